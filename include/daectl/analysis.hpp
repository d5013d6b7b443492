#pragma once
/// \file
/// Every API header of `daectl/analysis/`: the metrics of closed-loop runs (accumulators, the
/// named metric set, and the tracking-metric recorders of the shipped robots); no SUNDIALS.
/// One include for users who want the whole part; each header also stands alone.
/// (tests/tools/check_umbrella_headers.cmake keeps this list complete.)

#include "daectl/analysis/accumulators.hpp"
#include "daectl/analysis/delta_tracking_metrics.hpp"
#include "daectl/analysis/force_position_tracking_metrics.hpp"
#include "daectl/analysis/metric_set.hpp"
#include "daectl/analysis/slider_pkm_tracking_metrics.hpp"
