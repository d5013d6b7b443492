// Terminal-sliding position/force control of the two-link arm on the inclined wall
// (docs/theory/arm-on-wall.md §6), run as a continuous controller inside the DAE residual so that the
// contact force and the control are solved together, as the paper's BDF solver did.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "daectl/controllers/sampled_force_sensor.hpp"
#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/core/bound_reference.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/trajectories/wall_trajectory.hpp"

namespace {

using daectl::Vector;
using Arm = daectl::controllers::TsmForcePosition::Arm;
using daectl::controllers::TsmForcePosition;
using daectl::controllers::TsmForcePositionGains;
using daectl::controllers::ForceMeasurement;
using daectl::controllers::SampledForceSensor;

static_assert(daectl::ContinuousController<TsmForcePosition, 2, 1, 2>);
// In continuous mode the loop runs the law bound to its reference inside the residual.
static_assert(daectl::ContinuousController<daectl::BoundReference<TsmForcePosition, daectl::trajectories::WallTrajectory>,
                                           2, 1, 2>);

struct ArmRun {
  double max_cartesian_after_1s = 0.0;
  double max_force_error_after_2s = 0.0;
  double max_residual = 0.0;
  double first_sqp = 0.0, first_sqf = 0.0;
  double max_torque_jump_after_1s = 0.0;  ///< max_k ‖U_k − U_{k−1}‖∞ over t_k ≥ 1 s [N·m]
};

/// `sensor`: run the sampled loop with a measured force (SampledForceSensor) instead of the
/// consistent λ_k.
ArmRun run_arm(const TsmForcePositionGains& gains, double duration,
               daectl::sim::ControllerMode mode = daectl::sim::ControllerMode::kContinuous, double sample_period = 1e-3,
               std::optional<ForceMeasurement> sensor = std::nullopt, double rtol = 1e-9,
               double perturbation = 0.0) {
  const Arm arm;  // ParraVega2001 Table I parameters, the wall of docs/theory/arm-on-wall.md §4
  const daectl::trajectories::WallTrajectory reference(arm);
  const TsmForcePosition controller(arm, gains);
  // §7: start on the wall 5 cm up from X_d(0), at rest.
  const double theta_w = arm.surface().slope_angle();
  const Vector<double, 2> x0 = reference.at(0.0).cartesian + 0.05 * Vector<double, 2>(-std::cos(theta_w), std::sin(theta_w));
  const Vector<double, 2> q0 = arm.inverse_kinematics(x0);
  daectl::sim::LoopSettings s;
  s.duration = duration;
  s.sample_period = sample_period;
  s.mode = mode;
  // The sampled arm loop is validated with re-initialization only (ida-sampled-loops.md, Limits).
  s.restart = daectl::sim::RestartPolicy::kReinitialize;
  s.ida.relative_tolerance = rtol;
  s.ida.initial_step = 1e-7;
  s.ida.max_steps_per_call = 100000;
  s.tolerances.position = 1e-11;
  s.tolerances.velocity = 1e-9;
  s.tolerances.controller_state = 1e-9;
  ArmRun out;
  bool first = true;
  Vector<double, 2> u_previous = Vector<double, 2>::Zero();
  auto observe = [&](const auto& sample) {
    const daectl::trajectories::ArmWallReference& ref = sample.reference;  // the sample the controller followed
    const double ex = (arm.forward_kinematics(sample.q) - ref.cartesian).norm();
    const double ef = std::abs(sample.lambda(0) - ref.force);
    if (first) {
      const TsmForcePosition::State xc = sample.controller_state.template head<TsmForcePosition::kNumStates>();
      const auto terms = controller.terms(sample.t, {sample.q, sample.v, sample.lambda}, xc, ref);
      out.first_sqp = terms.s_qp;
      out.first_sqf = terms.s_qf;
      first = false;
    }
    if (sample.t >= 1.0) out.max_cartesian_after_1s = std::max(out.max_cartesian_after_1s, ex);
    if (sample.t >= 2.0) out.max_force_error_after_2s = std::max(out.max_force_error_after_2s, ef);
    if (sample.t >= 1.0) {
      out.max_torque_jump_after_1s = std::max(out.max_torque_jump_after_1s, (sample.u - u_previous).cwiseAbs().maxCoeff());
    }
    u_previous = sample.u;
  };
  // The joint perturbation P = p0 sin t on both joints (the example's 'pert' variants).
  daectl::sim::Disturbances<2> d;
  if (perturbation != 0.0) d.smooth.add(Vector<double, 2>::Constant(perturbation), 1.0);
  const daectl::sim::LoopResult result =
      sensor ? daectl::sim::simulate(arm, SampledForceSensor<TsmForcePosition>(controller, *sensor), reference, q0,
                                     Vector<double, 2>::Zero(), d, s, observe)
             : daectl::sim::simulate(arm, controller, reference, q0, Vector<double, 2>::Zero(), d, s, observe);
  out.max_residual = result.max_constraint_residual;
  return out;
}

TEST(ArmForcePosition, ContinuousNominalEstimateTracksPositionAndForce) {
  // Issue 3: Cartesian error below 1e-6 m after 1 s, contact-force error below 1e-3 after 2 s
  // (docs/theory/arm-on-wall.md §8 reports ≈ 1e-9 m and ≈ 2e-4 for this set), no reaching phase.
  const ArmRun r = run_arm(TsmForcePositionGains{}, 3.0);
  RecordProperty("max_cartesian_error_after_1s", testing::PrintToString(r.max_cartesian_after_1s));
  RecordProperty("max_force_error_after_2s", testing::PrintToString(r.max_force_error_after_2s));
  EXPECT_LT(r.max_cartesian_after_1s, 1e-6);
  EXPECT_LT(r.max_force_error_after_2s, 1e-3);
  EXPECT_NEAR(r.first_sqp, 0.0, 1e-12);
  EXPECT_NEAR(r.first_sqf, 0.0, 1e-12);
  EXPECT_LT(r.max_residual, 1e-9);
}

TEST(ArmForcePosition, RobustTermAloneKeepsTheErrorsBounded) {
  // Θ̂ = 0 (the literal reading): only the robust term Y_c Θ* sat(·) with Θ* = 1.1|Θ| acts.
  // docs/theory/arm-on-wall.md §8 reports ≈ 2e-5 m and a force error ≈ 3 (RMS 0.8); stated bounds 5 × and
  // 2 × those (measured over 10 s: 1.6e-5 m, 3.04, docs/arm-force-position.md). 5 s.
  TsmForcePositionGains g;
  g.estimate = daectl::controllers::ParameterEstimate::kLiteral;
  const ArmRun r = run_arm(g, 5.0);
  RecordProperty("robust_max_cartesian_error_after_1s", testing::PrintToString(r.max_cartesian_after_1s));
  RecordProperty("robust_max_force_error_after_2s", testing::PrintToString(r.max_force_error_after_2s));
  EXPECT_LT(r.max_cartesian_after_1s, 1e-4);
  EXPECT_LT(r.max_force_error_after_2s, 6.0);
  EXPECT_LT(r.max_residual, 1e-9);
}

TEST(ArmForcePosition, PerturbationIsRejectedWithoutChangingGains) {
  // P = 10 sin t N·m on both joints ([choice]: the paper's amplitude is lost), Set C unchanged:
  // the position stays within the 1e-6 m after 1 s, the force within 1e-2 after 2 s
  // (10 × the unperturbed bound for a disturbance of 10 N·m against |U| ≈ 80 N·m; measured
  // 1.3e-8 m and 3.2e-3 over 10 s).
  const ArmRun r = run_arm(TsmForcePositionGains{}, 4.0, daectl::sim::ControllerMode::kContinuous, 1e-3, std::nullopt,
                           1e-9, 10.0);
  EXPECT_LT(r.max_cartesian_after_1s, 1e-6);
  EXPECT_LT(r.max_force_error_after_2s, 1e-2);
}

TEST(ArmForcePosition, ContinuousLoopRunsAtEveryTolerance) {
  // With the exact terminal powers inside the residual the Set C run failed at rtol 1e-8
  // (t = 6.21 s), 0.999e-9 (0.84 s) and 1e-10 (4.71 s) with IDA_TOO_MUCH_WORK or IDA_CONV_FAIL
  // (docs/arm-force-position.md). The regularized powers (δ = 1e-6) must run at these and at
  // 1.00001e-9, 7 s each (past the failure times), meeting the bounds.
  for (double rtol : {1e-8, 0.999e-9, 1.00001e-9, 1e-10}) {
    ArmRun r;
    ASSERT_NO_THROW(r = run_arm(TsmForcePositionGains{}, 7.0, daectl::sim::ControllerMode::kContinuous, 1e-3,
                                std::nullopt, rtol))
        << "rtol " << rtol;
    EXPECT_LT(r.max_cartesian_after_1s, 1e-6) << "rtol " << rtol;
    EXPECT_LT(r.max_force_error_after_2s, 1e-3) << "rtol " << rtol;
  }
}

TEST(ArmForcePosition, SampledSetSWithConsistentContactForce) {
  // Set S of docs/theory/arm-on-wall.md §8 (K_d = 100) at Ts = 1 ms, λ_k solved consistently with U_k at
  // every sample: docs/theory/arm-on-wall.md §8 expects ≈ 1e-8 m and ≈ 7e-3 (the hold error of λ_d over one
  // sample); the test allows 1e-6 m and 5e-2.
  const ArmRun r = run_arm(TsmForcePositionGains::sampled_set(), 3.0, daectl::sim::ControllerMode::kSampled);
  RecordProperty("sampled_max_cartesian_error_after_1s", testing::PrintToString(r.max_cartesian_after_1s));
  RecordProperty("sampled_max_force_error_after_2s", testing::PrintToString(r.max_force_error_after_2s));
  EXPECT_LT(r.max_cartesian_after_1s, 1e-6);
  EXPECT_LT(r.max_force_error_after_2s, 5e-2);
  EXPECT_LT(r.max_residual, 1e-9);
}

/// The joint torque that the plant needs to follow the task exactly (q = q_d, λ = λ_d), from
/// §1 with the reference of §7: U_ff = H(q_d) q̈_d + C(q_d, q̇_d) q̇_d + B0 q̇_d + G(q_d) − J_φ^{T+}(q_d) λ_d.
/// It depends on the task and the plant only, not on the controller: on perfect tracking every
/// controller must apply exactly this torque.
Vector<double, 2> task_torque(const Arm& arm, const daectl::trajectories::WallTrajectory& reference, double t) {
  const auto r = reference.at(t);
  return arm.mass_matrix(r.position) * r.acceleration + arm.bias_forces(r.position, r.velocity) -
         arm.constraint_jacobian_pseudo_inverse_transpose(r.position) * r.force;
}

TEST(ArmForcePosition, ControlIsContinuousOnTheSlidingSurface) {
  // Issue 3: the control is continuous. From t = 1 s on the loop slides on S_p = 0 itself:
  // S_qp = S_qF = 0 from t0 (no reaching phase), the O4 surface S_dp has decayed to
  // e^{−κ_p t} = 2e-9 of its start, and |X − X_d| < 1e-6 m (the tests above). The torque
  // then is the task torque U_ff plus a small correction, so a continuous control changes
  // by about Ts·|dU_ff/dt| per sample. Bound: 1.25 Ts·B with B = max over one period of
  // ‖dU_ff/dt‖∞ (central differences, 0.1-ms grid; measured B = 24.3 N·m/s at t = 0.239 s,
  // so the bound is 0.0304 N·m at Ts = 1 ms). The 25 % margin is for the correction term; the
  // measured jumps are 0.85 Ts·B (0.0207 N·m), within 0.5 % of the local Ts·|dU_ff/dt|.
  const Arm arm;
  const daectl::trajectories::WallTrajectory reference(arm);
  double rate_bound = 0.0;  // B [N·m/s]
  const double h = 1e-5;
  for (double t = 0.0; t <= reference.period(); t += 1e-4) {
    const Vector<double, 2> rate = (task_torque(arm, reference, t + h) - task_torque(arm, reference, t - h)) / (2.0 * h);
    rate_bound = std::max(rate_bound, rate.cwiseAbs().maxCoeff());
  }
  const double ts = 1e-3;
  const double jump_bound = 1.25 * ts * rate_bound;
  RecordProperty("task_torque_rate_bound_Nm_per_s", testing::PrintToString(rate_bound));
  // Sanity of B against a hand estimate: the joint references move at ≈ 0.17 rad/s with
  // H ≈ 8 kg·m², G ≈ 110 N·m and λ_d varies at 5 s⁻¹ × 1 N·m² × |J_φ^{T+}| ≈ 1.4 rad/m: tens
  // of N·m/s, not thousands.
  EXPECT_GT(rate_bound, 5.0);
  EXPECT_LT(rate_bound, 100.0);

  const ArmRun continuous = run_arm(TsmForcePositionGains{}, 3.0);
  const ArmRun sampled = run_arm(TsmForcePositionGains::sampled_set(), 3.0, daectl::sim::ControllerMode::kSampled);
  RecordProperty("continuous_max_torque_jump_after_1s_Nm", testing::PrintToString(continuous.max_torque_jump_after_1s));
  RecordProperty("sampled_max_torque_jump_after_1s_Nm", testing::PrintToString(sampled.max_torque_jump_after_1s));
  EXPECT_LE(continuous.max_torque_jump_after_1s, jump_bound);
  EXPECT_LE(sampled.max_torque_jump_after_1s, jump_bound);
  // The bound can fail: with sgn instead of tanh in σ̇ (docs/theory/arm-on-wall.md §9.2) σ chatters in
  // the sampled loop and U jumps by several N·m per sample (measured 5.9 N·m).
  TsmForcePositionGains chattering = TsmForcePositionGains::sampled_set();
  chattering.sigma_slope = std::numeric_limits<double>::infinity();
  const ArmRun sgn = run_arm(chattering, 3.0, daectl::sim::ControllerMode::kSampled);
  RecordProperty("sampled_sgn_max_torque_jump_after_1s_Nm", testing::PrintToString(sgn.max_torque_jump_after_1s));
  EXPECT_GT(sgn.max_torque_jump_after_1s, 10.0 * jump_bound);
}

TEST(ArmForcePosition, MeasuredForceOfThePreviousSampleLimitCyclesAtOneMillisecond) {
  // docs/theory/arm-on-wall.md §9.1: a sampled controller fed with a measured force instead of the
  // consistent λ_k may limit-cycle. Set S, 3 s, force error over t ≥ 2 s:
  // - consistent λ_k (the default loop): ≈ 3.6e-4 (test above: < 5e-2);
  // - the reading of the previous sample, Ts = 0.5 ms: no limit cycle; what remains is the
  //   delay of the reading behind λ_d: about two samples (the reading at t_{k−1}, taken under
  //   U_{k−2}) times max|λ̇_d| = 5 N·m²/s, 5e-3; the test allows 2e-2;
  // - the same at Ts = 1 ms: a persistent oscillation of λ at ≈ 93 Hz (measured amplitude 0.4
  //   on t ∈ [2, 3] s, 1.7 during the reversal at t ≈ 5 s), i.e. above 5e-2, ten times what
  //   the two-sample delay alone explains.
  const ArmRun fine = run_arm(TsmForcePositionGains::sampled_set(), 3.0, daectl::sim::ControllerMode::kSampled, 5e-4,
                              ForceMeasurement::kPreviousSample);
  const ArmRun coarse = run_arm(TsmForcePositionGains::sampled_set(), 3.0, daectl::sim::ControllerMode::kSampled, 1e-3,
                                ForceMeasurement::kPreviousSample);
  RecordProperty("previous_force_ts_0.5ms_max_force_error_after_2s", testing::PrintToString(fine.max_force_error_after_2s));
  RecordProperty("previous_force_ts_1ms_max_force_error_after_2s", testing::PrintToString(coarse.max_force_error_after_2s));
  EXPECT_LT(fine.max_force_error_after_2s, 2e-2);
  EXPECT_GT(coarse.max_force_error_after_2s, 5e-2);
  // The position loop is barely affected in either case (§8: ≈ 1e-5 m or better).
  EXPECT_LT(fine.max_cartesian_after_1s, 1e-6);
  EXPECT_LT(coarse.max_cartesian_after_1s, 1e-5);
  EXPECT_LT(coarse.max_residual, 1e-9);
}

TEST(ArmForcePosition, DelayedForceLimitCycleFollowsTheSwitchingIntegratorSlope) {
  // Measured mechanism (docs/arm-force-position.md): with the previous-sample force the cycle
  // appears once k_σ Ts (σ̇ = tanh(k_σ S_q)) exceeds ≈ 0.5–0.6; at Ts = 1 ms, k_σ = 500
  // (k_σ Ts = 0.5) removes it — the force error falls back to the two-sample delay times
  // max|λ̇_d|, 1e-2 (measured 1.13e-2; bound 2e-2 as at 0.5 ms above) — while Set S's k_σ = 1000
  // cycles (test above).
  TsmForcePositionGains g = TsmForcePositionGains::sampled_set();
  g.sigma_slope = 500.0;
  const ArmRun r = run_arm(g, 3.0, daectl::sim::ControllerMode::kSampled, 1e-3, ForceMeasurement::kPreviousSample);
  RecordProperty("previous_force_ksigma_500_max_force_error_after_2s", testing::PrintToString(r.max_force_error_after_2s));
  EXPECT_LT(r.max_force_error_after_2s, 2e-2);
}

}  // namespace
