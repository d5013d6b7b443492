// Identities of the terminal-sliding position/force controller (docs/theory/arm-on-wall.md §6.8) and the
// wall reference (§7), at random states on the constraint; the law follows the reference sample
// it is given and repeats the law that owned its reference; the force-sensor wrapper forwards it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <type_traits>

#include "daectl/controllers/sampled_force_sensor.hpp"
#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/core/bound_reference.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/trajectories/wall_trajectory.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

using daectl::Vector;
using daectl::controllers::TsmForcePosition;
using daectl::controllers::TsmForcePositionGains;
using daectl::trajectories::ArmWallReference;
using Arm = TsmForcePosition::Arm;

static_assert(std::is_same_v<TsmForcePosition::Reference, ArmWallReference>);
static_assert(daectl::ReferenceGenerator<daectl::trajectories::WallTrajectory, ArmWallReference>);

TEST(WallTrajectory, StaysOnTheWallWithConsistentJointReferences) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  // docs/theory/arm-on-wall.md §7 test values at t = 0.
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
  EXPECT_THROW(daectl::trajectories::WallTrajectory(arm, {.x0 = 2.5}), std::invalid_argument);
  EXPECT_THROW(daectl::trajectories::WallTrajectory(arm, {.amplitude = -1.0}), std::invalid_argument);
}

TEST(WallTrajectory, DescribesWhyItFailsAtATime) {
  // The constructor's checks are exact over the whole path, so only a time that is not finite
  // makes evaluate fail; describe_failure and at name X_d and the reason, and the loop gets the
  // same text through describe_reference_failure.
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  ArmWallReference out;
  EXPECT_EQ(ref.evaluate(0.3, out), daectl::KinematicStatus::kOk);
  EXPECT_EQ(ref.describe_failure(0.3), "ok");
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ref.evaluate(inf, out), daectl::KinematicStatus::kNotFinite);
  const std::string why = ref.describe_failure(inf);  // "X_d = (nan, nan) m: non-finite value" (the sign of nan varies)
  EXPECT_EQ(why.rfind("X_d = (", 0), 0u) << why;
  EXPECT_NE(why.find("nan"), std::string::npos) << why;
  const std::string reason = std::string(" m: ") + std::string(daectl::to_string(daectl::KinematicStatus::kNotFinite));
  EXPECT_EQ(why.substr(why.size() - reason.size()), reason) << why;
  EXPECT_EQ(daectl::describe_reference_failure(ref, inf, daectl::KinematicStatus::kNotFinite), why);
  try {
    (void)ref.at(inf);
    ADD_FAILURE() << "at(inf) returned";
  } catch (const std::domain_error& e) {
    EXPECT_EQ(std::string(e.what()), "wall reference unreachable at t = inf s: " + why);
  }
}

template <class F>
std::string invalid_argument_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

/// The number printed after `key` in `text` (NaN if absent).
double number_after(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key);
  return at == std::string::npos ? NAN : std::stod(text.substr(at + key.size()));
}

constexpr double kPi = 3.14159265358979323846;

TEST(WallTrajectory, PathLeavingTheWorkspaceIsRejectedWithTheTime) {
  const Arm arm;  // reach 0.35 … 1.85 m, default wall
  // x_d ∈ [1.55, 1.75] m on the wall: the lower end (x_d = 1.75 at sin t = −1, t = 3π/2) is
  // 1.915 m from the base, the upper end (t = π/2) 1.75 m.
  const std::string m = invalid_argument_message([&] { daectl::trajectories::WallTrajectory r(arm, {.x0 = 1.65}); });
  EXPECT_NE(m.find("WallTrajectoryParams: desired path out of reach"), std::string::npos) << m;
  EXPECT_NE(m.find("x0 = 1.65 m"), std::string::npos) << m;
  const double t = number_after(m, "at t = ");
  EXPECT_NEAR(t, 1.5 * kPi, 1e-9) << m;
  // Independently: the IK fails at the reported time and succeeds at the other end.
  const double slope = std::tan(0.804);
  auto on_wall = [&](double time) {
    const double x = 1.65 - 0.1 * std::sin(time);
    return Vector<double, 2>(x, slope * (1.0 - x));
  };
  Vector<double, 2> q;
  EXPECT_EQ(arm.try_inverse_kinematics(on_wall(t), q), daectl::KinematicStatus::kUnreachable);
  EXPECT_EQ(arm.try_inverse_kinematics(on_wall(0.5 * kPi), q), daectl::KinematicStatus::kOk);
}

TEST(WallTrajectory, PathOffTheWallIsRejectedAtTheStatedTolerance) {
  const Arm arm;
  const double slope = std::tan(0.804), cos_w = std::cos(0.804);
  // y0 one centimetre above the wall: φ = −cos θ_w · 0.01 m at every t (reported at t = 3π/2,
  // the first end of the stroke checked).
  const double y0_wall = slope * (1.0 - 0.7);
  const std::string m =
      invalid_argument_message([&] { daectl::trajectories::WallTrajectory r(arm, {.y0 = y0_wall + 0.01}); });
  EXPECT_NE(m.find("desired path off the wall"), std::string::npos) << m;
  EXPECT_NEAR(number_after(m, "phi(X_d) = "), -0.01 * cos_w, 1e-10) << m;  // 10 printed digits
  EXPECT_NE(m.find("y0 = 0.3213"), std::string::npos) << m;
  EXPECT_FALSE(std::isnan(number_after(m, "at t = "))) << m;
  // A stroke that is not along the wall (B = 0.2 m instead of A tan θ_w = 0.1038 m): φ grows
  // with sin t; the worst point is an end of the stroke, t = π/2 or 3π/2.
  const std::string tilt = invalid_argument_message([&] { daectl::trajectories::WallTrajectory r(arm, {.y_amplitude = 0.2}); });
  const double t_tilt = number_after(tilt, "at t = ");
  EXPECT_TRUE(std::abs(t_tilt - 0.5 * kPi) < 1e-9 || std::abs(t_tilt - 1.5 * kPi) < 1e-9) << tilt;
  EXPECT_NEAR(std::abs(number_after(tilt, "phi(X_d) = ")), cos_w * (0.2 - 0.1 * slope), 1e-10) << tilt;
  // The coefficients printed in docs/theory/arm-on-wall.md §7 (y_d = 0.311374 + 0.103791 sin t, six
  // digits) are off the wall by up to 5e-7 m: rejected at the default 1e-9 m, accepted at
  // 1e-6 m, and then the joint reference is off the wall by no more than that.
  const daectl::trajectories::WallTrajectoryParams printed{.y0 = 0.311374, .y_amplitude = 0.103791};
  EXPECT_NE(invalid_argument_message([&] { daectl::trajectories::WallTrajectory r(arm, printed); }).find("off the wall"),
            std::string::npos);
  daectl::trajectories::WallTrajectoryParams loose = printed;
  loose.on_wall_tolerance = 1e-6;
  const daectl::trajectories::WallTrajectory r(arm, loose);
  for (double t = 0.0; t < 7.0; t += 0.1) EXPECT_LE(std::abs(arm.constraints(r.at(t).position)(0)), 1e-6);
}

TEST(WallTrajectory, PathThroughANearSingularIkConfigurationIsRejected) {
  const Arm arm;
  const double theta = 0.804;
  // Stretched elbow: a stroke whose lower end is 1.8498 m from the base (|sin q2d| = 0.029,
  // still reachable) at t = 3π/2.
  const double d = std::sin(theta);  // distance of the default wall from the base (x_w = 1 m)
  const double foot_x = d * std::sin(theta);
  const double x_far = foot_x + std::cos(theta) * std::sqrt(1.8498 * 1.8498 - d * d);
  const std::string m =
      invalid_argument_message([&] { daectl::trajectories::WallTrajectory r(arm, {.x0 = x_far - 0.1}); });
  EXPECT_NE(m.find("near-singular configuration of the IK (elbow stretched)"), std::string::npos) << m;
  EXPECT_NEAR(number_after(m, "at t = "), 1.5 * kPi, 1e-9) << m;
  const double cos_q2 = (1.8498 * 1.8498 - 1.1 * 1.1 - 0.75 * 0.75) / (2 * 1.1 * 0.75);
  EXPECT_NEAR(number_after(m, "|sin q2d| = "), std::sqrt(1 - cos_q2 * cos_q2), 1e-6) << m;
  // Accepted with a smaller margin (the reach is not exceeded).
  EXPECT_NO_THROW(daectl::trajectories::WallTrajectory(arm, {.x0 = x_far - 0.1, .singularity_margin = 0.01}));
  // Folded elbow: a wall 0.3529 m from the base (|l1 − l2| = 0.35 m); the stroke passes the
  // foot of the perpendicular at t = 0, where |X_d| is smallest (the vertex of |X_d(s)|²).
  const Arm close(daectl::models::PlanarArmParams<2>::two_link_paper(), daectl::models::InclinedWall<double>(theta, 0.49));
  const double foot_close = close.surface().closest_point(Vector<double, 2>::Zero())(0);
  const std::string f =
      invalid_argument_message([&] { daectl::trajectories::WallTrajectory r(close, {.x0 = foot_close, .amplitude = 0.05}); });
  EXPECT_NE(f.find("(elbow folded)"), std::string::npos) << f;
  EXPECT_NEAR(number_after(f, "at t = "), 0.0, 1e-12) << f;
  EXPECT_NEAR(number_after(f, "|X_d| = "), 0.49 * std::sin(theta), 1e-9) << f;
}

TEST(TsmForcePosition, SingularPartitionOnTheReferenceIsRejectedWithTheTime) {
  const Arm arm;
  // A stroke centred on the foot of the perpendicular, where X ∥ n̂ and ∂φ/∂q1 = 0 (§4): the
  // shoulder cannot be the dependent joint there (at t = 0); the elbow can.
  const double foot_x = arm.surface().closest_point(Vector<double, 2>::Zero())(0);
  const daectl::trajectories::WallTrajectory ref(arm, {.x0 = foot_x});
  TsmForcePositionGains g;
  g.dependent_joint = 0;
  const TsmForcePosition shoulder_dependent(arm, g);
  const std::string m = invalid_argument_message([&] { shoulder_dependent.check_partition(ref); });
  EXPECT_NE(m.find("TsmForcePositionGains.dependent_joint = 0: the partition is singular on the reference at t = 0 s"),
            std::string::npos)
      << m;
  EXPECT_GT(number_after(m, "|Omega| = |J_phi1/J_phi0| = "), TsmForcePosition::kMaxPartitionRatio) << m;
  // The loop's start checks the sample it is given, with the same message.
  daectl::PlantMeasurement<2, 1> y;
  y.q = ref.at(0.0).position;
  EXPECT_EQ(invalid_argument_message([&] { (void)shoulder_dependent.initial_state(0.0, y, ref.at(0.0)); }), m);
  g.dependent_joint = 1;
  const TsmForcePosition elbow_dependent(arm, g);
  EXPECT_NO_THROW(elbow_dependent.check_partition(ref));
  EXPECT_NO_THROW((void)elbow_dependent.initial_state(0.0, y, ref.at(0.0)));
}

TEST(TsmForcePosition, PartitionAndExtendedErrorIdentities) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int dependent : {0, 1}) {
    TsmForcePositionGains g;
    g.dependent_joint = dependent;
    const TsmForcePosition c(arm, g);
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
      const auto e = c.terms(t, y, x, ref.at(t));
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
  const TsmForcePosition c(arm);
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(ref.at(0.0).cartesian + 0.05 * Vector<double, 2>(-std::cos(0.804), std::sin(0.804)));
  y.v.setZero();
  y.lambda(0) = 3.0;
  const TsmForcePosition::State x0 = c.initial_state(0.0, y, ref.at(0.0));
  const auto e = c.terms(0.0, y, x0, ref.at(0.0));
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
    TsmForcePosition c(arm, g);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("TsmForcePositionGains.r = 1.2"), std::string::npos) << e.what();
  }
  g = TsmForcePositionGains{};
  g.kd(1) = -3.0;
  EXPECT_THROW(TsmForcePosition(arm, g), std::invalid_argument);
}

TEST(TsmForcePosition, ALawGivenAReferenceSampleRepeatsTheLawThatOwnedItsReference) {
  // The law used to evaluate its own WallTrajectory at t; given that trajectory's sample at t it
  // must compute what it computed then. The numbers were printed (17 digits) by the law that
  // owned the reference (commit edb11c6), off the path, for Set C and Set S.
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(ref.at(0.0).cartesian + Vector<double, 2>(-0.03, 0.03));
  y.v = Vector<double, 2>(0.1, -0.2);
  y.lambda(0) = 19.0;
  const Vector<double, 2> u_then[2] = {{372.12055326729404, 49.145457455597132},
                                       {263.29495369681337, 29.696921719333261}};
  TsmForcePosition::State dx_then;
  dx_then << -1.0, 0.99505475368673046, -0.063543312709203548, 0.0, 0.0;
  for (int sampled = 0; sampled < 2; ++sampled) {
    const TsmForcePosition c(arm, sampled ? TsmForcePositionGains::sampled_set() : TsmForcePositionGains{});
    TsmForcePosition::State x = c.initial_state(0.0, y, ref.at(0.0));
    EXPECT_NEAR(x(3), 0.33308243724341641, 1e-15);
    x.head<3>() << 0.01, -0.02, 0.003;
    EXPECT_EIGEN_NEAR(c.compute(0.7, y, x, ref.at(0.7)).u, u_then[sampled], 0.0, 1e-13) << "sampled " << sampled;
    EXPECT_EIGEN_NEAR(c.state_derivative(0.7, y, x, ref.at(0.7)), dx_then, 0.0, 1e-13) << "sampled " << sampled;
    // Bound to the trajectory it is the same law, bit for bit; both from one evaluation too.
    const auto bound = daectl::bind_reference(c, ref);
    EXPECT_TRUE(bound.compute(0.7, y, x).u == c.compute(0.7, y, x, ref.at(0.7)).u);
    EXPECT_TRUE(bound.state_derivative(0.7, y, x) == c.state_derivative(0.7, y, x, ref.at(0.7)));
    const auto both = c.compute_and_state_derivative(0.7, y, x, ref.at(0.7));
    EXPECT_TRUE(both.control.u == c.compute(0.7, y, x, ref.at(0.7)).u);
    EXPECT_TRUE(both.state_rate == c.state_derivative(0.7, y, x, ref.at(0.7)));
  }
}

TEST(TsmForcePosition, FollowsOnlyTheSampleItIsGivenAndRefusesANonFiniteOne) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  const TsmForcePosition c(arm, TsmForcePositionGains::sampled_set());
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(ref.at(0.0).cartesian + 0.02 * arm.surface().tangent());
  y.lambda(0) = 20.0;
  TsmForcePosition::State x = c.initial_state(0.0, y, ref.at(0.0));
  // A larger desired force λ_d at the same time changes the force terms only through the sample.
  ArmWallReference harder = ref.at(0.5);
  harder.force += 5.0;
  EXPECT_GT((c.compute(0.5, y, x, harder).u - c.compute(0.5, y, x, ref.at(0.5)).u).norm(), 1.0);
  EXPECT_EQ(c.state_derivative(0.5, y, x, harder)(2), y.lambda(0) - harder.force);
  ArmWallReference bad = ref.at(0.5);
  bad.velocity(1) = std::nan("");
  EXPECT_EQ(c.compute(0.5, y, x, bad).status, daectl::ControlStatus::kReferenceUnavailable);
  EXPECT_TRUE(c.compute(0.5, y, x, bad).u.isZero());
  const TsmForcePosition::State kept = x;
  EXPECT_EQ(c.advance_state(0.5, 1e-3, y, x, bad), daectl::ControlStatus::kReferenceUnavailable);
  EXPECT_TRUE(x == kept);
  EXPECT_NE(c.describe_failure(0.5, y, x, bad).find("non-finite reference"), std::string::npos)
      << c.describe_failure(0.5, y, x, bad);
  EXPECT_THROW((void)c.initial_state(0.5, y, bad), std::domain_error);
}

TEST(TsmForcePosition, RegularizedTerminalPowerIsC1AndExactOutsideItsWidth) {
  // sig^p_δ (tsm_force_position.hpp): odd, equal to sig^p for |x| ≥ δ, value and slope
  // continuous at |x| = δ, monotone, finite slope (3 − p)/2 δ^{p−1} at 0; slope against central
  // differences inside and outside.
  const double p = 11.0 / 13.0, delta = 1e-6;
  auto exact = [&](double x) { return std::copysign(std::pow(std::abs(x), p), x); };
  for (double x : {1e-6, 2e-6, 1e-3, 0.7, -1e-6, -0.3}) {
    EXPECT_EQ(TsmForcePosition::smooth_sig(x, p, delta), exact(x)) << x;
  }
  const double below = std::nextafter(delta, 0.0);
  EXPECT_NEAR(TsmForcePosition::smooth_sig(below, p, delta), exact(delta), 1e-15 * exact(delta));
  EXPECT_NEAR(TsmForcePosition::smooth_sig_slope(below, p, delta), p * std::pow(delta, p - 1.0),
              1e-9 * std::pow(delta, p - 1.0));
  EXPECT_NEAR(TsmForcePosition::smooth_sig_slope(0.0, p, delta), 0.5 * (3.0 - p) * std::pow(delta, p - 1.0), 1e-12);
  double previous = -std::numeric_limits<double>::infinity();
  for (int k = -100; k <= 100; ++k) {
    const double x = 1.2 * delta * k / 100.0;
    const double v = TsmForcePosition::smooth_sig(x, p, delta);
    EXPECT_EQ(v, -TsmForcePosition::smooth_sig(-x, p, delta)) << "odd at " << x;
    EXPECT_GT(v, previous) << "monotone at " << x;
    previous = v;
    const double h = 1e-4 * delta;
    const double fd = (TsmForcePosition::smooth_sig(x + h, p, delta) - TsmForcePosition::smooth_sig(x - h, p, delta)) / (2 * h);
    EXPECT_NEAR(TsmForcePosition::smooth_sig_slope(x, p, delta), fd, 1e-5 * std::abs(fd) + 1e-3) << x;
  }
  // δ = 0 is the exact power (the sampled set).
  EXPECT_EQ(TsmForcePosition::smooth_sig(1e-9, p, 0.0), exact(1e-9));
  EXPECT_EQ(TsmForcePositionGains::sampled_set().smoothing_position, 0.0);
  TsmForcePositionGains g;
  g.smoothing_velocity = -1e-6;
  EXPECT_THROW(g.validate(), std::invalid_argument);
}

}  // namespace

namespace {

using daectl::controllers::DesiredSurface;

/// Evaluates the controller at time t, with the default path's sample at t, a fixed measurement
/// and the latched S_p(t0) = s0, S_F(t0) = sf0 (state entries 3 and 4); the desired surfaces
/// depend on t only.
daectl::controllers::TsmForcePositionTerms terms_at(const TsmForcePosition& c, double t, double s0, double sf0) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory reference(arm);
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(reference.at(0.0).cartesian + 0.02 * arm.surface().tangent());
  y.lambda(0) = 20.0;
  TsmForcePosition::State x = TsmForcePosition::State::Zero();
  x(3) = s0;
  x(4) = sf0;
  return c.terms(t, y, x, reference.at(t));
}

TEST(TsmForcePosition, TerminalDesiredSurfaceO2ReachesZeroInFiniteTime) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  TsmForcePositionGains g;
  g.desired_surface = DesiredSurface::kTerminal;
  g.terminal_exponent = 0.7;
  g.terminal_rate_p = 3.0;
  g.terminal_rate_f = 5.0;
  const double t0 = 0.4;
  const TsmForcePosition c(arm, g, t0);
  const double a = g.terminal_exponent;
  for (double s0 : {0.3, -0.3, 2.0, -1e-3}) {
    const double sf0 = -0.5 * s0;
    // t_d = t0 + |S0|^{1−a}/(b (1 − a)) (docs/theory/arm-on-wall.md §6.3).
    const double td_p = t0 + std::pow(std::abs(s0), 1 - a) / (g.terminal_rate_p * (1 - a));
    const double td_f = t0 + std::pow(std::abs(sf0), 1 - a) / (g.terminal_rate_f * (1 - a));
    // (C2) S_d(t0) = S(t0).
    EXPECT_DOUBLE_EQ(terms_at(c, t0, s0, sf0).s_dp, s0);
    EXPECT_DOUBLE_EQ(terms_at(c, t0, s0, sf0).s_df, sf0);
    // The defining ODE Ṡ_d = −b sig^a(S_d): the reported Ṡ_d obeys it and equals a central
    // difference of S_d in time, on [t0, t_d).
    for (double frac : {0.0, 0.2, 0.5, 0.9, 0.99}) {
      const double t = t0 + frac * (td_p - t0) + (frac == 0.0 ? 1e-6 : 0.0);
      const auto e = terms_at(c, t, s0, sf0);
      const double sd = e.s_dp;
      EXPECT_NEAR(e.s_dp_dot, -g.terminal_rate_p * std::copysign(std::pow(std::abs(sd), a), sd), 1e-13);
      const double h = 1e-7 * (td_p - t0);
      const double fd = (terms_at(c, t + h, s0, sf0).s_dp - terms_at(c, t - h, s0, sf0).s_dp) / (2 * h);
      EXPECT_NEAR(e.s_dp_dot, fd, 1e-6 * (std::abs(fd) + 1e-3)) << "s0 = " << s0 << ", t = " << t;
      EXPECT_EQ(std::signbit(sd), std::signbit(s0)) << "S_d keeps the sign of S0 before t_d";
      EXPECT_LT(std::abs(sd), std::abs(s0) + 1e-15);
    }
    // (C3) Exactly zero from t_d on, and not before: S_d(t_d − ε) = sign(S0) (b (1 − a) ε)^{1/(1−a)}.
    for (double eps : {1e-2, 1e-4}) {
      const double dt = eps * (td_p - t0);
      const auto before = terms_at(c, td_p - dt, s0, sf0);
      const double expected = std::copysign(std::pow(g.terminal_rate_p * (1 - a) * dt, 1 / (1 - a)), s0);
      EXPECT_NEAR(before.s_dp, expected, 1e-9 * std::abs(expected) + 1e-14) << "s0 = " << s0;
      EXPECT_NE(before.s_dp, 0.0);
    }
    for (double after : {1e-9, 1e-3, 5.0}) {
      const auto e = terms_at(c, td_p + after, s0, sf0);
      EXPECT_EQ(e.s_dp, 0.0) << "s0 = " << s0 << ", t = t_d + " << after;
      EXPECT_EQ(e.s_dp_dot, 0.0);
      EXPECT_EQ(terms_at(c, td_f + after, s0, sf0).s_df, 0.0);
    }
    // (C1) and the smoothness needed inside the residual: Ṡ_d → 0 continuously at t_d.
    EXPECT_LT(std::abs(terms_at(c, td_p - 1e-6, s0, sf0).s_dp_dot), 1e-3);
  }
  // O4 with the same start never reaches zero, and obeys Ṡ_d = −κ S_d.
  const TsmForcePosition o4(arm, TsmForcePositionGains{}, t0);
  const auto e4 = terms_at(o4, t0 + 1.0, 0.3, 0.0);
  EXPECT_NEAR(e4.s_dp, 0.3 * std::exp(-20.0), 1e-20);
  EXPECT_DOUBLE_EQ(e4.s_dp_dot, -20.0 * e4.s_dp);
  EXPECT_GT(e4.s_dp, 0.0);
}

TEST(TsmForcePosition, TerminalDesiredSurfaceApproachesO4AsTheExponentTendsToOne) {
  // With a = 1 − ε: ln(S_d/S0) = (1/ε) ln(1 − b ε τ |S0|^{−ε}) = −b τ + ε (b τ ln|S0| − (b τ)²/2) + O(ε²),
  // so O2 with b = κ tends to O4, and the gap to O4 is ε |S_O4| |b τ ln|S0| − (b τ)²/2| to first order.
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  TsmForcePositionGains g;
  g.desired_surface = DesiredSurface::kTerminal;
  g.terminal_rate_p = 20.0;
  const TsmForcePosition o4(arm);
  const double s0 = 0.3, tau = 0.1, bt = 20.0 * tau;
  const double s_o4 = terms_at(o4, tau, s0, 0.0).s_dp;
  EXPECT_NEAR(s_o4, s0 * std::exp(-bt), 1e-16);
  const double slope = std::abs(s_o4) * std::abs(bt * std::log(s0) - 0.5 * bt * bt);
  for (double eps : {1e-2, 1e-3, 1e-4}) {
    g.terminal_exponent = 1.0 - eps;
    const TsmForcePosition o2(arm, g);
    const double gap = std::abs(terms_at(o2, tau, s0, 0.0).s_dp - s_o4);
    EXPECT_NEAR(gap / eps, slope, 0.05 * slope * (eps / 1e-2)) << "a = 1 - " << eps;  // O(ε) remainder
  }
}

TEST(TsmForcePosition, TerminalSurfaceStartsWithoutReachingPhaseOnTheTask) {
  // On the task of §7 (start 5 cm up the wall, at rest) S_p(t0) ≈ 0.30 rad/s, so the default
  // O2 gains (a = 11/13, b = 20) give t_d ≈ 0.27 s; S_qp(t0) = S_qF(t0) = 0 as with O4.
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  TsmForcePositionGains g;
  g.desired_surface = DesiredSurface::kTerminal;
  const TsmForcePosition c(arm, g);
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(ref.at(0.0).cartesian + 0.05 * arm.surface().tangent());
  y.lambda(0) = 3.0;
  const TsmForcePosition::State x0 = c.initial_state(0.0, y, ref.at(0.0));
  const auto e = c.terms(0.0, y, x0, ref.at(0.0));
  EXPECT_NEAR(e.s_qp, 0.0, 1e-15);
  EXPECT_NEAR(e.s_qf, 0.0, 1e-15);
  EXPECT_NEAR(x0(3), 0.30, 0.01);
  const double a = g.terminal_exponent;
  const double td = std::pow(std::abs(x0(3)), 1 - a) / (g.terminal_rate_p * (1 - a));
  EXPECT_NEAR(td, 0.27, 0.01);
  g.terminal_exponent = 0.5;
  EXPECT_THROW(TsmForcePosition(arm, g), std::invalid_argument);
  g.terminal_exponent = 0.8;
  g.terminal_rate_p = 0.0;
  EXPECT_THROW(TsmForcePosition(arm, g), std::invalid_argument);
}

}  // namespace

namespace {

// The wrapper forwards describe_failure only when the inner controller has one (the loop asks
// for it with a requires-expression), so it wraps any sampled controller.
struct ControllerWithoutDescription {
  static constexpr int kNumStates = 0;
  using State = daectl::Vector<double, 0>;
  using Measurement = daectl::PlantMeasurement<2, 1>;
  using Output = daectl::ControlOutput<2>;
  State initial_state(double, const Measurement&) const { return {}; }
  Output compute(double, const Measurement&, const State&) const noexcept { return {}; }
  void advance_state(double, double, const Measurement&, State&) const noexcept {}
};
template <class C>
concept DescribesFailures =
    requires(const C& c, double t, const typename C::Measurement& y, const typename C::State& x) {
      c.describe_failure(t, y, x);
    } ||
    requires(const C& c, double t, const typename C::Measurement& y, const typename C::State& x,
             const typename C::Reference& r) { c.describe_failure(t, y, x, r); };
using daectl::controllers::SampledForceSensor;
static_assert(daectl::SampledController<SampledForceSensor<ControllerWithoutDescription>, 2, 1, 2>);
static_assert(!DescribesFailures<SampledForceSensor<ControllerWithoutDescription>>);
static_assert(DescribesFailures<SampledForceSensor<TsmForcePosition>>);
// The wrapper follows the reference of an inner law that follows one, and none otherwise.
static_assert(!daectl::FollowsReference<SampledForceSensor<ControllerWithoutDescription>>);
static_assert(std::is_same_v<SampledForceSensor<TsmForcePosition>::Reference, ArmWallReference>);

TEST(SampledForceSensor, AdvanceStateRefusesANonFiniteReadingOrInnerFailureAndKeepsTheState) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  const TsmForcePosition inner(arm, TsmForcePositionGains::sampled_set());
  const daectl::controllers::SampledForceSensor<TsmForcePosition> sensor(inner,
                                                                          daectl::controllers::ForceMeasurement::kPreviousSample);
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(ref.at(0.0).cartesian + 0.05 * arm.surface().tangent());
  y.lambda(0) = 17.0;
  auto x = sensor.initial_state(0.0, y, ref.at(0.0));
  const auto x_before = x;
  daectl::PlantMeasurement<2, 1> bad_force = y;
  bad_force.lambda(0) = std::nan("");
  EXPECT_EQ(sensor.advance_state(1e-3, 1e-3, bad_force, x, ref.at(1e-3)), daectl::ControlStatus::kNotFinite);
  EXPECT_TRUE(x == x_before);
  // The inner law fails on a non-finite joint angle; its status comes through, x stays.
  daectl::PlantMeasurement<2, 1> bad_angle = y;
  bad_angle.q(0) = std::nan("");
  TsmForcePosition::State xi = x.head<TsmForcePosition::kNumStates>();
  const daectl::ControlStatus inner_status = inner.advance_state(1e-3, 1e-3, bad_angle, xi, ref.at(1e-3));
  EXPECT_NE(inner_status, daectl::ControlStatus::kOk);
  EXPECT_EQ(sensor.advance_state(1e-3, 1e-3, bad_angle, x, ref.at(1e-3)), inner_status);
  EXPECT_TRUE(x == x_before);
  EXPECT_EQ(sensor.advance_state(1e-3, 1e-3, y, x, ref.at(1e-3)), daectl::ControlStatus::kOk);
}

TEST(SampledForceSensor, UsesThePreviousReadingAndAdvancesTheInnerStateWithIt) {
  const Arm arm;
  const daectl::trajectories::WallTrajectory ref(arm);
  const TsmForcePosition inner(arm, TsmForcePositionGains::sampled_set());
  using Sensor = daectl::controllers::SampledForceSensor<TsmForcePosition>;
  static_assert(!daectl::feeds_through_multipliers<Sensor>());
  static_assert(daectl::SampledController<Sensor, 2, 1, 2>);
  const Sensor previous(inner, daectl::controllers::ForceMeasurement::kPreviousSample);
  const Sensor current(inner, daectl::controllers::ForceMeasurement::kAtSampleBeforeUpdate);
  daectl::PlantMeasurement<2, 1> y;
  y.q = arm.inverse_kinematics(ref.at(0.0).cartesian + 0.05 * arm.surface().tangent());
  y.lambda(0) = 17.0;
  Sensor::State x = previous.initial_state(0.0, y, ref.at(0.0));
  EXPECT_EQ(x(TsmForcePosition::kNumStates), 17.0) << "the first stored reading is the force at t0";
  // Next sample: the plant force is now 23, the controller still sees 17.
  daectl::PlantMeasurement<2, 1> y1 = y;
  y1.lambda(0) = 23.0;
  daectl::PlantMeasurement<2, 1> seen = y1;
  seen.lambda(0) = 17.0;
  const TsmForcePosition::State xi = x.head<TsmForcePosition::kNumStates>();
  const ArmWallReference r1 = ref.at(1e-3);  // the sample both the wrapper and the inner law follow
  EXPECT_EIGEN_NEAR(previous.compute(1e-3, y1, x, r1).u, inner.compute(1e-3, seen, xi, r1).u, 0.0, 0.0);
  EXPECT_EIGEN_NEAR(current.compute(1e-3, y1, x, r1).u, inner.compute(1e-3, y1, xi, r1).u, 0.0, 0.0);
  // The force changes U (through q̈_cont and S_vF), so the two readings give different torques.
  EXPECT_GT((previous.compute(1e-3, y1, x, r1).u - current.compute(1e-3, y1, x, r1).u).norm(), 1e-6);
  // advance_state: ΔF integrates the force the controller saw (17 − λ_d), then 23 is stored.
  TsmForcePosition::State xi_expected = xi;
  inner.advance_state(1e-3, 1e-3, seen, xi_expected, r1);
  previous.advance_state(1e-3, 1e-3, y1, x, r1);
  EXPECT_EIGEN_NEAR(x.head<TsmForcePosition::kNumStates>(), xi_expected, 0.0, 0.0);
  EXPECT_NEAR(x(2), 1e-3 * (17.0 - ref.at(1e-3).force), 1e-15);
  EXPECT_EQ(x(TsmForcePosition::kNumStates), 23.0);
}

}  // namespace
