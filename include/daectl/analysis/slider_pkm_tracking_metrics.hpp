#pragma once
/// \file
/// The tracking metrics of a run of the redundantly actuated slider manipulator
/// (`models::SliderPm3`, coordinates q = [y, z, β]; docs/examples.md, "Metrics"), computed from
/// every control sample: per-axis maximum and RMS of |q_d − q| after the transient, and the four
/// slider forces F (RMS and maximum over the run, maximum after the transient, chattering index).
///
///     analysis::SliderPkmTrackingMetrics metrics({.transient = 1.0});
///     ... in the loop's observer:  metrics.add(sample);
///     analysis::MetricSet m = metrics.metrics();   // then sim::append_loop_metrics(m, result)

#include <array>
#include <cstddef>

#include "daectl/analysis/accumulators.hpp"
#include "daectl/analysis/metric_set.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::analysis {

struct SliderPkmTrackingMetricSettings {
  double start_time = 0.0;  ///< [s] time of the run's first sample
  double transient = 1.0;   ///< [s] errors (and the "after transient" force) count from start_time + transient

  void validate() const {
    require("SliderPkmTrackingMetricSettings.start_time", start_time, finite_number);
    require("SliderPkmTrackingMetricSettings.transient", transient, non_negative_finite);
  }
};

class SliderPkmTrackingMetrics {
 public:
  explicit SliderPkmTrackingMetrics(const SliderPkmTrackingMetricSettings& settings)
      : transient_end_((settings.validate(), settings.start_time + settings.transient)) {}

  /// One control sample at time t: the measured pose q = [y, z, β], the reference q_d the
  /// controller followed and the slider forces F held from t on [N].
  void add(double t, const Vector3d& q, const Vector3d& q_d, const Vector<double, 4>& force) noexcept {
    if (t >= transient_end_ - 1e-12) {  // the sample at the transient's end counts despite rounding
      const Vector3d error = (q_d - q).cwiseAbs();
      for (std::size_t i = 0; i < 3; ++i) axis_error_[i].add(error[static_cast<int>(i)]);
      for (int i = 0; i < 4; ++i) force_after_.add(force[i]);
    }
    for (int i = 0; i < 4; ++i) force_.add(force[i]);
    variation_.add(t, force);
  }

  /// A loop sample of `models::SliderPm3` following a `trajectories::TaskSample` reference.
  template <class Sample>
  void add(const Sample& s) noexcept {
    add(s.t, s.q, s.reference.position, s.u);
  }

  /// max/rms error per axis after the transient (y, z [m], β [rad]), rms/max slider force over
  /// the run [N], max force after the transient [N], chattering index [N/s].
  [[nodiscard]] MetricSet metrics() const {
    MetricSet m;
    m.add("max_error_y_m", axis_error_[0].max())
        .add("max_error_z_m", axis_error_[1].max())
        .add("max_error_beta_rad", axis_error_[2].max())
        .add("rms_error_y_m", axis_error_[0].rms())
        .add("rms_error_z_m", axis_error_[1].rms())
        .add("rms_error_beta_rad", axis_error_[2].rms())
        .add("rms_slider_force_N", force_.rms())
        .add("max_slider_force_N", force_.max())
        .add("max_slider_force_after_transient_N", force_after_.max())
        .add("chattering_index_N_per_s", variation_.per_second());
    return m;
  }

 private:
  double transient_end_;
  std::array<RmsMax, 3> axis_error_;
  RmsMax force_, force_after_;
  TotalVariation<4> variation_;
};

}  // namespace daectl::analysis
