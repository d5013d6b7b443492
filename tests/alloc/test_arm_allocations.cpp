// The arm's force/position controller computes without heap allocation (issue 3), and so does
// the sampled loop with the contact-force/control fixed point solved at every sample.
#include <gtest/gtest.h>

#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/core/bound_reference.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using daectl::Vector;
using daectl::controllers::TsmForcePosition;

TEST(ArmAllocations, ComputeAndStateDerivativeAllocateNothing) {
  const TsmForcePosition::Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  const TsmForcePosition c(arm);
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(ref.at(0.0).cartesian + Vector<double, 2>(-0.03, 0.03));
  y.v.setZero();
  y.lambda(0) = 19.0;
  TsmForcePosition::State x = c.initial_state(0.0, y, ref.at(0.0));
  daectl::trajectories::ArmWallReference r;
  const auto bound = daectl::bind_reference(c, ref);
  (void)c.compute(0.01, y, x, ref.at(0.01));  // warm-up
  {
    // As the loops run it: the trajectory's sample (evaluate, the noexcept form), then the law;
    // and the law bound to the trajectory, as inside the residual.
    daectl::testing::AllocationGuard guard;
    const bool available = ref.evaluate(0.01, r) == daectl::KinematicStatus::kOk;
    const auto out = c.compute(0.01, y, x, r);
    const auto dx = c.state_derivative(0.01, y, x, r);
    c.advance_state(0.01, 1e-3, y, x, r);
    const auto out_bound = bound.compute(0.011, y, x);
    const auto dx_bound = bound.state_derivative(0.011, y, x);
    daectl::testing::do_not_optimize(&available);
    daectl::testing::do_not_optimize(&out);
    daectl::testing::do_not_optimize(&dx);
    daectl::testing::do_not_optimize(&out_bound);
    daectl::testing::do_not_optimize(&dx_bound);
  }
  daectl::testing::ScopedAllocationCounter control;
  auto* p = new double(1.0);
  daectl::testing::do_not_optimize(p);
  delete p;
  EXPECT_GT(control.count(), 0u) << "positive control";
}

TEST(ArmAllocations, SampledLoopWithForceFixedPointAllocatesNothingPerSample) {
  const TsmForcePosition::Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  const TsmForcePosition c(arm, daectl::controllers::TsmForcePositionGains::sampled_set());
  const Vector<double, 2> q0 = arm.inverse_kinematics(ref.at(0.0).cartesian + 0.05 * Vector<double, 2>(-std::cos(0.804), std::sin(0.804)));
  daectl::sim::LoopSettings s;
  s.duration = 0.2;
  s.ida.relative_tolerance = 1e-8;
  daectl::testing::SampleWindowAllocationCounter window(20, 180);
  (void)daectl::sim::simulate(arm, c, ref, q0, Vector<double, 2>::Zero(), {}, s,
                              [&](const auto& sample) { window.observe(sample.index); });
  EXPECT_TRUE(window.reached_end());
  EXPECT_EQ(window.count(), 0u);
}

}  // namespace
