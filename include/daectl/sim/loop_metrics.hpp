#pragma once
/// \file
/// The loop's own metrics of a run, the same for every model (docs/examples.md, "Metrics"),
/// appended after the tracking metrics of one of the recorders in daectl/analysis/:
///
/// | name | meaning |
/// |---|---|
/// | `max_constraint_residual_m` | max ‖Φ(q)‖∞ over the samples (model units: m for the shipped models; 0 for a model without constraints) |
/// | `ida_steps`, `ida_residual_evals`, `ida_jacobian_evals`, `ida_error_test_failures`, `ida_convergence_failures` | IDA's counters over the run (counts) |
/// | `samples` | control samples taken (count) |
/// | `wall_us_per_sample` | wall time of controller + integrator per control sample [µs], the observer excluded |

#include "daectl/analysis/metric_set.hpp"
#include "daectl/sim/closed_loop.hpp"

namespace daectl::sim {

/// The one timing metric of every run.
inline constexpr const char* kWallTimeMetric = "wall_us_per_sample";

/// Appends the loop metrics of `result` to `metrics` (the table above, in that order).
inline analysis::MetricSet& append_loop_metrics(analysis::MetricSet& metrics, const LoopResult& result) {
  using analysis::MetricKind;
  const auto count = [](long n) { return static_cast<double>(n); };
  metrics.add("max_constraint_residual_m", result.max_constraint_residual)
      .add("ida_steps", count(result.ida.steps), MetricKind::kCount)
      .add("ida_residual_evals", count(result.ida.residual_evaluations), MetricKind::kCount)
      .add("ida_jacobian_evals", count(result.ida.jacobian_evaluations), MetricKind::kCount)
      .add("ida_error_test_failures", count(result.ida.error_test_failures), MetricKind::kCount)
      .add("ida_convergence_failures", count(result.ida.nonlinear_convergence_failures), MetricKind::kCount)
      .add("samples", count(result.samples), MetricKind::kCount)
      .add(kWallTimeMetric, result.microseconds_per_sample());
  return metrics;
}

}  // namespace daectl::sim
