// Cost of the slider-PKM controllers (docs/theory/slider-pkm.md §6–§8) and of their sampled loop.
//   BM_DntsmcCompute/<compensator>  one compute() with the circle's sample at t (evaluated in the
//                                   loop, as the closed loop does): surfaces, decoupled model,
//                                   τ̂_c, F = J(JᵀJ)⁻¹τ
//   BM_DntsmcCompute_AdaptiveRbf   the same with the online weight law's network (weights in the state)
//   BM_SmcCompute/<compensator>
//   BM_CompensatorEvaluate          the trained 9-200-3 RBF network alone
//   BM_PkmLoop/<controller>         4 s of the circle at 1 kHz (history shift, rtol 1e-8, the
//                                   seeded held disturbance); counter us_per_sample = controller +
//                                   IDA per control sample, steps_per_sample
#include <benchmark/benchmark.h>

#include "daectl/controllers/decoupled_ntsmc.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_compensator_training.hpp"
#include "daectl/controllers/pkm_smc.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/trajectories/pkm_paths.hpp"

namespace {

using daectl::Vector3d;
using daectl::controllers::DecoupledNtsmc;
using daectl::controllers::ModelCompensation;
using daectl::controllers::NoCompensation;
using daectl::controllers::PkmSmc;
using daectl::controllers::RbfCompensation;
using daectl::trajectories::PkmCircle;
using Model = daectl::models::SliderPm3<double>;

const RbfCompensation& compensator() {
  static const RbfCompensation c(daectl::controllers::train_compensator(Model{}).network);
  return c;
}

daectl::controllers::PkmMeasurement measurement() {
  daectl::controllers::PkmMeasurement y;
  y.q = Vector3d(0.012, 0.041, 0.51);
  y.v = Vector3d(0.05, -0.03, 0.02);
  return y;
}

template <class Controller>
void bench_compute(benchmark::State& state, const Controller& c) {
  const PkmCircle path;
  const auto y = measurement();
  auto x = c.initial_state(0.3, y, path.evaluate(0.3));
  double t = 0.3;
  for (auto _ : state) {
    auto out = c.compute(t, y, x, path.evaluate(t));
    benchmark::DoNotOptimize(out);
    t += 1e-9;
  }
}

void BM_DntsmcCompute_Rbf(benchmark::State& s) {
  bench_compute(s, DecoupledNtsmc<RbfCompensation>(Model{}, compensator()));
}
void BM_DntsmcCompute_None(benchmark::State& s) {
  bench_compute(s, DecoupledNtsmc<NoCompensation>(Model{}, NoCompensation{}));
}
void BM_DntsmcCompute_Model(benchmark::State& s) {
  bench_compute(s, DecoupledNtsmc<ModelCompensation>(Model{}, ModelCompensation(Model{})));
}
void BM_DntsmcCompute_AdaptiveRbf(benchmark::State& s) {
  using Adaptive = daectl::controllers::AdaptiveRbfCompensation<200>;
  bench_compute(s, DecoupledNtsmc<Adaptive>(Model{}, Adaptive(compensator().network(), 1.0)));
}
void BM_SmcCompute_Rbf(benchmark::State& s) {
  bench_compute(s, PkmSmc<RbfCompensation>(Model{}, compensator()));
}
void BM_CompensatorEvaluate(benchmark::State& state) {
  const auto y = measurement();
  const Vector3d a(0.1, -0.05, 0.02);
  for (auto _ : state) {
    auto out = compensator().evaluate(y.q, y.v, a);
    benchmark::DoNotOptimize(out);
  }
}

template <class Controller>
void bench_loop(benchmark::State& state, const Controller& c) {
  daectl::sim::LoopSettings s;
  s.duration = 4.0;
  s.restart = daectl::sim::RestartPolicy::kShiftHistory;
  s.ida.relative_tolerance = 1e-8;
  s.ida.initial_step = 1e-6;
  s.ida.max_steps_per_call = 100000;
  daectl::sim::Disturbances<3> d;
  daectl::sim::LoopResult r;
  for (auto _ : state) {
    d.noise = daectl::WhiteNoise<3>(Vector3d::Constant(0.005), 2015);
    r = daectl::sim::simulate(Model{}, c, PkmCircle{}, Model::reference_initial_pose(), Vector3d::Zero(), d, s,
                              [](const auto&) {});
  }
  state.counters["us_per_sample"] = r.microseconds_per_sample();
  state.counters["steps_per_sample"] = static_cast<double>(r.ida.steps) / static_cast<double>(r.samples);
}
void BM_PkmLoop_DntsmcRbf(benchmark::State& s) {
  bench_loop(s, DecoupledNtsmc<RbfCompensation>(Model{}, compensator()));
}
void BM_PkmLoop_DntsmcNone(benchmark::State& s) {
  bench_loop(s, DecoupledNtsmc<NoCompensation>(Model{}, NoCompensation{}));
}
void BM_PkmLoop_DntsmcAdaptiveRbf(benchmark::State& s) {
  using Adaptive = daectl::controllers::AdaptiveRbfCompensation<200>;
  bench_loop(s, DecoupledNtsmc<Adaptive>(Model{}, Adaptive(compensator().network(), 1.0)));
}
void BM_PkmLoop_SmcRbf(benchmark::State& s) {
  bench_loop(s, PkmSmc<RbfCompensation>(Model{}, compensator()));
}

}  // namespace

BENCHMARK(BM_DntsmcCompute_Rbf);
BENCHMARK(BM_DntsmcCompute_None);
BENCHMARK(BM_DntsmcCompute_Model);
BENCHMARK(BM_DntsmcCompute_AdaptiveRbf);
BENCHMARK(BM_SmcCompute_Rbf);
BENCHMARK(BM_CompensatorEvaluate);
BENCHMARK(BM_PkmLoop_DntsmcRbf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PkmLoop_DntsmcNone)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PkmLoop_DntsmcAdaptiveRbf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PkmLoop_SmcRbf)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
