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

namespace daectl::harness {

enum class DeltaControllerKind { kBackstepping, kDscSmc };
enum class DeltaReferenceKind { kFigureEight, kCircle };
enum class DeltaStartPose { kSmall, kLarge };
enum class LoopMode { kSampled, kContinuous };
enum class RestartKind { kShift, kContinue, kReinit };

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

/// One term of core/disturbance.hpp's SinusoidalDisturbance: a_i sin(ω t + φ_i) on coordinate
/// i of s = [θ1..3, x, y, z] (N·m on the joints, N on the platform).
struct SinusoidTerm {
  Vector<double, 6> amplitude = Vector<double, 6>::Zero();
  double angular_frequency = 20.0;  ///< [rad/s]
  Vector<double, 6> phase = Vector<double, 6>::Zero();  ///< [rad]
};

struct DeltaExperiment {
  std::string name = "backstepping";  ///< the run's name: <out>/<name>.csv and the metrics row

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

  // disturbances (the examples' default: σ = 0.5 N·m white noise on the motors, seed 1)
  Vector<double, 6> noise_sigma = (Vector<double, 6>() << 0.5, 0.5, 0.5, 0.0, 0.0, 0.0).finished();
  std::uint64_t seed = 1;
  std::vector<SinusoidTerm> sinusoids{};

  // sampling, integrator, duration
  double duration = 10.0;       ///< [s]
  double sample_period = 1e-3;  ///< [s]
  LoopMode mode = LoopMode::kSampled;
  RestartKind restart = RestartKind::kShift;
  double rtol = 1e-8;

  // outputs and metrics
  std::int64_t output_every = 1;  ///< a CSV row every k samples and at the end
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
/// left as `<name>.csv.partial`), std::invalid_argument for invalid values, std::runtime_error
/// when a file cannot be written.
analysis::MetricSet run(const DeltaExperiment& e, const std::filesystem::path& out_dir);

/// The run of `run` without its metrics file: writes only the time series to `csv_path` and
/// returns the metrics (the Delta example programs gather several runs in one table).
analysis::MetricSet run_time_series(const DeltaExperiment& e, const std::filesystem::path& csv_path);

}  // namespace daectl::harness
