#pragma once
/// \file
/// The tracking metrics of a force/position run of a planar arm on a wall (docs/examples.md,
/// "Metrics"; docs/arm-force-position.md), computed from every control sample: the Cartesian
/// error ‖X − X_d‖ and the force error λ − λ_d after the transient (λ is the contact
/// multiplier, in N·m² for the unit-normal wall), the settling time of ‖X − X_d‖ into a band,
/// the joint torques (RMS, maximum, chattering index) and the largest torque jump between two
/// samples once the start-up is over.
///
///     analysis::ForcePositionTrackingMetrics<2> metrics({.transient = 2.0, .torque_jump_from = 1.0,
///                                                        .settle_band = 1e-6, .sample_period = 1e-3});
///     ... in the loop's observer:  metrics.add(t, x, x_d, lambda, lambda_d, u);
///     analysis::MetricSet m = metrics.metrics();   // then sim::append_loop_metrics(m, result)

#include <algorithm>

#include "daectl/analysis/accumulators.hpp"
#include "daectl/analysis/metric_set.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::analysis {

struct ForcePositionTrackingMetricSettings {
  double start_time = 0.0;        ///< [s] time of the run's first sample
  double transient = 2.0;         ///< [s] the position and force errors count from start_time + transient
  double torque_jump_from = 1.0;  ///< [s] the torque jump counts from start_time + torque_jump_from
  double settle_band = 1e-6;      ///< [m] band on ‖X − X_d‖ for the settling time
  double sample_period = 1e-3;    ///< [s] control sample period (the settling time resolves one sample)

  void validate() const {
    require("ForcePositionTrackingMetricSettings.start_time", start_time, finite_number);
    require("ForcePositionTrackingMetricSettings.transient", transient, non_negative_finite);
    require("ForcePositionTrackingMetricSettings.torque_jump_from", torque_jump_from, non_negative_finite);
    require("ForcePositionTrackingMetricSettings.settle_band", settle_band, positive_finite);
    require("ForcePositionTrackingMetricSettings.sample_period", sample_period, positive_finite);
  }
};

/// `NU` joint torques.
template <int NU>
class ForcePositionTrackingMetrics {
 public:
  explicit ForcePositionTrackingMetrics(const ForcePositionTrackingMetricSettings& settings)
      : settings_((settings.validate(), settings)),
        transient_end_(settings.start_time + settings.transient),
        jump_from_(settings.start_time + settings.torque_jump_from),
        settling_(settings.settle_band, settings.start_time) {}

  /// One control sample at time t: the end-effector position X and its reference X_d [m], the
  /// contact multiplier λ and its reference λ_d, and the torques u held from t on [N·m].
  void add(double t, const Vector<double, 2>& x, const Vector<double, 2>& x_d, double lambda, double lambda_d,
           const Vector<double, NU>& u) noexcept {
    const double position_error = (x - x_d).norm();
    if (t >= transient_end_ - 1e-12) {  // the sample at the window's start counts despite rounding
      position_.add(position_error);
      force_.add(lambda - lambda_d);
    }
    settling_.add(t, position_error, t + settings_.sample_period);
    for (int i = 0; i < NU; ++i) torque_.add(u(i));
    variation_.add(t, u);
    if (t >= jump_from_ - 1e-12) max_jump_ = std::max(max_jump_, (u - u_previous_).cwiseAbs().maxCoeff());
    u_previous_ = u;
  }

  /// max/rms Cartesian error [m] and force error [N·m²] after the transient, settling time [s]
  /// (NaN if never settled), rms/max torque [N·m], chattering index [N·m/s], largest torque
  /// jump [N·m].
  [[nodiscard]] MetricSet metrics() const {
    MetricSet m;
    m.add("max_cartesian_error_m", position_.max())
        .add("rms_cartesian_error_m", position_.rms())
        .add("max_force_error_Nm2", force_.max())
        .add("rms_force_error_Nm2", force_.rms())
        .add("settling_time_s", settling_.time())
        .add("rms_torque_Nm", torque_.rms())
        .add("max_torque_Nm", torque_.max())
        .add("chattering_index_Nm_per_s", variation_.per_second())
        .add("max_torque_jump_Nm", max_jump_);
    return m;
  }

 private:
  ForcePositionTrackingMetricSettings settings_;
  double transient_end_;
  double jump_from_;
  RmsMax position_, force_, torque_;
  SettlingTime settling_;
  TotalVariation<NU> variation_;
  double max_jump_ = 0.0;
  Vector<double, NU> u_previous_ = Vector<double, NU>::Zero();
};

}  // namespace daectl::analysis
