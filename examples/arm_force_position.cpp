// The two-link arm sliding on the inclined wall under terminal-sliding position/force control
// (docs/theory/arm-on-wall.md): the default scenario and its variants (parameter estimate, continuous or
// sampled controller, with or without the sinusoidal joint perturbation). Prints a metrics
// table and writes one CSV per variant plus arm_force_position_metrics.csv (one row per
// variant; docs/arm-force-position.md).
// Each variant is one harness::ArmExperiment run by the harness (src/harness/arm_run.cpp), the
// run `daectl run scenarios/arm_<variant>.toml` makes: one implementation.
// A wall out of reach, or one on which the reference path leaves the workspace, stops the
// program before any simulation with exit status 1 and the offending field on stderr.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/program.hpp"
#include "daectl/analysis/metric_set.hpp"
#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/io/metrics_table.hpp"
#include "harness/arm_experiment.hpp"
#include "harness/stop_signal.hpp"

namespace {

using namespace daectl;
using controllers::TsmForcePositionGains;

struct Options {
  std::string out = "out";
  double duration = 10.0;
  std::uint64_t seed = 1;
  double noise = 0.0;         // white-noise joint torque σ [N·m], held per sample
  double mismatch = 0.0;      // plant masses and inertias × (1 + mismatch)
  double perturbation = 10.0; // amplitude p0 of P = p0 sin t on both joints [N·m] [choice]
  double sample_period = 1e-3;
  double wall_slope = 0.804;  // θ_w [rad] (docs/theory/arm-on-wall.md §4)
  double wall_x = 1.0;        // x_w [m]
  double rtol = 1e-9;         // IDA relative tolerance
  double sigma_slope = 1e3;   // k_σ of σ̇ = tanh(k_σ S_q) (docs/theory/arm-on-wall.md §6.3; Set C and S)
  std::string desired_surface = "o4";  // S_dp, S_dF: o4 (exponential) or o2 (terminal), §6.3
  std::string force_measurement = "consistent";  // force seen by the sampled variants (§9.1)
  std::string variants = "all";                  // comma-separated variant names
};

struct Variant {
  std::string name;
  bool sampled;
  controllers::ParameterEstimate estimate;
  bool perturbed;
};

/// One variant's run: its name (the CSV's `variant` cell) and its metrics.
struct Run {
  std::string name;
  analysis::MetricSet metrics;
};

const std::vector<Variant>& all_variants() {
  static const std::vector<Variant> variants = {
      {"continuous", false, controllers::ParameterEstimate::kNominal, false},
      {"continuous_robust", false, controllers::ParameterEstimate::kLiteral, false},
      {"continuous_pert", false, controllers::ParameterEstimate::kNominal, true},
      {"sampled", true, controllers::ParameterEstimate::kNominal, false},
      {"sampled_pert", true, controllers::ParameterEstimate::kNominal, true},
  };
  return variants;
}

/// The variant as a harness experiment (src/harness/arm_experiment.hpp): what `daectl run`
/// runs for scenarios/arm_<variant>.toml with these flags.
harness::ArmExperiment experiment(const Variant& v, const Options& o) {
  harness::ArmExperiment e;  // the nominal model (ParraVega2001 Table I), the default wall path
  e.run.name = v.name;
  e.run.duration = o.duration;
  e.run.sample_period = o.sample_period;
  e.run.mode = v.sampled ? harness::LoopMode::kSampled : harness::LoopMode::kContinuous;
  // Re-initialize at every sample: on this loop the history shift is not reliable (it lets
  // force errors of ≈ 1 through around t ≈ 5 s that re-initialization does not show;
  // docs/ida-sampled-loops.md, "Limits").
  e.run.restart = harness::RestartKind::kReinit;
  e.run.rtol = o.rtol;
  e.mismatch = o.mismatch;
  e.wall_slope = o.wall_slope;
  e.wall_x = o.wall_x;
  e.gains = v.sampled ? TsmForcePositionGains::sampled_set() : TsmForcePositionGains{};
  e.gains.estimate = v.estimate;
  e.gains.sigma_slope = o.sigma_slope;
  e.gains.desired_surface =
      o.desired_surface == "o2" ? controllers::DesiredSurface::kTerminal : controllers::DesiredSurface::kExponential;
  // --force-measurement acts on the sampled variants only (§9.1).
  e.force_measurement = !v.sampled || o.force_measurement == "consistent" ? harness::ArmForceMeasurement::kConsistent
                        : o.force_measurement == "previous"              ? harness::ArmForceMeasurement::kPreviousSample
                                                                         : harness::ArmForceMeasurement::kAtSample;
  // P = p0 sin t on both joints
  if (v.perturbed) e.disturbance.sinusoids.push_back({.amplitude = Vector<double, 2>::Constant(o.perturbation)});
  e.disturbance.noise_sigma = Vector<double, 2>::Constant(o.noise);  // 0: no noise
  e.disturbance.seed = o.seed;
  return e;
}

/// One variant through the harness: <out>/arm_force_position_<variant>.csv and its metrics.
Run run(const Variant& v, const Options& o) {
  const std::filesystem::path csv = std::filesystem::path(o.out) / ("arm_force_position_" + v.name + ".csv");
  return {v.name, harness::run_time_series(experiment(v, o), csv, harness::stop_on_signal())};
}

/// One column (CSV row) per variant run, named as its CSV file arm_force_position_<variant>.csv.
/// analysis::ForcePositionTrackingMetrics (errors over t >= 2 s, the torque jump over t >= 1 s,
/// the settling time of ‖X − X_d‖ into 1e-6 m), then the loop's metrics (docs/examples.md, "Metrics").
io::MetricsTable metrics_table(const std::vector<Run>& runs) {
  io::MetricsTable table("variant");
  for (const Run& r : runs) table.add_run(r.name, r.metrics);
  return table;
}

void print_table(const std::vector<Run>& runs, const Options& o) {
  std::cout << "Two-link arm on the inclined wall, " << o.duration << " s, Ts = " << o.sample_period * 1e3
            << " ms, perturbation p0 = " << o.perturbation << " N m (variants marked 'pert'), noise sigma = " << o.noise
            << " N m, mismatch " << o.mismatch << ", rtol " << o.rtol << ", desired surface " << o.desired_surface
            << "\nerrors 'after' are over t >= 2 s; lambda in N m^2\n\n";
  metrics_table(runs).print(std::cout, 28, 20);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  examples::OptionParser parser("arm_force_position",
                                "Simulates the two-link arm sliding on the inclined wall under terminal-sliding\n"
                                "position/force control: continuous and sampled controller, nominal and robust-only\n"
                                "parameter estimate, with and without the sinusoidal joint perturbation. Writes\n"
                                "arm_force_position_<variant>.csv to --out and prints the metrics table.");
  parser.add("out", "DIR", "output directory for the CSV files", &o.out);
  parser.add("duration", "SECONDS", "simulated time", &o.duration);
  parser.add("seed", "N", "seed of the white-noise disturbance", &o.seed);
  parser.add("noise", "NM", "white-noise joint torque sigma [N m], held per sample", &o.noise);
  parser.add("mismatch", "FRACTION", "plant masses and inertias scaled by 1 + FRACTION", &o.mismatch);
  parser.add("perturbation", "NM", "amplitude p0 of the joint perturbation p0 sin t in the 'pert' variants", &o.perturbation);
  parser.add("sample-period", "SECONDS", "control sample period", &o.sample_period);
  parser.add("wall-slope", "RAD", "slope angle theta_w of the wall, in (0, pi)", &o.wall_slope);
  parser.add("wall-x", "M", "x_w, where the wall crosses y = 0", &o.wall_x);
  parser.add("rtol", "RTOL", "IDA relative tolerance", &o.rtol);
  parser.add("sigma-slope", "PER_UNIT", "slope k_sigma of the switching integrators sigma' = tanh(k_sigma S_q)",
             &o.sigma_slope);
  parser.add_choice("desired-surface", "desired surfaces S_dp, S_dF: o4 exponential, o2 terminal (docs/theory/arm-on-wall.md §6.3)",
                    &o.desired_surface, {"o4", "o2"});
  parser.add_choice("force-measurement",
                    "force seen by the sampled variants: consistent (solved with U_k), sample (measured at t_k before\n"
                    "U_k acts), previous (the reading of the previous sample)",
                    &o.force_measurement, {"consistent", "sample", "previous"});
  parser.add("variants", "LIST",
             "comma-separated subset of continuous,continuous_robust,continuous_pert,sampled,sampled_pert, or all",
             &o.variants);
  parser.parse_or_exit(argc, argv);
  auto usage_error = [&](const std::string& msg) {
    std::cerr << "arm_force_position: error: " << msg << "\n\n";
    parser.print_usage(std::cerr);
    std::exit(2);
  };
  if (!(o.duration > 0.0)) usage_error("--duration must be positive");
  if (!(o.sample_period > 0.0)) usage_error("--sample-period must be positive");
  if (!(o.noise >= 0.0)) usage_error("--noise must be non-negative");
  if (!(o.mismatch > -1.0)) usage_error("--mismatch must be greater than -1");
  if (!(o.rtol > 0.0 && o.rtol < 1e-3)) usage_error("--rtol must be in (0, 1e-3)");
  if (!(o.sigma_slope > 0.0)) usage_error("--sigma-slope must be positive");
  const double samples = o.duration / o.sample_period;
  if (std::abs(samples - std::round(samples)) > 1e-9 * samples) usage_error("--duration must be a whole number of sample periods");
  std::vector<bool> selected(all_variants().size(), o.variants == "all");
  if (o.variants != "all") {
    std::stringstream list(o.variants);
    std::string name;
    while (std::getline(list, name, ',')) {
      bool found = false;
      for (std::size_t i = 0; i < all_variants().size(); ++i) {
        if (all_variants()[i].name == name) selected[i] = found = true;
      }
      if (!found) usage_error("--variants: unknown variant '" + name + "'");
    }
  }
  if (std::find(selected.begin(), selected.end(), true) == selected.end()) {
    usage_error("--variants '" + o.variants + "' selects no variant");
  }
  for (std::size_t i = 0; i < all_variants().size(); ++i) {  // what daectl check checks: wall, path, partition
    if (!selected[i]) continue;
    try {
      harness::validate(experiment(all_variants()[i], o));
    } catch (const std::exception& e) {
      usage_error(std::string("the options describe an experiment the library refuses: ") + e.what());
    }
  }
  bool any_sampled = false;
  for (std::size_t i = 0; i < all_variants().size(); ++i) any_sampled = any_sampled || (selected[i] && all_variants()[i].sampled);
  if (o.force_measurement != "consistent" && !any_sampled) {
    usage_error("--force-measurement " + o.force_measurement + " applies to the sampled variants, and none is selected");
  }
  if (!examples::prepare_output_directory(o.out)) return 1;
  return examples::run_reporting_errors("arm_force_position", o.out, [&] {
    std::vector<Run> runs;
    std::string written;
    for (int i = 0; i < static_cast<int>(all_variants().size()); ++i) {
      const Variant& v = all_variants()[static_cast<std::size_t>(i)];
      if (!selected[static_cast<std::size_t>(i)]) continue;
      runs.push_back(run(v, o));
      written += v.name + ",";
    }
    print_table(runs, o);
    metrics_table(runs).write_csv((std::filesystem::path(o.out) / "arm_force_position_metrics.csv").string());
    std::cout << "\nwrote " << o.out << "/arm_force_position_{" << written << "metrics}.csv\n";
  });
}
