// Faults injected into a user's model, controller and observer (issue 15): every one ends with
// an exception that names the time, the member and the reason, never with a crash, a hang or a
// misleading reason (a NaN called a singular matrix).
//
// - `ModelFaults`: a NaN in each member of the model concept (docs/model-interface.md: the
//   required members, the time-dependent forms and the optional W, project_positions,
//   project_velocities), at the start and in the middle of a run, through each path that
//   evaluates it: the residual (IDA), the history shift across a sampled input jump, the
//   re-initialization, the consistent start, and the plain-double (finite-difference) and
//   castable (AutoDiff) iteration matrices.
// - `ControllerFaults`: a NaN input, a non-kOk status, a NaN state rate, a NaN state, in the
//   sampled and the continuous loop.
// - the constraint Jacobian losing rank in the middle of a run, and the observer throwing.
//
// Three model types only (each one instantiates the whole loop): the fault is chosen at run
// time. The CSV disk filling up is tests/harness/disk_full.sh (the daectl program).
#include <gtest/gtest.h>

#include <cmath>
#include <exception>
#include <limits>
#include <ostream>
#include <regex>
#include <stdexcept>
#include <string>

#include "daectl/core/constrained_model.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/sim/closed_loop.hpp"

namespace {

using daectl::ControlStatus;
using daectl::Vector;
using daectl::sim::ConsistencyError;
using daectl::sim::ControllerMode;
using daectl::sim::LoopSettings;
using daectl::sim::RestartPolicy;
using daectl::sim::SimulationError;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTs = 1e-2;

/// The member that returns NaN (kRankLoss: the constraint Jacobian returns a zero row instead).
enum class Member {
  kNone,
  kMassMatrix,
  kBiasForces,
  kInputMatrix,
  kConstraints,
  kConstraintJacobian,
  kConstraintBias,
  kConstraintTimeDerivative,
  kConstraintForceMatrix,
  kProjectPositions,
  kProjectVelocities,
  kRankLoss,
};

/// Sets entry (0, 0) of `value` to NaN when `active`: one bad entry, as a user's bug makes.
template <class Value>
Value poisoned(bool active, Value value) {
  if (active) value(0, 0) = typename Value::Scalar(kNaN);
  return value;
}

/// A point mass on a circle (tests/models/point_on_circle.hpp) whose `member` returns NaN where
/// y < `nan_below_y` (+inf: everywhere, i.e. from the start; −0.1 m: on its way down, released
/// at rest from (R, 0)). `kFull`: castable (AutoDiff iteration matrix) and with every optional
/// member (W = G, its own projections); otherwise plain double with the required members only
/// (finite-difference iteration matrix, Gauss–Newton projections).
template <bool kFull, class ScalarType = double>
struct FaultyPoint {
  using Scalar = ScalarType;
  static constexpr int kNumCoordinates = 2, kNumConstraints = 1, kNumInputs = 2;
  using Q = Vector<Scalar, 2>;
  double mass = 0.7, radius = 0.4, gravity = 9.81, damping = 0.2;
  Member member = Member::kNone;
  double nan_below_y = -kInf;

  [[nodiscard]] bool hit(Member which, const Q& q) const { return which == member && daectl::scalar_value(q(1)) < nan_below_y; }

  daectl::Matrix<Scalar, 2, 2> mass_matrix(const Q& q) const {
    return poisoned(hit(Member::kMassMatrix, q), daectl::Matrix<Scalar, 2, 2>(daectl::Matrix<Scalar, 2, 2>::Identity() * Scalar(mass)));
  }
  Q bias_forces(const Q& q, const Q& v) const {
    return poisoned(hit(Member::kBiasForces, q), Q(Scalar(damping) * v(0), Scalar(damping) * v(1) + Scalar(mass * gravity)));
  }
  daectl::Matrix<Scalar, 2, 2> input_matrix(const Q& q) const {
    return poisoned(hit(Member::kInputMatrix, q), daectl::Matrix<Scalar, 2, 2>(daectl::Matrix<Scalar, 2, 2>::Identity()));
  }
  Vector<Scalar, 1> constraints(const Q& q) const {
    return poisoned(hit(Member::kConstraints, q), Vector<Scalar, 1>(Scalar(0.5) * (q.squaredNorm() - Scalar(radius * radius))));
  }
  daectl::Matrix<Scalar, 1, 2> constraint_jacobian(const Q& q) const {
    daectl::Matrix<Scalar, 1, 2> g = q.transpose();
    if (hit(Member::kRankLoss, q)) g.setZero();
    return poisoned(hit(Member::kConstraintJacobian, q), g);
  }
  Vector<Scalar, 1> constraint_bias(const Q& q, const Q& v) const {
    return poisoned(hit(Member::kConstraintBias, q), Vector<Scalar, 1>(v.squaredNorm()));
  }
  daectl::Matrix<Scalar, 1, 2> constraint_force_matrix(const Q& q) const
    requires kFull
  {
    return poisoned(hit(Member::kConstraintForceMatrix, q), daectl::Matrix<Scalar, 1, 2>(q.transpose()));
  }
  Q project_positions(const Q& q) const
    requires kFull
  {
    return poisoned(hit(Member::kProjectPositions, q), Q(q * Scalar(radius) / q.norm()));
  }
  Q project_velocities(const Q& q, const Q& v) const
    requires kFull
  {
    return poisoned(hit(Member::kProjectVelocities, q), Q(v - q * (q.dot(v) / q.squaredNorm())));
  }
  template <class T>
    requires kFull
  FaultyPoint<kFull, T> cast() const {
    return FaultyPoint<kFull, T>{mass, radius, gravity, damping, member, nan_below_y};
  }
};
static_assert(daectl::check_constrained_model<FaultyPoint<true>>());
static_assert(daectl::check_constrained_model<FaultyPoint<false>>());
static_assert(daectl::HasConstraintForceMatrix<FaultyPoint<true>> && daectl::HasPositionProjection<FaultyPoint<true>> &&
              daectl::HasVelocityProjection<FaultyPoint<true>>);
static_assert(!daectl::HasConstraintForceMatrix<FaultyPoint<false>> && !daectl::HasPositionProjection<FaultyPoint<false>> &&
              !daectl::HasVelocityProjection<FaultyPoint<false>>);
static_assert(!daectl::CastableModel<FaultyPoint<false>, Eigen::AutoDiffScalar<Vector<double, 2>>>);

/// The pendulum on a driven pivot (tests/models/driven_pendulum.hpp: g(q, t), ∂g/∂t, the
/// rheonomic bias, here also a time-dependent force h(q, v, t) = 0) whose `member` returns NaN
/// from t = `nan_from` on: the time-dependent forms of the members.
template <class ScalarType = double>
struct FaultyDriven {
  using Scalar = ScalarType;
  static constexpr int kNumCoordinates = 2, kNumConstraints = 1, kNumInputs = 2;
  using Q = Vector<Scalar, 2>;
  double mass = 0.5, length = 0.3, radius = 0.2, omega = 5.0;
  Member member = Member::kNone;
  double nan_from = kInf;

  [[nodiscard]] bool hit(Member which, double t) const { return which == member && t >= nan_from; }
  [[nodiscard]] Q pivot(double t) const { return Q(Scalar(radius * std::cos(omega * t)), Scalar(radius * std::sin(omega * t))); }
  [[nodiscard]] Q pivot_velocity(double t) const {
    return Q(Scalar(-radius * omega * std::sin(omega * t)), Scalar(radius * omega * std::cos(omega * t)));
  }

  daectl::Matrix<Scalar, 2, 2> mass_matrix(const Q&) const { return daectl::Matrix<Scalar, 2, 2>::Identity() * Scalar(mass); }
  Q bias_forces(const Q&, const Q&, double t) const { return poisoned(hit(Member::kBiasForces, t), Q(Q::Zero())); }
  daectl::Matrix<Scalar, 2, 2> input_matrix(const Q&) const { return daectl::Matrix<Scalar, 2, 2>::Identity(); }
  Vector<Scalar, 1> constraints(const Q& q, double t) const {
    return poisoned(hit(Member::kConstraints, t),
                    Vector<Scalar, 1>(Scalar(0.5) * ((q - pivot(t)).squaredNorm() - Scalar(length * length))));
  }
  daectl::Matrix<Scalar, 1, 2> constraint_jacobian(const Q& q, double t) const {
    return poisoned(hit(Member::kConstraintJacobian, t), daectl::Matrix<Scalar, 1, 2>((q - pivot(t)).transpose()));
  }
  Vector<Scalar, 1> constraint_time_derivative(const Q& q, double t) const {
    return poisoned(hit(Member::kConstraintTimeDerivative, t), Vector<Scalar, 1>(-(q - pivot(t)).dot(pivot_velocity(t))));
  }
  Vector<Scalar, 1> constraint_bias(const Q& q, const Q& v, double t) const {
    const Q r = q - pivot(t), w = v - pivot_velocity(t);
    return poisoned(hit(Member::kConstraintBias, t),
                    Vector<Scalar, 1>(w.squaredNorm() + Scalar(omega * omega) * r.dot(pivot(t))));
  }
  template <class T>
  FaultyDriven<T> cast() const {
    return FaultyDriven<T>{mass, length, radius, omega, member, nan_from};
  }
  /// On the exact solution (the mass on the circle of radius R + L in phase with the pivot).
  [[nodiscard]] Eigen::Vector2d start_position() const { return Eigen::Vector2d((radius + length), 0.0); }
  [[nodiscard]] Eigen::Vector2d start_velocity() const { return Eigen::Vector2d(0.0, (radius + length) * omega); }
};
static_assert(daectl::check_constrained_model<FaultyDriven<>>());
static_assert(daectl::kHasTimeDependentConstraints<FaultyDriven<>> && daectl::HasTimeDependentForces<FaultyDriven<>>);

using Measurement = daectl::PlantMeasurement<2, 1>;

/// PI on the angle φ = atan2(y, x) towards φ_d(t) = sin t (tests/sim/test_closed_loop.cpp's
/// AnglePi) scaled by `gain` (0: no input at all, the passive mechanism), with faults from the
/// given times on: a NaN in u1, a non-kOk status, a NaN state rate (continuous), a NaN state
/// left by advance_state with status ok (sampled).
struct FaultyPi {
  static constexpr int kNumStates = 1;
  using State = Vector<double, 1>;
  double gain = 1.0;
  double nan_u_from = kInf, status_from = kInf, nan_rate_from = kInf, nan_state_from = kInf;

  static double angle(const Measurement& y) { return std::atan2(y.q(1), y.q(0)); }
  State initial_state(double, const Measurement&) const { return State::Zero(); }
  daectl::ControlOutput<2> compute(double t, const Measurement& y, const State& x) const noexcept {
    const double phi = angle(y);
    const double rate = (y.q(0) * y.v(1) - y.q(1) * y.v(0)) / y.q.squaredNorm();
    const Eigen::Vector2d tangent(-std::sin(phi), std::cos(phi));
    daectl::ControlOutput<2> out;
    out.u = gain * ((4.0 * (std::sin(t) - phi) + 1.5 * (std::cos(t) - rate) + 2.0 * x(0)) * tangent +
                    Eigen::Vector2d(0.0, 0.7 * 9.81));
    if (t >= nan_u_from) out.u(1) = kNaN;
    if (t >= status_from) out.status = ControlStatus::kSingularConfiguration;
    return out;
  }
  ControlStatus advance_state(double t, double ts, const Measurement& y, State& x) const noexcept {
    x(0) += ts * (std::sin(t) - angle(y));
    if (t >= nan_state_from) x(0) = kNaN;
    return ControlStatus::kOk;
  }
  State state_derivative(double t, const Measurement& y, const State&) const noexcept {
    return State(t >= nan_rate_from ? kNaN : std::sin(t) - angle(y));
  }
};
static_assert(daectl::ContinuousController<FaultyPi, 2, 1, 2>);

LoopSettings settings(ControllerMode mode, RestartPolicy policy, double duration = 1.0) {
  LoopSettings s;
  s.duration = duration;
  s.sample_period = kTs;
  s.mode = mode;
  s.restart = policy;
  s.ida.relative_tolerance = 1e-8;
  return s;
}

/// The time named in "<member> returned (…) at t = <time> s" (NaN when there is none).
double named_time(const std::string& what, const std::string& member) {
  std::smatch m;
  const std::regex re(std::regex_replace(member, std::regex(R"([()\[\]])"), R"(\$&)") +
                      R"( returned \([^)]*nan[^)]*\) at t = ([-+0-9.e]+) s)");
  return std::regex_search(what, m, re) ? std::stod(m[1].str()) : kNaN;
}

/// The first sample time at which the unfaulted point, released at rest from (R, 0), is below
/// y = −0.1 m: the faults of the mid-run cases begin in the sample period that ends there.
double crossing_time() {
  static const double t = [] {
    double found = kNaN;
    FaultyPoint<true> plant;
    FaultyPi passive;
    passive.gain = 0.0;
    (void)daectl::sim::simulate(plant, passive, Vector<double, 2>(0.4, 0.0), Vector<double, 2>::Zero(), {},
                                settings(ControllerMode::kSampled, RestartPolicy::kShiftHistory), [&](const auto& s) {
                                  if (std::isnan(found) && s.q(1) < -0.1) found = s.t;
                                });
    return found;
  }();
  return t;
}

enum class Variant { kFull, kPlainDouble, kRheonomic };
enum class Onset { kStart, kMidRun };

struct ModelFault {
  const char* name;
  Variant variant;
  Member member;
  Onset onset;
  RestartPolicy policy;
  ControllerMode mode;
  const char* named;  ///< how the message must name the member
};
std::ostream& operator<<(std::ostream& os, const ModelFault& f) { return os << f.name; }

/// Runs the case; returns the message and the error's time (or fails the test).
template <class Plant>
void expect_named_fault(const ModelFault& f, const Plant& plant, const Eigen::Vector2d& q0, const Eigen::Vector2d& v0,
                        double window_begin, double window_end) {
  FaultyPi passive;
  passive.gain = 0.0;
  std::string what;
  double error_time = kNaN;
  bool consistency = false;
  try {
    (void)daectl::sim::simulate(plant, passive, q0, v0, {}, settings(f.mode, f.policy), [](const auto&) {});
    FAIL() << f.name << ": the NaN went unnoticed";
  } catch (const SimulationError& e) {
    what = e.what();
    error_time = e.time();
  } catch (const ConsistencyError& e) {
    what = e.what();
    consistency = true;
  }
  SCOPED_TRACE(what);
  const double t_named = named_time(what, f.named);
  ASSERT_FALSE(std::isnan(t_named)) << "the message does not name " << f.named << " with the NaN it returned and the time";
  EXPECT_GE(t_named, window_begin);
  EXPECT_LE(t_named, window_end);
  EXPECT_EQ(what.find("singular"), std::string::npos) << "a NaN is not a singular matrix";
  if (consistency) {
    EXPECT_EQ(f.onset, Onset::kStart) << "a failure after the start must be a SimulationError";
  } else {
    EXPECT_GE(error_time, window_begin - kTs);
    EXPECT_LE(error_time, window_end);
  }
}

class ModelFaults : public ::testing::TestWithParam<ModelFault> {};

TEST_P(ModelFaults, NanIsNamedWithTheMemberAndTheTime) {
  const ModelFault& f = GetParam();
  if (f.variant == Variant::kRheonomic) {
    FaultyDriven<> plant;
    plant.member = f.member;
    plant.nan_from = f.onset == Onset::kStart ? 0.0 : 0.305;  // inside the period [0.30, 0.31]
    const double begin = f.onset == Onset::kStart ? 0.0 : 0.305;
    const double end = f.onset == Onset::kStart ? kTs : 0.31;
    expect_named_fault(f, plant, plant.start_position(), plant.start_velocity(), begin, end);
    return;
  }
  const double t_cross = crossing_time();
  ASSERT_GT(t_cross, 5 * kTs);
  ASSERT_LT(t_cross, 0.5);
  const double y_fault = f.onset == Onset::kStart ? kInf : -0.1;
  // Mid-run: the point passes y = −0.1 m inside the period that ends at t_cross (IDA may try a
  // predicted state there one period earlier); a sampled-only path meets it at t_cross.
  const double begin = f.onset == Onset::kStart ? 0.0 : t_cross - 2 * kTs;
  const double end = f.onset == Onset::kStart ? kTs : t_cross;
  if (f.variant == Variant::kFull) {
    FaultyPoint<true> plant;
    plant.member = f.member;
    plant.nan_below_y = y_fault;
    expect_named_fault(f, plant, Eigen::Vector2d(0.4, 0.0), Eigen::Vector2d::Zero(), begin, end);
  } else {
    FaultyPoint<false> plant;
    plant.member = f.member;
    plant.nan_below_y = y_fault;
    expect_named_fault(f, plant, Eigen::Vector2d(0.4, 0.0), Eigen::Vector2d::Zero(), begin, end);
  }
}

constexpr auto kShift = RestartPolicy::kShiftHistory;
constexpr auto kReinit = RestartPolicy::kReinitialize;
constexpr auto kSampled = ControllerMode::kSampled;
constexpr auto kContinuous = ControllerMode::kContinuous;
using enum Member;

const ModelFault kModelFaults[] = {
    // At the start: the consistent initial state (projections, KKT system) meets the NaN.
    {"Start_MassMatrix", Variant::kFull, kMassMatrix, Onset::kStart, kShift, kSampled, "mass_matrix(q)"},
    {"Start_BiasForces", Variant::kPlainDouble, kBiasForces, Onset::kStart, kShift, kSampled, "bias_forces(q, v)"},
    {"Start_InputMatrix", Variant::kFull, kInputMatrix, Onset::kStart, kShift, kSampled, "input_matrix(q)"},
    {"Start_Constraints_GaussNewton", Variant::kPlainDouble, kConstraints, Onset::kStart, kShift, kSampled, "constraints(q)"},
    {"Start_Constraints_OwnProjection", Variant::kFull, kConstraints, Onset::kStart, kShift, kSampled, "constraints(q)"},
    {"Start_ConstraintJacobian", Variant::kPlainDouble, kConstraintJacobian, Onset::kStart, kShift, kSampled,
     "constraint_jacobian(q)"},
    {"Start_ConstraintBias", Variant::kPlainDouble, kConstraintBias, Onset::kStart, kShift, kSampled, "constraint_bias(q, v)"},
    {"Start_ConstraintForceMatrix", Variant::kFull, kConstraintForceMatrix, Onset::kStart, kShift, kSampled,
     "constraint_force_matrix(q)"},
    {"Start_ProjectPositions", Variant::kFull, kProjectPositions, Onset::kStart, kShift, kSampled, "project_positions(q)"},
    {"Start_ProjectVelocities", Variant::kFull, kProjectVelocities, Onset::kStart, kShift, kSampled, "project_velocities(q, v)"},
    {"Start_ConstraintTimeDerivative", Variant::kRheonomic, kConstraintTimeDerivative, Onset::kStart, kShift, kSampled,
     "constraint_time_derivative(q, t)"},
    {"Start_RheonomicConstraintBias", Variant::kRheonomic, kConstraintBias, Onset::kStart, kShift, kSampled,
     "constraint_bias(q, v, t)"},
    // In the middle of a run: the residual (IDA, both iteration matrices).
    {"MidRun_MassMatrix_AutoDiff", Variant::kFull, kMassMatrix, Onset::kMidRun, kShift, kSampled, "mass_matrix(q)"},
    {"MidRun_MassMatrix_FiniteDifferences", Variant::kPlainDouble, kMassMatrix, Onset::kMidRun, kShift, kSampled,
     "mass_matrix(q)"},
    {"MidRun_BiasForces", Variant::kPlainDouble, kBiasForces, Onset::kMidRun, kShift, kSampled, "bias_forces(q, v)"},
    {"MidRun_BiasForces_Continuous", Variant::kFull, kBiasForces, Onset::kMidRun, kShift, kContinuous, "bias_forces(q, v)"},
    {"MidRun_InputMatrix", Variant::kFull, kInputMatrix, Onset::kMidRun, kShift, kSampled, "input_matrix(q)"},
    {"MidRun_Constraints", Variant::kFull, kConstraints, Onset::kMidRun, kShift, kSampled, "constraints(q)"},
    {"MidRun_ConstraintJacobian", Variant::kPlainDouble, kConstraintJacobian, Onset::kMidRun, kShift, kSampled,
     "constraint_jacobian(q)"},
    {"MidRun_ConstraintForceMatrix", Variant::kFull, kConstraintForceMatrix, Onset::kMidRun, kShift, kSampled,
     "constraint_force_matrix(q)"},
    {"MidRun_RheonomicBiasForces", Variant::kRheonomic, kBiasForces, Onset::kMidRun, kShift, kSampled, "bias_forces(q, v, t)"},
    {"MidRun_ConstraintTimeDerivative", Variant::kRheonomic, kConstraintTimeDerivative, Onset::kMidRun, kShift, kSampled,
     "constraint_time_derivative(q, t)"},
    // … only at the samples: the history shift across the input jump and the re-initialization.
    {"MidRun_ConstraintBias_HistoryShift", Variant::kPlainDouble, kConstraintBias, Onset::kMidRun, kShift, kSampled,
     "constraint_bias(q, v)"},
    {"MidRun_ConstraintBias_Reinitialize", Variant::kFull, kConstraintBias, Onset::kMidRun, kReinit, kSampled,
     "constraint_bias(q, v)"},
    {"MidRun_RheonomicConstraintBias_HistoryShift", Variant::kRheonomic, kConstraintBias, Onset::kMidRun, kShift, kSampled,
     "constraint_bias(q, v, t)"},
    {"MidRun_ProjectPositions_Reinitialize", Variant::kFull, kProjectPositions, Onset::kMidRun, kReinit, kSampled,
     "project_positions(q)"},
    {"MidRun_ProjectVelocities_Reinitialize", Variant::kFull, kProjectVelocities, Onset::kMidRun, kReinit, kSampled,
     "project_velocities(q, v)"},
};

INSTANTIATE_TEST_SUITE_P(EveryMember, ModelFaults, ::testing::ValuesIn(kModelFaults),
                         [](const auto& info) { return std::string(info.param.name); });

// ---- the constraint Jacobian loses rank mid-run -------------------------------------------------

TEST(FaultInjection, ConstraintJacobianLosingRankMidRunIsNamedWithTheTime) {
  const double t_cross = crossing_time();
  for (const RestartPolicy policy : {kShift, kReinit}) {
    SCOPED_TRACE(std::string(daectl::sim::to_string(policy)));
    FaultyPoint<true> plant;
    plant.member = kRankLoss;
    plant.nan_below_y = -0.1;
    FaultyPi passive;
    passive.gain = 0.0;
    try {
      (void)daectl::sim::simulate(plant, passive, Eigen::Vector2d(0.4, 0.0), Eigen::Vector2d::Zero(), {},
                                  settings(kSampled, policy), [](const auto&) {});
      FAIL() << "a zero constraint Jacobian went through";
    } catch (const SimulationError& e) {
      const std::string what = e.what();
      EXPECT_GE(e.time(), t_cross - 2 * kTs) << what;
      EXPECT_LE(e.time(), t_cross) << what;
      EXPECT_NE(what.find("the constraint Jacobian has rank 0 of 1"), std::string::npos) << what;
      EXPECT_TRUE(std::regex_search(what, std::regex("at t = [0-9.e-]+ s"))) << what;
    }
  }
}

// ---- the controller -----------------------------------------------------------------------------

struct ControllerFault {
  const char* name;
  ControllerMode mode;
  FaultyPi controller;
  double fault_time;
  const char* expect;  ///< regex the message must match
};
std::ostream& operator<<(std::ostream& os, const ControllerFault& f) { return os << f.name; }

FaultyPi with(double FaultyPi::*fault, double t) {
  FaultyPi c;
  c.*fault = t;
  return c;
}

class ControllerFaults : public ::testing::TestWithParam<ControllerFault> {};

TEST_P(ControllerFaults, FailureIsNamedWithTheTimeAndTheReason) {
  const ControllerFault& f = GetParam();
  FaultyPoint<true> plant;
  try {
    (void)daectl::sim::simulate(plant, f.controller, Eigen::Vector2d(0.4, 0.0), Eigen::Vector2d::Zero(), {},
                                settings(f.mode, kShift), [](const auto&) {});
    FAIL() << f.name << ": the fault went unnoticed";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_TRUE(std::regex_search(what, std::regex(f.expect))) << what;
    // Sampled: the sample where compute ran; continuous: inside the period the law ran in.
    if (f.mode == kSampled) {
      EXPECT_NEAR(e.time(), f.fault_time, 1e-12) << what;
    } else {
      EXPECT_GE(e.time(), f.fault_time - kTs) << what;
      EXPECT_LE(e.time(), f.fault_time + kTs) << what;
    }
  }
}

const ControllerFault kControllerFaults[] = {
    // Sampled: u_k is checked before it reaches the plant (0.305 → the sample at 0.31 s).
    {"Sampled_NanInput", kSampled, with(&FaultyPi::nan_u_from, 0.305), 0.31,
     R"(controller failed at t = 0\.31 s: compute returned status ok but a non-finite input u = \([^,]+, -?nan\) at q = )"},
    // advance_state left a NaN state with status ok: caught where it was made, not one sample later.
    {"Sampled_NanStateWithStatusOk", kSampled, with(&FaultyPi::nan_state_from, 0.305), 0.31,
     R"(controller failed at t = 0\.31 s: advance_state returned status ok but a non-finite state x = \(-?nan\) at q = )"},
    // Continuous: the law runs inside the residual.
    {"Continuous_NanInput", kContinuous, with(&FaultyPi::nan_u_from, 0.305), 0.305,
     R"(the input u \(the controller's output\) returned \([^,]+, -?nan\) at t = 0\.3(0[5-9]|1)[0-9]* s)"},
    {"Continuous_Status", kContinuous, with(&FaultyPi::status_from, 0.305), 0.305,
     R"(last residual failure at t = 0\.3(0[5-9]|1)[0-9]* s: controller reports singular configuration)"},
    {"Continuous_NanStateRate", kContinuous, with(&FaultyPi::nan_rate_from, 0.305), 0.305,
     R"(the controller's state_derivative\(t, y, x\) returned \(-?nan\) at t = 0\.3(0[5-9]|1)[0-9]* s)"},
};

INSTANTIATE_TEST_SUITE_P(SampledAndContinuous, ControllerFaults, ::testing::ValuesIn(kControllerFaults),
                         [](const auto& info) { return std::string(info.param.name); });

// ---- the observer -------------------------------------------------------------------------------

TEST(FaultInjection, ObserverExceptionIsNamedWithTheTimeAndKeptNested) {
  FaultyPoint<true> plant;
  daectl::sim::ClosedLoop<FaultyPoint<true>, FaultyPi> loop(plant, FaultyPi{}, settings(kSampled, kShift));
  loop.initialize(Eigen::Vector2d(0.4, 0.0), Eigen::Vector2d::Zero());
  try {
    (void)loop.run([](const auto& s) {
      if (s.t >= 0.5) throw std::runtime_error("writing 'run.csv.partial' failed: File too large");
    });
    FAIL() << "the observer's exception was lost";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NEAR(e.time(), 0.5, 1e-12);
    EXPECT_NE(what.find("the observer failed at t = 0.5 s (sample 50): writing 'run.csv.partial' failed: File too large"),
              std::string::npos)
        << what;
    try {
      std::rethrow_if_nested(e);
      FAIL() << "the observer's own exception is not nested";
    } catch (const std::runtime_error& inner) {
      EXPECT_STREQ(inner.what(), "writing 'run.csv.partial' failed: File too large");
    }
  }
  // As after any SimulationError, the loop does not go on from a sample nobody recorded.
  try {
    loop.step();
    FAIL() << "the loop went on after its observer failed";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("failed at t = 0.5 s"), std::string::npos) << e.what();
  }
}

TEST(FaultInjection, ObserverThrowingSomethingElseIsNamedToo) {
  FaultyPoint<true> plant;
  try {
    (void)daectl::sim::simulate(plant, FaultyPi{}, Eigen::Vector2d(0.4, 0.0), Eigen::Vector2d::Zero(), {},
                                settings(kSampled, kShift), [](const auto& s) {
                                  if (s.index == 7) throw 42;  // not a std::exception
                                });
    FAIL() << "the observer's exception was lost";
  } catch (const SimulationError& e) {
    EXPECT_NEAR(e.time(), 0.07, 1e-12);
    EXPECT_NE(std::string(e.what()).find("the observer failed at t = 0.07 s (sample 7): an exception not derived from std::exception"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
