#pragma once
/// \file
/// The tracking metrics of a Delta-robot run (docs/examples.md, "Metrics"), computed from every
/// control sample: joint errors θ − θ_d after the transient and over the whole run, the
/// Cartesian error ‖P − P_d‖ after the transient, the settling time of ‖θ − θ_d‖∞ into a band,
/// and the motor torques (RMS, maximum, chattering index).
///
///     analysis::DeltaTrackingMetrics metrics({.start_time = 0.0, .transient = 1.0,
///                                             .settle_band = 1e-2, .sample_period = 1e-3});
///     ... in the loop's observer:  metrics.add(sample);
///     analysis::MetricSet m = metrics.metrics();   // then sim::append_loop_metrics(m, result)
///
/// The loop's own figures (constraint residual, IDA counters, wall time) come from the
/// `sim::LoopResult` through `sim::append_loop_metrics` (daectl/sim/loop_metrics.hpp).

#include "daectl/analysis/accumulators.hpp"
#include "daectl/analysis/metric_set.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::analysis {

struct DeltaTrackingMetricSettings {
  double start_time = 0.0;      ///< [s] time of the run's first sample
  double transient = 1.0;       ///< [s] the "after the transient" metrics count from start_time + transient
  double settle_band = 1e-2;    ///< [rad] band on ‖θ − θ_d‖∞ for the settling time
  double sample_period = 1e-3;  ///< [s] control sample period (the settling time resolves one sample)

  void validate() const {
    require("DeltaTrackingMetricSettings.start_time", start_time, finite_number);
    require("DeltaTrackingMetricSettings.transient", transient, non_negative_finite);
    require("DeltaTrackingMetricSettings.settle_band", settle_band, positive_finite);
    require("DeltaTrackingMetricSettings.sample_period", sample_period, positive_finite);
  }
};

class DeltaTrackingMetrics {
 public:
  explicit DeltaTrackingMetrics(const DeltaTrackingMetricSettings& settings)
      : settings_((settings.validate(), settings)),
        transient_end_(settings.start_time + settings.transient),
        settling_(settings.settle_band, settings.start_time) {}

  /// One control sample at time t: measured joint angles θ and platform position P, the
  /// reference θ_d, P_d the controller followed, and the torque u held from t on.
  void add(double t, const Vector3d& theta, const Vector3d& theta_d, const Vector3d& p, const Vector3d& p_d,
           const Vector3d& u) noexcept {
    const Vector3d joint_error = theta - theta_d;
    const double worst_joint = joint_error.cwiseAbs().maxCoeff();
    joint_all_.add(worst_joint);
    settling_.add(t, worst_joint, t + settings_.sample_period);
    if (t >= transient_end_ - 1e-12) {  // the sample at the transient's end counts despite rounding
      for (int i = 0; i < 3; ++i) joint_after_.add(joint_error(i));
      cartesian_after_.add((p - p_d).norm());
    }
    for (int i = 0; i < 3; ++i) torque_.add(u(i));
    variation_.add(t, u);
  }

  /// A loop sample of a Delta robot (`s.q = [θ; P]`) following a `trajectories::JointReference`.
  template <class Sample>
  void add(const Sample& s) noexcept {
    add(s.t, s.q.template head<3>(), s.reference.position, s.q.template tail<3>(), s.reference.cartesian.position,
        s.u);
  }

  /// rms/max joint error after the transient [rad], max joint error over the run [rad], rms/max
  /// Cartesian error after the transient [m], settling time [s] (NaN if never settled), rms/max
  /// torque [N·m] and the chattering index [N·m/s].
  [[nodiscard]] MetricSet metrics() const {
    MetricSet m;
    m.add("rms_joint_error_rad", joint_after_.rms())
        .add("max_joint_error_rad", joint_after_.max())
        .add("max_joint_error_total_rad", joint_all_.max())
        .add("rms_cartesian_error_m", cartesian_after_.rms())
        .add("max_cartesian_error_m", cartesian_after_.max())
        .add("settling_time_s", settling_.time())
        .add("rms_torque_Nm", torque_.rms())
        .add("max_torque_Nm", torque_.max())
        .add("chattering_index_Nm_per_s", variation_.per_second());
    return m;
  }

 private:
  DeltaTrackingMetricSettings settings_;
  double transient_end_;
  RmsMax joint_after_, cartesian_after_, joint_all_, torque_;
  SettlingTime settling_;
  TotalVariation<3> variation_;
};

}  // namespace daectl::analysis
