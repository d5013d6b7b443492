/// Unit and closed-loop property tests of the Delta-robot trajectories, joint reference,
/// backstepping and DSC-SMC controllers (docs/theory/delta-robot.md §11–§16).
///
/// The closed-loop tests simulate the plant by the REDUCED model of §8,
/// M̄ θ̈ + C̄ θ̇ + ḡ = u, with a fixed-step RK4 written here. Every asserted bound is derived
/// from the control theory of §12/§13 (or taken from §14) and the derivation is stated next
/// to the assertion; no observed number is asserted.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "daectl/controllers/backstepping.hpp"
#include "daectl/controllers/dsc_smc.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/core/reference.hpp"
#include "daectl/models/delta_dynamics.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/trajectories/cartesian_path.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

using daectl::ControlStatus;
using daectl::KinematicStatus;
using daectl::Matrix3d;
using daectl::Vector3d;
using daectl::controllers::Backstepping;
using daectl::controllers::BacksteppingGains;
using daectl::controllers::DscSmc;
using daectl::controllers::DscSmcGains;
using daectl::models::DeltaRobotd;
using DeltaReducedDynamics = daectl::models::DeltaReducedDynamics<double>;
using daectl::models::inverse_kinematics;
using daectl::models::reduced_dynamics;
using daectl::trajectories::CartesianSample;
using daectl::trajectories::Circle;
using daectl::trajectories::DeltaJointReference;
using daectl::trajectories::FigureEight;
using daectl::trajectories::JointReference;

using Measurement = daectl::PlantMeasurement<6, 3>;
using EightReference = DeltaJointReference<FigureEight>;
using CircleReference = DeltaJointReference<Circle>;

// ---- concept checks ----------------------------------------------------------------------

static_assert(daectl::ReferenceGenerator<EightReference, JointReference>);
static_assert(daectl::ReferenceGenerator<CircleReference, JointReference>);
static_assert(daectl::FollowsReference<Backstepping>);
static_assert(daectl::FollowsReference<DscSmc>);
static_assert(daectl::SampledController<Backstepping, 6, 3, 3>);
static_assert(daectl::ContinuousController<Backstepping, 6, 3, 3>);
static_assert(daectl::SampledController<DscSmc, 6, 3, 3>);
static_assert(daectl::ContinuousController<DscSmc, 6, 3, 3>);
static_assert(Backstepping::kNumStates == 0);
static_assert(DscSmc::kNumStates == 3);

// ---- helpers -------------------------------------------------------------------------------

template <class F>
std::string thrown_message(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<nothing thrown>";
}

/// Measurement of a Delta robot at joint state (θ, θ̇): q = [θ; P], v = [θ̇; Ṗ] (P, Ṗ by FK).
Measurement measure(const DeltaRobotd& robot, const Vector3d& theta, const Vector3d& dtheta) {
  Measurement y;
  y.q.head<3>() = theta;
  y.v.head<3>() = dtheta;
  const DeltaReducedDynamics rd = reduced_dynamics(robot, theta, dtheta);
  if (rd.status == KinematicStatus::kOk) {
    y.q.tail<3>() = rd.platform_position;
    y.v.tail<3>() = rd.platform_velocity;
  }
  return y;
}

/// θ̈ of the reduced plant M̄ θ̈ + C̄ θ̇ + ḡ = u (§8).
Vector3d plant_acceleration(const DeltaRobotd& plant, const Vector3d& theta, const Vector3d& dtheta,
                            const Vector3d& u) {
  const DeltaReducedDynamics rd = reduced_dynamics(plant, theta, dtheta);
  EXPECT_EQ(rd.status, KinematicStatus::kOk);
  const Vector3d rhs = u - rd.coriolis_matrix * dtheta - rd.gravity;
  return rd.mass_matrix.ldlt().solve(rhs);
}

/// Small-transient initial pose of §16: P(0) = P_d(0) + (0.01, −0.01, 0.005), at rest.
Vector3d small_transient_theta0(const DeltaRobotd& robot, const CartesianSample& s0) {
  return inverse_kinematics(robot, s0.position + Vector3d(0.01, -0.01, 0.005));
}

/// max_t |θ̈_d(t)| per joint over one period of the path (for the DSC filter-lag estimate).
template <class Ref>
Vector3d max_reference_acceleration(const Ref& ref, double period) {
  Vector3d m = Vector3d::Zero();
  for (int k = 0; k <= 2000; ++k) {
    const JointReference r = ref.at(period * k / 2000.0);
    m = m.cwiseMax(r.acceleration.cwiseAbs());
  }
  return m;
}

// ---- trajectories --------------------------------------------------------------------------

template <class Path>
void expect_analytic_derivatives(const Path& path) {
  const double h = 1e-5;
  for (double t : {0.0, 0.13, 0.5, 0.77, 1.31, 1.9}) {
    const CartesianSample s = path.evaluate(t);
    const CartesianSample sp = path.evaluate(t + h);
    const CartesianSample sm = path.evaluate(t - h);
    // Central differences: truncation h²/6·|P'''| ≤ 1e-10·(ω³ a) ~ 1e-8, round-off ~1e-16/h = 1e-11.
    EXPECT_EIGEN_NEAR(Vector3d((sp.position - sm.position) / (2 * h)), s.velocity, 1e-7, 1e-7) << "t = " << t;
    EXPECT_EIGEN_NEAR(Vector3d((sp.velocity - sm.velocity) / (2 * h)), s.acceleration, 1e-6, 1e-7) << "t = " << t;
  }
}

TEST(CartesianPath, FigureEightMatchesDefinitionAndDerivatives) {
  const FigureEight eight;
  EXPECT_DOUBLE_EQ(eight.amplitude_x(), 0.2);
  EXPECT_DOUBLE_EQ(eight.amplitude_y(), 0.1);
  EXPECT_DOUBLE_EQ(eight.omega(), std::numbers::pi);
  EXPECT_DOUBLE_EQ(eight.z0(), -0.7);
  const CartesianSample s0 = eight.evaluate(0.0);
  EXPECT_EIGEN_NEAR(s0.position, Vector3d(0.0, 0.0, -0.7), 1e-15, 0.0);
  const CartesianSample s = eight.evaluate(0.25);
  EXPECT_NEAR(s.position.x(), 0.2 * std::sin(std::numbers::pi / 4), 1e-15);
  EXPECT_NEAR(s.position.y(), 0.1, 1e-15);
  // Period 2 s.
  EXPECT_EIGEN_NEAR(eight.evaluate(2.3).position, eight.evaluate(0.3).position, 1e-14, 0.0);
  expect_analytic_derivatives(eight);
  expect_analytic_derivatives(FigureEight(0.15, 0.05, 2.0, -0.6));
}

TEST(CartesianPath, CircleMatchesDefinitionAndDerivatives) {
  const Circle circle;
  EXPECT_DOUBLE_EQ(circle.radius(), 0.3);
  EXPECT_DOUBLE_EQ(circle.omega(), 2 * std::numbers::pi);
  EXPECT_EIGEN_NEAR(circle.evaluate(0.0).position, Vector3d(0.3, 0.0, -0.7), 1e-15, 0.0);
  EXPECT_EIGEN_NEAR(circle.evaluate(0.25).position, Vector3d(0.0, 0.3, -0.7), 1e-15, 0.0);
  expect_analytic_derivatives(circle);
  expect_analytic_derivatives(Circle(0.1, -3.0, -0.8));
}

TEST(CartesianPath, ConstructorsValidateAndNameFieldAndValue) {
  EXPECT_EQ(thrown_message([] { (void)FigureEight(-0.1); }),
            "FigureEight.amplitude_x = -0.1: must be finite and non-negative");
  EXPECT_EQ(thrown_message([] { (void)FigureEight(0.2, std::numeric_limits<double>::infinity()); }),
            "FigureEight.amplitude_y = inf: must be finite and non-negative");
  EXPECT_EQ(thrown_message([] { (void)FigureEight(0.2, 0.1, -1.0); }),
            "FigureEight.omega = -1: must be finite and non-negative");
  EXPECT_EQ(thrown_message([] { (void)FigureEight(0.2, 0.1, 1.0, std::nan("")); }),
            "FigureEight.z0 = nan: must be finite");
  EXPECT_EQ(thrown_message([] { (void)Circle(-0.3); }), "Circle.radius = -0.3: must be finite and non-negative");
  EXPECT_EQ(thrown_message([] { (void)Circle(0.3, std::nan("")); }), "Circle.omega = nan: must be finite");
  EXPECT_THROW((void)Circle(0.3, 1.0, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

// ---- joint reference -----------------------------------------------------------------------

TEST(DeltaJointReference, PositionIsInverseKinematicsOfThePath) {
  const DeltaRobotd robot;
  const EightReference ref(robot, FigureEight{});
  // docs/theory/delta-robot.md §19: θ_i = 0.292071 rad at P = (0, 0, −0.7), the figure-eight's start.
  const JointReference r0 = ref.at(0.0);
  EXPECT_EIGEN_NEAR(r0.position, Vector3d::Constant(0.292071), 5e-7, 0.0);
  for (double t : {0.0, 0.21, 0.6, 1.1, 1.7}) {
    JointReference r;
    ASSERT_EQ(ref.evaluate(t, r), KinematicStatus::kOk);
    const CartesianSample s = FigureEight{}.evaluate(t);
    EXPECT_EIGEN_NEAR(r.cartesian.position, s.position, 0.0, 0.0);
    EXPECT_EIGEN_NEAR(r.cartesian.velocity, s.velocity, 0.0, 0.0);
    EXPECT_EIGEN_NEAR(r.cartesian.acceleration, s.acceleration, 0.0, 0.0);
    EXPECT_EIGEN_NEAR(r.position, inverse_kinematics(robot, s.position), 1e-14, 0.0);
  }
  // The circle of Nguyen2018 starts at its start angles (docs/theory/delta-robot.md §19).
  const CircleReference cref(robot, Circle{});
  EXPECT_EIGEN_NEAR(cref.at(0.0).position, Vector3d(-0.2348, 0.8105, 0.8105), 5e-5, 0.0);
}

template <class Ref>
void expect_joint_rates_match_finite_differences(const Ref& ref) {
  const double h = 1e-5;
  for (double t : {0.0, 0.17, 0.45, 0.9, 1.33}) {
    const JointReference r = ref.at(t);
    const JointReference rp = ref.at(t + h);
    const JointReference rm = ref.at(t - h);
    // Central differences of the smooth θ_d(t): truncation h²/6·|θ'''| ~ 1e-10·O(100),
    // round-off ~ 1e-16/h; 1e-6 leaves a wide margin yet catches any sign/term error.
    EXPECT_EIGEN_NEAR(Vector3d((rp.position - rm.position) / (2 * h)), r.velocity, 1e-6, 1e-6) << "t = " << t;
    EXPECT_EIGEN_NEAR(Vector3d((rp.velocity - rm.velocity) / (2 * h)), r.acceleration, 1e-5, 1e-6) << "t = " << t;
  }
}

TEST(DeltaJointReference, RatesMatchFiniteDifferencesOfPosition) {
  const DeltaRobotd robot;
  expect_joint_rates_match_finite_differences(EightReference(robot, FigureEight{}));
  expect_joint_rates_match_finite_differences(CircleReference(robot, Circle{}));
}

TEST(DeltaJointReference, UnreachablePathReportsTimeAndPose) {
  const DeltaRobotd robot;
  const CircleReference far(robot, Circle(0.9));  // |P| far outside the workspace
  JointReference r;
  EXPECT_NE(far.evaluate(0.0, r), KinematicStatus::kOk);
  EXPECT_EIGEN_NEAR(r.cartesian.position, Vector3d(0.9, 0.0, -0.7), 1e-15, 0.0);

  const std::string m0 = thrown_message([&] { (void)far.at(0.0); });
  EXPECT_NE(m0.find("reference unreachable at t = 0 s"), std::string::npos) << m0;
  EXPECT_NE(m0.find("P = (0.9, 0, -0.7) m"), std::string::npos) << m0;
  EXPECT_NE(m0.find("leg "), std::string::npos) << m0;
  EXPECT_NE(m0.find("unreachable"), std::string::npos) << m0;

  const std::string m1 = thrown_message([&] { (void)far.at(0.35); });
  EXPECT_NE(m1.find("t = 0.35 s"), std::string::npos) << m1;
  EXPECT_THROW((void)far.at(0.35), std::domain_error);

  EXPECT_EQ(far.evaluate(std::nan(""), r), KinematicStatus::kNotFinite);
}

// ---- gains validation ----------------------------------------------------------------------

TEST(ControllerGains, DefaultsAreTheReferenceValues) {
  const BacksteppingGains b;  // docs/theory/delta-robot.md §14, DeltaReport §3
  EXPECT_EIGEN_NEAR(b.c1, Vector3d(18.9, 9.65, 8.65), 0.0, 0.0);
  EXPECT_EIGEN_NEAR(b.c2, Vector3d(50.8, 26.5, 24.5), 0.0, 0.0);
  EXPECT_TRUE(std::isinf(b.torque_limit));
  EXPECT_NO_THROW(b.validate());
  const DscSmcGains d;  // docs/theory/delta-robot.md §14 [choice]
  EXPECT_EIGEN_NEAR(d.c1, b.c1, 0.0, 0.0);
  EXPECT_EIGEN_NEAR(d.c2, b.c2, 0.0, 0.0);
  EXPECT_EIGEN_NEAR(d.lambda1, Vector3d::Constant(10.0), 0.0, 0.0);
  EXPECT_EIGEN_NEAR(d.disturbance_bound, Vector3d::Constant(5.0), 0.0, 0.0);
  EXPECT_DOUBLE_EQ(d.filter_time_constant, 0.005);
  EXPECT_DOUBLE_EQ(d.epsilon, 0.05);
  EXPECT_FALSE(d.boundary_layer_sign);
  EXPECT_NO_THROW(d.validate());
}

TEST(ControllerGains, ValidationNamesFieldIndexAndValue) {
  BacksteppingGains b;
  b.c1[1] = -1.0;
  EXPECT_EQ(thrown_message([&] { b.validate(); }), "BacksteppingGains.c1[1] = -1: must be positive and finite");
  b = {};
  b.c2[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(thrown_message([&] { b.validate(); }), "BacksteppingGains.c2[0] = inf: must be positive and finite");
  b = {};
  b.torque_limit = 0.0;
  EXPECT_EQ(thrown_message([&] { b.validate(); }),
            "BacksteppingGains.torque_limit = 0: must be positive (+inf disables saturation)");
  b.torque_limit = std::nan("");
  EXPECT_THROW(b.validate(), std::invalid_argument);

  DscSmcGains d;
  d.lambda1[2] = -1.0;
  EXPECT_EQ(thrown_message([&] { d.validate(); }), "DscSmcGains.lambda1[2] = -1: must be positive and finite");
  d = {};
  d.filter_time_constant = 0.0;
  EXPECT_EQ(thrown_message([&] { d.validate(); }),
            "DscSmcGains.filter_time_constant = 0: must be positive and finite");
  d = {};
  d.disturbance_bound[1] = std::nan("");
  EXPECT_EQ(thrown_message([&] { d.validate(); }),
            "DscSmcGains.disturbance_bound[1] = nan: must be positive and finite");
  d = {};
  d.epsilon = -0.05;
  EXPECT_EQ(thrown_message([&] { d.validate(); }), "DscSmcGains.epsilon = -0.05: must be positive and finite");
  d = {};
  d.c2[2] = 0.0;
  EXPECT_EQ(thrown_message([&] { d.validate(); }), "DscSmcGains.c2[2] = 0: must be positive and finite");
  d = {};
  d.boundary_layer_width = 0.0;
  EXPECT_THROW(d.validate(), std::invalid_argument);
}

TEST(ControllerGains, ConstructorsValidate) {
  const DeltaRobotd robot;
  BacksteppingGains b;
  b.c1[0] = 0.0;
  EXPECT_THROW(Backstepping(robot, b), std::invalid_argument);
  DscSmcGains d;
  d.epsilon = 0.0;
  EXPECT_THROW(DscSmc(robot, d), std::invalid_argument);
}

TEST(ControllerGains, SampledStabilityRuleOfThumb) {
  const DeltaRobotd robot;
  const DscSmc dsc(robot);
  // §13: Ts·max(c2 + β²/(2ε)) = 1e-3·(50.8 + 25/0.1) for the defaults; T = 5 Ts.
  EXPECT_NEAR(dsc.sampled_gain_margin(1e-3), 1e-3 * (50.8 + 250.0), 1e-12);
  EXPECT_TRUE(dsc.sampled_rule_satisfied(1e-3));
  // §13 counter-example: B = 10, ε = 0.01 → 5000 s⁻¹, the 1 kHz loop diverges.
  DscSmcGains bad;
  bad.disturbance_bound = Vector3d::Constant(10.0);
  bad.epsilon = 0.01;
  const DscSmc dsc_bad(robot, bad);
  EXPECT_NEAR(dsc_bad.sampled_gain_margin(1e-3), 1e-3 * (50.8 + 5000.0), 1e-12);
  EXPECT_FALSE(dsc_bad.sampled_rule_satisfied(1e-3));
  EXPECT_FALSE(dsc.sampled_rule_satisfied(2e-3));  // T < 5 Ts
}

// ---- controller point checks ---------------------------------------------------------------

TEST(Backstepping, ComputeMatchesTheLawAndClosesTheErrorDynamics) {
  const DeltaRobotd robot;
  const Backstepping ctrl(robot);
  const EightReference ref(robot, FigureEight{});
  const double t = 0.37;
  const JointReference r = ref.at(t);
  const Vector3d theta = r.position + Vector3d(0.02, -0.01, 0.03);
  const Vector3d dtheta(0.3, -0.5, 0.8);
  const Measurement y = measure(robot, theta, dtheta);
  const Backstepping::Output out = ctrl.compute(t, y, {}, r);
  ASSERT_EQ(out.status, ControlStatus::kOk);
  const daectl::controllers::BacksteppingTerms e = ctrl.terms(t, y, r);
  EXPECT_EIGEN_NEAR(out.u, e.u, 0.0, 0.0);
  // On the nominal plant the §12 law gives ż2 = θ̈ − α̇1 = −z1 − c2 z2 exactly.
  const Vector3d ddtheta = plant_acceleration(robot, theta, dtheta, out.u);
  const BacksteppingGains g;
  EXPECT_EIGEN_NEAR(Vector3d(ddtheta - e.dalpha1), Vector3d(-e.z1 - g.c2.cwiseProduct(e.z2)), 1e-10, 1e-10);
  // And z1, z2 follow their definitions.
  EXPECT_EIGEN_NEAR(e.z1, Vector3d(theta - r.position), 1e-15, 0.0);
  EXPECT_EIGEN_NEAR(e.z2, Vector3d(dtheta - r.velocity + g.c1.cwiseProduct(e.z1)), 1e-14, 0.0);
}

TEST(Backstepping, SaturationAndFailureStatuses) {
  const DeltaRobotd robot;
  BacksteppingGains g;
  g.torque_limit = 0.5;
  const Backstepping ctrl(robot, g);
  const JointReference r = EightReference(robot, FigureEight{}).at(0.0);
  const Vector3d theta = r.position + Vector3d(0.05, 0.05, -0.05);
  const Measurement y = measure(robot, theta, Vector3d::Zero());
  const daectl::controllers::BacksteppingTerms e = ctrl.terms(0.0, y, r);
  ASSERT_EQ(e.status, ControlStatus::kOk);
  ASSERT_GT(e.u_unsaturated.cwiseAbs().maxCoeff(), 0.5);  // the static torque alone is 2.7 N·m (§19)
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(e.u[i], std::clamp(e.u_unsaturated[i], -0.5, 0.5));

  Measurement bad = y;
  bad.v[1] = std::nan("");
  EXPECT_EQ(ctrl.compute(0.0, bad, {}, r).status, ControlStatus::kNotFinite);
  EXPECT_EIGEN_NEAR(ctrl.compute(0.0, bad, {}, r).u, Vector3d::Zero(), 0.0, 0.0);

  // An unreachable path point fails in its generator, before any law sees it; a non-finite
  // reference sample handed to the law is refused as unavailable.
  JointReference unreachable;
  EXPECT_NE(CircleReference(robot, Circle(0.9)).evaluate(0.0, unreachable), KinematicStatus::kOk);
  JointReference not_finite = r;
  not_finite.acceleration[2] = std::nan("");
  EXPECT_EQ(ctrl.compute(0.0, y, {}, not_finite).status, ControlStatus::kReferenceUnavailable);
  EXPECT_NE(ctrl.describe_failure(0.0, y, {}, not_finite).find("non-finite reference"), std::string::npos);

  // No state: advance_state has nothing that can fail (the loop still reads its status).
  Backstepping::State none;
  EXPECT_EQ(ctrl.advance_state(0.0, 1e-3, bad, none, r), ControlStatus::kOk);
}

TEST(DscSmc, InitialStateFilterAdvanceAndDerivative) {
  const DeltaRobotd robot;
  const DscSmc ctrl(robot);
  const DscSmcGains g;
  const double t0 = 0.1;
  const JointReference r = EightReference(robot, FigureEight{}).at(t0);
  const Vector3d theta = r.position + Vector3d(0.01, -0.02, 0.015);
  const Measurement y = measure(robot, theta, Vector3d(0.1, 0.2, -0.1));
  // x_2d(t0) = α1(t0) = ẋ_ref − c1 z1 (§13), hence no filter error and ẋ_2d = 0 at t0.
  const DscSmc::State x0 = ctrl.initial_state(t0, y, r);
  EXPECT_EIGEN_NEAR(x0, Vector3d(r.velocity - g.c1.cwiseProduct(theta - r.position)), 1e-14, 0.0);
  EXPECT_EIGEN_NEAR(ctrl.state_derivative(t0, y, x0, r), Vector3d::Zero(), 1e-9, 0.0);
  const daectl::controllers::DscSmcTerms e0 = ctrl.terms(t0, y, x0, r);
  EXPECT_EIGEN_NEAR(e0.filter_error, Vector3d::Zero(), 1e-14, 0.0);

  // Exact advance for held α1: x − α1 scales by exp(−Ts/T).
  const Vector3d x = x0 + Vector3d(1.0, -2.0, 0.5);
  for (double Ts : {0.0, 1e-3, 0.005}) {
    DscSmc::State xa = x;
    EXPECT_EQ(ctrl.advance_state(t0, Ts, y, xa, r), ControlStatus::kOk);
    EXPECT_EIGEN_NEAR(xa, Vector3d(x0 + (x - x0) * std::exp(-Ts / g.filter_time_constant)), 1e-14, 1e-14);
  }
  EXPECT_EIGEN_NEAR(ctrl.state_derivative(t0, y, x, r), Vector3d((x0 - x) / g.filter_time_constant), 1e-9, 1e-12);

  // σ̇ = −c2σ − ρ(σ) on the nominal plant: check through the plant acceleration.
  const DscSmc::Output out = ctrl.compute(t0, y, x, r);
  ASSERT_EQ(out.status, ControlStatus::kOk);
  const daectl::controllers::DscSmcTerms e = ctrl.terms(t0, y, x, r);
  const Vector3d ddtheta = plant_acceleration(robot, theta, y.v.head<3>(), out.u);
  // σ̇ = λ1 ż1 + ż2 = λ1(θ̇ − θ̇_d) + θ̈ − ẋ_2d.
  const Vector3d dsigma = g.lambda1.cwiseProduct(y.v.head<3>() - r.velocity) + ddtheta - e.dx2d;
  const Vector3d k = g.c2 + g.robust_gain();
  EXPECT_EIGEN_NEAR(dsigma, Vector3d(-k.cwiseProduct(e.sigma)), 1e-9, 1e-10);

  Measurement bad = y;
  bad.q[0] = std::numeric_limits<double>::infinity();
  DscSmc::State xb = x;
  EXPECT_EQ(ctrl.advance_state(t0, 1e-3, bad, xb, r), ControlStatus::kNotFinite);
  EXPECT_EIGEN_NEAR(xb, x, 0.0, 0.0);
  EXPECT_EQ(ctrl.compute(t0, bad, x, r).status, ControlStatus::kNotFinite);
  EXPECT_THROW((void)ctrl.initial_state(t0, bad, r), std::domain_error);
}

TEST(DscSmc, BoundaryLayerVariantSaturatesTheRobustTerm) {
  const DeltaRobotd robot;
  DscSmcGains g;
  g.boundary_layer_sign = true;
  g.boundary_layer_width = 0.02;
  const DscSmc ctrl(robot, g);
  const JointReference r = EightReference(robot, FigureEight{}).at(0.0);
  const Measurement y = measure(robot, r.position + Vector3d(0.05, 0.0005, -0.05), Vector3d::Zero());
  const Vector3d x = ctrl.initial_state(0.0, y, r);
  const daectl::controllers::DscSmcTerms e = ctrl.terms(0.0, y, x, r);
  ASSERT_EQ(e.status, ControlStatus::kOk);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(e.robust[i], g.disturbance_bound[i] * std::clamp(e.sigma[i] / 0.02, -1.0, 1.0));
  }
}

// ---- closed loop on the reduced model ------------------------------------------------------

struct JointState {
  Vector3d theta;
  Vector3d dtheta;
  Vector3d x2d = Vector3d::Zero();  // DSC filter (unused by backstepping)
};

/// ẏ of the continuous closed loop: plant (θ, θ̇) + controller state.
template <class Controller>
JointState closed_loop_rate(const DeltaRobotd& plant, const Controller& ctrl, const EightReference& ref, double t,
                            const JointState& s) {
  const Measurement y = measure(plant, s.theta, s.dtheta);
  const JointReference r = ref.at(t);
  typename Controller::State x;
  if constexpr (Controller::kNumStates == 3) x = s.x2d;
  const typename Controller::Output out = ctrl.compute(t, y, x, r);
  EXPECT_EQ(out.status, ControlStatus::kOk) << "t = " << t;
  JointState d;
  d.theta = s.dtheta;
  d.dtheta = plant_acceleration(plant, s.theta, s.dtheta, out.u);
  if constexpr (Controller::kNumStates == 3) d.x2d = ctrl.state_derivative(t, y, x, r);
  return d;
}

JointState axpy(const JointState& s, double h, const JointState& d) {
  return {s.theta + h * d.theta, s.dtheta + h * d.dtheta, s.x2d + h * d.x2d};
}

template <class Controller>
JointState rk4_step(const DeltaRobotd& plant, const Controller& ctrl, const EightReference& ref, double t,
                    const JointState& s, double h) {
  const JointState k1 = closed_loop_rate(plant, ctrl, ref, t, s);
  const JointState k2 = closed_loop_rate(plant, ctrl, ref, t + h / 2, axpy(s, h / 2, k1));
  const JointState k3 = closed_loop_rate(plant, ctrl, ref, t + h / 2, axpy(s, h / 2, k2));
  const JointState k4 = closed_loop_rate(plant, ctrl, ref, t + h, axpy(s, h, k3));
  JointState out;
  out.theta = s.theta + h / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta);
  out.dtheta = s.dtheta + h / 6 * (k1.dtheta + 2 * k2.dtheta + 2 * k3.dtheta + k4.dtheta);
  out.x2d = s.x2d + h / 6 * (k1.x2d + 2 * k2.x2d + 2 * k3.x2d + k4.x2d);
  return out;
}

TEST(BacksteppingClosedLoop, NominalReducedModelConvergesExponentiallyWithLyapunovRate) {
  const DeltaRobotd robot;
  const EightReference ref(robot, FigureEight{});
  const BacksteppingGains g;
  const Backstepping ctrl(robot, g);
  const double dt = 1e-4;
  const int steps = 20000;  // 2 s

  JointState s{small_transient_theta0(robot, FigureEight{}.evaluate(0.0)), Vector3d::Zero()};
  std::vector<double> V(steps + 1), Vdot(steps + 1);
  std::vector<Vector3d> z1(steps + 1);
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    const daectl::controllers::BacksteppingTerms e = ctrl.terms(t, measure(robot, s.theta, s.dtheta), ref.at(t));
    ASSERT_EQ(e.status, ControlStatus::kOk) << "t = " << t;
    V[k] = e.lyapunov;
    Vdot[k] = e.lyapunov_rate;
    z1[k] = e.z1;
    if (k < steps) s = rk4_step(robot, ctrl, ref, t, s, dt);
  }
  ASSERT_GT(V[0], 1e-6);  // a genuine transient (1.4 cm offset, §16)

  // (1) V̇ = −z1ᵀc1z1 − z2ᵀc2z2 (§12): central difference of V along the trajectory.
  //     Truncation dt²/6·|V'''| with |V'''| ≲ (2·max c)³ V ≈ 1e6 V gives ≈ 2e-3 V, i.e. a
  //     relative error ≲ 2e-3/(2 min c) ≈ 1e-4 of |V̇|; round-off stays below that while
  //     V > 1e-12 (first second). Allow 1e-3 relative.
  for (int k = 1; k < steps && k * dt <= 1.0; ++k) {
    const double fd = (V[k + 1] - V[k - 1]) / (2 * dt);
    ASSERT_NEAR(fd, Vdot[k], 1e-3 * std::abs(Vdot[k]) + 1e-14) << "t = " << k * dt;
    ASSERT_LT(Vdot[k], 0.0);
  }

  // (2) V̇ ≤ −2 c_min V ⇒ V(t) ≤ V(0) exp(−2 c_min t) with c_min = min(c1, c2) = 8.65.
  //     Allowance: RK4 global error ~1e-14 rad on the errors (a floor of ~1e-26 on V).
  const double cmin = std::min(g.c1.minCoeff(), g.c2.minCoeff());
  for (int k = 0; k <= steps; ++k) {
    ASSERT_LE(V[k], V[0] * std::exp(-2 * cmin * k * dt) * (1 + 1e-6) + 1e-24) << "t = " << k * dt;
  }

  // (3) Hence |z1(2 s)| ≤ sqrt(2 V(0)) exp(−2 c_min) < 1e-6 rad (checked as a precondition).
  const double bound = std::sqrt(2 * V[0]) * std::exp(-cmin * 2.0);
  ASSERT_LT(bound, 1e-6);
  EXPECT_LT(z1[steps].cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE(z1[steps].norm(), bound * (1 + 1e-6) + 1e-12);
}

TEST(DscSmcClosedLoop, ContinuousNominalSigmaDecaysAndErrorIsSmallWithinHalfASecond) {
  const DeltaRobotd robot;
  const EightReference ref(robot, FigureEight{});
  const DscSmcGains g;
  const DscSmc ctrl(robot, g);
  const double dt = 1e-4;
  const int steps = 10000;  // 1 s
  const Vector3d a = g.c1 + g.lambda1;     // z1 pole: ż1 = −(c1+λ1) z1 + σ + y2 (§13)
  const Vector3d k = g.c2 + g.robust_gain();  // σ̇ = −k σ on the nominal model (§13)

  JointState s{small_transient_theta0(robot, FigureEight{}.evaluate(0.0)), Vector3d::Zero()};
  s.x2d = ctrl.initial_state(0.0, measure(robot, s.theta, s.dtheta), ref.at(0.0));

  const daectl::controllers::DscSmcTerms e0 = ctrl.terms(0.0, measure(robot, s.theta, s.dtheta), s.x2d, ref.at(0.0));
  const Vector3d sigma0 = e0.sigma;
  const Vector3d z10 = e0.z1;
  ASSERT_GT(sigma0.cwiseAbs().maxCoeff(), 1e-3);
  Vector3d sup_w = Vector3d::Zero();       // sup |σ + y2| so far
  Vector3d sup_dalpha = Vector3d::Zero();  // sup |α̇1| so far
  double max_late_error = 0.0;
  for (int n = 0; n <= steps; ++n) {
    const double t = n * dt;
    const Measurement y = measure(robot, s.theta, s.dtheta);
    const JointReference r = ref.at(t);
    const daectl::controllers::DscSmcTerms e = ctrl.terms(t, y, s.x2d, r);
    ASSERT_EQ(e.status, ControlStatus::kOk) << "t = " << t;
    // α̇1 = ẍ_ref − c1 (θ̇ − θ̇_d)
    const Vector3d dalpha = r.acceleration - g.c1.cwiseProduct(s.dtheta - r.velocity);
    sup_w = sup_w.cwiseMax((e.sigma + e.filter_error).cwiseAbs());
    sup_dalpha = sup_dalpha.cwiseMax(dalpha.cwiseAbs());
    for (int i = 0; i < 3; ++i) {
      // (1) σ_i(t) = σ_i(0) exp(−k_i t) exactly on the nominal model. RK4 with k·dt ≤ 0.03 has a
      //     relative error per step ≈ (k dt)⁵/120 ≈ 2e-10, accumulating to ≲ 1e-8 of |σ(0)|.
      ASSERT_NEAR(e.sigma[i], sigma0[i] * std::exp(-k[i] * t), 1e-6 * sigma0.cwiseAbs().maxCoeff())
          << "joint " << i << ", t = " << t;
      // (2) comparison lemma on ż1 = −a z1 + w: |z1(t)| ≤ e^{−a t}|z1(0)| + sup|w|/a.
      ASSERT_LE(std::abs(e.z1[i]), std::exp(-a[i] * t) * std::abs(z10[i]) + sup_w[i] / a[i] * (1 + 1e-3) + 1e-12)
          << "joint " << i << ", t = " << t;
      // (3) filter: ẏ2 = −y2/T − α̇1, y2(0) = 0 ⇒ |y2(t)| ≤ T sup|α̇1|.
      ASSERT_LE(std::abs(e.filter_error[i]), g.filter_time_constant * sup_dalpha[i] * (1 + 1e-3) + 1e-12)
          << "joint " << i << ", t = " << t;
    }
    if (t >= 0.5) max_late_error = std::max(max_late_error, e.z1.cwiseAbs().maxCoeff());
    if (n < steps) s = rk4_step(robot, ctrl, ref, t, s, dt);
  }
  // (4) After the transient (slowest (z1, y2) mode ≈ 19 s⁻¹ for joint 3, so e^{-9.5} of the
  //     initial offset is left at 0.5 s), the residual is the filter lag z1 ≈ −T ẍ_ref/(c1+λ1)
  //     (§13 quasi-static solution). That estimate, with the §14 target < 1e-2 rad, must hold:
  const Vector3d lag = g.filter_time_constant * max_reference_acceleration(ref, 2.0).cwiseQuotient(a);
  ASSERT_LT(lag.maxCoeff(), 5e-3);
  EXPECT_LT(max_late_error, 1e-2);
}

TEST(DscSmcClosedLoop, SampledZohExactFilterAdvanceMatchesFilterOde) {
  const DeltaRobotd robot;
  const EightReference ref(robot, FigureEight{});
  const DscSmcGains g;
  const DscSmc ctrl(robot, g);
  const double Ts = 1e-3;
  const int substeps = 10;
  const double h = Ts / substeps;
  const int samples = 1000;  // 1 s
  ASSERT_TRUE(ctrl.sampled_rule_satisfied(Ts));  // §13 rule of thumb: 0.30 ≤ 1, T = 5 Ts

  Vector3d theta = small_transient_theta0(robot, FigureEight{}.evaluate(0.0));
  Vector3d dtheta = Vector3d::Zero();
  DscSmc::State x = ctrl.initial_state(0.0, measure(robot, theta, dtheta), ref.at(0.0));
  double max_late_error = 0.0;
  for (int n = 0; n < samples; ++n) {
    const double t = n * Ts;
    const Measurement y = measure(robot, theta, dtheta);
    const JointReference r = ref.at(t);
    const daectl::controllers::DscSmcTerms e = ctrl.terms(t, y, x, r);
    ASSERT_EQ(e.status, ControlStatus::kOk) << "t = " << t;
    const DscSmc::Output out = ctrl.compute(t, y, x, r);
    ASSERT_EQ(out.status, ControlStatus::kOk);
    if (t >= 0.5) max_late_error = std::max(max_late_error, e.z1.cwiseAbs().maxCoeff());

    // Plant over [t, t+Ts] with u held (RK4, 10 substeps), and the filter ODE
    // T ẋ + x = α1 with α1 = α1(t_k) held, integrated by the same RK4.
    const Vector3d alpha1 = e.alpha1;
    Vector3d xf = x;
    for (int j = 0; j < substeps; ++j) {
      const double tj = t + j * h;
      auto f = [&](const Vector3d& th, const Vector3d& dth) { return plant_acceleration(robot, th, dth, out.u); };
      (void)tj;
      const Vector3d k1v = f(theta, dtheta);
      const Vector3d k1x = dtheta;
      const Vector3d k2v = f(theta + h / 2 * k1x, dtheta + h / 2 * k1v);
      const Vector3d k2x = dtheta + h / 2 * k1v;
      const Vector3d k3v = f(theta + h / 2 * k2x, dtheta + h / 2 * k2v);
      const Vector3d k3x = dtheta + h / 2 * k2v;
      const Vector3d k4v = f(theta + h * k3x, dtheta + h * k3v);
      const Vector3d k4x = dtheta + h * k3v;
      theta += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      dtheta += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);

      const double T = g.filter_time_constant;
      const Vector3d q1 = (alpha1 - xf) / T;
      const Vector3d q2 = (alpha1 - (xf + h / 2 * q1)) / T;
      const Vector3d q3 = (alpha1 - (xf + h / 2 * q2)) / T;
      const Vector3d q4 = (alpha1 - (xf + h * q3)) / T;
      xf += h / 6 * (q1 + 2 * q2 + 2 * q3 + q4);
    }
    const Vector3d gap = x - alpha1;
    ASSERT_EQ(ctrl.advance_state(t, Ts, y, x, r), ControlStatus::kOk);
    // RK4 on ẋ = −(x − α1)/T has relative error ≈ (h/T)⁵/120 = 2.7e-11 per substep; 10 substeps
    // stay below 1e-9 of |x − α1|.
    ASSERT_EIGEN_NEAR(x, xf, 1e-9 * gap.cwiseAbs().maxCoeff() + 1e-13, 0.0) << "t = " << t;
  }
  // §14: DSC-SMC at Ts = 1 ms from the small offset: < 1e-2 rad after ≈0.06–0.1 s; we allow 0.5 s.
  EXPECT_LT(max_late_error, 1e-2);
}

}  // namespace
