#pragma once
// One slider-PKM experiment as plain C++ values (no TOML, no CLI): what a `slider_pkm` scenario
// file resolves to (docs/scenarios.md). Every field is a library type or maps onto one in
// src/harness/pkm_run.cpp; the defaults are those of examples/pkm_compare.cpp, so a
// default-constructed experiment is pkm_compare's `dntsmc_rbf` run with its default flags
// (the 4 s circle from Niu2015's initial pose, σ = 0.005 held noise, seed 2015).

#include <filesystem>
#include <string>
#include <vector>

#include "daectl/analysis/metric_set.hpp"
#include "daectl/approximation/rbf_training.hpp"
#include "daectl/controllers/decoupled_ntsmc.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_smc.hpp"
#include "daectl/core/types.hpp"
#include "daectl/models/slider_pm3.hpp"
#include "daectl/trajectories/pkm_paths.hpp"
#include "harness/run_settings.hpp"

namespace daectl::harness {

enum class PkmControllerKind { kDntsmc, kSmc };
enum class PkmCompensatorKind { kRbf, kNone, kAdaptiveRbf };
enum class PkmReferenceKind { kCircle, kSquare };
/// The start pose, at rest: Niu2015 §5's q0 (SliderPm3::reference_initial_pose(), pkm_compare's
/// circle) or the reference's q_d(0) (pkm_compare's square).
enum class PkmStartPose { kNiu2015, kPathStart };

/// The centre count of the adaptive RBF compensator (its weights are fixed-size controller state).
inline constexpr int kPkmAdaptiveCentres = 200;
using PkmAdaptiveRbf = controllers::AdaptiveRbfCompensation<kPkmAdaptiveCentres>;

struct PkmExperiment {
  // the run: 4 s (one lap of the circle) at Ts = 1 ms, sampled, history shift, rtol 1e-8
  RunSettings run{.name = "dntsmc_rbf", .duration = 4.0};

  // plant: the controller's model is `model`; the simulated plant is `model` with every mass
  // and I_p scaled by 1 + mismatch (SliderPm3Params::with_inertia_scale).
  models::SliderPm3Params<double> model{};
  double mismatch = 0.0;
  PkmStartPose start = PkmStartPose::kNiu2015;

  // controller
  PkmControllerKind controller = PkmControllerKind::kDntsmc;
  controllers::DntsmcGains dntsmc{};
  controllers::PkmSmcGains smc{};

  // compensator of τ_cc + G: the RBF network of §7 (trained on `model` with the library's
  // default CompensatorTrainingOptions, or loaded from `network_file`), none, or the RBF with
  // the online weight law (DNTSMC only; rate Γ, leakage ν)
  PkmCompensatorKind compensator = PkmCompensatorKind::kRbf;
  std::string network_file;  ///< "" trains the network; else a GaussianRbf text file (relative: to the working directory)
  double adapt_rate = 0.0;   ///< Γ of AdaptiveRbfCompensation
  double adapt_leakage = 0.0;  ///< ν [1/s] of AdaptiveRbfCompensation

  // reference
  PkmReferenceKind reference = PkmReferenceKind::kCircle;
  trajectories::PkmCircleParams circle{};
  trajectories::PkmSquareParams square{.laps = 2};  // pkm_compare's --laps default

  // disturbance τ_d on q = [y, z, β] [N, N, N·m]: σ = 0.005 white noise held per sample, seed 2015
  DisturbanceSettings<3> disturbance{.noise_sigma = Vector3d::Constant(0.005), .seed = 2015};

  // metrics
  double transient = 1.0;  ///< [s]

  [[nodiscard]] bool uses_network() const noexcept { return compensator != PkmCompensatorKind::kNone; }
};

/// The mean error at one Niu2015 Table 1 test point of the square (PkmSquare::test_points()):
/// the measured pose, interpolated linearly between the two samples around the time the
/// reference passes the point, minus the desired pose, averaged over the laps that passed it.
struct PkmTestPointError {
  std::string label;            ///< "P1" .. "P16"
  Vector3d desired;             ///< q_d at the point [m, m, rad]
  double time_in_lap = 0.0;     ///< [s] from the start of a lap
  int passes = 0;               ///< laps averaged (0: the run ended before the point; error NaN)
  Vector3d mean_error;          ///< measured − desired [m, m, rad]
  trajectories::Niu2015TestPoint paper{};  ///< the paper's row (desired and measured, mm and degrees)
};

/// What one run returns besides its CSV.
struct PkmRunResult {
  analysis::MetricSet metrics;                 ///< SliderPkmTrackingMetrics, then the loop's
  std::vector<PkmTestPointError> test_points;  ///< the square's 16 points; empty on the circle
};

/// Checks what the key tables cannot: the library's own validation of every value (gains,
/// model and path parameters, loop and metric settings, disturbances), the combinations
/// (duration a whole number of sample periods, adaptive_rbf only with dntsmc, sampled mode) and
/// that `network_file`, when set, loads as a compensator network. Throws std::invalid_argument
/// naming the key and value.
void validate(const PkmExperiment& e);

/// The compensator network of the experiment: loaded from `e.network_file` (std::invalid_argument
/// naming the key when it cannot be read) or else trained on `e.model`.
controllers::CompensatorNetwork compensator_network(const PkmExperiment& e);
/// Loads a compensator network file; std::invalid_argument naming compensator.network_file and the
/// loader's reason (its line number) when it cannot be read or parsed.
controllers::CompensatorNetwork load_compensator_network(const std::string& file);
/// Trains the compensator on `e.model` as pkm_compare does (controllers::train_compensator with
/// its defaults), with the training and validation errors.
approximation::RbfFit<9, 3, Eigen::Dynamic> train_compensator_network(const PkmExperiment& e);

/// Runs the experiment with the library's types: writes `<out_dir>/<name>.csv` (pkm_compare's
/// columns), `<out_dir>/metrics.csv` (io::MetricsTable, first column `controller` = the run's
/// name) and, on the square, `<out_dir>/<name>_test_points.csv` (docs/scenarios.md); returns
/// the metrics. Throws sim::SimulationError when the loop fails (the CSV is then left as
/// `<name>.csv.partial`), RunInterrupted when `monitor` stopped it (the same),
/// std::invalid_argument for invalid values, std::runtime_error when a file cannot be written.
analysis::MetricSet run(const PkmExperiment& e, const std::filesystem::path& out_dir, const RunMonitor& monitor = {});

/// The run of `run` without its metrics and test-point files: writes only the time series to
/// `csv_path` and returns the metrics and the test-point errors. The network is loaded or
/// trained (compensator_network) when the compensator needs one.
PkmRunResult run_time_series(const PkmExperiment& e, const std::filesystem::path& csv_path,
                             const RunMonitor& monitor = {});
/// The same with the compensator network given (`network_file` is then not read): pkm_compare
/// trains once for its runs. The network is unused with compensator `none`.
PkmRunResult run_time_series(const PkmExperiment& e, const controllers::CompensatorNetwork& network,
                             const std::filesystem::path& csv_path, const RunMonitor& monitor = {});

/// Writes the test-point errors as CSV (docs/scenarios.md, "Test points"): one row per point.
void write_test_points_csv(const std::vector<PkmTestPointError>& points, const std::filesystem::path& path);

}  // namespace daectl::harness
