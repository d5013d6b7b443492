// Google Benchmark programs for the Gaussian RBF network (approximation/rbf_network.hpp) at the
// size of the slider-PKM compensator (docs/theory/slider-pkm.md §7): 9 inputs, 3 outputs,
// 200 centres, b = 2, κ = 1e-8.
//
//   BM_RbfEvaluate_9_3_200         one evaluate() (issue budget: controller incl. RBF ≤ 3 µs)
//   BM_RbfEvaluateDynamic_9_3_200  the same network with Eigen::Dynamic centres
//   BM_RbfTrain_3000Samples        split 70/30 of 3000 samples + train on 2100 (budget ≤ 2 s)
//   BM_RbfHiddenLayer_9_3_200      H only (what an online weight law would need)
//
// The data are the compensator's: τ_cc + G of the slider PKM sampled uniformly on the §7 box
// with a fixed seed (controllers/pkm_compensator.hpp).
#include <benchmark/benchmark.h>

#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_compensator_training.hpp"
#include "daectl/approximation/rbf_training.hpp"
#include "daectl/models/slider_pm3.hpp"

namespace {

using daectl::approximation::GaussianRbf;
using daectl::approximation::RbfTrainingOptions;
using Compensator = GaussianRbf<9, 3, 200>;
using CompensatorDyn = GaussianRbf<9, 3, Eigen::Dynamic>;
using Input = Eigen::Matrix<double, 9, 1>;

/// The compensator's own training data: 3000 samples of τ_cc + G of the slider PKM on the §7
/// box (controllers/pkm_compensator.hpp), fixed seed.
const daectl::controllers::CompensatorSamples& data() {
  static const daectl::controllers::CompensatorSamples d = daectl::controllers::sample_compensator_targets(
      daectl::models::SliderPm3<double>{}, daectl::controllers::CompensatorSampleBox{}, 3000, 42);
  return d;
}

template <class Net>
Net trained(int m) {
  const daectl::approximation::RbfDataSplit s = daectl::approximation::split_train_validation(data().x, data().y);
  RbfTrainingOptions o;
  o.num_centres = Net::kNumCentres == Eigen::Dynamic ? m : 0;
  return Net::train(s.x_train, s.y_train, o);
}

template <class Net>
void evaluate_loop(benchmark::State& state, const Net& net) {
  const Eigen::MatrixXd& x = data().x;
  Eigen::Index i = 0;
  for (auto _ : state) {
    const Input xi = x.row(i).transpose();
    benchmark::DoNotOptimize(xi.data());
    Eigen::Vector3d out = net.evaluate(xi);
    benchmark::DoNotOptimize(out.data());
    i = (i + 1) % x.rows();
  }
}

void BM_RbfEvaluate_9_3_200(benchmark::State& state) {
  const Compensator net = trained<Compensator>(200);
  evaluate_loop(state, net);
}
BENCHMARK(BM_RbfEvaluate_9_3_200);

void BM_RbfEvaluateDynamic_9_3_200(benchmark::State& state) {
  const CompensatorDyn net = trained<CompensatorDyn>(200);
  evaluate_loop(state, net);
}
BENCHMARK(BM_RbfEvaluateDynamic_9_3_200);

void BM_RbfHiddenLayer_9_3_200(benchmark::State& state) {
  const Compensator net = trained<Compensator>(200);
  const Input xn = net.input_scaling().normalise(data().x.row(7).transpose());
  Compensator::HiddenVector h;
  for (auto _ : state) {
    benchmark::DoNotOptimize(xn.data());
    net.hidden_layer(xn, h);
    benchmark::DoNotOptimize(h.data());
  }
}
BENCHMARK(BM_RbfHiddenLayer_9_3_200);

void BM_RbfTrain_3000Samples(benchmark::State& state) {
  for (auto _ : state) {
    const daectl::approximation::RbfFit<9, 3, 200> fit =
        daectl::approximation::fit_with_validation<9, 3, 200>(data().x, data().y);
    benchmark::DoNotOptimize(fit.network.weights().data());
    state.counters["val_rms_1"] = fit.validation.rms(0);
    state.counters["val_rms_2"] = fit.validation.rms(1);
    state.counters["val_rms_3"] = fit.validation.rms(2);
  }
}
BENCHMARK(BM_RbfTrain_3000Samples)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
