#pragma once
// The key tables of the Delta robot's experiments (src/harness/key_table.hpp): every section,
// kind and key a Delta scenario may hold, with its default (read from a default-constructed
// DeltaExperiment), unit, range and documentation.

#include "harness/delta_experiment.hpp"
#include "harness/key_table.hpp"

namespace daectl::harness {

/// The Delta schema (built once). Adding a Delta controller kind: one `Kind` in the controller
/// section here, one enum value and one branch in `run` (src/harness/delta_run.cpp).
const Schema<DeltaExperiment>& delta_schema();

}  // namespace daectl::harness
