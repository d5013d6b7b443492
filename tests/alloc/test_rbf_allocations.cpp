/// Zero-allocation tests of the Gaussian RBF network (approximation/rbf_network.hpp; training
/// and saving from rbf_training.hpp and rbf_text_format.hpp; docs/design.md §5):
/// `evaluate` and `hidden_layer` of the compensator-sized network, fixed-size and with
/// `Eigen::Dynamic` centres (fixed-capacity stack blocks), after one warm-up call; training and
/// saving allocate (positive controls showing that the hook sees this code).
///
/// Link with tests/support/alloc_counter.cpp.

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "daectl/approximation/rbf_network.hpp"
#include "daectl/approximation/rbf_text_format.hpp"
#include "daectl/approximation/rbf_training.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using daectl::approximation::GaussianRbf;
using daectl::approximation::RbfTrainingOptions;
using daectl::testing::AllocationGuard;
using daectl::testing::ScopedAllocationCounter;
using daectl::testing::do_not_optimize;
using Input9 = Eigen::Matrix<double, 9, 1>;

/// 400 samples of a smooth 9 → 3 map on the unit box (deterministic, no RNG needed).
void sample_data(Eigen::MatrixXd& x, Eigen::MatrixXd& y) {
  x.resize(400, 9);
  y.resize(400, 3);
  for (int i = 0; i < 400; ++i) {
    for (int k = 0; k < 9; ++k) x(i, k) = 0.5 + 0.5 * std::sin(0.37 * (i + 1) * (k + 1) + k);
    y(i, 0) = 100.0 * x(i, 0) + std::sin(3.0 * x(i, 1)) * x(i, 6);
    y(i, 1) = 768.0 + x(i, 2) * x(i, 3);
    y(i, 2) = 23.0 + std::cos(x(i, 4) + x(i, 8));
  }
}

template <class Net>
Net trained_network(int m) {
  Eigen::MatrixXd x, y;
  sample_data(x, y);
  RbfTrainingOptions o;
  o.num_centres = Net::kNumCentres == Eigen::Dynamic ? m : 0;
  return Net::train(x, y, o);
}

template <class Net>
void expect_allocation_free_hot_paths(const Net& net) {
  const Input9 x = (Input9() << 0.3, 0.7, 0.5, 0.1, 0.9, 0.4, 0.6, 0.2, 0.8).finished();
  Eigen::Vector3d out = net.evaluate(x);  // warm-up
  typename Net::HiddenVector h;
  h.resize(net.num_centres() + 1);
  const Input9 xn = net.input_scaling().normalise(x);
  net.hidden_layer(xn, h);
  {
    AllocationGuard guard;
    out = net.evaluate(x);
    do_not_optimize(&out);
    const Input9 x2 = x * 1.01;
    out += net.evaluate(x2);
    do_not_optimize(&out);
    net.hidden_layer(xn, h);
    do_not_optimize(h.data());
    const Input9 bad = Input9::Constant(std::nan(""));
    out = net.evaluate(bad);  // the non-finite early return is allocation-free as well
    do_not_optimize(&out);
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(std::isnan(out(0)));
  EXPECT_TRUE(h.allFinite());
}

TEST(RbfAllocations, HookIsLive) {
  EXPECT_TRUE(daectl::testing::allocation_hook_installed());
  // Positive control: the guard reports an allocation made inside it.
  EXPECT_NONFATAL_FAILURE(DAECTL_EXPECT_NO_ALLOCATIONS(Eigen::VectorXd v(50); do_not_optimize(v.data())),
                          "heap allocation");
}

TEST(RbfAllocations, FixedSizeCompensatorEvaluateIsAllocationFree) {
  const GaussianRbf<9, 3, 200> net = trained_network<GaussianRbf<9, 3, 200>>(200);
  expect_allocation_free_hot_paths(net);
  // Copying the fixed-size network (into a controller, say) does not allocate either.
  {
    AllocationGuard guard;
    const GaussianRbf<9, 3, 200> copy = net;
    do_not_optimize(&copy);
  }
}

TEST(RbfAllocations, DynamicCentresEvaluateIsAllocationFree) {
  // 200 centres = 3 full blocks of 64 and a partial one of 8.
  const GaussianRbf<9, 3, Eigen::Dynamic> net = trained_network<GaussianRbf<9, 3, Eigen::Dynamic>>(200);
  expect_allocation_free_hot_paths(net);
}

TEST(RbfAllocations, TrainingAndSavingAllocateAsDocumented) {
  // Positive controls on this very code: the hook sees the allocations of train and save.
  Eigen::MatrixXd x, y;
  sample_data(x, y);
  std::size_t train_count = 0;
  {
    ScopedAllocationCounter counter;
    const GaussianRbf<9, 3, 200> net = GaussianRbf<9, 3, 200>::train(x, y);
    do_not_optimize(&net);
    counter.stop();
    train_count = counter.count();
  }
  EXPECT_GT(train_count, 0u);
  const GaussianRbf<9, 3, 200> net = GaussianRbf<9, 3, 200>::train(x, y);
  std::ostringstream os;
  EXPECT_NONFATAL_FAILURE(DAECTL_EXPECT_NO_ALLOCATIONS(net.save(os)), "heap allocation");
}

}  // namespace
