// The redundantly actuated slider PKM (docs/theory/slider-pkm.md) under the paper's three
// controllers on the same seeded disturbance: DNTSMC with the RBF compensator, DNTSMC without
// compensator, and the conventional SMC with the compensator. The plant is driven by the four
// held slider forces. Prints a metrics table (and, on the square, the errors at the 16 test
// points of Niu2015 Table 1 beside the paper's), writes pkm_compare_<controller>.csv (one row per
// control sample, the forces held from that row to the next) and pkm_compare_metrics.csv.
// docs/pkm-controllers.md explains the settings and the measured results.
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/program.hpp"
#include "daectl/analysis/slider_pkm_tracking_metrics.hpp"
#include "daectl/approximation/rbf_text_format.hpp"
#include "daectl/controllers/decoupled_ntsmc.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_smc.hpp"
#include "daectl/io/metrics_table.hpp"
#include "daectl/io/sample_schema.hpp"
#include "daectl/models/slider_pm3.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/loop_metrics.hpp"
#include "daectl/trajectories/pkm_paths.hpp"

namespace {

using namespace daectl;
using Model = models::SliderPm3<double>;
using controllers::CompensatorAcceleration;
using controllers::DecoupledNtsmc;
using controllers::DntsmcGains;
using controllers::NoCompensation;
using controllers::PkmSmc;
using controllers::PkmSmcGains;
using controllers::RbfCompensation;
using AdaptiveRbf = controllers::AdaptiveRbfCompensation<200>;
using trajectories::PkmCircle;
using trajectories::PkmSquare;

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

/// One run: its name, its metrics and, on the square, the mean error at each Table 1 test point.
struct Run {
  std::string name;
  analysis::MetricSet metrics;
  std::vector<Vector3d> test_point_errors;  // square only: measured − desired, mean over laps
};

/// The reference input of the controllers: one of the two paths, a closed-form generator of
/// `TaskSample`s (core/reference.hpp) given to the loop, which hands each sample to the law.
struct TaskPath {
  std::optional<PkmCircle> circle;
  std::optional<PkmSquare> square;
  [[nodiscard]] trajectories::TaskSample evaluate(double t) const noexcept {
    return circle ? circle->evaluate(t) : square->evaluate(t);
  }
};

/// Linear interpolation of the measured pose at the test-point times between two samples.
class TestPointRecorder {
 public:
  TestPointRecorder(const PkmSquare* square, double duration) : square_(square) {
    if (square_ == nullptr) return;
    const int laps = square_->params().laps;
    for (int lap = 0; lap < laps; ++lap) {
      for (const auto& tp : square_->test_points()) {
        const double t = lap * square_->lap_duration() + tp.time;
        if (t <= duration + 1e-12) times_.push_back({t, &tp});
      }
    }
    sums_.assign(square_->test_points().size(), Vector3d::Zero());
    counts_.assign(square_->test_points().size(), 0);
  }
  void add(double t, const Vector3d& q) {
    if (square_ == nullptr) return;
    while (next_ < times_.size() && times_[next_].first <= t + 1e-12) {
      const double tp = times_[next_].first;
      Vector3d qi = q;
      if (have_prev_ && t > t_prev_) qi = q_prev_ + (q - q_prev_) * ((tp - t_prev_) / (t - t_prev_));
      const std::size_t m = static_cast<std::size_t>(times_[next_].second - square_->test_points().data());
      sums_[m] += qi - times_[next_].second->position;
      ++counts_[m];
      ++next_;
    }
    have_prev_ = true;
    t_prev_ = t;
    q_prev_ = q;
  }
  [[nodiscard]] std::vector<Vector3d> mean_errors() const {
    std::vector<Vector3d> out;
    for (std::size_t m = 0; m < sums_.size(); ++m) {
      out.push_back(counts_[m] > 0 ? Vector3d(sums_[m] / counts_[m])
                                   : Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    }
    return out;
  }

 private:
  const PkmSquare* square_;
  std::vector<std::pair<double, const trajectories::PkmSquareTestPoint*>> times_;
  std::size_t next_ = 0;
  std::vector<Vector3d> sums_;
  std::vector<int> counts_;
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  Vector3d q_prev_ = Vector3d::Zero();
};

/// What one CSV row shows besides the loop sample: computed once per sample in the observer.
template <class Sample>
struct PkmRow {
  const Sample& sample;
  Vector3d generalized_force;  // τ = B(q) F, what the held slider forces apply now
  Vector3d sliding;            // the law's sliding variables s1..s3
};

/// The PKM CSV (docs/examples.md, "PKM CSV columns"), each column declared once with what it
/// reads: the pose q = [y, z, β], q̇, the reference the controller followed, the held slider
/// forces F1..F4, τ = B(q) F and the sliding variables.
template <class Sample>
io::SampleSchema<PkmRow<Sample>> pkm_csv_schema() {
  using Row = PkmRow<Sample>;
  io::SampleSchema<Row> c;
  const char* axes[] = {"y", "z", "beta"};
  auto per_axis = [&](const char* prefix, const char* suffix, auto read) {
    for (int i = 0; i < 3; ++i) {
      c.add(std::string(prefix) + axes[i] + suffix, [read, i](const Row& r) { return read(r, i); });
    }
  };
  c.add("t", [](const Row& r) { return r.sample.t; });
  per_axis("", "", [](const Row& r, int i) { return r.sample.q[i]; });
  per_axis("d", "", [](const Row& r, int i) { return r.sample.v[i]; });
  per_axis("", "_d", [](const Row& r, int i) { return r.sample.reference.position[i]; });
  c.add_indexed("F", 4, "", [](const Row& r, int i) { return r.sample.u[i]; });
  c.add_indexed("tau", 3, "", [](const Row& r, int i) { return r.generalized_force[i]; });
  c.add_indexed("s", 3, "", [](const Row& r, int i) { return r.sliding[i]; });
  return c;
}

template <class Controller>
Run run(const std::string& name, const Controller& controller, const Model& plant, const TaskPath& path,
        const Vector3d& q0, const Options& o, double duration) {
  sim::LoopSettings s;
  s.duration = duration;
  s.sample_period = o.sample_period;
  s.restart = sim::RestartPolicy::kShiftHistory;  // validated against re-initialization in tests/sim
  s.ida.relative_tolerance = o.rtol;
  s.ida.initial_step = 1e-6;
  s.ida.max_steps_per_call = 100000;
  s.tolerances.position = 1e-10;  // ≈ rtol × 10 mm
  s.tolerances.velocity = 1e-8;
  sim::Disturbances<3> d;
  if (o.noise > 0.0) d.noise = WhiteNoise<3>(Vector3d::Constant(o.noise), o.seed);

  using Sample = typename sim::ClosedLoop<Model, Controller, TaskPath>::Sample;
  const std::string file = (std::filesystem::path(o.out) / ("pkm_compare_" + name + ".csv")).string();
  io::SampleCsvWriter<PkmRow<Sample>> csv(file, pkm_csv_schema<Sample>());
  analysis::SliderPkmTrackingMetrics tracking({.start_time = 0.0, .transient = o.transient});
  TestPointRecorder points(path.square ? &*path.square : nullptr, duration);
  const sim::LoopResult result = sim::simulate(plant, controller, path, q0, Vector3d::Zero(), d, s, [&](const Sample& smp) {
    tracking.add(smp);  // with the reference sample the controller followed
    points.add(smp.t, smp.q);
    const auto terms = controller.terms(smp.t, typename Controller::Measurement{smp.q, smp.v, {}}, smp.controller_state,
                                        smp.reference);
    csv.write(PkmRow<Sample>{smp, plant.input_matrix(smp.q) * smp.u, terms.sliding});
  });
  csv.commit();
  Run r{name, tracking.metrics(), points.mean_errors()};
  sim::append_loop_metrics(r.metrics, result);
  return r;
}

/// One column (CSV row) per controller: analysis::SliderPkmTrackingMetrics, then the loop's
/// metrics (docs/examples.md, "Metrics").
io::MetricsTable metrics_table(const std::vector<Run>& runs) {
  io::MetricsTable table("controller");
  for (const Run& r : runs) table.add_run(r.name, r.metrics);
  return table;
}

/// Errors (measured − desired) at the 16 test points in the paper's units, beside Table 1.
void print_test_points(const PkmSquare& square, const std::vector<Run>& runs) {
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
  for (std::size_t m = 0; m < square.test_points().size(); ++m) {
    const auto& tp = square.test_points()[m];
    const auto ps = trajectories::paper_error(tp, trajectories::PaperController::kSmc);
    const auto pd = trajectories::paper_error(tp, trajectories::PaperController::kDntsmc);
    paper_max_smc = paper_max_smc.cwiseMax(Vector3d(std::abs(ps.y_mm), std::abs(ps.z_mm), std::abs(ps.beta_deg)));
    paper_max_dntsmc = paper_max_dntsmc.cwiseMax(Vector3d(std::abs(pd.y_mm), std::abs(pd.z_mm), std::abs(pd.beta_deg)));
    std::cout << std::left << std::setw(6) << tp.label << "   " << cell(ps.y_mm, ps.z_mm, ps.beta_deg) << "   "
              << cell(pd.y_mm, pd.z_mm, pd.beta_deg);
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const Vector3d e = runs[k].test_point_errors[m];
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

controllers::CompensatorNetwork compensator_network(const Model& model, const Options& o) {
  if (!o.network_file.empty()) {
    controllers::CompensatorNetwork net = controllers::CompensatorNetwork::load_from_file(o.network_file);
    std::cout << "compensator: loaded " << o.network_file << " (" << net.num_centres() << " centres)\n";
    return net;
  }
  const auto fit = controllers::train_compensator(model);
  std::cout << std::setprecision(4) << "compensator: RBF, 200 centres, b = 2, trained on 2100 samples of tau_cc + G; "
            << "validation rms (900 samples) = (" << fit.validation.rms.transpose() << ") [N, N, N m]\n";
  if (!o.save_network_file.empty()) {
    fit.network.save_to_file(o.save_network_file);
    std::cout << "compensator: saved to " << o.save_network_file << "\n";
  }
  return fit.network;
}

void run_all(const Options& o) {
  const Model model;  // the controllers' nominal model
  const Model plant(model.params().with_inertia_scale(1.0 + o.mismatch));
  TaskPath path;
  Vector3d q0;
  double duration = o.duration;
  if (o.path == "circle") {
    path.circle.emplace();
    q0 = Model::reference_initial_pose();  // §10: (0.015 m, 0.035 m, 0.518 rad), at rest
    if (duration == 0.0) duration = path.circle->period();
  } else {
    trajectories::PkmSquareParams sp;
    sp.laps = static_cast<int>(o.laps);
    path.square.emplace(sp);
    q0 = path.square->evaluate(0.0).position;  // the experiment starts on the path, at rest
    if (duration == 0.0) duration = std::ceil(path.square->duration() / o.sample_period) * o.sample_period;
  }
  const double samples = duration / o.sample_period;
  if (std::abs(samples - std::round(samples)) > 1e-9 * samples) {
    throw std::invalid_argument("--duration " + std::to_string(duration) + " is not a whole number of sample periods");
  }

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
  const controllers::CompensatorNetwork network = compensator_network(model, o);
  const RbfCompensation rbf(network);
  std::cout << "PKM " << o.path << ", " << duration << " s, Ts = " << o.sample_period * 1e3 << " ms, gains " << o.gains
            << ": gamma = " << g.gamma[0] << ", zu = " << g.intermediate_bound[0] << " m, Phi_z = " << g.boundary_layer[0]
            << ", k = " << g.k[0] << ", compensator acceleration input: " << o.acceleration
            << "\ndisturbance sigma = " << o.noise << " (seed " << o.seed << "), plant inertia x " << 1.0 + o.mismatch
            << ", rtol " << o.rtol << "; errors 'after' are over t >= " << o.transient << " s\n\n";
  std::vector<Run> runs;
  runs.push_back(run("dntsmc_rbf", DecoupledNtsmc<RbfCompensation>(model, rbf, g), plant, path, q0, o, duration));
  runs.push_back(
      run("dntsmc_none", DecoupledNtsmc<NoCompensation>(model, NoCompensation{}, g), plant, path, q0, o, duration));
  runs.push_back(run("smc_rbf", PkmSmc<RbfCompensation>(model, rbf, sg), plant, path, q0, o, duration));
  if (o.adapt_rate > 0.0) {
    runs.push_back(run("dntsmc_adaptive", DecoupledNtsmc<AdaptiveRbf>(model, AdaptiveRbf(network, o.adapt_rate), g),
                       plant, path, q0, o, duration));
  }
  metrics_table(runs).print(std::cout, 38, 16);
  if (path.square) print_test_points(*path.square, runs);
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
  if (o.duration > 0.0) {
    const double samples = o.duration / o.sample_period;
    if (std::abs(samples - std::round(samples)) > 1e-9 * samples) {
      usage_error("--duration must be a whole number of sample periods");
    }
  }
  if (!examples::prepare_output_directory(o.out)) return 1;
  return examples::run_reporting_errors("pkm_compare", o.out, [&] { run_all(o); });
}
