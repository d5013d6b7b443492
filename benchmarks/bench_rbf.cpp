// Google Benchmark programs for the Gaussian RBF network (controllers/rbf_network.hpp) at the
// size of the slider-PKM compensator (redundant-slider-pkm.md §7): 9 inputs, 3 outputs,
// 200 centres, b = 2, κ = 1e-8.
//
//   BM_RbfEvaluate_9_3_200         one evaluate() (issue budget: controller incl. RBF ≤ 3 µs)
//   BM_RbfEvaluateDynamic_9_3_200  the same network with Eigen::Dynamic centres
//   BM_RbfTrain_3000Samples        split 70/30 of 3000 samples + train on 2100 (budget ≤ 2 s)
//   BM_RbfHiddenLayer_9_3_200      H only (what an online weight law would need)
//
// The data are a smooth 9-input function resembling τ_cc + G on the §7 sampling box (the same
// function as tests/unit/test_rbf_network.cpp), uniform with a fixed seed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "daectl/controllers/rbf_network.hpp"

namespace {

using daectl::controllers::GaussianRbf;
using daectl::controllers::RbfTrainingOptions;
using Compensator = GaussianRbf<9, 3, 200>;
using CompensatorDyn = GaussianRbf<9, 3, Eigen::Dynamic>;
using Input = Eigen::Matrix<double, 9, 1>;

Eigen::Vector3d compensator_like(const Input& x) {
  const double y = x(0), z = x(1), b = x(2), dy = x(3), dz = x(4), db = x(5), ay = x(6), az = x(7), ab = x(8);
  const double u = (b - M_PI / 6.0) / 0.05;
  Eigen::Vector3d t;
  t(0) = 1900.0 * y * std::cos(b - M_PI / 6.0) + 8.0 * std::sin(10.0 * z) * (1.0 + db) +
         30.0 * (az + 0.5 * ab) * std::cos(b) + 200.0 * dy * dz;
  t(1) = 768.0 + 2.5 * std::sin(15.0 * y) * std::cos(10.0 * z) + 8.0 * (ay + ab) * std::sin(b) + 30.0 * dy * dy +
         5.0 * z * db;
  t(2) = 23.5 + 2.0 * std::sin(1.5 * u) + 0.5 * ay * std::cos(20.0 * y) + 2.0 * dz * db + 0.3 * u * u;
  return t;
}

struct Data {
  Eigen::MatrixXd x, y;
};

Data make_data(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Input half, mid = Input::Zero();
  half << 0.07, 0.07, 0.05, 0.1, 0.1, 0.05, 0.2, 0.2, 0.1;
  mid(2) = M_PI / 6.0;
  Data d{Eigen::MatrixXd(n, 9), Eigen::MatrixXd(n, 3)};
  for (int i = 0; i < n; ++i) {
    Input x;
    for (int k = 0; k < 9; ++k) x(k) = mid(k) + half(k) * u(rng);
    d.x.row(i) = x.transpose();
    d.y.row(i) = compensator_like(x).transpose();
  }
  return d;
}

const Data& data() {
  static const Data d = make_data(3000, 42);
  return d;
}

template <class Net>
Net trained(int m) {
  const daectl::controllers::RbfDataSplit s = daectl::controllers::split_train_validation(data().x, data().y);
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
    const daectl::controllers::RbfFit<9, 3, 200> fit =
        daectl::controllers::fit_with_validation<9, 3, 200>(data().x, data().y);
    benchmark::DoNotOptimize(fit.network.weights().data());
    state.counters["val_rms_1"] = fit.validation.rms(0);
    state.counters["val_rms_2"] = fit.validation.rms(1);
    state.counters["val_rms_3"] = fit.validation.rms(2);
  }
}
BENCHMARK(BM_RbfTrain_3000Samples)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
