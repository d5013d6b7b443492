// The closed loop performs no heap allocation per sample once it runs: controller compute,
// input hold, KKT jump response, IDA history shift or re-initialization, IDASolve with the
// user Jacobian and the Eigen LU linear solver (docs/design.md §5; docs/theory/ggl-sampled-loop.md §6).
#include <gtest/gtest.h>

#include <cstddef>

#include "daectl/controllers/backstepping.hpp"
#include "daectl/controllers/dsc_smc.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/trajectories/cartesian_path.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using daectl::Vector;
using daectl::Vector3d;
using Reference = daectl::trajectories::DeltaJointReference<daectl::trajectories::FigureEight>;

/// Counts allocations between output sample `from` and sample `to` of a closed-loop run whose
/// controller follows the figure-eight (the loop evaluates the reference at every sample).
template <class Controller>
std::size_t allocations_in_loop(const Controller& controller, daectl::sim::LoopSettings s,
                                daectl::sim::Disturbances<6> disturbances = {}) {
  const daectl::models::DeltaRobotd model;
  const Vector3d p0(0.01, -0.01, -0.695);
  Vector<double, 6> s0;
  s0 << daectl::models::inverse_kinematics(model, p0), p0;
  daectl::testing::SampleWindowAllocationCounter window(20, 220);
  const Reference reference(model, daectl::trajectories::FigureEight{});
  (void)daectl::sim::simulate(model, controller, reference, s0, Vector<double, 6>::Zero(), disturbances, s,
                              [&](const auto& sample) { window.observe(sample.index); });
  EXPECT_TRUE(window.reached_end());
  return window.count();
}

daectl::sim::LoopSettings settings(daectl::sim::RestartPolicy policy, daectl::sim::ControllerMode mode) {
  daectl::sim::LoopSettings s;
  s.duration = 0.25;
  s.restart = policy;
  s.mode = mode;
  s.ida.relative_tolerance = 1e-8;
  s.tolerances.position = 1e-9;
  s.tolerances.velocity = 1e-8;
  return s;
}

class LoopAllocations : public ::testing::Test {
 protected:
  daectl::models::DeltaRobotd model{};
  Reference reference{model, daectl::trajectories::FigureEight{}};
};

TEST_F(LoopAllocations, PositiveControlSeesAnAllocationInTheObserverWindow) {
  // The same window with an allocation inside proves the counter is armed there.
  const daectl::controllers::Backstepping c(model);
  const Vector3d p0(0.01, -0.01, -0.695);
  Vector<double, 6> s0;
  s0 << daectl::models::inverse_kinematics(model, p0), p0;
  std::size_t start = 0, count = 0;
  (void)daectl::sim::simulate(model, c, reference, s0, Vector<double, 6>::Zero(), {},
                              settings(daectl::sim::RestartPolicy::kShiftHistory, daectl::sim::ControllerMode::kSampled),
                              [&](const auto& sample) {
                                if (sample.index == 20) {
                                  start = daectl::testing::alloc_detail::thread_count();
                                  daectl::testing::alloc_detail::arm(+1);
                                  int* p = new int(3);
                                  daectl::testing::do_not_optimize(p);
                                  delete p;
                                  daectl::testing::alloc_detail::arm(-1);
                                  count = daectl::testing::alloc_detail::thread_count() - start;
                                }
                              });
  EXPECT_GT(count, 0u);
}

TEST_F(LoopAllocations, SampledBacksteppingWithHistoryShift) {
  const daectl::controllers::Backstepping c(model);
  EXPECT_EQ(allocations_in_loop(c, settings(daectl::sim::RestartPolicy::kShiftHistory, daectl::sim::ControllerMode::kSampled)), 0u);
}

TEST_F(LoopAllocations, SampledDscSmcWithReinitializationAndNoise) {
  const daectl::controllers::DscSmc c(model);
  daectl::sim::Disturbances<6> d;
  d.noise = daectl::WhiteNoise<6>((Vector<double, 6>() << 0.5, 0.5, 0.5, 0, 0, 0).finished(), 3);
  d.smooth.add(Vector<double, 6>::Constant(0.5), 20.0);
  EXPECT_EQ(allocations_in_loop(c, settings(daectl::sim::RestartPolicy::kReinitialize, daectl::sim::ControllerMode::kSampled), d), 0u);
}

TEST_F(LoopAllocations, SampledBacksteppingPlainContinuation) {
  const daectl::controllers::Backstepping c(model);
  EXPECT_EQ(allocations_in_loop(c, settings(daectl::sim::RestartPolicy::kContinue, daectl::sim::ControllerMode::kSampled)), 0u);
}

TEST_F(LoopAllocations, ContinuousDscSmcInsideTheResidual) {
  const daectl::controllers::DscSmc c(model);
  EXPECT_EQ(allocations_in_loop(c, settings(daectl::sim::RestartPolicy::kContinue, daectl::sim::ControllerMode::kContinuous)), 0u);
}

}  // namespace
