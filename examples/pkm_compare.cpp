// The redundantly actuated slider PKM (docs/theory/slider-pkm.md) under the paper's three
// controllers on the same seeded disturbance: DNTSMC with the RBF compensator, DNTSMC without
// compensator, and the conventional SMC with the compensator. The plant is driven by the four
// held slider forces. Prints a metrics table (and, on the square, the errors at the 16 test
// points of Niu2015 Table 1 beside the paper's), writes pkm_compare_<controller>.csv (one row per
// control sample, the forces held from that row to the next) and pkm_compare_metrics.csv.
// docs/pkm-controllers.md explains the settings and the measured results.
//
// A thin wrapper over the harness (src/harness/pkm_experiment.hpp): its flags map onto one
// PkmExperiment per run, which harness::run_time_series runs, so `daectl run` of the matching
// scenario (scenarios/pkm_*.toml) is the same implementation; the network is trained once.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/program.hpp"
#include "daectl/approximation/rbf_text_format.hpp"
#include "daectl/controllers/decoupled_ntsmc.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_compensator_training.hpp"
#include "daectl/controllers/pkm_smc.hpp"
#include "daectl/io/metrics_table.hpp"
#include "daectl/trajectories/pkm_paths.hpp"
#include "harness/pkm_experiment.hpp"
#include "harness/stop_signal.hpp"

namespace {

using namespace daectl;
using controllers::CompensatorAcceleration;
using controllers::DntsmcGains;
using controllers::PkmSmcGains;
using harness::PkmCompensatorKind;
using harness::PkmControllerKind;
using harness::PkmExperiment;

struct Options {
  std::string out = "out";
  double duration = 0.0;  // 0: the path's own length (circle 4 s, square all laps)
  std::uint64_t seed = 2015;
  double noise = 0.005;   // σ of τ_d [N, N, N·m], held per sample (§10)
  double mismatch = 0.0;  // plant masses and inertias × (1 + mismatch)
  std::string path = "circle";
  std::uint64_t laps = 2;
  std::string gains = "working";  // preset: working set, printed, corrected (γ = 7/9)
  double zu = -1.0;  // < 0: the preset's value
  double k = -1.0;   // < 0: the preset's value
  std::string acceleration = "desired";
  double sample_period = 1e-3;
  double transient = 1.0;
  double rtol = 1e-8;
  double adapt_rate = 0.0;        // Γ of the online RBF weight law; > 0 adds the adaptive DNTSMC run
  std::string network_file;       // load instead of training
  std::string save_network_file;  // save the trained network
};

/// One run: its name (the metrics table's column) and what the harness returned.
struct Run {
  std::string name;
  harness::PkmRunResult result;
};

/// The experiment the options describe (src/harness/pkm_experiment.hpp), without the controller
/// and compensator of a run: what `daectl run` runs for the equivalent scenario file
/// (scenarios/pkm_*.toml), so the program and the harness are one implementation.
PkmExperiment experiment(const Options& o) {
  PkmExperiment e;
  e.mismatch = o.mismatch;
  e.disturbance.noise_sigma = Vector3d::Constant(o.noise);  // 0: no disturbance
  e.disturbance.seed = o.seed;
  if (o.path == "circle") {
    e.reference = harness::PkmReferenceKind::kCircle;
    e.start = harness::PkmStartPose::kNiu2015;  // §10: (0.015 m, 0.035 m, 0.518 rad), at rest
    // 0: one period, rounded up to whole samples (as the square's length below)
    e.run.duration = o.duration > 0.0 ? o.duration
                                      : std::ceil(trajectories::PkmCircle(e.circle).period() / o.sample_period - 1e-9) *
                                            o.sample_period;
  } else {
    e.reference = harness::PkmReferenceKind::kSquare;
    e.square.laps = static_cast<int>(o.laps);
    e.start = harness::PkmStartPose::kPathStart;  // the experiment starts on the path, at rest
    e.run.duration = o.duration > 0.0
                         ? o.duration
                         : std::ceil(trajectories::PkmSquare(e.square).duration() / o.sample_period) * o.sample_period;
  }
  e.run.sample_period = o.sample_period;
  e.run.rtol = o.rtol;
  e.transient = o.transient;

  DntsmcGains g = o.gains == "printed"     ? DntsmcGains::printed()
                  : o.gains == "corrected" ? DntsmcGains::corrected()
                                           : DntsmcGains::working_set();
  if (o.zu >= 0.0) g.intermediate_bound.setConstant(o.zu);
  if (o.k > 0.0) g.k.setConstant(o.k);
  PkmSmcGains sg;  // §8: the same λ, k and k_w as the DNTSMC
  sg.lambda = g.lambda;
  sg.k = g.k;
  sg.switching_gain = g.switching_gain;
  if (o.acceleration == "delayed") {
    g.compensator_acceleration = CompensatorAcceleration::kDelayedMeasured;
    sg.compensator_acceleration = CompensatorAcceleration::kDelayedMeasured;
  }
  e.dntsmc = g;
  e.smc = sg;
  e.network_file = o.network_file;
  return e;
}

/// One run of `base` with the given law and compensator through the harness: writes
/// `<out>/pkm_compare_<name>.csv`.
Run run(const PkmExperiment& base, const std::string& name, PkmControllerKind controller, PkmCompensatorKind compensator,
        const controllers::CompensatorNetwork& network, const Options& o) {
  PkmExperiment e = base;
  e.run.name = name;
  e.controller = controller;
  e.compensator = compensator;
  if (compensator == PkmCompensatorKind::kAdaptiveRbf) e.adapt_rate = o.adapt_rate;
  const std::filesystem::path csv = std::filesystem::path(o.out) / ("pkm_compare_" + name + ".csv");
  return {name, harness::run_time_series(e, network, csv, harness::stop_on_signal())};
}

/// One column (CSV row) per controller: analysis::SliderPkmTrackingMetrics, then the loop's
/// metrics (docs/examples.md, "Metrics").
io::MetricsTable metrics_table(const std::vector<Run>& runs) {
  io::MetricsTable table("controller");
  for (const Run& r : runs) table.add_run(r.name, r.result.metrics);
  return table;
}

/// Errors (measured − desired) at the 16 test points in the paper's units, beside Table 1.
void print_test_points(const std::vector<Run>& runs) {
  std::cout << "\nErrors at the Niu2015 Table 1 test points, measured - desired (mean over laps), y and z in mm, "
               "beta in deg\n";
  std::cout << std::left << std::setw(6) << "point";
  auto head = [](const std::string& who) {
    std::ostringstream os;
    os << std::right << std::setw(26) << who;
    return os.str();
  };
  std::cout << head("paper SMC") << head("paper DNTSMC");
  for (const auto& r : runs) std::cout << head(r.name);
  std::cout << "\n";
  auto cell = [](double y, double z, double b) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(3) << std::setw(8) << y << " " << std::setw(8) << z << " " << std::setw(7) << b;
    return os.str();
  };
  const double deg = 180.0 / 3.141592653589793;
  Vector3d paper_max_smc = Vector3d::Zero(), paper_max_dntsmc = Vector3d::Zero();
  std::vector<Vector3d> max_runs(runs.size(), Vector3d::Zero());
  const std::vector<harness::PkmTestPointError>& points = runs.front().result.test_points;
  for (std::size_t m = 0; m < points.size(); ++m) {
    const harness::PkmTestPointError& tp = points[m];
    const auto ps = trajectories::paper_error(tp.paper, trajectories::PaperController::kSmc);
    const auto pd = trajectories::paper_error(tp.paper, trajectories::PaperController::kDntsmc);
    paper_max_smc = paper_max_smc.cwiseMax(Vector3d(std::abs(ps.y_mm), std::abs(ps.z_mm), std::abs(ps.beta_deg)));
    paper_max_dntsmc = paper_max_dntsmc.cwiseMax(Vector3d(std::abs(pd.y_mm), std::abs(pd.z_mm), std::abs(pd.beta_deg)));
    std::cout << std::left << std::setw(6) << tp.label << "   " << cell(ps.y_mm, ps.z_mm, ps.beta_deg) << "   "
              << cell(pd.y_mm, pd.z_mm, pd.beta_deg);
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const Vector3d e = runs[k].result.test_points[m].mean_error;
      const Vector3d paper_units(1e3 * e[0], 1e3 * e[1], deg * e[2]);
      max_runs[k] = max_runs[k].cwiseMax(paper_units.cwiseAbs());
      std::cout << "   " << cell(paper_units[0], paper_units[1], paper_units[2]);
    }
    std::cout << "\n";
  }
  std::cout << std::left << std::setw(6) << "max" << "   " << cell(paper_max_smc[0], paper_max_smc[1], paper_max_smc[2])
            << "   " << cell(paper_max_dntsmc[0], paper_max_dntsmc[1], paper_max_dntsmc[2]);
  for (const Vector3d& mx : max_runs) std::cout << "   " << cell(mx[0], mx[1], mx[2]);
  std::cout << "\n(paper text: DNTSMC max 0.67 mm, 0.52 mm, 0.24 deg; SMC 0.85 mm, 0.99 mm, 0.33 deg)\n";
}

/// The network of all runs, loaded or trained once (on the controllers' nominal model).
controllers::CompensatorNetwork compensator_network(const PkmExperiment& base, const Options& o) {
  if (!o.network_file.empty()) {
    controllers::CompensatorNetwork net = controllers::CompensatorNetwork::load_from_file(o.network_file);
    std::cout << "compensator: loaded " << o.network_file << " (" << net.num_centres() << " centres)\n";
    return net;
  }
  const auto fit = harness::train_compensator_network(base);
  std::cout << std::setprecision(4) << "compensator: RBF, 200 centres, b = 2, trained on 2100 samples of tau_cc + G; "
            << "validation rms (900 samples) = (" << fit.validation.rms.transpose() << ") [N, N, N m]\n";
  if (!o.save_network_file.empty()) {
    fit.network.save_to_file(o.save_network_file);
    std::cout << "compensator: saved to " << o.save_network_file << "\n";
  }
  return fit.network;
}

void run_all(const Options& o) {
  const PkmExperiment base = experiment(o);
  const double duration = base.run.duration;
  const double samples = duration / o.sample_period;
  if (std::abs(samples - std::round(samples)) > 1e-9 * samples) {
    throw std::invalid_argument("--duration " + std::to_string(duration) + " is not a whole number of sample periods");
  }
  const DntsmcGains& g = base.dntsmc;
  const controllers::CompensatorNetwork network = compensator_network(base, o);
  std::cout << "PKM " << o.path << ", " << duration << " s, Ts = " << o.sample_period * 1e3 << " ms, gains " << o.gains
            << ": gamma = " << g.gamma[0] << ", zu = " << g.intermediate_bound[0] << " m, Phi_z = " << g.boundary_layer[0]
            << ", k = " << g.k[0] << ", compensator acceleration input: " << o.acceleration
            << "\ndisturbance sigma = " << o.noise << " (seed " << o.seed << "), plant inertia x " << 1.0 + o.mismatch
            << ", rtol " << o.rtol << "; errors 'after' are over t >= " << o.transient << " s\n\n";
  std::vector<Run> runs;
  runs.push_back(run(base, "dntsmc_rbf", PkmControllerKind::kDntsmc, PkmCompensatorKind::kRbf, network, o));
  runs.push_back(run(base, "dntsmc_none", PkmControllerKind::kDntsmc, PkmCompensatorKind::kNone, network, o));
  runs.push_back(run(base, "smc_rbf", PkmControllerKind::kSmc, PkmCompensatorKind::kRbf, network, o));
  if (o.adapt_rate > 0.0) {
    runs.push_back(run(base, "dntsmc_adaptive", PkmControllerKind::kDntsmc, PkmCompensatorKind::kAdaptiveRbf, network, o));
  }
  metrics_table(runs).print(std::cout, 38, 16);
  if (base.reference == harness::PkmReferenceKind::kSquare) print_test_points(runs);
  metrics_table(runs).write_csv((std::filesystem::path(o.out) / "pkm_compare_metrics.csv").string());
  std::cout << "\nwrote " << o.out << "/pkm_compare_{dntsmc_rbf,dntsmc_none,smc_rbf," << (o.adapt_rate > 0.0 ? "dntsmc_adaptive," : "")
            << "metrics}.csv\n";
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  examples::OptionParser parser(
      "pkm_compare",
      "Simulates the redundantly actuated 3-DOF slider manipulator (four slider forces, held\n"
      "per sample) under DNTSMC with the RBF compensator, DNTSMC without compensator and SMC with\n"
      "the compensator, on the same seeded disturbance. Writes pkm_compare_<controller>.csv and\n"
      "pkm_compare_metrics.csv to --out and prints the metrics table (and the Table 1 test points\n"
      "of the square).");
  parser.add("out", "DIR", "output directory for the CSV files", &o.out);
  parser.add("duration", "SECONDS", "simulated time; 0 = the path's length (circle 4 s, square all laps)", &o.duration);
  parser.add("seed", "N", "seed of the disturbance tau_d", &o.seed);
  parser.add("noise", "SIGMA", "standard deviation of tau_d [N, N, N m], held per sample", &o.noise);
  parser.add("mismatch", "FRACTION", "plant masses and inertias scaled by 1 + FRACTION", &o.mismatch);
  parser.add_choice("path", "reference path: the circle of the simulation or the square of the experiment", &o.path,
                    {"circle", "square"});
  parser.add("laps", "N", "laps of the square", &o.laps);
  parser.add_choice("gains",
                    "DNTSMC gain preset: the working set (gamma 9/7, zu 9e-3 m, Phi_z 0.5, k 200), as printed "
                    "(zu 0.9, Phi_z 0.005, k 500), or corrected (the working set with gamma 7/9)",
                    &o.gains, {"working", "printed", "corrected"});
  parser.add("zu", "M", "bound zu of the intermediate variables z1, z2 [m]; negative: the preset's", &o.zu);
  parser.add("k", "PER_SECOND", "reaching-law gain k of all axes (both controllers); negative: the preset's", &o.k);
  parser.add_choice("acceleration", "acceleration input of the compensator: desired or delayed measured", &o.acceleration,
                    {"desired", "delayed"});
  parser.add("sample-period", "SECONDS", "control sample period", &o.sample_period);
  parser.add("transient", "SECONDS", "errors and forces 'after' are taken from this time on", &o.transient);
  parser.add("rtol", "RTOL", "IDA relative tolerance", &o.rtol);
  parser.add("adapt-rate", "GAMMA",
             "rate of the online RBF weight law (eq. 38); > 0 adds a fourth run, DNTSMC with the adaptive "
             "compensator (needs 200 centres)",
             &o.adapt_rate);
  parser.add("network", "FILE", "load the compensator network from FILE instead of training it", &o.network_file);
  parser.add("save-network", "FILE", "save the trained compensator network to FILE", &o.save_network_file);
  parser.parse_or_exit(argc, argv);
  auto usage_error = [&](const std::string& msg) {
    std::cerr << "pkm_compare: error: " << msg << "\n\n";
    parser.print_usage(std::cerr);
    std::exit(2);
  };
  if (!(o.duration >= 0.0 && std::isfinite(o.duration))) usage_error("--duration must be non-negative");
  if (!(o.sample_period > 0.0 && std::isfinite(o.sample_period))) usage_error("--sample-period must be positive");
  if (!(o.noise >= 0.0 && std::isfinite(o.noise))) usage_error("--noise must be non-negative");
  if (!(o.mismatch > -1.0 && std::isfinite(o.mismatch))) usage_error("--mismatch must be greater than -1");
  if (!std::isfinite(o.zu)) usage_error("--zu must be finite");
  if (!(std::isfinite(o.k) && o.k != 0.0)) usage_error("--k must be positive (or negative for the preset's)");
  if (o.laps < 1 || o.laps > 1000) usage_error("--laps must be in 1..1000");
  if (!(o.transient >= 0.0 && std::isfinite(o.transient))) usage_error("--transient must be non-negative");
  if (!(o.rtol > 0.0 && o.rtol < 1e-3)) usage_error("--rtol must be in (0, 1e-3)");
  if (!(o.adapt_rate >= 0.0 && std::isfinite(o.adapt_rate))) usage_error("--adapt-rate must be non-negative");
  if (!o.network_file.empty() && !o.save_network_file.empty()) {
    usage_error("--save-network saves the network trained in this run; with --network nothing is trained");
  }
  if (o.duration > 0.0) {
    const double samples = o.duration / o.sample_period;
    if (std::abs(samples - std::round(samples)) > 1e-9 * samples) {
      usage_error("--duration must be a whole number of sample periods");
    }
  }
  try {  // what daectl check checks (the path and the start in the workspace); the network is read later
    PkmExperiment e = experiment(o);
    e.network_file.clear();
    harness::validate(e);
  } catch (const std::exception& e) {
    usage_error(std::string("the options describe an experiment the library refuses: ") + e.what());
  }
  if (!examples::prepare_output_directory(o.out)) return 1;
  return examples::run_reporting_errors("pkm_compare", o.out, [&] { run_all(o); });
}
