#pragma once
// The key tables of the arm-on-the-wall experiments (src/harness/key_table.hpp): every section,
// kind and key an `arm_on_wall` scenario may hold, with its default (read from a
// default-constructed ArmExperiment), unit, range and documentation.

#include "harness/arm_experiment.hpp"
#include "harness/key_table.hpp"

namespace daectl::harness {

/// The arm schema (built once).
const Schema<ArmExperiment>& arm_schema();

}  // namespace daectl::harness
