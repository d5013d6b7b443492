#pragma once
/// \file
/// Every API header of `daectl/controllers/`: the control laws (Delta, slider PKM, arm on the wall), the PKM compensators and the sampled force sensor.
/// One include for users who want the whole part; each header also stands alone.
/// (tests/tools/check_umbrella_headers.cmake keeps this list complete.)

#include "daectl/controllers/backstepping.hpp"
#include "daectl/controllers/decoupled_ntsmc.hpp"
#include "daectl/controllers/dsc_smc.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_compensator_training.hpp"
#include "daectl/controllers/pkm_law_terms.hpp"
#include "daectl/controllers/pkm_smc.hpp"
#include "daectl/controllers/sampled_force_sensor.hpp"
#include "daectl/controllers/tsm_force_position.hpp"
