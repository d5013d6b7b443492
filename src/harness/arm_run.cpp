// The arm-on-the-wall experiment built from the library's own types and run. arm_force_position
// runs through here too (one ArmExperiment per variant), so a scenario describing one of its
// variants reproduces that variant's CSV and metrics.
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "daectl/analysis/force_position_tracking_metrics.hpp"
#include "daectl/controllers/sampled_force_sensor.hpp"
#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/io/metrics_table.hpp"
#include "daectl/io/sample_schema.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/loop_metrics.hpp"
#include "harness/arm_csv.hpp"
#include "harness/arm_experiment.hpp"
#include "harness/key_table.hpp"

namespace daectl::harness {
namespace {

using controllers::TsmForcePosition;
using Arm = TsmForcePosition::Arm;

/// The loop settings of the run: the run's own, then what arm_force_position has always set on
/// top (a small first step, a large step budget, tight absolute tolerances).
sim::LoopSettings loop_settings(const ArmExperiment& e) {
  sim::LoopSettings s = e.run.loop_settings();
  s.ida.initial_step = 1e-7;
  s.ida.max_steps_per_call = 100000;
  s.tolerances.position = 1e-11;
  s.tolerances.velocity = 1e-9;
  s.tolerances.controller_state = 1e-9;
  return s;
}

analysis::ForcePositionTrackingMetricSettings metric_settings(const ArmExperiment& e, const sim::LoopSettings& s) {
  return {.start_time = s.start_time, .transient = e.transient, .torque_jump_from = e.torque_jump_from,
          .settle_band = e.settle_band, .sample_period = e.run.sample_period};
}

/// The simulated arm: the model with its link masses and COM inertias × (1 + mismatch).
models::PlanarArmParams<2> plant_params(const ArmExperiment& e) {
  models::PlanarArmParams<2> p = e.model;
  p.link_mass *= 1.0 + e.mismatch;
  p.com_inertia *= 1.0 + e.mismatch;
  return p;
}

std::string wall_keys(const ArmExperiment& e) {
  return "plant.wall_x_m = " + format_real(e.wall_x) + " (plant.wall_slope_rad = " + format_real(e.wall_slope) + ")";
}

/// How `build` reports a failed step. As the library throws it (`kAsThrown`: what
/// arm_force_position has always printed), or (`kNamingKeys`, for `validate`, i.e. `daectl
/// check` and `daectl run`) as std::invalid_argument beginning with the scenario key that set
/// the value (`keys`; the scenario loader blames the message on that key's line or --set
/// argument), then the library's message. An empty `keys` keeps the message (the library's
/// own "Struct.field = ..." names its field).
enum class Failure { kAsThrown, kNamingKeys };

template <class Make>
auto guarded(Failure failure, const std::string& keys, Make&& make) {
  if (failure == Failure::kAsThrown) return make();
  try {
    return make();
  } catch (const std::exception& ex) {
    throw std::invalid_argument(keys.empty() ? std::string(ex.what()) : keys + ": " + ex.what());
  }
}

/// Everything of one run built and checked: the two arms, the reference, the law, the start.
struct ArmSetup {
  Arm model;
  Arm plant;
  trajectories::WallTrajectory reference;
  TsmForcePosition controller;
  Vector<double, 2> q0;
};

/// The library's objects of the run, in arm_force_position's order; each constructor checks
/// its part (the wall within reach, the path on the wall and in the workspace, the partition
/// along the path, the start pose reachable).
ArmSetup build(const ArmExperiment& e, Failure failure) {
  // the controller's nominal model, then the plant (the same geometry: the same reach check)
  const Arm model = guarded(failure, wall_keys(e), [&] { return Arm(e.model, e.wall()); });
  const Arm plant = guarded(failure, wall_keys(e), [&] { return Arm(plant_params(e), e.wall()); });
  const trajectories::WallTrajectory reference =
      guarded(failure, "reference (kind wall_path, x0_m = " + format_real(e.reference.path.x0) + ", amplitude_m = " +
                           format_real(e.reference.path.amplitude) + ") on the wall " + wall_keys(e),
              [&] { return trajectories::WallTrajectory(model, e.reference.params()); });
  const TsmForcePosition controller(model, e.gains);
  // the partition of §5 stays regular along the path ("TsmForcePositionGains.dependent_joint = ...")
  guarded(failure, "", [&] {
    controller.check_partition(reference);
    return 0;
  });
  const double theta_w = model.surface().slope_angle();
  const Vector<double, 2> q0 = guarded(failure, "plant.start_offset_m = " + format_real(e.start_offset), [&] {
    const Vector<double, 2> x0 =
        reference.at(0.0).cartesian + e.start_offset * Vector<double, 2>(-std::cos(theta_w), std::sin(theta_w));
    return Vector<double, 2>(plant.inverse_kinematics(x0));
  });
  return ArmSetup{model, plant, reference, controller, q0};
}

/// The checks of the values and their combinations (the same messages for every caller).
void check_values(const ArmExperiment& e) {
  e.run.validate();
  e.model.validate();
  if (!(e.mismatch > -1.0) || !std::isfinite(e.mismatch)) {
    throw std::invalid_argument("plant.mismatch = " + format_real(e.mismatch) + ": must be finite and greater than -1");
  }
  plant_params(e).validate();
  e.gains.validate();
  e.reference.params().validate();
  if (e.reference.on_wall) {
    const char* on_wall = ": only read with reference.on_wall = false (on the wall y_d = tan(theta_w) (x_w - x_d)); "
                          "set on_wall = false or leave it 0";
    if (e.reference.y0 != 0.0) throw std::invalid_argument("reference.y0_m = " + format_real(e.reference.y0) + on_wall);
    if (e.reference.y_amplitude != 0.0) {
      throw std::invalid_argument("reference.y_amplitude_m = " + format_real(e.reference.y_amplitude) + on_wall);
    }
  }
  if (e.force_measurement != ArmForceMeasurement::kConsistent && e.run.mode == LoopMode::kContinuous) {
    throw std::invalid_argument(
        std::string("controller.force_measurement = \"") +
        (e.force_measurement == ArmForceMeasurement::kAtSample ? "sample" : "previous") +
        "\" with mode = \"continuous\": a measured force is a sampled-mode element (the reading at a sample); "
        "use mode = \"sampled\" or force_measurement = \"consistent\"");
  }
  const sim::LoopSettings s = loop_settings(e);
  s.validate();
  metric_settings(e, s).validate();
  (void)e.disturbance.build();  // the library checks σ, amplitudes, frequencies and phases
}

}  // namespace

void validate(const ArmExperiment& e) {
  check_values(e);
  (void)build(e, Failure::kNamingKeys);  // reach, path, partition, start pose
}

analysis::MetricSet run_time_series(const ArmExperiment& e, const std::filesystem::path& csv_path, const RunMonitor& monitor) {
  check_values(e);
  const ArmSetup setup = build(e, Failure::kAsThrown);  // the library's messages, as arm_force_position prints them
  const Arm& plant = setup.plant;
  const sim::LoopSettings settings = loop_settings(e);

  io::SampleCsvWriter<ArmRow> csv(csv_path.string(), arm_csv_schema());
  analysis::ForcePositionTrackingMetrics<2> tracking(metric_settings(e, settings));
  const auto every = static_cast<std::uint64_t>(e.run.output_every);
  auto observe = [&](const auto& smp) {
    const trajectories::ArmWallReference& ref = smp.reference;  // the sample the controller followed
    ArmRow row;
    row.t = smp.t;
    row.q = smp.q;
    row.v = smp.v;
    row.x = plant.forward_kinematics(smp.q);
    row.x_d = ref.cartesian;
    row.lambda = smp.lambda(0);
    row.lambda_d = ref.force;
    row.u = smp.u;
    row.residual = smp.constraint_residual;
    // The normal force on the wall [N]: λ / (J_φ J_φᵀ) (docs/planar-arm-model.md).
    row.contact_force = smp.lambda(0) / plant.constraint_jacobian(smp.q).squaredNorm();
    tracking.add(row.t, row.x, row.x_d, row.lambda, row.lambda_d, row.u);
    if (static_cast<std::uint64_t>(smp.index) % every == 0 || e.run.is_last_sample(smp.t, settings.start_time)) {
      csv.write(row);
    }
    return monitor ? monitor(smp.t) : sim::LoopDecision::kContinue;
  };
  const sim::Disturbances<2> d = e.disturbance.build();
  // A measured force (sampled runs only: validate) breaks the λ/U loop of §9.1.
  const sim::LoopResult result = [&] {
    if (e.force_measurement != ArmForceMeasurement::kConsistent) {
      const controllers::SampledForceSensor<TsmForcePosition> sensor(
          setup.controller, e.force_measurement == ArmForceMeasurement::kPreviousSample
                                ? controllers::ForceMeasurement::kPreviousSample
                                : controllers::ForceMeasurement::kAtSampleBeforeUpdate);
      return sim::simulate(plant, sensor, setup.reference, setup.q0, Vector<double, 2>::Zero(), d, settings, observe);
    }
    return sim::simulate(plant, setup.controller, setup.reference, setup.q0, Vector<double, 2>::Zero(), d, settings, observe);
  }();
  if (result.stopped_by_observer) throw RunInterrupted(result.final_time);  // the CSV stays .partial
  csv.commit();
  analysis::MetricSet metrics = tracking.metrics();
  sim::append_loop_metrics(metrics, result);
  return metrics;
}

namespace {
/// The metrics file of one run; first column `variant`, as arm_force_position_metrics.csv, so
/// that one stored reference serves both (a named function: GCC 12 warns of a temporary table).
io::MetricsTable arm_metrics_table(const std::string& name, const analysis::MetricSet& metrics) {
  io::MetricsTable table("variant");
  table.add_run(name, metrics);
  return table;
}
}  // namespace

analysis::MetricSet run(const ArmExperiment& e, const std::filesystem::path& out_dir, const RunMonitor& monitor) {
  analysis::MetricSet metrics = run_time_series(e, out_dir / (e.run.name + ".csv"), monitor);
  arm_metrics_table(e.run.name, metrics).write_csv((out_dir / "metrics.csv").string());
  return metrics;
}

}  // namespace daectl::harness
