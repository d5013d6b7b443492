#pragma once
/// \file
/// Every API header of `daectl/sim/`: the closed-loop simulator on SUNDIALS IDA (link daectl::sim).
/// One include for users who want the whole part; each header also stands alone.
/// (tests/tools/check_umbrella_headers.cmake keeps this list complete.)

#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/consistent_ic.hpp"
#include "daectl/sim/ggl_system.hpp"
#include "daectl/sim/ida_stepper.hpp"
#include "daectl/sim/loop_metrics.hpp"
