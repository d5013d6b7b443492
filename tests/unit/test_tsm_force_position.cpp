// Identities of the terminal-sliding position/force controller (arm-on-wall.md §6.8) and the
// wall reference (§7), at random states on the constraint.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/trajectories/wall_trajectory.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

using daectl::Vector;
using daectl::controllers::TsmForcePosition;
using daectl::controllers::TsmForcePositionGains;
using Arm = TsmForcePosition::Arm;

TEST(WallTrajectory, StaysOnTheWallWithConsistentJointReferences) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  // arm-on-wall.md §7 test values at t = 0.
  const auto r0 = ref.at(0.0);
  EXPECT_EIGEN_NEAR(r0.cartesian, (Vector<double, 2>(0.7, 0.311374)), 1e-6, 0.0);
  EXPECT_EIGEN_NEAR(r0.position, (Vector<double, 2>(1.167489, -2.372458)), 1e-6, 0.0);
  EXPECT_EIGEN_NEAR(r0.velocity, (Vector<double, 2>(0.173443, -0.065671)), 1e-6, 0.0);
  EXPECT_DOUBLE_EQ(r0.force, 21.0);
  for (double t = 0.0; t < 7.0; t += 0.37) {
    const auto r = ref.at(t);
    EXPECT_NEAR(arm.constraints(r.position)(0), 0.0, 1e-12) << "φ(q_d) = 0 at t = " << t;
    EXPECT_NEAR((arm.constraint_jacobian(r.position) * r.velocity)(0), 0.0, 1e-12) << "J_φ q̇_d = 0 at t = " << t;
    const double h = 1e-6;
    const Vector<double, 2> fd_v = (ref.at(t + h).position - ref.at(t - h).position) / (2 * h);
    const Vector<double, 2> fd_a = (ref.at(t + h).velocity - ref.at(t - h).velocity) / (2 * h);
    EXPECT_EIGEN_NEAR(r.velocity, fd_v, 1e-7, 0.0);
    EXPECT_EIGEN_NEAR(r.acceleration, fd_a, 1e-6, 0.0);
  }
  EXPECT_THROW(daectl::trajectories::WallTrajectory(arm, {.x0 = 2.5}), std::domain_error);
  EXPECT_THROW(daectl::trajectories::WallTrajectory(arm, {.amplitude = -1.0}), std::invalid_argument);
}

TEST(TsmForcePosition, PartitionAndExtendedErrorIdentities) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int dependent : {0, 1}) {
    TsmForcePositionGains g;
    g.dependent_joint = dependent;
    const TsmForcePosition c(arm, ref, g);
    for (int trial = 0; trial < 20; ++trial) {
      // A state on the wall: X on the wall near the path, q̇ tangent (J_φ q̇ = 0).
      const double t = 3.0 * (u(rng) + 1.0);
      const auto r = ref.at(t);
      const Vector<double, 2> x_wall = r.cartesian + 0.05 * u(rng) * arm.surface().tangent();
      daectl::PlantMeasurement<2, 1> y;
      y.q = arm.inverse_kinematics(x_wall);
      const Eigen::Matrix<double, 1, 2> jphi = arm.constraint_jacobian(y.q);
      y.v = Vector<double, 2>(-jphi(1), jphi(0)) * u(rng);
      y.lambda(0) = 20.0 + 5.0 * u(rng);
      TsmForcePosition::State x;
      x << 0.1 * u(rng), 0.1 * u(rng), 0.2 * u(rng), 0.3 * u(rng), 0.05 * u(rng);
      const auto e = c.terms(t, y, x);
      ASSERT_EQ(e.status, daectl::ControlStatus::kOk);
      EXPECT_NEAR((jphi * e.q_basis)(0), 0.0, 1e-13) << "J_φ Q = 0";
      // S = Q S_vp − β J_φᵀ S_vF on the constraint.
      const Vector<double, 2> s_expected = e.q_basis * e.s_vp - g.beta * jphi.transpose() * e.s_vf;
      EXPECT_EIGEN_NEAR(e.s, s_expected, 1e-12, 1e-12);
      // Sᵀ J_φ^{T+} = −β S_vF.
      const Vector<double, 2> jphi_pinv_t = jphi.transpose() / jphi.squaredNorm();
      EXPECT_NEAR(e.s.dot(jphi_pinv_t), -g.beta * e.s_vf, 1e-12 * (1 + std::abs(e.s_vf)));
    }
  }
}

TEST(TsmForcePosition, NoReachingPhaseAtTheStart) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  const TsmForcePosition c(arm, ref);
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(ref.at(0.0).cartesian + 0.05 * Vector<double, 2>(-std::cos(0.804), std::sin(0.804)));
  y.v.setZero();
  y.lambda(0) = 3.0;
  const TsmForcePosition::State x0 = c.initial_state(0.0, y);
  const auto e = c.terms(0.0, y, x0);
  EXPECT_NEAR(e.s_qp, 0.0, 1e-15);
  EXPECT_NEAR(e.s_qf, 0.0, 1e-15);
  EXPECT_NE(e.s_p, 0.0) << "the start is off the reference";
}

TEST(TsmForcePosition, InvalidGainsNameTheField) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  TsmForcePositionGains g;
  g.r = 1.2;
  try {
    TsmForcePosition c(arm, ref, g);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("TsmForcePositionGains.r = 1.2"), std::string::npos) << e.what();
  }
  g = TsmForcePositionGains{};
  g.kd(1) = -3.0;
  EXPECT_THROW(TsmForcePosition(arm, ref, g), std::invalid_argument);
}

}  // namespace
