// The simulator on models and controllers a user writes, each only against the public concepts:
// - an unconstrained (m = 0) actuated oscillator under a sampled PID, against the exact solution
//   of the sampled (zero-order-hold) linear loop;
// - a point mass on a circle written in plain double (no `cast`), against the same model with
//   `cast` (central-difference against AutoDiff iteration matrix), with default settings;
// - a pendulum whose pivot moves on a circle (a time-dependent constraint), against its exact
//   relative-equilibrium solution, and the history shift against re-initialization on it.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <regex>
#include <vector>

#include "daectl/core/constrained_model.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "tests/models/driven_pendulum.hpp"
#include "tests/models/oscillator.hpp"
#include "tests/models/point_on_circle.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

using daectl::Vector;

/// m ẍ + c ẋ + k x = u: n = 1, no constraint, one input (tests/models/oscillator.hpp).
using daectl_test_models::Oscillator;
static_assert(daectl::ConstrainedModel<Oscillator<double>>);

/// u_k = −kp x_k − kd ẋ_k − ki z_k, with the discrete integrator z_{k+1} = z_k + Ts x_k.
struct SampledPid {
  static constexpr int kNumStates = 1;
  using State = Vector<double, 1>;
  double kp = 20.0, kd = 3.0, ki = 5.0;
  State initial_state(double, const daectl::PlantMeasurement<1, 0>&) const { return State::Zero(); }
  daectl::ControlOutput<1> compute(double, const daectl::PlantMeasurement<1, 0>& y, const State& z) const noexcept {
    daectl::ControlOutput<1> out;
    out.u(0) = -kp * y.q(0) - kd * y.v(0) - ki * z(0);
    return out;
  }
  void advance_state(double, double ts, const daectl::PlantMeasurement<1, 0>& y, State& z) const noexcept { z(0) += ts * y.q(0); }
};
static_assert(daectl::SampledController<SampledPid, 1, 0, 1>);

TEST(UserModels, SampledPidOnAnUnconstrainedOscillatorMatchesTheExactDiscreteLoop) {
  const Oscillator<double> plant;
  const SampledPid pid;
  const double ts = 0.01;
  // Exact zero-order-hold discretization: x_{k+1} = Φ x_k + Γ u_k with [Φ Γ; 0 1] = exp([A B; 0 0] Ts).
  Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
  aug.block<2, 2>(0, 0) << 0, 1, -plant.stiffness / plant.mass, -plant.damping / plant.mass;
  aug(1, 2) = 1.0 / plant.mass;
  const Eigen::Matrix3d e = (aug * ts).exp();
  Eigen::Vector2d x(0.3, -0.5);
  double z = 0.0;
  std::vector<Eigen::Vector2d> exact;
  for (int k = 0; k <= 200; ++k) {
    exact.push_back(x);
    const double u = -pid.kp * x(0) - pid.kd * x(1) - pid.ki * z;
    z += ts * x(0);
    x = e.block<2, 2>(0, 0) * x + e.block<2, 1>(0, 2) * u;
  }
  for (auto policy : {daectl::sim::RestartPolicy::kShiftHistory, daectl::sim::RestartPolicy::kReinitialize,
                      daectl::sim::RestartPolicy::kContinue}) {
    daectl::sim::LoopSettings s;
    s.duration = 2.0;
    s.sample_period = ts;
    s.restart = policy;
    s.ida.relative_tolerance = 1e-10;
    s.ida.initial_step = 1e-5;
    s.tolerances.position = 1e-11;
    s.tolerances.velocity = 1e-10;
    double max_err = 0.0;
    (void)daectl::sim::simulate(plant, pid, Vector<double, 1>(0.3), Vector<double, 1>(-0.5), {}, s, [&](const auto& sample) {
      const Eigen::Vector2d xs(sample.q(0), sample.v(0));
      max_err = std::max(max_err, (xs - exact[static_cast<std::size_t>(sample.index)]).cwiseAbs().maxCoeff());
    });
    EXPECT_LT(max_err, 1e-7) << "policy " << static_cast<int>(policy);
  }
}

/// A point mass on a circle pushed by a force in the plane (tests/models/point_on_circle.hpp):
/// `kCastable` selects whether it offers `cast<T>()`; without it the model is plain double.
using daectl_test_models::PointOnCircle;
using DoubleOnlyPoint = PointOnCircle<false>;
using CastablePoint = PointOnCircle<true>;
static_assert(daectl::check_constrained_model<DoubleOnlyPoint>());
static_assert(!daectl::CastableModel<DoubleOnlyPoint, Eigen::AutoDiffScalar<Vector<double, 2>>>);
static_assert(daectl::CastableModel<CastablePoint, Eigen::AutoDiffScalar<Vector<double, 2>>>);

/// Sampled PD on the angle φ = atan2(y, x) towards a moving target φ_d(t) = sin t, with a
/// tangential force plus a gravity feed-forward.
struct AnglePd {
  static constexpr int kNumStates = 0;
  using State = Vector<double, 0>;
  double kp = 4.0, kd = 1.5, weight = 0.7 * 9.81;
  State initial_state(double, const daectl::PlantMeasurement<2, 1>&) const { return {}; }
  daectl::ControlOutput<2> compute(double t, const daectl::PlantMeasurement<2, 1>& y, const State&) const noexcept {
    const double phi = std::atan2(y.q(1), y.q(0));
    const double rate = (y.q(0) * y.v(1) - y.q(1) * y.v(0)) / y.q.squaredNorm();
    const Eigen::Vector2d tangent(-std::sin(phi), std::cos(phi));
    daectl::ControlOutput<2> out;
    out.u = (kp * (std::sin(t) - phi) + kd * (std::cos(t) - rate)) * tangent + Eigen::Vector2d(0.0, weight);
    return out;
  }
  void advance_state(double, double, const daectl::PlantMeasurement<2, 1>&, State&) const noexcept {}
};

template <class Model>
std::vector<Eigen::Vector4d> point_trajectory(const Model& model, double rtol, daectl::sim::LoopResult* result = nullptr) {
  daectl::sim::LoopSettings s;  // defaults but the tolerance: the point of the test
  s.duration = 3.0;
  s.sample_period = 1e-2;
  s.ida.relative_tolerance = rtol;
  std::vector<Eigen::Vector4d> out;
  const auto r = daectl::sim::simulate(model, AnglePd{}, Vector<double, 2>(model.radius, 0.0), Vector<double, 2>::Zero(), {}, s,
                                       [&](const auto& smp) { out.emplace_back(smp.q(0), smp.q(1), smp.v(0), smp.v(1)); });
  if (result) *result = r;
  return out;
}

TEST(UserModels, DoubleOnlyModelRunsWithDefaultsAndMatchesItsCastableTwin) {
  // The same mechanism, once in plain double (iteration matrix by central differences of the
  // residual) and once castable (AutoDiff): both solve the same DAE to rtol = 1e-9, so their
  // samples agree to the global error of either, ~100 rtol on O(1) values (here |q| = 0.4 m,
  // |v| < 1 m/s); the constraint holds to the Newton tolerance.
  constexpr double rtol = 1e-9;
  daectl::sim::LoopResult plain_result, cast_result;
  const auto plain = point_trajectory(DoubleOnlyPoint{}, rtol, &plain_result);
  const auto castable = point_trajectory(CastablePoint{}, rtol, &cast_result);
  ASSERT_EQ(plain.size(), castable.size());
  ASSERT_EQ(plain.size(), 301u);
  double max_diff = 0.0, max_speed = 0.0;
  for (std::size_t k = 0; k < plain.size(); ++k) {
    max_diff = std::max(max_diff, (plain[k] - castable[k]).cwiseAbs().maxCoeff());
    max_speed = std::max(max_speed, castable[k].tail<2>().norm());
  }
  RecordProperty("max_difference", testing::PrintToString(max_diff));
  EXPECT_LT(max_diff, 100 * rtol);
  EXPECT_GT(max_speed, 0.1);  // it moved: the comparison is not between two resting states
  EXPECT_LT(plain_result.max_constraint_residual, 1e-9);
  EXPECT_LT(cast_result.max_constraint_residual, 1e-9);
  EXPECT_EQ(plain_result.restart_policy, daectl::sim::effective_restart_policy(daectl::sim::RestartPolicy::kShiftHistory));
}

/// A pendulum whose pivot is driven on a circle (a time-dependent constraint) with an exact
/// solution (tests/models/driven_pendulum.hpp).
using daectl_test_models::DrivenPendulum;
static_assert(daectl::kHasTimeDependentConstraints<DrivenPendulum<double>>);
static_assert(daectl::check_constrained_model<DrivenPendulum<double>>());

/// No input: the passive mechanism.
template <int N, int M, int NU>
struct ZeroInput {
  static constexpr int kNumStates = 0;
  using State = Vector<double, 0>;
  State initial_state(double, const daectl::PlantMeasurement<N, M>&) const { return {}; }
  daectl::ControlOutput<NU> compute(double, const daectl::PlantMeasurement<N, M>&, const State&) const noexcept { return {}; }
  void advance_state(double, double, const daectl::PlantMeasurement<N, M>&, State&) const noexcept {}
};

TEST(UserModels, PendulumOnAMovingPivotFollowsTheExactSolution) {
  // Four revolutions of the pivot (t ∈ [0, 5] s, ω = 5 rad/s) with default settings at
  // rtol 1e-8: positions to 1e-6 m, velocities to 1e-5 m/s and the rod force to 1e-5 relative
  // (100 × rtol on |q| = 0.5 m, |v| = 2.5 m/s); the time-dependent constraint holds throughout.
  const DrivenPendulum<double> model;
  daectl::sim::LoopSettings s;
  s.duration = 5.0;
  s.sample_period = 1e-2;
  s.ida.relative_tolerance = 1e-8;
  double max_q = 0.0, max_v = 0.0, max_lambda = 0.0;
  const auto result = daectl::sim::simulate(model, ZeroInput<2, 1, 2>{}, model.exact_position(0.0), model.exact_velocity(0.0), {}, s,
                                            [&](const auto& smp) {
                                              max_q = std::max(max_q, (smp.q - model.exact_position(smp.t)).cwiseAbs().maxCoeff());
                                              max_v = std::max(max_v, (smp.v - model.exact_velocity(smp.t)).cwiseAbs().maxCoeff());
                                              max_lambda = std::max(max_lambda, std::abs(smp.lambda(0) / model.exact_multiplier() - 1.0));
                                            });
  RecordProperty("max_position_error_m", testing::PrintToString(max_q));
  RecordProperty("max_velocity_error_m_s", testing::PrintToString(max_v));
  EXPECT_LT(max_q, 1e-6);
  EXPECT_LT(max_v, 1e-5);
  EXPECT_LT(max_lambda, 1e-5);
  EXPECT_LT(result.max_constraint_residual, 1e-9);
  EXPECT_LT(result.max_velocity_constraint_residual, 1e-7);
  EXPECT_LT(result.initial_position_projection, 1e-15);
}

TEST(UserModels, InconsistentVelocityOfAMovingPivotIsProjectedWithItsTimeDerivative) {
  // At t = 0 the rod r = q − p = (L, 0) is radial and ṗ = (0, Rω) tangential, so ∂g/∂t = 0 and
  // the projection onto G v + ∂g/∂t = 0 removes exactly the radial part of v.
  const DrivenPendulum<double> model;
  const Eigen::Vector2d q0 = model.exact_position(0.0);
  const Eigen::Vector2d radial(1.0, 0.0);
  const Eigen::Vector2d projected = daectl::sim::project_velocities(model, q0, Eigen::Vector2d(0.3 * radial), 0.0);
  EXPECT_EIGEN_NEAR(projected, Eigen::Vector2d::Zero(), 1e-15, 0.0);
  // Off the exact solution ∂g/∂t ≠ 0: any v projected at any (q, t) satisfies the velocity
  // constraint with the time derivative included.
  const double t = 0.1;
  const Eigen::Vector2d q = model.pivot(t) + model.length * Eigen::Vector2d(0.6, 0.8);
  ASSERT_GT(std::abs(daectl::constraint_time_derivative(model, q, t)(0)), 0.1);
  const Eigen::Vector2d v = daectl::sim::project_velocities(model, q, Eigen::Vector2d(1.0, 2.0), t);
  EXPECT_NEAR((daectl::constraint_jacobian(model, q, t) * v + daectl::constraint_time_derivative(model, q, t))(0), 0.0, 1e-14);
}

TEST(UserModels, HistoryShiftOnAMovingPivotAgreesWithReinitialization) {
  // White-noise forces (σ = 0.2 N, held per 10 ms sample) push the mass off the exact solution;
  // the shifted history (default) and re-initialization at every sample at rtol 1e-11 agree to
  // 1e-6 m: the shift's KKT jump uses the time-dependent acceleration constraint correctly.
  const DrivenPendulum<double> model;
  daectl::sim::Disturbances<2> d;
  d.noise = daectl::WhiteNoise<2>(Eigen::Vector2d(0.2, 0.2), 5);
  auto run = [&](daectl::sim::RestartPolicy policy, double rtol) {
    daectl::sim::LoopSettings s;
    s.duration = 2.0;
    s.sample_period = 1e-2;
    s.restart = policy;
    s.ida.relative_tolerance = rtol;
    std::vector<Eigen::Vector2d> q;
    (void)daectl::sim::simulate(model, ZeroInput<2, 1, 2>{}, model.exact_position(0.0), model.exact_velocity(0.0), d, s,
                                [&](const auto& smp) { q.push_back(smp.q); });
    return q;
  };
  const auto shifted = run(daectl::sim::RestartPolicy::kShiftHistory, 1e-8);
  const auto reference = run(daectl::sim::RestartPolicy::kReinitialize, 1e-11);
  ASSERT_EQ(shifted.size(), reference.size());
  double max_diff = 0.0, max_offset = 0.0;
  for (std::size_t k = 0; k < shifted.size(); ++k) {
    max_diff = std::max(max_diff, (shifted[k] - reference[k]).cwiseAbs().maxCoeff());
    max_offset = std::max(max_offset, (reference[k] - model.exact_position(0.01 * static_cast<double>(k))).norm());
  }
  RecordProperty("max_difference_m", testing::PrintToString(max_diff));
  EXPECT_LT(max_diff, 1e-6);
  EXPECT_GT(max_offset, 1e-3);  // the noise did push it off the exact solution
}

TEST(UserModels, StartFarFromTheConstraintsIsRefusedNamingTheCoordinate) {
  const DoubleOnlyPoint model;
  daectl::sim::LoopSettings s;
  s.duration = 0.1;
  s.sample_period = 1e-2;
  try {
    (void)daectl::sim::simulate(model, AnglePd{}, Vector<double, 2>(0.5, 0.0), Vector<double, 2>::Zero(), {}, s, [](const auto&) {});
    FAIL() << "an initial state 0.1 m off the circle was accepted";
  } catch (const daectl::sim::ConsistencyError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("t = 0 s"), std::string::npos) << what;
    EXPECT_NE(what.find("moves q0 by 0.1"), std::string::npos) << what;
    EXPECT_NE(what.find("max_initial_projection"), std::string::npos) << what;
  }
}

/// Two identical constraints: G has rank 1 of 2 at every q. A point on the unit circle like
/// PointOnCircle with its constraint written twice, kept here as its own small model: it is
/// invalid on purpose, and every model in tests/models must pass the conformance suite.
struct DuplicatedConstraint {
  using Scalar = double;
  static constexpr int kNumCoordinates = 2, kNumConstraints = 2, kNumInputs = 0;
  using Q = Vector<double, 2>;
  daectl::Matrix<double, 2, 2> mass_matrix(const Q&) const { return daectl::Matrix<double, 2, 2>::Identity(); }
  Q bias_forces(const Q&, const Q&) const { return Q(0.0, 9.81); }
  daectl::Matrix<double, 2, 0> input_matrix(const Q&) const { return {}; }
  Vector<double, 2> constraints(const Q& q) const { return Vector<double, 2>::Constant(0.5 * (q.squaredNorm() - 1.0)); }
  daectl::Matrix<double, 2, 2> constraint_jacobian(const Q& q) const {
    daectl::Matrix<double, 2, 2> g;
    g << q.transpose(), q.transpose();
    return g;
  }
  Vector<double, 2> constraint_bias(const Q&, const Q& v) const { return Vector<double, 2>::Constant(v.squaredNorm()); }
};

TEST(UserModels, RankDeficientConstraintJacobianIsRefusedNamingTheRow) {
  daectl::sim::LoopSettings s;
  s.duration = 0.1;
  s.sample_period = 1e-2;
  try {
    (void)daectl::sim::simulate(DuplicatedConstraint{}, ZeroInput<2, 2, 0>{}, Vector<double, 2>(1.0, 0.0), Vector<double, 2>::Zero(), {}, s,
                                [](const auto&) {});
    FAIL() << "a rank-deficient constraint Jacobian was accepted";
  } catch (const daectl::sim::ConsistencyError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("t = 0 s"), std::string::npos) << what;
    EXPECT_NE(what.find("rank 1 of 2"), std::string::npos) << what;
    EXPECT_NE(what.find("row(s) 1"), std::string::npos) << what;
  }
}

/// AnglePd that also reports what it used: the reference angle φ_d(t) = sin t and the error φ_d − φ.
struct AnglePdWithTerms {
  static constexpr int kNumStates = 0;
  using State = Vector<double, 0>;
  AnglePd law;
  State initial_state(double t, const daectl::PlantMeasurement<2, 1>& y) const { return law.initial_state(t, y); }
  daectl::ControlOutputWithTerms<2, 1> compute(double t, const daectl::PlantMeasurement<2, 1>& y, const State& x) const noexcept {
    daectl::ControlOutputWithTerms<2, 1> out;
    static_cast<daectl::ControlOutput<2>&>(out) = law.compute(t, y, x);
    out.reference(0) = std::sin(t);
    out.error(0) = std::sin(t) - std::atan2(y.q(1), y.q(0));
    return out;
  }
  void advance_state(double, double, const daectl::PlantMeasurement<2, 1>&, State&) const noexcept {}
};
static_assert(daectl::SampledController<AnglePdWithTerms, 2, 1, 2>);
static_assert(daectl::control_terms_size<AnglePdWithTerms, 2, 1>() == 1);
static_assert(daectl::control_terms_size<AnglePd, 2, 1>() == 0);

TEST(UserModels, RecordedTrajectoryHoldsEveryObservedSampleWithTheControllersTerms) {
  daectl::sim::LoopSettings s;
  s.duration = 1.0;
  s.sample_period = 1e-2;
  s.samples_per_output = 7;  // 100 samples: rows at k = 0, 7, …, 98 and the last one, 100
  s.record_trajectory = true;
  std::vector<double> times, references, errors;
  std::vector<Eigen::Vector2d> positions;
  const auto result = daectl::sim::simulate(CastablePoint{}, AnglePdWithTerms{}, Vector<double, 2>(0.4, 0.0),
                                            Vector<double, 2>::Zero(), {}, s, [&](const auto& smp) {
                                              times.push_back(smp.t);
                                              positions.push_back(smp.q);
                                              references.push_back(smp.control.reference(0));
                                              errors.push_back(smp.control.error(0));
                                            });
  const auto& tr = result.trajectory;
  ASSERT_EQ(tr.size(), 16);
  ASSERT_EQ(static_cast<std::size_t>(tr.size()), times.size());
  EXPECT_EQ(tr.q.cols(), 2);
  EXPECT_EQ(tr.lambda.cols(), 1);
  EXPECT_EQ(tr.u.cols(), 2);
  EXPECT_EQ(tr.reference.cols(), 1);
  EXPECT_EQ(tr.index(15), 100);
  EXPECT_DOUBLE_EQ(tr.t(15), 1.0);
  for (Eigen::Index k = 0; k < tr.size(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_EQ(tr.t(k), times[i]);
    EXPECT_EQ(Eigen::Vector2d(tr.q.row(k).transpose()), positions[i]);
    EXPECT_EQ(tr.reference(k, 0), references[i]);
    EXPECT_EQ(tr.reference(k, 0), std::sin(tr.t(k)));  // the reference the law used at that sample
    EXPECT_DOUBLE_EQ(tr.error(k, 0), std::sin(tr.t(k)) - std::atan2(tr.q(k, 1), tr.q(k, 0)));
    EXPECT_EQ(tr.error(k, 0), errors[i]);
  }
  EXPECT_FALSE(result.stopped_by_observer);
  EXPECT_DOUBLE_EQ(result.final_time, 1.0);
}

TEST(UserModels, ObserverStopsTheRunAndTheResultSaysWhere) {
  daectl::sim::LoopSettings s;
  s.duration = 2.0;
  s.sample_period = 1e-2;
  s.record_trajectory = true;
  long shown = 0;
  const auto result = daectl::sim::simulate(CastablePoint{}, AnglePd{}, Vector<double, 2>(0.4, 0.0), Vector<double, 2>::Zero(), {}, s,
                                            [&](const auto& smp) {
                                              ++shown;
                                              return smp.t >= 0.5 - 1e-12 ? daectl::sim::LoopDecision::kStop
                                                                          : daectl::sim::LoopDecision::kContinue;
                                            });
  EXPECT_TRUE(result.stopped_by_observer);
  EXPECT_NEAR(result.final_time, 0.5, 1e-12);
  EXPECT_EQ(shown, 51);
  EXPECT_EQ(result.samples, 50);  // integrated up to the sample where it stopped, not beyond
  ASSERT_EQ(result.trajectory.size(), 51);
  EXPECT_NEAR(result.trajectory.t(50), 0.5, 1e-12);
}

/// PointOnCircle whose bias force jumps by 1e9 N below y = −0.1 m (a hidden discontinuity), to
/// test the message. (A NaN in each model member, the controller and the observer:
/// tests/sim/test_fault_injection.cpp.)
struct JumpingPoint : DoubleOnlyPoint {
  Q bias_forces(const Q& q, const Q& v) const {
    Q h = DoubleOnlyPoint::bias_forces(q, v);
    if (q(1) < -0.1) h(1) += 1e9;
    return h;
  }
};

TEST(UserModels, IntegratorFailureNamesTheDominantUnknownsAndTheLikelyCause) {
  daectl::sim::LoopSettings s;
  s.duration = 1.0;
  s.sample_period = 0.5;
  try {
    (void)daectl::sim::simulate(JumpingPoint{}, ZeroInput<2, 1, 2>{}, Vector<double, 2>(0.4, 0.0), Vector<double, 2>::Zero(),
                                {}, s, [](const auto&) {});
    FAIL() << "a 1e9 N jump inside a step went through";
  } catch (const daectl::sim::SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("IDA failed at t = "), std::string::npos) << what;
    EXPECT_NE(what.find("largest weighted"), std::string::npos) << what;
    EXPECT_NE(what.find("likely"), std::string::npos) << what;
    // Named unknowns with their weighted sizes, e.g. "μ of constraint 0 (1561), λ of constraint 0 (1104)".
    EXPECT_TRUE(std::regex_search(what, std::regex("(failed|last) step: (q[01]|v[01]|λ of constraint 0|μ of constraint 0) \\(")))
        << what;
  }
}

}  // namespace
