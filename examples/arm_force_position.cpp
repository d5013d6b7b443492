// The two-link arm sliding on the inclined wall under terminal-sliding position/force control
// (docs/theory/arm-on-wall.md): the default scenario and its variants (parameter estimate, continuous or
// sampled controller, with or without the sinusoidal joint perturbation). Prints a metrics
// table and writes one CSV per variant plus arm_force_position_metrics.csv (one row per
// variant; docs/arm-force-position.md).
// A wall out of reach, or one on which the reference path leaves the workspace, stops the
// program before any simulation with exit status 1 and the offending field on stderr.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/program.hpp"
#include "daectl/analysis/force_position_tracking_metrics.hpp"
#include "daectl/controllers/sampled_force_sensor.hpp"
#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/io/metrics_table.hpp"
#include "daectl/io/sample_schema.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/loop_metrics.hpp"

namespace {

using namespace daectl;
using controllers::TsmForcePosition;
using controllers::TsmForcePositionGains;
using Arm = TsmForcePosition::Arm;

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

/// One CSV row: what the observer reads of a loop sample, computed once (the two controller
/// set-ups, with and without the force sensor, have different sample types).
struct ArmRow {
  double t = 0.0;
  Vector<double, 2> q, v;           // joint angles [rad] and rates [rad/s]
  Vector<double, 2> x, x_d;         // end effector and its reference [m]
  double lambda = 0.0, lambda_d = 0.0;  // contact multiplier and its reference [N·m²]
  Vector<double, 2> u;              // joint torques held from t on [N·m]
  double residual = 0.0;            // φ(q) [m]
  double contact_force = 0.0;       // λ / (J_φ J_φᵀ): the normal force on the wall [N]
};

/// The arm CSV (docs/examples.md, "Arm CSV columns"), each column declared once with what it reads.
io::SampleSchema<ArmRow> arm_csv_schema() {
  io::SampleSchema<ArmRow> c;
  c.add("t", [](const ArmRow& r) { return r.t; });
  c.add_indexed("q", 2, "", [](const ArmRow& r, int i) { return r.q(i); });
  c.add_indexed("dq", 2, "", [](const ArmRow& r, int i) { return r.v(i); });
  c.add("x", [](const ArmRow& r) { return r.x(0); });
  c.add("y", [](const ArmRow& r) { return r.x(1); });
  c.add("x_d", [](const ArmRow& r) { return r.x_d(0); });
  c.add("y_d", [](const ArmRow& r) { return r.x_d(1); });
  c.add("lambda", [](const ArmRow& r) { return r.lambda; });
  c.add("lambda_d", [](const ArmRow& r) { return r.lambda_d; });
  c.add_indexed("u", 2, "", [](const ArmRow& r, int i) { return r.u(i); });
  c.add("phi", [](const ArmRow& r) { return r.residual; });
  c.add("contact_force_n", [](const ArmRow& r) { return r.contact_force; });
  return c;
}

models::InclinedWall<double> wall(const Options& o) { return models::InclinedWall<double>(o.wall_slope, o.wall_x); }

Arm plant_arm(const Options& o) {
  models::PlanarArmParams<2> p = models::PlanarArmParams<2>::two_link_paper();
  p.link_mass *= 1.0 + o.mismatch;
  p.com_inertia *= 1.0 + o.mismatch;
  return Arm(p, wall(o));
}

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

Run run(const Variant& v, const Options& o) {
  const Arm model(models::PlanarArmParams<2>::two_link_paper(), wall(o));  // the controller's nominal model (ParraVega2001 Table I)
  const Arm plant = plant_arm(o);
  const trajectories::WallTrajectory reference(model);
  const TsmForcePositionGains gains = [&] {
    TsmForcePositionGains g = v.sampled ? TsmForcePositionGains::sampled_set() : TsmForcePositionGains{};
    g.estimate = v.estimate;
    g.sigma_slope = o.sigma_slope;
    g.desired_surface = o.desired_surface == "o2" ? controllers::DesiredSurface::kTerminal : controllers::DesiredSurface::kExponential;
    return g;
  }();
  const TsmForcePosition controller(model, gains);
  controller.check_partition(reference);  // the partition of §5 stays regular along the path
  const double theta_w = model.surface().slope_angle();
  const Vector<double, 2> x0 =
      reference.at(0.0).cartesian + 0.05 * Vector<double, 2>(-std::cos(theta_w), std::sin(theta_w));
  const Vector<double, 2> q0 = plant.inverse_kinematics(x0);

  sim::LoopSettings s;
  s.duration = o.duration;
  s.sample_period = o.sample_period;
  s.mode = v.sampled ? sim::ControllerMode::kSampled : sim::ControllerMode::kContinuous;
  // Re-initialize at every sample: on this loop the history shift is not reliable (it lets
  // force errors of ≈ 1 through around t ≈ 5 s that re-initialization does not show;
  // docs/ida-sampled-loops.md, "Limits").
  s.restart = sim::RestartPolicy::kReinitialize;
  s.ida.initial_step = 1e-7;
  s.ida.relative_tolerance = o.rtol;
  s.ida.max_steps_per_call = 100000;
  s.tolerances.position = 1e-11;
  s.tolerances.velocity = 1e-9;
  s.tolerances.controller_state = 1e-9;
  sim::Disturbances<2> d;
  if (v.perturbed) d.smooth.add(Vector<double, 2>::Constant(o.perturbation), 1.0);
  if (o.noise > 0.0) d.noise = WhiteNoise<2>(Vector<double, 2>::Constant(o.noise), o.seed);

  const std::string path = (std::filesystem::path(o.out) / ("arm_force_position_" + v.name + ".csv")).string();
  io::SampleCsvWriter<ArmRow> csv(path, arm_csv_schema());
  analysis::ForcePositionTrackingMetrics<2> tracking(
      {.start_time = 0.0, .transient = 2.0, .torque_jump_from = 1.0, .settle_band = 1e-6, .sample_period = o.sample_period});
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
    csv.write(row);
  };
  // Sampled variants with a measured force (--force-measurement) break the λ/U loop of §9.1.
  const sim::LoopResult result = [&] {
    if (v.sampled && o.force_measurement != "consistent") {
      const controllers::SampledForceSensor<TsmForcePosition> sensor(
          controller, o.force_measurement == "previous" ? controllers::ForceMeasurement::kPreviousSample
                                                        : controllers::ForceMeasurement::kAtSampleBeforeUpdate);
      return sim::simulate(plant, sensor, reference, q0, Vector<double, 2>::Zero(), d, s, observe);
    }
    return sim::simulate(plant, controller, reference, q0, Vector<double, 2>::Zero(), d, s, observe);
  }();
  csv.commit();
  Run r{v.name, tracking.metrics()};
  sim::append_loop_metrics(r.metrics, result);
  return r;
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
