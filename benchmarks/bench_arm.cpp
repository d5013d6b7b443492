// Google Benchmark: the arm's terminal-sliding force/position controller (issue 3 target:
// at most 2 µs median for N = 2) and the 10 s default closed-loop scenario (target: under
// 0.5 s of wall time), continuous and sampled.
#include <benchmark/benchmark.h>

#include <cmath>

#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/sim/closed_loop.hpp"

namespace {

using daectl::Vector;
using daectl::controllers::TsmForcePosition;
using daectl::controllers::TsmForcePositionGains;

void BM_TsmForcePositionCompute(benchmark::State& state) {
  const TsmForcePosition::Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  const TsmForcePosition c(arm, ref);
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(ref.at(0.0).cartesian + Vector<double, 2>(-0.03, 0.03));
  y.v = Vector<double, 2>(0.1, -0.2);
  y.lambda(0) = 19.0;
  const TsmForcePosition::State x = c.initial_state(0.0, y);
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    const auto out = c.compute(t, y, x);
    benchmark::DoNotOptimize(out.u.data());
  }
}
BENCHMARK(BM_TsmForcePositionCompute);

void BM_ArmOnWallTenSeconds(benchmark::State& state) {
  const bool sampled = state.range(0) == 1;
  const TsmForcePosition::Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  const TsmForcePosition c(arm, ref, sampled ? TsmForcePositionGains::sampled_set() : TsmForcePositionGains{});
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
  s.tolerances.multiplier = 1e-5;
  s.tolerances.correction = 1e-5;
  daectl::sim::LoopResult r;
  for (auto _ : state) {
    r = daectl::sim::simulate(arm, c, q0, Vector<double, 2>::Zero(), {}, s, [](const auto&) {});
  }
  state.counters["us_per_sample"] = r.microseconds_per_sample();
  state.counters["steps_per_sample"] = static_cast<double>(r.ida.steps) / static_cast<double>(r.samples);
}
BENCHMARK(BM_ArmOnWallTenSeconds)->ArgName("sampled")->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
