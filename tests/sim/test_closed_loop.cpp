// ClosedLoop: a loop object that is initialized, advanced to a time, watched and stopped; run
// in pieces it repeats one run bit for bit, and a failure stops it for good with the time.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "daectl/sim/closed_loop.hpp"
#include "tests/models/point_on_circle.hpp"
#include "tests/support/loop_settings.hpp"

namespace {

using daectl::ControlStatus;
using daectl::Vector;
using daectl::sim::ClosedLoop;
using daectl::sim::ControllerMode;
using daectl::sim::LoopResult;
using daectl::sim::LoopSettings;
using daectl::sim::SimulationError;
using Point = daectl_test_models::PointOnCircle<true>;
using Measurement = daectl::PlantMeasurement<2, 1>;

constexpr double kNever = std::numeric_limits<double>::infinity();

/// PI on the angle φ = atan2(y, x) towards φ_d(t) = sin t with a rate term and a gravity
/// feed-forward; the integral of the error is its state (sampled: x += Ts e; continuous:
/// ẋ = e). `compute` reports a singular configuration from `fail_compute_at` on, and
/// `advance_state` a non-finite state from `fail_advance_at` on.
struct AnglePi {
  static constexpr int kNumStates = 1;
  using State = Vector<double, 1>;
  double kp = 4.0, kd = 1.5, ki = 2.0, weight = 0.7 * 9.81;
  double fail_compute_at = kNever, fail_advance_at = kNever;

  static double angle(const Measurement& y) { return std::atan2(y.q(1), y.q(0)); }
  State initial_state(double, const Measurement&) const { return State::Zero(); }
  daectl::ControlOutput<2> compute(double t, const Measurement& y, const State& x) const noexcept {
    const double phi = angle(y);
    const double rate = (y.q(0) * y.v(1) - y.q(1) * y.v(0)) / y.q.squaredNorm();
    const Eigen::Vector2d tangent(-std::sin(phi), std::cos(phi));
    daectl::ControlOutput<2> out;
    out.u = (kp * (std::sin(t) - phi) + kd * (std::cos(t) - rate) + ki * x(0)) * tangent + Eigen::Vector2d(0.0, weight);
    if (t >= fail_compute_at) out.status = ControlStatus::kSingularConfiguration;
    return out;
  }
  ControlStatus advance_state(double t, double ts, const Measurement& y, State& x) const noexcept {
    if (t >= fail_advance_at) return ControlStatus::kNotFinite;
    x(0) += ts * (std::sin(t) - angle(y));
    return ControlStatus::kOk;
  }
  State state_derivative(double t, const Measurement& y, const State&) const noexcept {
    return State(std::sin(t) - angle(y));
  }
};

/// A sampled-only controller (no state_derivative).
struct HoldWeight {
  static constexpr int kNumStates = 0;
  using State = Vector<double, 0>;
  State initial_state(double, const Measurement&) const { return {}; }
  daectl::ControlOutput<2> compute(double, const Measurement&, const State&) const noexcept {
    daectl::ControlOutput<2> out;
    out.u = Eigen::Vector2d(0.0, 0.7 * 9.81);
    return out;
  }
  void advance_state(double, double, const Measurement&, State&) const noexcept {}
};

using daectl::testing::settings_for;  // 2 s at Ts = 10 ms, rtol 1e-8, recorded (tests/support/loop_settings.hpp)

daectl::sim::Disturbances<2> seeded_noise() {
  daectl::sim::Disturbances<2> d;
  d.noise = daectl::WhiteNoise<2>(Eigen::Vector2d(0.05, 0.05), 7);
  return d;
}

const Eigen::Vector2d kStart(0.4, 0.0);

class ClosedLoopModes : public ::testing::TestWithParam<ControllerMode> {};

TEST_P(ClosedLoopModes, AdvancingInPiecesRepeatsOneRunBitForBit) {
  const LoopSettings s = settings_for(GetParam());
  const LoopResult whole = daectl::sim::simulate(Point{}, AnglePi{}, kStart, Eigen::Vector2d::Zero(), seeded_noise(), s,
                                                 [](const auto&) {});
  ASSERT_EQ(whole.trajectory.size(), 201);

  ClosedLoop<Point, AnglePi> loop(Point{}, AnglePi{}, s, seeded_noise());
  loop.initialize(kStart, Eigen::Vector2d::Zero());
  EXPECT_EQ(loop.sample_index(), 0);
  loop.advance_to(0.374);  // the last sample at or before 0.374 s
  EXPECT_EQ(loop.sample_index(), 37);
  EXPECT_DOUBLE_EQ(loop.time(), 0.37);
  EXPECT_TRUE(loop.sample().q == whole.trajectory.q.row(37).transpose()) << loop.sample().q.transpose();
  EXPECT_TRUE(loop.sample().u == whole.trajectory.u.row(37).transpose()) << loop.sample().u.transpose();
  loop.step();
  EXPECT_EQ(loop.sample_index(), 38);
  loop.advance_to(1.2);
  EXPECT_EQ(loop.sample_index(), 120);
  int shown = 0;
  const LoopResult rest = loop.run([&](const auto&) { ++shown; });
  EXPECT_EQ(shown, 81);  // samples 120 … 200
  EXPECT_TRUE(loop.finished());
  EXPECT_EQ(rest.samples, whole.samples);
  EXPECT_EQ(rest.ida.steps, whole.ida.steps);
  EXPECT_EQ(rest.ida.residual_evaluations, whole.ida.residual_evaluations);
  ASSERT_EQ(rest.trajectory.size(), whole.trajectory.size());
  EXPECT_TRUE(rest.trajectory.q == whole.trajectory.q);
  EXPECT_TRUE(rest.trajectory.v == whole.trajectory.v);
  EXPECT_TRUE(rest.trajectory.lambda == whole.trajectory.lambda);
  EXPECT_TRUE(rest.trajectory.u == whole.trajectory.u);
  EXPECT_DOUBLE_EQ(rest.final_time, 2.0);
  // The integral state moved: the controller's state is the loop's, not a copy left behind.
  EXPECT_NE(loop.sample().controller_state(0), 0.0);
}

INSTANTIATE_TEST_SUITE_P(SampledAndContinuous, ClosedLoopModes,
                         ::testing::Values(ControllerMode::kSampled, ControllerMode::kContinuous),
                         [](const auto& info) { return info.param == ControllerMode::kSampled ? "Sampled" : "Continuous"; });

TEST(ClosedLoop, ResultMidRunHoldsTheSamplesSoFar) {
  ClosedLoop<Point, AnglePi> loop(Point{}, AnglePi{}, settings_for(ControllerMode::kSampled));
  loop.initialize(kStart, Eigen::Vector2d::Zero());
  loop.advance_to(0.5);
  const LoopResult so_far = loop.result();
  EXPECT_EQ(so_far.samples, 50);
  EXPECT_EQ(so_far.trajectory.size(), 51);
  EXPECT_DOUBLE_EQ(so_far.trajectory.t(50), 0.5);
  EXPECT_GT(so_far.ida.steps, 0);
  EXPECT_LT(so_far.max_constraint_residual, 1e-9);
  loop.advance_to(100.0);  // past the end: stops at the final sample
  EXPECT_TRUE(loop.finished());
  EXPECT_DOUBLE_EQ(loop.time(), 2.0);
  EXPECT_EQ(loop.take_result().trajectory.size(), 201);
}

TEST(ClosedLoop, RefusesUseBeforeInitializationTwiceInitializedAndPastTheEnd) {
  ClosedLoop<Point, AnglePi> loop(Point{}, AnglePi{}, settings_for(ControllerMode::kSampled));
  EXPECT_FALSE(loop.initialized());
  EXPECT_THROW((void)loop.sample(), std::logic_error);
  EXPECT_THROW(loop.step(), std::logic_error);
  loop.initialize(kStart, Eigen::Vector2d::Zero());
  EXPECT_THROW(loop.initialize(kStart, Eigen::Vector2d::Zero()), std::logic_error);
  loop.advance_to(2.0);
  try {
    loop.step();
    FAIL() << "step() past the final time";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("final time 2 s"), std::string::npos) << e.what();
  }
}

TEST(ClosedLoop, AFailedControllerStopsTheLoopForGoodAtItsTime) {
  AnglePi controller;
  controller.fail_compute_at = 0.5;
  ClosedLoop<Point, AnglePi> loop(Point{}, controller, settings_for(ControllerMode::kSampled));
  loop.initialize(kStart, Eigen::Vector2d::Zero());
  try {
    loop.advance_to(1.0);
    FAIL() << "the controller's failure was not reported";
  } catch (const SimulationError& e) {
    EXPECT_NEAR(e.time(), 0.5, 1e-12);
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
  try {
    loop.step();
    FAIL() << "a failed loop went on";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("failed at t = 0.5 s"), std::string::npos) << e.what();
  }
}

TEST(ClosedLoop, AdvanceStateStatusIsHonoured) {
  AnglePi controller;
  controller.fail_advance_at = 0.3;
  try {
    (void)daectl::sim::simulate(Point{}, controller, kStart, Eigen::Vector2d::Zero(), {},
                                settings_for(ControllerMode::kSampled), [](const auto&) {});
    FAIL() << "advance_state's status was dropped";
  } catch (const SimulationError& e) {
    EXPECT_NEAR(e.time(), 0.3, 1e-12);
    EXPECT_NE(std::string(e.what()).find("advance_state reports"), std::string::npos) << e.what();
  }
}

TEST(ClosedLoop, ContinuousModeNeedsAStateDerivative) {
  try {
    ClosedLoop<Point, HoldWeight> loop(Point{}, HoldWeight{}, settings_for(ControllerMode::kContinuous));
    FAIL() << "a sampled-only controller was accepted in continuous mode";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("state_derivative"), std::string::npos) << e.what();
  }
}

TEST(ClosedLoop, ASampleCountBeyondOneTrillionIsRefusedNamingTheDuration) {
  // --duration 1e16 or --sample-period 1e-300 overflowed the sample count and simulated
  // nothing; now the settings are refused before anything runs.
  for (const auto& [duration, period] : {std::pair{1e16, 1e-3}, std::pair{1.0, 1e-300}}) {
    LoopSettings s = settings_for(ControllerMode::kSampled);
    s.duration = duration;
    s.sample_period = period;
    try {
      ClosedLoop loop(Point{}, HoldWeight{}, s);
      FAIL() << "duration " << duration << " s at Ts = " << period << " s was accepted";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("LoopSettings.duration = "), std::string::npos) << what;
      EXPECT_NE(what.find("at most 1e12 sample periods"), std::string::npos) << what;
    }
  }
  LoopSettings s = settings_for(ControllerMode::kSampled);
  s.duration = 1e9;  // 1e11 samples of 10 ms: allowed (and not run here)
  EXPECT_NO_THROW(s.validate());
}

}  // namespace
