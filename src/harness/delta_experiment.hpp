#pragma once
// One Delta-robot experiment as plain C++ values (no TOML, no CLI): what a scenario file
// resolves to (docs/scenarios.md). Every field is a library type or maps onto one in
// `run_delta` (src/harness/delta_run.cpp); the defaults are those of the Delta example
// programs (examples/common/delta_scenario.hpp), so a default-constructed experiment is
// `delta_backstepping` with its default flags.

#include <cstdint>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "daectl/analysis/metric_set.hpp"
#include "daectl/controllers/backstepping.hpp"
#include "daectl/controllers/dsc_smc.hpp"
#include "daectl/core/types.hpp"
#include "daectl/models/delta_robot_params.hpp"
#include "harness/run_settings.hpp"

namespace daectl::harness {

enum class DeltaControllerKind { kBackstepping, kDscSmc };
enum class DeltaReferenceKind { kFigureEight, kCircle };
enum class DeltaStartPose { kSmall, kLarge };

/// trajectories::FigureEight's parameters (docs/theory/delta-robot.md §15).
struct FigureEightParams {
  double amplitude_x = 0.2;        ///< [m]
  double amplitude_y = 0.1;        ///< [m]
  double omega = std::numbers::pi; ///< [rad/s]
  double z0 = -0.7;                ///< [m]
};

/// trajectories::Circle's parameters.
struct CircleParams {
  double radius = 0.3;                   ///< [m]
  double omega = 2.0 * std::numbers::pi; ///< [rad/s]
  double z0 = -0.7;                      ///< [m]
};

struct DeltaExperiment {
  // the run: name, 10 s at Ts = 1 ms, sampled, history shift, rtol 1e-8, every sample in the CSV
  RunSettings run{.name = "backstepping"};

  // plant: the controller's model is `model`; the simulated plant is `model` with masses and
  // inertias scaled by 1 + mismatch (DeltaRobotParams::with_inertia_scale).
  models::DeltaRobotParams<double> model{};
  double mismatch = 0.0;
  DeltaStartPose start = DeltaStartPose::kSmall;

  // controller
  DeltaControllerKind controller = DeltaControllerKind::kBackstepping;
  controllers::BacksteppingGains backstepping{};
  controllers::DscSmcGains dsc_smc{};

  // reference
  DeltaReferenceKind reference = DeltaReferenceKind::kFigureEight;
  FigureEightParams figure_eight{};
  CircleParams circle{};

  // disturbances on s = [θ1..3, x, y, z] (N·m on the joints, N on the platform); the
  // examples' default: σ = 0.5 N·m white noise on the motors, seed 1
  DisturbanceSettings<6> disturbance{.noise_sigma = (Vector<double, 6>() << 0.5, 0.5, 0.5, 0.0, 0.0, 0.0).finished()};

  // metrics
  double transient = 1.0;         ///< [s]
  double settle_band = 1e-2;      ///< [rad]

  /// The torque limit of the chosen controller's gains [N·m] (+inf: none).
  [[nodiscard]] double torque_limit() const {
    return controller == DeltaControllerKind::kBackstepping ? backstepping.torque_limit : dsc_smc.torque_limit;
  }
};

/// Checks what the key tables cannot: the library's own validation of every value (gains,
/// model parameters, loop settings, metric settings) and the combinations (duration a whole
/// number of sample periods). Throws std::invalid_argument with the library's message.
void validate(const DeltaExperiment& e);

/// Runs the experiment with the library's types: writes `<out_dir>/<name>.csv` (the Delta
/// example programs' columns) and `<out_dir>/metrics.csv` (io::MetricsTable, first column
/// `controller` = the run's name) and returns the metrics (analysis::DeltaTrackingMetrics, then
/// sim::append_loop_metrics). Throws sim::SimulationError when the loop fails (the CSV is then
/// left as `<name>.csv.partial`), RunInterrupted when `monitor` stopped it (the same),
/// std::invalid_argument for invalid values, std::runtime_error
/// when a file cannot be written.
analysis::MetricSet run(const DeltaExperiment& e, const std::filesystem::path& out_dir, const RunMonitor& monitor = {});

/// The run of `run` without its metrics file: writes only the time series to `csv_path` and
/// returns the metrics (the Delta example programs gather several runs in one table).
analysis::MetricSet run_time_series(const DeltaExperiment& e, const std::filesystem::path& csv_path,
                                    const RunMonitor& monitor = {});

}  // namespace daectl::harness
