/// Zero-allocation tests of the hot paths (docs/design.md §5): controller `compute`,
/// `advance_state`, `state_derivative`, the Delta reduced model and the joint reference.
///
/// Link with tests/support/alloc_counter.cpp. Every check runs one warm-up call outside the
/// guard, then arms the guard.

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "daectl/controllers/backstepping.hpp"
#include "daectl/controllers/dsc_smc.hpp"
#include "daectl/models/delta_dynamics.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/trajectories/cartesian_path.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using daectl::ControlStatus;
using daectl::KinematicStatus;
using daectl::Vector3d;
using daectl::models::DeltaRobotd;
using daectl::testing::AllocationGuard;
using daectl::testing::ScopedAllocationCounter;
using daectl::testing::do_not_optimize;
using daectl::trajectories::FigureEight;
using EightReference = daectl::trajectories::DeltaJointReference<FigureEight>;
using Measurement = daectl::PlantMeasurement<6, 3>;

/// A measurement near the figure-eight at t, off the reference so that every term is non-zero.
Measurement measurement_near_reference(const DeltaRobotd& robot, const EightReference& ref, double t) {
  const daectl::trajectories::JointReference r = ref.at(t);
  Measurement y;
  y.q.head<3>() = r.position + Vector3d(0.01, -0.02, 0.015);
  y.v.head<3>() = r.velocity + Vector3d(0.1, 0.05, -0.2);
  y.q.tail<3>() = daectl::models::forward_kinematics(robot, y.q.head<3>());
  return y;
}

TEST(AllocationCounter, HookIsLiveAndDetectsAllocations) {
  EXPECT_TRUE(daectl::testing::allocation_hook_installed());
  ScopedAllocationCounter counter;
  auto p = std::make_unique<double>(1.0);
  do_not_optimize(p.get());
  std::vector<int> v(16);
  do_not_optimize(v.data());
  void* raw = std::malloc(32);
  do_not_optimize(raw);
  std::free(raw);
  counter.stop();
  EXPECT_GE(counter.count(), 3u);
  EXPECT_GE(counter.bytes(), sizeof(double) + 16 * sizeof(int) + 32);
}

TEST(AllocationCounter, GuardFailsTheTestWhenSomethingAllocates) {
  // Positive control for AllocationGuard itself: an allocation inside the guard is a failure.
  EXPECT_NONFATAL_FAILURE(
      {
        AllocationGuard guard;
        std::vector<double> v(8);
        do_not_optimize(v.data());
      },
      "heap allocation");
  EXPECT_NONFATAL_FAILURE(DAECTL_EXPECT_NO_ALLOCATIONS(std::unique_ptr<int> p(new int(1)); do_not_optimize(p.get())),
                          "heap allocation");
}

TEST(AllocationCounter, GuardPassesWhenNothingAllocates) {
  AllocationGuard guard;
  Vector3d a(1.0, 2.0, 3.0);
  const Vector3d b = a * 2.0;
  do_not_optimize(&b);
  EXPECT_EQ(guard.count(), 0u);
}

TEST(Allocations, DeltaReducedDynamicsAndJointReference) {
  const DeltaRobotd robot;
  const EightReference ref(robot, FigureEight{});
  const Measurement y = measurement_near_reference(robot, ref, 0.3);
  const Vector3d theta = y.q.head<3>();
  const Vector3d dtheta = y.v.head<3>();
  daectl::trajectories::JointReference r;
  daectl::models::DeltaReducedDynamics<double> rd = daectl::models::reduced_dynamics(robot, theta, dtheta);  // warm-up
  ASSERT_EQ(ref.evaluate(0.3, r), KinematicStatus::kOk);
  {
    AllocationGuard guard;
    rd = daectl::models::reduced_dynamics(robot, theta, dtheta);
    const KinematicStatus s = ref.evaluate(0.31, r);
    do_not_optimize(&rd);
    do_not_optimize(&s);
  }
  EXPECT_EQ(rd.status, KinematicStatus::kOk);
}

TEST(Allocations, BacksteppingHotPaths) {
  const DeltaRobotd robot;
  const EightReference ref(robot, FigureEight{});
  const daectl::controllers::Backstepping ctrl(robot);
  const Measurement y = measurement_near_reference(robot, ref, 0.4);
  const daectl::trajectories::JointReference r0 = ref.at(0.4);
  daectl::controllers::Backstepping::State x = ctrl.initial_state(0.0, y, r0);
  daectl::controllers::Backstepping::Output out = ctrl.compute(0.4, y, x, r0);  // warm-up
  ctrl.advance_state(0.4, 1e-3, y, x, r0);
  (void)ctrl.state_derivative(0.4, y, x, r0);
  daectl::trajectories::JointReference r;
  {
    AllocationGuard guard;
    const KinematicStatus rs = ref.evaluate(0.401, r);
    out = ctrl.compute(0.401, y, x, r);
    ctrl.advance_state(0.401, 1e-3, y, x, r);
    const daectl::controllers::Backstepping::State dx = ctrl.state_derivative(0.401, y, x, r);
    do_not_optimize(&rs);
    do_not_optimize(&out);
    do_not_optimize(&dx);
  }
  EXPECT_EQ(out.status, ControlStatus::kOk);
}

TEST(Allocations, DscSmcHotPaths) {
  for (bool boundary_layer : {false, true}) {
    const DeltaRobotd robot;
    const EightReference ref(robot, FigureEight{});
    daectl::controllers::DscSmcGains gains;
    gains.boundary_layer_sign = boundary_layer;
    gains.torque_limit = 50.0;  // exercise the saturation branch too
    const daectl::controllers::DscSmc ctrl(robot, gains);
    const Measurement y = measurement_near_reference(robot, ref, 0.4);
    const daectl::trajectories::JointReference r0 = ref.at(0.4);
    daectl::controllers::DscSmc::State x = ctrl.initial_state(0.4, y, r0);
    daectl::controllers::DscSmc::Output out = ctrl.compute(0.4, y, x, r0);  // warm-up
    (void)ctrl.advance_state(0.4, 1e-3, y, x, r0);
    (void)ctrl.state_derivative(0.4, y, x, r0);
    daectl::trajectories::JointReference r;
    {
      AllocationGuard guard;
      const KinematicStatus rs = ref.evaluate(0.401, r);
      out = ctrl.compute(0.401, y, x, r);
      const ControlStatus s = ctrl.advance_state(0.401, 1e-3, y, x, r);
      const daectl::controllers::DscSmc::State dx = ctrl.state_derivative(0.402, y, x, r);
      do_not_optimize(&rs);
      do_not_optimize(&out);
      do_not_optimize(&s);
      do_not_optimize(&dx);
    }
    EXPECT_EQ(out.status, ControlStatus::kOk) << "boundary_layer = " << boundary_layer;
  }
}

TEST(Allocations, ControllersReportFailuresWithoutAllocating) {
  const DeltaRobotd robot;
  // An unreachable path point fails in the generator; a non-finite sample fails in the law.
  const daectl::trajectories::DeltaJointReference<daectl::trajectories::Circle> far(
      robot, daectl::trajectories::Circle(0.9));
  const daectl::controllers::DscSmc ctrl(robot);
  Measurement y;
  y.q.head<3>() = Vector3d::Constant(0.3);
  daectl::controllers::DscSmc::State x = Vector3d::Zero();
  daectl::trajectories::JointReference r;
  r.position.setConstant(std::nan(""));
  KinematicStatus rs = far.evaluate(0.0, r);
  daectl::controllers::DscSmc::Output out = ctrl.compute(0.0, y, x, r);
  {
    AllocationGuard guard;
    rs = far.evaluate(0.1, r);
    out = ctrl.compute(0.1, y, x, r);
    do_not_optimize(&rs);
    do_not_optimize(&out);
  }
  EXPECT_NE(rs, KinematicStatus::kOk);
  EXPECT_EQ(out.status, ControlStatus::kReferenceUnavailable);
}

}  // namespace
