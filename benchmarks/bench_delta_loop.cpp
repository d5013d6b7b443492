// Cost and accuracy of the sampled closed loop: the 10 s figure-eight under backstepping at
// 1 kHz (zero-order hold), for several integrator settings. Counters:
//   (each configuration once; noise: the same seeded white-noise torque in run and reference)
//   us_per_sample   wall time of controller + IDA per control sample [µs]
//   steps_per_sample IDA steps per sample
//   max_err_rad     max over all samples of ‖θ − θ_ref‖∞ against a reference solution of the
//                   same sampled loop (rtol 1e-11, re-initialized at every sample)
//   max_residual_m  max constraint residual ‖f̃(s)‖∞ over the samples [m]
#include <benchmark/benchmark.h>

#include <vector>

#include "daectl/controllers/backstepping.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/trajectories/cartesian_path.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"

namespace {

using daectl::Vector;
using daectl::Vector3d;
using daectl::models::DeltaRobotd;
using Reference = daectl::trajectories::DeltaJointReference<daectl::trajectories::FigureEight>;
using Controller = daectl::controllers::Backstepping;

constexpr double kDuration = 10.0;

struct Run {
  std::vector<Vector3d> theta;
  daectl::sim::LoopResult result;
};

Run simulate(double rtol, daectl::sim::RestartPolicy policy, double h0, daectl::sim::LinearSolverKind solver, double noise) {
  const DeltaRobotd model;
  const Reference reference(model, daectl::trajectories::FigureEight{});
  const Controller controller(model);
  const Vector3d p0 = reference.at(0.0).cartesian.position + Vector3d(0.01, -0.01, 0.005);
  Vector<double, 6> s0;
  s0 << daectl::models::inverse_kinematics(model, p0), p0;
  daectl::sim::LoopSettings s;
  s.duration = kDuration;
  s.restart = policy;
  s.ida.relative_tolerance = rtol;
  s.ida.initial_step = h0;
  s.ida.linear_solver = solver;
  s.ida.max_steps_per_call = 100000;
  s.tolerances.position = 0.1 * rtol;
  s.tolerances.velocity = rtol;
  // Multipliers are not in the error test; their Newton weights are derived by the library
  // (docs/theory/ggl-sampled-loop.md §3.2).
  daectl::sim::Disturbances<6> disturbances;
  if (noise > 0) disturbances.noise = daectl::WhiteNoise<6>((Vector<double, 6>() << noise, noise, noise, 0, 0, 0).finished(), 1);
  Run run;
  run.theta.reserve(static_cast<std::size_t>(kDuration / s.sample_period) + 1);
  run.result = daectl::sim::simulate(model, controller, reference, s0, Vector<double, 6>::Zero(), disturbances, s,
                                     [&](const auto& sample) { run.theta.push_back(sample.q.template head<3>()); });
  return run;
}

const Run& reference_run(bool noise) {
  static const Run quiet = simulate(1e-11, daectl::sim::RestartPolicy::kReinitialize, 1e-6,
                                    daectl::sim::LinearSolverKind::kEigenDense, 0.0);
  static const Run noisy = simulate(1e-11, daectl::sim::RestartPolicy::kReinitialize, 1e-6,
                                    daectl::sim::LinearSolverKind::kEigenDense, 0.5);
  return noise ? noisy : quiet;
}

void BM_DeltaFigureEightLoop(benchmark::State& state) {
  const double rtol = std::pow(10.0, -static_cast<double>(state.range(0)));
  const auto policy = state.range(1) == 0   ? daectl::sim::RestartPolicy::kContinue
                      : state.range(1) == 1 ? daectl::sim::RestartPolicy::kReinitialize
                                            : daectl::sim::RestartPolicy::kShiftHistory;
  const double h0 = std::pow(10.0, -static_cast<double>(state.range(2)));
  const auto solver = state.range(3) == 0 ? daectl::sim::LinearSolverKind::kEigenDense : daectl::sim::LinearSolverKind::kSundialsDense;
  const double noise = state.range(4) == 0 ? 0.0 : 0.5;
  const Run& ref = reference_run(noise > 0);
  Run run;
  for (auto _ : state) run = simulate(rtol, policy, h0, solver, noise);
  double max_err = 0.0;
  for (std::size_t k = 0; k < run.theta.size() && k < ref.theta.size(); ++k) {
    max_err = std::max(max_err, (run.theta[k] - ref.theta[k]).cwiseAbs().maxCoeff());
  }
  const double samples = static_cast<double>(run.result.samples);
  state.counters["us_per_sample"] = run.result.microseconds_per_sample();
  state.counters["steps_per_sample"] = static_cast<double>(run.result.ida.steps) / samples;
  state.counters["jac_per_sample"] = static_cast<double>(run.result.ida.jacobian_evaluations) / samples;
  state.counters["res_per_sample"] = static_cast<double>(run.result.ida.residual_evaluations) / samples;
  state.counters["max_err_rad"] = max_err;
  state.counters["max_residual_m"] = run.result.max_constraint_residual;
}
// Args: -log10(rtol), policy (0 continue, 1 reinit, 2 shift history), -log10(h0),
//       linear solver (0 Eigen LU, 1 SUNDIALS dense), white noise (0 none, 1 sigma = 0.5 N m)
BENCHMARK(BM_DeltaFigureEightLoop)
    ->ArgNames({"rtol_exp", "policy", "h0_exp", "sundials_lu", "noise"})
    ->Args({6, 0, 5, 0, 0})
    ->Args({8, 0, 5, 0, 0})
    ->Args({10, 0, 5, 0, 0})
    ->Args({6, 1, 4, 0, 0})
    ->Args({8, 1, 4, 0, 0})
    ->Args({8, 1, 5, 0, 0})
    ->Args({10, 1, 5, 0, 0})
    ->Args({8, 0, 5, 1, 0})
    ->Args({6, 2, 5, 0, 0})
    ->Args({8, 2, 5, 0, 0})
    ->Args({10, 2, 5, 0, 0})
    ->Args({8, 0, 5, 0, 1})
    ->Args({8, 1, 5, 0, 1})
    ->Args({8, 2, 5, 0, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
