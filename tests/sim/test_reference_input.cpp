// References as inputs: the loop evaluates the generator once per sample and hands that sample
// to the controller and to the observer; a law following a generator repeats, bit for bit, the
// same law with the reference written into it; an unavailable reference stops the loop with the
// time and the generator's reason.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "daectl/core/bound_reference.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "tests/models/point_on_circle.hpp"
#include "tests/support/loop_settings.hpp"

namespace {

using daectl::ControlStatus;
using daectl::KinematicStatus;
using daectl::Vector;
using daectl::sim::ClosedLoop;
using daectl::sim::ControllerMode;
using daectl::sim::LoopSettings;
using daectl::sim::SimulationError;
using Point = daectl_test_models::PointOnCircle<true>;
using Measurement = daectl::PlantMeasurement<2, 1>;

/// One sample of an angle reference φ_d, φ̇_d [rad, rad/s].
struct AngleReference {
  double angle = 0.0;
  double rate = 0.0;
};

double angle_of(const Measurement& y) { return std::atan2(y.q(1), y.q(0)); }
double rate_of(const Measurement& y) { return (y.q(0) * y.v(1) - y.q(1) * y.v(0)) / y.q.squaredNorm(); }

/// The PI law on the angle with a gravity feed-forward, following any `AngleReference`; the
/// integral of the error is its state. It exposes the reference and error it used.
struct AnglePiTracking {
  using Reference = AngleReference;
  static constexpr int kNumStates = 1;
  using State = Vector<double, 1>;
  double kp = 4.0, kd = 1.5, ki = 2.0, weight = 0.7 * 9.81;

  State initial_state(double, const Measurement&, const Reference&) const { return State::Zero(); }
  daectl::ControlOutputWithTerms<2, 1> compute(double, const Measurement& y, const State& x,
                                               const Reference& r) const noexcept {
    const double phi = angle_of(y);
    const Eigen::Vector2d tangent(-std::sin(phi), std::cos(phi));
    daectl::ControlOutputWithTerms<2, 1> out;
    out.reference(0) = r.angle;
    out.error(0) = r.angle - phi;
    out.u = (kp * (r.angle - phi) + kd * (r.rate - rate_of(y)) + ki * x(0)) * tangent + Eigen::Vector2d(0.0, weight);
    return out;
  }
  ControlStatus advance_state(double, double ts, const Measurement& y, State& x, const Reference& r) const noexcept {
    x(0) += ts * (r.angle - angle_of(y));
    return ControlStatus::kOk;
  }
  State state_derivative(double, const Measurement& y, const State&, const Reference& r) const noexcept {
    return State(r.angle - angle_of(y));
  }
};

/// The same law with φ_d(t) = sin t written into it (no reference input).
struct AnglePiWelded {
  static constexpr int kNumStates = 1;
  using State = Vector<double, 1>;
  AnglePiTracking law;
  State initial_state(double, const Measurement&) const { return State::Zero(); }
  daectl::ControlOutputWithTerms<2, 1> compute(double t, const Measurement& y, const State& x) const noexcept {
    return law.compute(t, y, x, {std::sin(t), std::cos(t)});
  }
  ControlStatus advance_state(double t, double ts, const Measurement& y, State& x) const noexcept {
    return law.advance_state(t, ts, y, x, {std::sin(t), std::cos(t)});
  }
  State state_derivative(double t, const Measurement& y, const State& x) const noexcept {
    return law.state_derivative(t, y, x, {std::sin(t), std::cos(t)});
  }
};

/// φ_d(t) = sin t: the closed-form generator form, which cannot fail. Each copy counts its own
/// evaluations (the loop's copy is `ClosedLoop::reference_generator()`).
struct SineAngle {
  mutable long evaluations = 0;
  AngleReference evaluate(double t) const noexcept {
    ++evaluations;
    return {std::sin(t), std::cos(t)};
  }
};

/// φ_d(t) = sin t up to `limit`, unreachable after it: the generator form that can fail.
struct SineAngleUntil {
  double limit = 1.0;
  KinematicStatus evaluate(double t, AngleReference& out) const noexcept {
    if (t > limit) return KinematicStatus::kUnreachable;
    out = {std::sin(t), std::cos(t)};
    return KinematicStatus::kOk;
  }
  std::string describe_failure(double t) const {
    return "phi_d is defined up to " + std::to_string(limit) + " s, asked at " + std::to_string(t) + " s";
  }
};

static_assert(daectl::FollowsReference<AnglePiTracking>);
static_assert(!daectl::FollowsReference<AnglePiWelded>);
static_assert(daectl::ReferenceGenerator<SineAngle, AngleReference>);
static_assert(daectl::ReferenceGenerator<SineAngleUntil, AngleReference>);
static_assert(!daectl::ReferenceGenerator<SineAngle, Eigen::Vector3d>);
static_assert(daectl::SampledController<AnglePiTracking, 2, 1, 2>);
static_assert(daectl::ContinuousController<AnglePiTracking, 2, 1, 2>);
static_assert(daectl::ContinuousController<daectl::BoundReference<AnglePiTracking, SineAngle>, 2, 1, 2>);

using daectl::testing::settings_for;  // 2 s at Ts = 10 ms, rtol 1e-8, recorded (tests/support/loop_settings.hpp)

const Eigen::Vector2d kQ0(0.4, 0.0);  // on the circle of radius 0.4 m
const Eigen::Vector2d kV0(0.0, 0.0);

class ReferenceInput : public ::testing::TestWithParam<ControllerMode> {};

TEST_P(ReferenceInput, ALawFollowingAGeneratorRepeatsTheLawWithTheReferenceWrittenIn) {
  ClosedLoop welded(Point{}, AnglePiWelded{}, settings_for(GetParam()));
  welded.initialize(kQ0, kV0);
  const auto expected = welded.run([](const auto&) {});

  ClosedLoop tracking(Point{}, AnglePiTracking{}, SineAngle{}, settings_for(GetParam()));
  tracking.initialize(kQ0, kV0);
  const auto got = tracking.run([](const auto&) {});

  ClosedLoop bound(Point{}, daectl::bind_reference(AnglePiTracking{}, SineAngle{}), settings_for(GetParam()));
  bound.initialize(kQ0, kV0);
  const auto got_bound = bound.run([](const auto&) {});

  ASSERT_EQ(got.trajectory.size(), expected.trajectory.size());
  EXPECT_TRUE(got.trajectory.q == expected.trajectory.q);
  EXPECT_TRUE(got.trajectory.u == expected.trajectory.u);
  EXPECT_TRUE(got.trajectory.error == expected.trajectory.error);
  EXPECT_TRUE(got_bound.trajectory.q == expected.trajectory.q);
  EXPECT_TRUE(got_bound.trajectory.u == expected.trajectory.u);
}

TEST_P(ReferenceInput, TheObserverSeesTheReferenceTheControllerUsed) {
  ClosedLoop loop(Point{}, AnglePiTracking{}, SineAngle{}, settings_for(GetParam()));
  loop.initialize(kQ0, kV0);
  long shown = 0;
  loop.run([&](const auto& s) {
    ++shown;
    EXPECT_EQ(s.reference.angle, std::sin(s.t)) << "t = " << s.t;
    EXPECT_EQ(s.reference.rate, std::cos(s.t)) << "t = " << s.t;
    EXPECT_EQ(s.control.reference(0), s.reference.angle);  // the value compute was handed
    EXPECT_EQ(s.control.error(0), s.reference.angle - angle_of({s.q, s.v, s.lambda}));
    EXPECT_TRUE(s.control.u == s.u);
  });
  EXPECT_EQ(shown, loop.num_samples() + 1);
}

TEST_P(ReferenceInput, TheLoopEvaluatesTheGeneratorOncePerSample) {
  // Counted: the evaluations of the loop's own generator, whose sample the controller's initial
  // state, u_k, advance_state and the observer share. Sampled, these are all of them. Continuous,
  // the law also runs inside the residual with its own copy of the generator (BoundReference),
  // evaluated at every residual evaluation of IDA; that copy's evaluations are not counted here.
  ClosedLoop loop(Point{}, AnglePiTracking{}, SineAngle{}, settings_for(GetParam()));
  loop.initialize(kQ0, kV0);
  EXPECT_EQ(loop.reference_generator().evaluations, 1);  // sample 0: initial state and u_0
  loop.step();
  EXPECT_EQ(loop.reference_generator().evaluations, 2);
  loop.run([](const auto&) {});
  EXPECT_EQ(loop.reference_generator().evaluations, loop.num_samples() + 1);
}

TEST_P(ReferenceInput, AnUnavailableReferenceStopsTheLoopWithTheTimeAndTheGeneratorsReason) {
  ClosedLoop loop(Point{}, AnglePiTracking{}, SineAngleUntil{0.5}, settings_for(GetParam()));
  loop.initialize(kQ0, kV0);
  try {
    loop.run([](const auto&) {});
    FAIL() << "the loop ran past the end of the reference";
  } catch (const SimulationError& e) {
    // Sampled: the sample after 0.5 s is refused. Continuous: the law runs inside the residual,
    // so IDA stops in the step that crosses 0.5 s and the message adds the generator's reason.
    const std::string what = e.what();
    const bool sampled = GetParam() == ControllerMode::kSampled;
    EXPECT_NE(what.find(sampled ? "reference unavailable at t = 0.51 s" : "reference unavailable at t = 0.50"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("phi_d is defined up to 0.5"), std::string::npos) << what;
    if (sampled) {
      EXPECT_NEAR(e.time(), 0.51, 1e-12);
    } else {
      EXPECT_NEAR(e.time(), 0.5, 1e-6);
    }
  }
  EXPECT_THROW(loop.step(), std::logic_error);
}

TEST(ReferenceInput, AReferenceUnavailableAtTheStartIsRefusedAtInitialize) {
  ClosedLoop loop(Point{}, AnglePiTracking{}, SineAngleUntil{-1.0}, settings_for(ControllerMode::kSampled));
  EXPECT_THROW(loop.initialize(kQ0, kV0), SimulationError);
}

TEST(ReferenceInput, BindReferenceReportsAnUnavailableReferenceAsAStatus) {
  const auto bound = daectl::bind_reference(AnglePiTracking{}, SineAngleUntil{0.5});
  const Measurement y{kQ0, kV0, Vector<double, 1>::Zero()};
  Vector<double, 1> x = Vector<double, 1>::Constant(0.25);
  EXPECT_EQ(bound.compute(0.4, y, x).status, ControlStatus::kOk);
  EXPECT_EQ(bound.compute(0.6, y, x).status, ControlStatus::kReferenceUnavailable);
  EXPECT_TRUE(bound.compute(0.6, y, x).u.isZero());
  EXPECT_EQ(bound.advance_state(0.6, 0.01, y, x), ControlStatus::kReferenceUnavailable);
  EXPECT_EQ(x(0), 0.25);
  EXPECT_NE(bound.describe_failure(0.6, y, x).find("defined up to 0.5"), std::string::npos);
  EXPECT_THROW((void)bound.initial_state(0.6, y), std::domain_error);
}

INSTANTIATE_TEST_SUITE_P(Modes, ReferenceInput,
                         ::testing::Values(ControllerMode::kSampled, ControllerMode::kContinuous),
                         [](const auto& info) {
                           return info.param == ControllerMode::kSampled ? std::string("Sampled")
                                                                         : std::string("Continuous");
                         });

}  // namespace
