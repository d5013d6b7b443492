// The Delta experiment built from the library's own types and run. The Delta example programs
// run through here too (examples/common/delta_scenario.hpp maps their flags onto a
// DeltaExperiment), so a scenario describing a program's flags reproduces its CSV and metrics.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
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

sim::LoopSettings loop_settings(const DeltaExperiment& e) {
  sim::LoopSettings s;
  s.duration = e.duration;
  s.sample_period = e.sample_period;
  s.mode = e.mode == LoopMode::kContinuous ? sim::ControllerMode::kContinuous : sim::ControllerMode::kSampled;
  s.restart = e.restart == RestartKind::kReinit     ? sim::RestartPolicy::kReinitialize
              : e.restart == RestartKind::kContinue ? sim::RestartPolicy::kContinue
                                                    : sim::RestartPolicy::kShiftHistory;
  s.ida.relative_tolerance = e.rtol;  // everything else: the library's defaults
  return s;
}

DeltaPath path(const DeltaExperiment& e) {
  if (e.reference == DeltaReferenceKind::kCircle) {
    return DeltaPath(trajectories::Circle(e.circle.radius, e.circle.omega, e.circle.z0));
  }
  const FigureEightParams& f = e.figure_eight;
  return DeltaPath(trajectories::FigureEight(f.amplitude_x, f.amplitude_y, f.omega, f.z0));
}

sim::Disturbances<6> disturbances(const DeltaExperiment& e) {
  sim::Disturbances<6> d;
  if (!(e.noise_sigma.array() == 0.0).all()) d.noise = WhiteNoise<6>(e.noise_sigma, e.seed);
  for (const SinusoidTerm& term : e.sinusoids) d.smooth.add(term.amplitude, term.angular_frequency, term.phase);
  return d;
}

analysis::DeltaTrackingMetricSettings metric_settings(const DeltaExperiment& e, const sim::LoopSettings& s) {
  return {.start_time = s.start_time, .transient = e.transient, .settle_band = e.settle_band,
          .sample_period = e.sample_period};
}

template <class Controller>
analysis::MetricSet run_with(const Controller& controller, const models::DeltaRobotd& plant, const DeltaReference& reference,
                             const Vector<double, 6>& s0, const DeltaExperiment& e, const std::filesystem::path& csv_path) {
  using Sample = typename sim::ClosedLoop<models::DeltaRobotd, Controller, DeltaReference>::Sample;
  const double limit = e.torque_limit();
  io::SampleCsvWriter<Sample> csv(csv_path.string(),
                                  delta_csv_schema<Sample>(std::isfinite(limit) ? limit : 0.0));
  const sim::LoopSettings settings = loop_settings(e);
  analysis::DeltaTrackingMetrics tracking(metric_settings(e, settings));
  const auto every = static_cast<std::uint64_t>(e.output_every);
  auto observer = [&](const Sample& s) {
    tracking.add(s);  // with the reference sample the controller followed
    const bool last = s.t >= settings.start_time + e.duration - 0.5 * e.sample_period;
    if (static_cast<std::uint64_t>(s.index) % every == 0 || last) csv.write(s);
  };
  const sim::LoopResult result =
      sim::simulate(plant, controller, reference, s0, Vector<double, 6>::Zero(), disturbances(e), settings, observer);
  csv.commit();
  analysis::MetricSet metrics = tracking.metrics();
  sim::append_loop_metrics(metrics, result);
  return metrics;
}

}  // namespace

void validate(const DeltaExperiment& e) {
  const bool name_ok = !e.name.empty() && e.name.size() <= 64 && std::all_of(e.name.begin(), e.name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
  if (!name_ok) {
    throw std::invalid_argument("name = \"" + e.name + "\": must be 1 to 64 letters, digits, '_' or '-' (it names the CSV file)");
  }
  e.model.validate();
  if (!(e.mismatch > -1.0) || !std::isfinite(e.mismatch)) {
    throw std::invalid_argument("plant.mismatch = " + std::to_string(e.mismatch) + ": must be finite and greater than -1");
  }
  (void)e.model.with_inertia_scale(1.0 + e.mismatch);
  if (e.controller == DeltaControllerKind::kBackstepping) e.backstepping.validate();
  else e.dsc_smc.validate();
  const sim::LoopSettings s = loop_settings(e);
  s.validate();
  metric_settings(e, s).validate();
  if (e.sinusoids.size() > static_cast<std::size_t>(SinusoidalDisturbance<6>::kMaxTerms)) {
    throw std::invalid_argument("disturbance.sinusoid: at most " + std::to_string(SinusoidalDisturbance<6>::kMaxTerms) +
                                " terms, got " + std::to_string(e.sinusoids.size()));
  }
  (void)disturbances(e);  // the library checks σ, amplitudes, frequencies and phases
  if (e.output_every < 1) throw std::invalid_argument("output.every = " + std::to_string(e.output_every) + ": must be at least 1");
}

analysis::MetricSet run_time_series(const DeltaExperiment& e, const std::filesystem::path& csv_path) {
  validate(e);
  const models::DeltaRobotd nominal(e.model);
  const models::DeltaRobotd plant(e.model.with_inertia_scale(1.0 + e.mismatch));
  const DeltaReference reference(nominal, path(e));
  const Vector3d p_start = e.start == DeltaStartPose::kLarge
                               ? Vector3d(0.31, -0.01, -0.695)
                               : Vector3d(reference.at(0.0).cartesian.position + Vector3d(0.01, -0.01, 0.005));
  Vector<double, 6> s0;
  s0.head<3>() = models::inverse_kinematics(nominal, p_start);
  s0.tail<3>() = p_start;

  return e.controller == DeltaControllerKind::kBackstepping
             ? run_with(controllers::Backstepping(nominal, e.backstepping), plant, reference, s0, e, csv_path)
             : run_with(controllers::DscSmc(nominal, e.dsc_smc), plant, reference, s0, e, csv_path);
}

analysis::MetricSet run(const DeltaExperiment& e, const std::filesystem::path& out_dir) {
  analysis::MetricSet metrics = run_time_series(e, out_dir / (e.name + ".csv"));
  io::MetricsTable table("controller");
  table.add_run(e.name, metrics);
  table.write_csv((out_dir / "metrics.csv").string());
  return metrics;
}

}  // namespace daectl::harness
