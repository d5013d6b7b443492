// Google Benchmark: the arm's terminal-sliding force/position controller (issue 3 target:
// at most 2 µs median for N = 2), the 10 s default closed-loop scenario (target: under
// 0.5 s of wall time), continuous and sampled, and the passive N-link arm on the default wall
// for N = 2, 4, 8 and, when configured with -DDAECTL_BENCH_ARM_MAX_LINKS=16, 16 (cost per
// simulated second; docs/planar-arm-model.md, "Cost versus N").
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/consistent_ic.hpp"
#include "daectl/sim/ggl_system.hpp"
#include "daectl/sim/ida_stepper.hpp"

#ifndef DAECTL_BENCH_ARM_MAX_LINKS
#define DAECTL_BENCH_ARM_MAX_LINKS 8
#endif

namespace {

using daectl::Vector;
using daectl::controllers::TsmForcePosition;
using daectl::controllers::TsmForcePositionGains;

/// One compute() with the trajectory's sample at t evaluated in the loop, as the closed loop
/// does (the reference's IK and the law; the law used to evaluate it itself).
void BM_TsmForcePositionCompute(benchmark::State& state) {
  const TsmForcePosition::Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  const TsmForcePosition c(arm);
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(ref.at(0.0).cartesian + Vector<double, 2>(-0.03, 0.03));
  y.v = Vector<double, 2>(0.1, -0.2);
  y.lambda(0) = 19.0;
  const TsmForcePosition::State x = c.initial_state(0.0, y, ref.at(0.0));
  daectl::trajectories::ArmWallReference r;
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    benchmark::DoNotOptimize(ref.evaluate(t, r));
    const auto out = c.compute(t, y, x, r);
    benchmark::DoNotOptimize(out.u.data());
  }
}
BENCHMARK(BM_TsmForcePositionCompute);

void BM_ArmOnWallTenSeconds(benchmark::State& state) {
  const bool sampled = state.range(0) == 1;
  const TsmForcePosition::Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  const TsmForcePosition c(arm, sampled ? TsmForcePositionGains::sampled_set() : TsmForcePositionGains{});
  const Vector<double, 2> q0 =
      arm.inverse_kinematics(ref.at(0.0).cartesian + 0.05 * Vector<double, 2>(-std::cos(0.804), std::sin(0.804)));
  daectl::sim::LoopSettings s;
  s.duration = 10.0;
  s.mode = sampled ? daectl::sim::ControllerMode::kSampled : daectl::sim::ControllerMode::kContinuous;
  s.restart = daectl::sim::RestartPolicy::kReinitialize;  // see ida-sampled-loops.md, Limits
  s.ida.relative_tolerance = 1e-9;
  s.ida.initial_step = 1e-7;
  s.ida.max_steps_per_call = 100000;
  s.tolerances.position = 1e-11;
  s.tolerances.velocity = 1e-9;
  daectl::sim::LoopResult r;
  for (auto _ : state) {
    r = daectl::sim::simulate(arm, c, ref, q0, Vector<double, 2>::Zero(), {}, s, [](const auto&) {});
  }
  state.counters["us_per_sample"] = r.microseconds_per_sample();
  state.counters["steps_per_sample"] = static_cast<double>(r.ida.steps) / static_cast<double>(r.samples);
}
BENCHMARK(BM_ArmOnWallTenSeconds)->ArgName("sampled")->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

/// Passive arm (U = 0) released at rest on the default wall (θ_w = 0.804 rad, x_w = 1 m), 2 s
/// of IDA in GGL form with outputs every 10 ms, as in tests/sim/test_planar_arm_dae.cpp.
/// Start: N = 2 by IK 5 cm up the wall from X_d(0) of §7; N > 2 the uniform arm bent by the
/// same relative angle at every joint (3.3 rad in total), projected onto the wall.
/// Settings: rtol 1e-8, atol_q 1e-9 rad, atol_v 1e-7 rad/s, and atol_λ = atol_μ = rtol × λ_scale
/// with λ_scale = 4000 N·m² (the peak multiplier when the arm swings through full stretch).
template <int N>
void BM_PassiveArmOnWall(benchmark::State& state) {
  using Arm = daectl::models::PlanarArm<N>;
  using System = daectl::sim::GglSystem<Arm>;
  const Arm arm;
  Vector<double, N> q0;
  if constexpr (N == 2) {
    q0 = arm.inverse_kinematics(Vector<double, 2>(0.7, std::tan(0.804) * 0.3) + 0.05 * arm.surface().tangent());
  } else {
    q0.setConstant(-3.3 / (N - 1));
    q0(0) = 2.1;
    q0 = daectl::sim::project_positions(arm, q0);
  }
  constexpr double kRtol = 1e-8, kDuration = 2.0, kOutput = 1e-2;
  daectl::sim::IdaSettings settings;
  settings.relative_tolerance = kRtol;
  settings.initial_step = 1e-6;
  settings.max_steps_per_call = 100000;
  daectl::sim::GglTolerances tol;
  tol.position = 1e-9;
  tol.velocity = 1e-7;
  daectl::sim::IdaStatistics stats{};
  double max_lambda = 0.0;
  for (auto _ : state) {
    daectl::sim::IdaStepper<System> stepper(System(arm), settings);
    typename System::StateVector y, yp;
    daectl::sim::consistent_state(stepper.system(), 0.0, q0, Vector<double, N>::Zero(), Vector<double, 0>{}, y, yp);
    stepper.initialize(0.0, y, yp, stepper.system().absolute_tolerances(tol, kRtol, y));
    const long outputs = std::lround(kDuration / kOutput);
    for (long k = 1; k <= outputs; ++k) {
      const auto r = stepper.advance_to(kOutput * static_cast<double>(k));
      if (!r.ok()) {
        state.SkipWithError(stepper.failure_message(r).c_str());
        return;
      }
      max_lambda = std::max(max_lambda, std::abs(stepper.y()(System::kLambda)));
    }
    stats = stepper.statistics();
  }
  const double per_second = 1.0 / kDuration;
  state.counters["us_per_sim_s"] =
      benchmark::Counter(kDuration, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["steps_per_sim_s"] = static_cast<double>(stats.steps) * per_second;
  state.counters["res_per_sim_s"] = static_cast<double>(stats.residual_evaluations) * per_second;
  state.counters["jac_per_sim_s"] = static_cast<double>(stats.jacobian_evaluations) * per_second;
  state.counters["max_lambda"] = max_lambda;
}
BENCHMARK(BM_PassiveArmOnWall<2>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PassiveArmOnWall<4>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PassiveArmOnWall<8>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
// N = 16 only with -DDAECTL_BENCH_ARM_MAX_LINKS=16 (benchmarks/CMakeLists.txt: compile time).
#if DAECTL_BENCH_ARM_MAX_LINKS >= 16
BENCHMARK(BM_PassiveArmOnWall<16>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
#endif

}  // namespace

BENCHMARK_MAIN();
