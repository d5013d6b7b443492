#pragma once
// One experiment of the two-link arm sliding on the inclined wall under terminal-sliding
// position/force control (docs/theory/arm-on-wall.md, docs/arm-force-position.md) as plain C++
// values (no TOML, no CLI): what an `arm_on_wall` scenario file resolves to (docs/scenarios.md).
// Every field is a library type or maps onto one in `run` (src/harness/arm_run.cpp); the
// defaults are those of arm_force_position's `continuous` variant, so a default-constructed
// experiment is `arm_force_position --variants continuous` with its default flags. The
// program maps its flags onto one ArmExperiment per variant (examples/arm_force_position.cpp).

#include <filesystem>

#include "daectl/analysis/metric_set.hpp"
#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/trajectories/wall_trajectory.hpp"
#include "harness/run_settings.hpp"

namespace daectl::harness {

/// Which contact force the sampled law sees (docs/theory/arm-on-wall.md §9.1): the force solved
/// consistently with its own output (TsmForcePosition as it is), or a measured one
/// (controllers::SampledForceSensor with ForceMeasurement::kAtSampleBeforeUpdate /
/// kPreviousSample). The measured ones are sampled-mode only.
enum class ArmForceMeasurement { kConsistent, kAtSample, kPreviousSample };

/// The path of WallTrajectoryParams with its two NaN-means-on-the-wall fields made explicit:
/// `on_wall` (y_d = tan θ_w (x_w − x_d)) or y_d = y0 + B sin ωt with the given y0, B.
struct WallPathSettings {
  trajectories::WallTrajectoryParams path{};  ///< y0 and y_amplitude are not read (see below)
  bool on_wall = true;
  double y0 = 0.0;           ///< [m], only with on_wall = false
  double y_amplitude = 0.0;  ///< [m], only with on_wall = false

  /// The library's parameters: NaN y0, y_amplitude (on the wall) or the explicit values.
  [[nodiscard]] trajectories::WallTrajectoryParams params() const {
    trajectories::WallTrajectoryParams p = path;
    if (!on_wall) {
      p.y0 = y0;
      p.y_amplitude = y_amplitude;
    }
    return p;
  }
};

struct ArmExperiment {
  // the run: arm_force_position's `continuous` variant: 10 s at Ts = 1 ms, the law inside the
  // DAE residual, IDA re-initialized at every sample (the history shift is not reliable on this
  // loop: docs/ida-sampled-loops.md, "Limits"), rtol 1e-9, every sample in the CSV
  RunSettings run{.name = "continuous", .mode = LoopMode::kContinuous, .restart = RestartKind::kReinit, .rtol = 1e-9};

  // plant: the controller's model is `model` on `wall`; the simulated arm is `model` with its
  // link masses and COM inertias scaled by 1 + mismatch (geometry, damping and gravity kept).
  models::PlanarArmParams<2> model = models::PlanarArmParams<2>::two_link_paper();  // ParraVega2001 Table I
  double mismatch = 0.0;
  double wall_slope = 0.804;  ///< θ_w [rad] (docs/theory/arm-on-wall.md §4)
  double wall_x = 1.0;        ///< x_w [m], where the wall crosses y = 0
  /// The start, at rest on the wall: X_d(0) + start_offset (−cos θ_w, sin θ_w), i.e. this far
  /// up the wall from the reference's start [m].
  double start_offset = 0.05;

  // controller: TsmForcePosition with these gains (Set C, the continuous set, by default; the
  // sampled variants use TsmForcePositionGains::sampled_set(), Set S), and the force it reads
  controllers::TsmForcePositionGains gains{};
  ArmForceMeasurement force_measurement = ArmForceMeasurement::kConsistent;

  // reference: trajectories::WallTrajectory on the controller's model
  WallPathSettings reference{};

  // disturbances on the joint torques q = [q1, q2] [N·m]: none by default (seed 1)
  DisturbanceSettings<2> disturbance{};

  // metrics (analysis::ForcePositionTrackingMetrics)
  double transient = 2.0;         ///< [s] errors after the transient from t >= transient
  double torque_jump_from = 1.0;  ///< [s] the largest torque jump from t >= torque_jump_from
  double settle_band = 1e-6;      ///< [m] band on ‖X − X_d‖ of the settling time

  [[nodiscard]] models::InclinedWall<double> wall() const { return models::InclinedWall<double>(wall_slope, wall_x); }
};

/// Checks what the key tables cannot, with the library's own validation: the parameters, the
/// gains, the loop and metric settings, the disturbances; the wall within the arm's reach
/// (models::PlanarArm), the path on the wall, in the workspace and away from IK singularities
/// (trajectories::WallTrajectory), a regular partition along it
/// (TsmForcePosition::check_partition), the start pose reachable; and the combinations (a
/// measured force only in sampled mode, the duration a whole number of sample periods).
/// Throws std::invalid_argument: the library's message, for the built objects after the scenario
/// key that set the value ("plant.wall_x_m = 3.0 (...): InclinedWall.x_intercept = 3 m ...").
void validate(const ArmExperiment& e);

/// Runs the experiment with the library's types: writes `<out_dir>/<name>.csv` (the arm CSV,
/// src/harness/arm_csv.hpp) and `<out_dir>/metrics.csv` (io::MetricsTable, first column
/// `variant` = the run's name, as arm_force_position_metrics.csv) and returns the metrics
/// (analysis::ForcePositionTrackingMetrics, then sim::append_loop_metrics). Throws
/// sim::SimulationError when the loop fails (the CSV is then left as `<name>.csv.partial`),
/// RunInterrupted when `monitor` stopped it (the same), std::invalid_argument for invalid
/// values, std::runtime_error when a file cannot be written.
analysis::MetricSet run(const ArmExperiment& e, const std::filesystem::path& out_dir, const RunMonitor& monitor = {});

/// The run of `run` without its metrics file: writes only the time series to `csv_path` and
/// returns the metrics (arm_force_position gathers its variants in one table). It checks what
/// `validate` checks; a failure of the built objects (wall, path, partition, start) is thrown
/// as the library throws it, without the scenario key (what arm_force_position prints).
analysis::MetricSet run_time_series(const ArmExperiment& e, const std::filesystem::path& csv_path,
                                    const RunMonitor& monitor = {});

}  // namespace daectl::harness
