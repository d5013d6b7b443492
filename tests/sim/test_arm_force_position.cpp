// Terminal-sliding position/force control of the two-link arm on the inclined wall
// (arm-on-wall.md §6), run as a continuous controller inside the DAE residual so that the
// contact force and the control are solved together, as the paper's BDF solver did.
#include <gtest/gtest.h>

#include <cmath>

#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/trajectories/wall_trajectory.hpp"

namespace {

using daectl::Vector;
using Arm = daectl::controllers::TsmForcePosition::Arm;
using daectl::controllers::TsmForcePosition;
using daectl::controllers::TsmForcePositionGains;

static_assert(daectl::ContinuousController<TsmForcePosition, 2, 1, 2>);

struct ArmRun {
  double max_cartesian_after_1s = 0.0;
  double max_force_error_after_2s = 0.0;
  double max_residual = 0.0;
  double first_sqp = 0.0, first_sqf = 0.0;
};

ArmRun run_arm(const TsmForcePositionGains& gains, double duration,
               daectl::sim::ControllerMode mode = daectl::sim::ControllerMode::kContinuous) {
  const Arm arm;  // Table I parameters, the wall of §4
  const daectl::trajectories::WallTrajectory reference(arm);
  const TsmForcePosition controller(arm, reference, gains);
  // §7: start on the wall 5 cm up from X_d(0), at rest.
  const double theta_w = arm.surface().slope_angle();
  const Vector<double, 2> x0 = reference.at(0.0).cartesian + 0.05 * Vector<double, 2>(-std::cos(theta_w), std::sin(theta_w));
  const Vector<double, 2> q0 = arm.inverse_kinematics(x0);
  daectl::sim::LoopSettings s;
  s.duration = duration;
  s.sample_period = 1e-3;
  s.mode = mode;
  // The sampled arm loop is validated with re-initialization only (ida-sampled-loops.md, Limits).
  s.restart = daectl::sim::RestartPolicy::kReinitialize;
  s.ida.relative_tolerance = 1e-9;
  s.ida.initial_step = 1e-7;
  s.ida.max_steps_per_call = 100000;
  s.tolerances.position = 1e-11;
  s.tolerances.velocity = 1e-9;
  s.tolerances.multiplier = 1e-5;
  s.tolerances.correction = 1e-5;
  s.tolerances.controller_state = 1e-9;
  ArmRun out;
  bool first = true;
  const auto result = daectl::sim::simulate(arm, controller, q0, Vector<double, 2>::Zero(), {}, s, [&](const auto& sample) {
    const auto ref = reference.at(sample.t);
    const double ex = (arm.forward_kinematics(sample.q) - ref.cartesian).norm();
    const double ef = std::abs(sample.lambda(0) - ref.force);
    if (first) {
      const auto terms = controller.terms(sample.t, {sample.q, sample.v, sample.lambda}, sample.controller_state);
      out.first_sqp = terms.s_qp;
      out.first_sqf = terms.s_qf;
      first = false;
    }
    if (sample.t >= 1.0) out.max_cartesian_after_1s = std::max(out.max_cartesian_after_1s, ex);
    if (sample.t >= 2.0) out.max_force_error_after_2s = std::max(out.max_force_error_after_2s, ef);
  });
  out.max_residual = result.max_constraint_residual;
  return out;
}

TEST(ArmForcePosition, ContinuousNominalEstimateTracksPositionAndForce) {
  // Issue 3: Cartesian error below 1e-6 m after 1 s, contact-force error below 1e-3 after 2 s
  // (arm-on-wall.md §8 reports ≈ 1e-9 m and ≈ 2e-4 for this set), no reaching phase.
  const ArmRun r = run_arm(TsmForcePositionGains{}, 3.0);
  RecordProperty("max_cartesian_error_after_1s", testing::PrintToString(r.max_cartesian_after_1s));
  RecordProperty("max_force_error_after_2s", testing::PrintToString(r.max_force_error_after_2s));
  EXPECT_LT(r.max_cartesian_after_1s, 1e-6);
  EXPECT_LT(r.max_force_error_after_2s, 1e-3);
  EXPECT_NEAR(r.first_sqp, 0.0, 1e-12);
  EXPECT_NEAR(r.first_sqf, 0.0, 1e-12);
  EXPECT_LT(r.max_residual, 1e-9);
}

TEST(ArmForcePosition, SampledSetSWithConsistentContactForce) {
  // Set S of arm-on-wall.md §8 (K_d = 100) at Ts = 1 ms, λ_k solved consistently with U_k at
  // every sample: the reference expects ≈ 1e-8 m and ≈ 7e-3 (the hold error of λ_d over one
  // sample); the test allows 1e-6 m and 5e-2.
  const ArmRun r = run_arm(TsmForcePositionGains::sampled_set(), 3.0, daectl::sim::ControllerMode::kSampled);
  RecordProperty("sampled_max_cartesian_error_after_1s", testing::PrintToString(r.max_cartesian_after_1s));
  RecordProperty("sampled_max_force_error_after_2s", testing::PrintToString(r.max_force_error_after_2s));
  EXPECT_LT(r.max_cartesian_after_1s, 1e-6);
  EXPECT_LT(r.max_force_error_after_2s, 5e-2);
  EXPECT_LT(r.max_residual, 1e-9);
}

}  // namespace
