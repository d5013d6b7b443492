#pragma once
// The key tables of the slider PKM's experiments (src/harness/key_table.hpp): every section,
// kind and key a `slider_pkm` scenario may hold, with its default (read from a
// default-constructed PkmExperiment), unit, range and documentation.

#include "harness/key_table.hpp"
#include "harness/pkm_experiment.hpp"

namespace daectl::harness {

/// The slider-PKM schema (built once). Adding a PKM controller or compensator kind: one `Kind`
/// in its section here, one enum value and one branch in src/harness/pkm_run.cpp.
const Schema<PkmExperiment>& pkm_schema();

}  // namespace daectl::harness
