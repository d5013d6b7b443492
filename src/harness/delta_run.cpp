// The Delta experiment built from the library's own types and run. The Delta example programs
// run through here too (examples/common/delta_scenario.hpp maps their flags onto a
// DeltaExperiment), so a scenario describing a program's flags reproduces its CSV and metrics.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "daectl/analysis/delta_tracking_metrics.hpp"
#include "daectl/controllers/backstepping.hpp"
#include "daectl/controllers/dsc_smc.hpp"
#include "daectl/io/metrics_table.hpp"
#include "daectl/io/sample_schema.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/loop_metrics.hpp"
#include "harness/delta_csv.hpp"
#include "harness/delta_experiment.hpp"

namespace daectl::harness {
namespace {

DeltaPath path(const DeltaExperiment& e) {
  if (e.reference == DeltaReferenceKind::kCircle) {
    return DeltaPath(trajectories::Circle(e.circle.radius, e.circle.omega, e.circle.z0));
  }
  const FigureEightParams& f = e.figure_eight;
  return DeltaPath(trajectories::FigureEight(f.amplitude_x, f.amplitude_y, f.omega, f.z0));
}

analysis::DeltaTrackingMetricSettings metric_settings(const DeltaExperiment& e, const sim::LoopSettings& s) {
  return {.start_time = s.start_time, .transient = e.transient, .settle_band = e.settle_band,
          .sample_period = e.run.sample_period};
}

template <class Controller>
analysis::MetricSet run_with(const Controller& controller, const models::DeltaRobotd& plant, const DeltaReference& reference,
                             const Vector<double, 6>& s0, const DeltaExperiment& e, const std::filesystem::path& csv_path,
                             const RunMonitor& monitor) {
  using Sample = typename sim::ClosedLoop<models::DeltaRobotd, Controller, DeltaReference>::Sample;
  const double limit = e.torque_limit();
  io::SampleCsvWriter<Sample> csv(csv_path.string(),
                                  delta_csv_schema<Sample>(std::isfinite(limit) ? limit : 0.0));
  const sim::LoopSettings settings = e.run.loop_settings();
  analysis::DeltaTrackingMetrics tracking(metric_settings(e, settings));
  const auto every = static_cast<std::uint64_t>(e.run.output_every);
  auto observer = [&](const Sample& s) {
    tracking.add(s);  // with the reference sample the controller followed
    if (static_cast<std::uint64_t>(s.index) % every == 0 || e.run.is_last_sample(s.t, settings.start_time)) csv.write(s);
    return monitor ? monitor(s.t) : sim::LoopDecision::kContinue;
  };
  const sim::LoopResult result =
      sim::simulate(plant, controller, reference, s0, Vector<double, 6>::Zero(), e.disturbance.build(), settings, observer);
  if (result.stopped_by_observer) throw RunInterrupted(result.final_time);  // the CSV stays .partial
  csv.commit();
  analysis::MetricSet metrics = tracking.metrics();
  sim::append_loop_metrics(metrics, result);
  return metrics;
}

/// The start at rest: the pose of `plant.start_pose` and its joint angles by IK (throws
/// std::invalid_argument naming the key when the pose is out of reach).
Vector<double, 6> start_state(const DeltaExperiment& e, const models::DeltaRobotd& nominal, const DeltaReference& reference) {
  try {
    const Vector3d p_start = e.start == DeltaStartPose::kLarge
                                 ? Vector3d(0.31, -0.01, -0.695)
                                 : Vector3d(reference.at(0.0).cartesian.position + Vector3d(0.01, -0.01, 0.005));
    Vector<double, 6> s0;
    s0.head<3>() = models::inverse_kinematics(nominal, p_start);
    s0.tail<3>() = p_start;
    return s0;
  } catch (const std::exception& ex) {
    throw std::invalid_argument(std::string("plant.start_pose = \"") + (e.start == DeltaStartPose::kLarge ? "large" : "small") +
                                "\": the start pose or the reference at t = 0 is not available on this robot: " + ex.what());
  }
}

}  // namespace

void validate(const DeltaExperiment& e) {
  e.run.validate();
  e.model.validate();
  if (!(e.mismatch > -1.0) || !std::isfinite(e.mismatch)) {
    throw std::invalid_argument("plant.mismatch = " + std::to_string(e.mismatch) + ": must be finite and greater than -1");
  }
  (void)e.model.with_inertia_scale(1.0 + e.mismatch);
  if (e.controller == DeltaControllerKind::kBackstepping) e.backstepping.validate();
  else e.dsc_smc.validate();
  const sim::LoopSettings s = e.run.loop_settings();
  s.validate();
  metric_settings(e, s).validate();
  (void)e.disturbance.build();  // the library checks σ, amplitudes, frequencies and phases
  const models::DeltaRobotd nominal(e.model);
  std::optional<DeltaReference> reference;
  try {
    reference.emplace(nominal, path(e));
  } catch (const std::exception& ex) {
    throw std::invalid_argument(std::string("reference: the path does not start inside the workspace of this robot: ") + ex.what());
  }
  (void)start_state(e, nominal, *reference);  // the start is reachable
}

analysis::MetricSet run_time_series(const DeltaExperiment& e, const std::filesystem::path& csv_path, const RunMonitor& monitor) {
  validate(e);
  const models::DeltaRobotd nominal(e.model);
  const models::DeltaRobotd plant(e.model.with_inertia_scale(1.0 + e.mismatch));
  const DeltaReference reference(nominal, path(e));
  const Vector<double, 6> s0 = start_state(e, nominal, reference);

  return e.controller == DeltaControllerKind::kBackstepping
             ? run_with(controllers::Backstepping(nominal, e.backstepping), plant, reference, s0, e, csv_path, monitor)
             : run_with(controllers::DscSmc(nominal, e.dsc_smc), plant, reference, s0, e, csv_path, monitor);
}

analysis::MetricSet run(const DeltaExperiment& e, const std::filesystem::path& out_dir, const RunMonitor& monitor) {
  analysis::MetricSet metrics = run_time_series(e, out_dir / (e.run.name + ".csv"), monitor);
  io::MetricsTable table("controller");
  table.add_run(e.run.name, metrics);
  table.write_csv((out_dir / "metrics.csv").string());
  return metrics;
}

}  // namespace daectl::harness
