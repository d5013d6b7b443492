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
#include "common/metrics_table.hpp"
#include "common/program.hpp"
#include "daectl/controllers/sampled_force_sensor.hpp"
#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/io/csv_writer.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/metrics.hpp"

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

struct Metrics {
  std::string name;
  double max_x = 0, rms_x = 0, max_f = 0, rms_f = 0, settle_1e6 = 0, rms_u = 0, max_u = 0, chatter = 0, residual = 0;
  double max_jump = 0;  // max ‖U_k − U_{k−1}‖∞ over t ≥ 1 s [N·m]
  sim::IdaStatistics ida{};
  double wall_us_per_sample = 0;  // [µs] controller + IDA per control sample
};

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

Metrics run(const Variant& v, const Options& o) {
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
  io::CsvWriter csv(path, {"t", "q1", "q2", "dq1", "dq2", "x", "y", "x_d", "y_d", "lambda", "lambda_d", "u1", "u2", "phi",
                           "contact_force_n"});
  sim::RmsMax ex, ef, eu;
  sim::SettlingTime settle(1e-6, 0.0);
  sim::TotalVariation<2> tv;
  double max_jump = 0.0;
  Vector<double, 2> u_previous = Vector<double, 2>::Zero();
  auto observe = [&](const auto& smp) {
    const trajectories::ArmWallReference& ref = smp.reference;  // the sample the controller followed
    const Vector<double, 2> x = plant.forward_kinematics(smp.q);
    const double e_x = (x - ref.cartesian).norm();
    const double e_f = smp.lambda(0) - ref.force;
    if (smp.t >= 2.0 - 1e-12) {
      ex.add(e_x);
      ef.add(e_f);
    }
    settle.add(smp.t, e_x, smp.t + o.sample_period);
    eu.add(smp.u(0));
    eu.add(smp.u(1));
    tv.add(smp.t, smp.u);
    if (smp.t >= 1.0 - 1e-12) max_jump = std::max(max_jump, (smp.u - u_previous).cwiseAbs().maxCoeff());
    u_previous = smp.u;
    // The normal force on the wall [N]: λ / (J_φ J_φᵀ) (planar-arm-model.md).
    const double jj = plant.constraint_jacobian(smp.q).squaredNorm();
    csv.write_row({smp.t, smp.q(0), smp.q(1), smp.v(0), smp.v(1), x(0), x(1), ref.cartesian(0), ref.cartesian(1),
                   smp.lambda(0), ref.force, smp.u(0), smp.u(1), smp.constraint_residual, smp.lambda(0) / jj});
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
  Metrics m;
  m.name = v.name;
  m.max_x = ex.max();
  m.rms_x = ex.rms();
  m.max_f = ef.max();
  m.rms_f = ef.rms();
  m.settle_1e6 = settle.time();
  m.rms_u = eu.rms();
  m.max_u = eu.max();
  m.chatter = tv.per_second();
  m.max_jump = max_jump;
  m.residual = result.max_constraint_residual;
  m.ida = result.ida;
  m.wall_us_per_sample = result.microseconds_per_sample();
  return m;
}

/// docs/examples.md, "Metrics": errors over t >= 2 s (the force error is that of the multiplier
/// λ, in N·m²), the settling time of ‖X − X_d‖ into 1e-6 m, torques over the whole run, the torque
/// jump over t >= 1 s, IDA counters as integers, then the wall time per control sample.
const std::vector<examples::MetricColumn>& metric_columns() {
  static const std::vector<examples::MetricColumn> columns = [] {
    std::vector<examples::MetricColumn> c = {
        {"max_cartesian_error_m"}, {"rms_cartesian_error_m"},     {"max_force_error_Nm2"},
        {"rms_force_error_Nm2"},   {"settling_time_s"},           {"rms_torque_Nm"},
        {"max_torque_Nm"},         {"chattering_index_Nm_per_s"}, {"max_torque_jump_Nm"},
        {"max_constraint_residual_m"}};
    for (examples::MetricColumn& ida : examples::ida_counter_columns(false)) c.push_back(std::move(ida));
    c.push_back({examples::kWallTimeMetric});
    return c;
  }();
  return columns;
}

std::vector<double> metric_values(const Metrics& r) {
  return {r.max_x, r.rms_x, r.max_f, r.rms_f, r.settle_1e6, r.rms_u, r.max_u, r.chatter, r.max_jump, r.residual,
          double(r.ida.steps), double(r.ida.residual_evaluations), double(r.ida.jacobian_evaluations),
          double(r.ida.error_test_failures), r.wall_us_per_sample};
}

/// One column (CSV row) per variant run, named as its CSV file arm_force_position_<variant>.csv.
examples::MetricsTable metrics_table(const std::vector<Metrics>& runs) {
  examples::MetricsTable table(metric_columns());
  for (const Metrics& r : runs) table.add_run(r.name, metric_values(r));
  return table;
}

void print_table(const std::vector<Metrics>& runs, const Options& o) {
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
    std::vector<Metrics> runs;
    std::string written;
    for (int i = 0; i < static_cast<int>(all_variants().size()); ++i) {
      const Variant& v = all_variants()[static_cast<std::size_t>(i)];
      if (!selected[static_cast<std::size_t>(i)]) continue;
      runs.push_back(run(v, o));
      written += v.name + ",";
    }
    print_table(runs, o);
    metrics_table(runs).write_csv((std::filesystem::path(o.out) / "arm_force_position_metrics.csv").string(), "variant");
    std::cout << "\nwrote " << o.out << "/arm_force_position_{" << written << "metrics}.csv\n";
  });
}
