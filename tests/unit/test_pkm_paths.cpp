// Task-space reference paths of the slider PKM (docs/theory/slider-pkm.md §10 circle, §11 square,
// Niu2015 Table 1): analytic derivatives against finite differences, C² continuity at every
// segment and lap boundary, peak speed and acceleration of the minimum-jerk edges, the Table 1
// test points and their times, the copied table, the SliderPm3 workspace, parameter errors.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "daectl/models/slider_pm3.hpp"
#include "daectl/trajectories/pkm_paths.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

using daectl::Vector3d;
using daectl::trajectories::kNiu2015Table1;
using daectl::trajectories::minimum_jerk;
using daectl::trajectories::minimum_jerk_inverse;
using daectl::trajectories::PaperController;
using daectl::trajectories::PaperPose;
using daectl::trajectories::PkmCircle;
using daectl::trajectories::PkmCircleParams;
using daectl::trajectories::PkmSquare;
using daectl::trajectories::PkmSquareParams;
using daectl::trajectories::TaskSample;

constexpr double kPi = std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();

static_assert(noexcept(std::declval<const PkmCircle&>().evaluate(0.0)));
static_assert(noexcept(std::declval<const PkmSquare&>().evaluate(0.0)));
// Both are closed-form generators of the PKM controllers' reference input (core/reference.hpp).
static_assert(daectl::ReferenceGenerator<PkmCircle, TaskSample>);
static_assert(daectl::ReferenceGenerator<PkmSquare, TaskSample>);

// Independent implementation of the quintic and its derivatives (the test's own reference).
double s_ref(double u) { return 10 * std::pow(u, 3) - 15 * std::pow(u, 4) + 6 * std::pow(u, 5); }
double ds_ref(double u) { return 30 * u * u - 60 * u * u * u + 30 * u * u * u * u; }
double dds_ref(double u) { return 60 * u - 180 * u * u + 120 * u * u * u; }

/// max |s''| = |s''((3 - sqrt 3)/6)| = 10/sqrt 3 (the test's own value of kMinimumJerkPeakCurvature).
const double kPeakCurvatureRef = 10.0 / std::sqrt(3.0);

/// The test's own timing rule: the shortest rest-to-rest quintic over length L whose peak speed
/// 1.875 L/T is <= v_max and whose peak acceleration (10/sqrt 3) L/T² is <= a_max.
double expected_duration(double length, double v_max, double a_max) {
  return std::max(1.875 * length / v_max, std::sqrt(kPeakCurvatureRef * length / a_max));
}

/// Segment lengths of one lap: half edge P1->P3, three edges, half edge P15->P1.
std::array<double, 5> expected_lengths(const PkmSquareParams& p) {
  return {0.5 * p.side, p.side, p.side, p.side, 0.5 * p.side};
}

std::array<double, 5> expected_durations(const PkmSquareParams& p) {
  std::array<double, 5> out{};
  const std::array<double, 5> lengths = expected_lengths(p);
  for (std::size_t j = 0; j < 5; ++j) out[j] = expected_duration(lengths[j], p.max_speed, p.max_acceleration);
  return out;
}

double expected_motion_duration(const PkmSquareParams& p) {
  double sum = 0.0;
  for (double t : expected_durations(p)) sum += t;
  return sum;
}

/// Bounds of the square's time derivatives beyond the acceleration, from the quintic:
/// |s'''| <= 60 (at u = 0, 1), |s''''| <= 360, so |jerk| <= 60 L/T³ and |snap| <= 360 L/T⁴.
struct DerivativeBounds {
  double jerk = 0.0;
  double snap = 0.0;
};

DerivativeBounds square_bounds(const PkmSquare& sq) {
  DerivativeBounds b;
  for (std::size_t j = 0; j < PkmSquare::kNumSegments; ++j) {
    const double length = (sq.waypoints()[j + 1] - sq.waypoints()[j]).norm();
    const double t = sq.segment_durations()[j];
    b.jerk = std::max(b.jerk, 60.0 * length / std::pow(t, 3));
    b.snap = std::max(b.snap, 360.0 * length / std::pow(t, 4));
  }
  return b;
}

/// Every time at which the square's piecewise definition switches (segment ends, lap ends,
/// pause ends, the start and the end of the motion).
std::vector<double> square_breakpoints(const PkmSquare& sq) {
  std::vector<double> out;
  for (int k = 0; k < sq.params().laps; ++k) {
    const double t0 = k * sq.lap_duration();
    for (double s : sq.segment_start_times()) out.push_back(t0 + s);
    out.push_back(t0 + sq.lap_duration());
  }
  out.push_back(sq.duration());
  return out;
}

bool straddles(const std::vector<double>& breaks, double t, double h) {
  return std::any_of(breaks.begin(), breaks.end(), [&](double b) { return b > t - h - 1e-12 && b < t + h + 1e-12; });
}

/// Square configurations used by several tests: the default (the acceleration bound is active on
/// every segment), a large a_max (the speed bound is active on every segment), several laps without
/// and with a pause, a smaller, slower, off-centre square (speed bound active), and a mixed one
/// (acceleration bound on the half edges, speed bound on the edges).
std::vector<PkmSquareParams> square_configurations() {
  std::vector<PkmSquareParams> out;
  out.push_back(PkmSquareParams{});
  PkmSquareParams speed_bound;
  speed_bound.max_acceleration = 10.0;
  out.push_back(speed_bound);
  PkmSquareParams laps;
  laps.laps = 3;
  out.push_back(laps);
  PkmSquareParams paused;
  paused.laps = 2;
  paused.lap_pause = 0.4;
  out.push_back(paused);
  PkmSquareParams other;
  other.side = 0.06;
  other.centre_y = 0.01;
  other.centre_z = -0.02;
  other.beta = 0.4;
  other.max_speed = 0.05;
  other.laps = 2;
  other.lap_pause = 0.25;
  out.push_back(other);
  // threshold length for the speed bound: L >= (10/sqrt 3) v_max² / (1.875² a_max) = 0.041 m here
  PkmSquareParams mixed;
  mixed.side = 0.06;
  mixed.max_speed = 0.1;
  mixed.max_acceleration = 0.4;
  mixed.laps = 2;
  out.push_back(mixed);
  return out;
}

std::string describe(const PkmSquareParams& p) {
  return "side " + std::to_string(p.side) + ", v_max " + std::to_string(p.max_speed) + ", a_max " +
         std::to_string(p.max_acceleration) + ", laps " +
         std::to_string(p.laps) + ", pause " + std::to_string(p.lap_pause);
}

// ---------------------------------------------------------------------------------------------
// Minimum-jerk profile
// ---------------------------------------------------------------------------------------------

TEST(PkmPathsMinimumJerk, ProfileMatchesTheQuinticAndItsInverseRoundTrips) {
  // s_ref sums terms up to 15 in size: its round-off is up to ~31 eps
  const double s_tol = 31 * kEps;
  for (int i = 0; i <= 1000; ++i) {
    const double u = i / 1000.0;
    const auto m = minimum_jerk(u);
    EXPECT_NEAR(m.s, s_ref(u), s_tol);
    EXPECT_NEAR(m.ds, ds_ref(u), 1e-13);
    EXPECT_NEAR(m.dds, dds_ref(u), 1e-12);
    if (i > 0 && i < 1000) {
      const double target = s_ref(u);
      const double tau = minimum_jerk_inverse(target);
      // bisection down to adjacent doubles: left with the round-off of the evaluated s (a few ulp)
      EXPECT_NEAR(minimum_jerk(tau).s, target, 8 * kEps) << u;
      EXPECT_NEAR(s_ref(tau), target, 2 * s_tol) << u;
      // the inverse is ill-conditioned where s' -> 0 (the ends): |du| <= |ds| / s'(u)
      EXPECT_NEAR(tau, u, 2 * s_tol / ds_ref(u) + 1e-15) << u;
    }
  }
  EXPECT_EQ(minimum_jerk_inverse(0.5), 0.5);
  EXPECT_EQ(minimum_jerk_inverse(0.0), 0.0);
  EXPECT_EQ(minimum_jerk_inverse(1.0), 1.0);
  EXPECT_EQ(minimum_jerk_inverse(-0.3), 0.0);
  EXPECT_EQ(minimum_jerk_inverse(1.7), 1.0);
  EXPECT_TRUE(std::isnan(minimum_jerk_inverse(std::numeric_limits<double>::quiet_NaN())));
  // symmetry s(1 - u) = 1 - s(u)
  EXPECT_NEAR(minimum_jerk_inverse(0.75), 1.0 - minimum_jerk_inverse(0.25), 1e-15);
  // clamping outside [0, 1]: rest at the ends
  EXPECT_EQ(minimum_jerk(-1.0).s, 0.0);
  EXPECT_EQ(minimum_jerk(2.0).s, 1.0);
  EXPECT_EQ(minimum_jerk(2.0).ds, 0.0);
}

TEST(PkmPathsMinimumJerk, PeakRateAndCurvatureConstants) {
  // s'(1/2) = 30/16; s''' = 60 - 360u + 360u² vanishes at u = (3 - sqrt 3)/6, where |s''| peaks.
  EXPECT_DOUBLE_EQ(daectl::trajectories::kMinimumJerkPeakRate, ds_ref(0.5));
  EXPECT_DOUBLE_EQ(daectl::trajectories::kMinimumJerkPeakRate, 1.875);
  const double u_star = (3.0 - std::sqrt(3.0)) / 6.0;
  EXPECT_NEAR(60 - 360 * u_star + 360 * u_star * u_star, 0.0, 1e-12);
  EXPECT_NEAR(daectl::trajectories::kMinimumJerkPeakCurvature, dds_ref(u_star), 1e-13);
  EXPECT_NEAR(daectl::trajectories::kMinimumJerkPeakCurvature, 5.7735, 1e-4);  // the brief's number
  double max_ds = 0.0, max_dds = 0.0;
  for (int i = 0; i <= 100000; ++i) {
    const auto m = minimum_jerk(i / 100000.0);
    max_ds = std::max(max_ds, m.ds);
    max_dds = std::max(max_dds, std::abs(m.dds));
  }
  EXPECT_LE(max_ds, 1.875 * (1 + 1e-15));
  EXPECT_LE(max_dds, daectl::trajectories::kMinimumJerkPeakCurvature * (1 + 1e-15));
  EXPECT_NEAR(max_dds, daectl::trajectories::kMinimumJerkPeakCurvature, 1e-8);
}

// ---------------------------------------------------------------------------------------------
// Circle (§10)
// ---------------------------------------------------------------------------------------------

TEST(PkmPathsCircle, DefaultsAreThePaperTrajectory) {
  const PkmCircle c;
  // §10: y_d = 0.05 sin(0.5 pi t), z_d = 0.05 cos(0.5 pi t), beta_d = pi/6, period 4 s
  EXPECT_EQ(c.params().amplitude, 0.05);
  EXPECT_EQ(c.params().omega, 0.5 * kPi);
  EXPECT_EQ(c.params().beta, kPi / 6.0);
  EXPECT_DOUBLE_EQ(c.period(), 4.0);
  for (double t : {0.0, 0.3, 1.0, 2.7, 3.9, 11.1}) {
    const TaskSample s = c.evaluate(t);
    EXPECT_NEAR(s.position(0), 0.05 * std::sin(0.5 * kPi * t), 1e-16);
    EXPECT_NEAR(s.position(1), 0.05 * std::cos(0.5 * kPi * t), 1e-16);
    EXPECT_EQ(s.position(2), kPi / 6.0);
    EXPECT_EQ(s.velocity(2), 0.0);
    EXPECT_EQ(s.acceleration(2), 0.0);
  }
  EXPECT_TRUE(std::isinf(PkmCircle(PkmCircleParams{0.05, 0.0, 0.5, 0.0, 0.0}).period()));
}

TEST(PkmPathsCircle, DerivativesMatchCentralDifferences) {
  PkmCircleParams off;
  off.amplitude = 0.03;
  off.omega = -1.3;
  off.beta = 0.2;
  off.centre_y = 0.01;
  off.centre_z = -0.02;
  for (const PkmCircleParams& p : {PkmCircleParams{}, off}) {
    const PkmCircle c(p);
    const double h1 = 1e-6, h2 = 1e-4;
    for (int i = -20; i <= 900; ++i) {
      const double t = 0.0123 * i;
      const TaskSample s = c.evaluate(t);
      const Vector3d fd_v = (c.evaluate(t + h1).position - c.evaluate(t - h1).position) / (2 * h1);
      const Vector3d fd_a =
          (c.evaluate(t + h2).position - 2.0 * s.position + c.evaluate(t - h2).position) / (h2 * h2);
      // errors: h²/6 A ω³ and h²/12 A ω⁴ plus round-off eps |p| / h, 4 eps |p| / h²
      EXPECT_EIGEN_NEAR(s.velocity, fd_v, 1e-9, 0.0) << "t = " << t;
      EXPECT_EIGEN_NEAR(s.acceleration, fd_a, 2e-8, 0.0) << "t = " << t;
      // on the circle, radius A about the centre
      EXPECT_NEAR(std::hypot(s.position(0) - p.centre_y, s.position(1) - p.centre_z), p.amplitude, 1e-16);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Square (§11): geometry and timing
// ---------------------------------------------------------------------------------------------

TEST(PkmPathsSquare, GeometryAndDurationsFollowTheDesign) {
  const PkmSquare sq;
  EXPECT_EQ(sq.params().max_speed, 0.1);
  EXPECT_EQ(sq.params().max_acceleration, 0.2);
  // corners of the 0.08 m square about (0, 0), from the middle of the right edge, counter-clockwise
  const std::array<Vector3d, 6> expected = {Vector3d(0.04, 0.0, kPi / 6), Vector3d(0.04, 0.04, kPi / 6),
                                            Vector3d(-0.04, 0.04, kPi / 6), Vector3d(-0.04, -0.04, kPi / 6),
                                            Vector3d(0.04, -0.04, kPi / 6), Vector3d(0.04, 0.0, kPi / 6)};
  for (std::size_t j = 0; j < 6; ++j) EXPECT_EIGEN_NEAR(sq.waypoints()[j], expected[j], 1e-17, 0.0) << j;
  // T = max(1.875 L / v_max, sqrt((10/sqrt 3) L / a_max)). Defaults (v_max 0.1 m/s, a_max 0.2 m/s²):
  // the acceleration bound is active on every segment, 1.07457 s for the half edges (the speed bound
  // alone would give 0.75 s) and 1.51967 s for the edges (1.5 s), 6.708 s per lap
  const double t_half = std::sqrt(kPeakCurvatureRef * 0.04 / 0.2);
  const double t_full = std::sqrt(kPeakCurvatureRef * 0.08 / 0.2);
  EXPECT_NEAR(t_half, 1.07457, 1e-5);
  EXPECT_NEAR(t_full, 1.51967, 1e-5);
  EXPECT_GT(t_half, 1.875 * 0.04 / 0.1);
  EXPECT_GT(t_full, 1.875 * 0.08 / 0.1);
  const double lap = 2 * t_half + 3 * t_full;
  EXPECT_NEAR(lap, 6.708, 1e-3);
  const std::array<double, 5> durations = {t_half, t_full, t_full, t_full, t_half};
  double start = 0.0;
  for (std::size_t j = 0; j < 5; ++j) {
    EXPECT_NEAR(sq.segment_start_times()[j], start, 1e-14) << j;
    EXPECT_NEAR(sq.segment_durations()[j], durations[j], 1e-14) << j;
    start += durations[j];
    // each corner is reached at the end of its segment
    EXPECT_EIGEN_NEAR(sq.evaluate(start).position, expected[j + 1], 1e-15, 0.0) << j;
  }
  EXPECT_NEAR(sq.segment_start_times()[5], lap, 1e-14);
  EXPECT_NEAR(sq.motion_duration(), lap, 1e-14);
  EXPECT_NEAR(sq.lap_duration(), lap, 1e-14);
  EXPECT_NEAR(sq.duration(), lap, 1e-14);

  // a large a_max: the speed bound is active everywhere, T = 1.875 L / v_max: 0.75 s for the half
  // edges, 1.5 s for the edges, 6 s per lap
  PkmSquareParams fast;
  fast.max_acceleration = 10.0;
  const PkmSquare sqf(fast);
  const std::array<double, 5> fast_durations = {0.75, 1.5, 1.5, 1.5, 0.75};
  start = 0.0;
  for (std::size_t j = 0; j < 5; ++j) {
    EXPECT_EIGEN_NEAR(sqf.waypoints()[j], expected[j], 1e-17, 0.0) << j;
    EXPECT_NEAR(sqf.segment_start_times()[j], start, 1e-15) << j;
    EXPECT_NEAR(sqf.segment_durations()[j], fast_durations[j], 1e-15) << j;
    start += fast_durations[j];
    EXPECT_EIGEN_NEAR(sqf.evaluate(start).position, expected[j + 1], 1e-15, 0.0) << j;
  }
  EXPECT_NEAR(sqf.motion_duration(), 6.0, 1e-14);
  EXPECT_NEAR(sqf.duration(), 6.0, 1e-14);

  // every configuration: the test's own durations, start times and totals
  for (const PkmSquareParams& p : square_configurations()) {
    const PkmSquare s(p);
    const std::array<double, 5> t = expected_durations(p);
    double t0 = 0.0;
    for (std::size_t j = 0; j < 5; ++j) {
      EXPECT_NEAR(s.segment_start_times()[j], t0, 1e-14) << describe(p) << ", segment " << j;
      EXPECT_NEAR(s.segment_durations()[j], t[j], 1e-14) << describe(p) << ", segment " << j;
      t0 += t[j];
    }
    EXPECT_NEAR(s.motion_duration(), t0, 1e-14) << describe(p);
    EXPECT_NEAR(s.lap_duration(), t0 + p.lap_pause, 1e-14) << describe(p);
    EXPECT_NEAR(s.duration(), p.laps * t0 + (p.laps - 1) * p.lap_pause, 1e-13) << describe(p);
  }

  PkmSquareParams p;
  p.laps = 3;
  p.lap_pause = 0.5;
  const PkmSquare sq3(p);
  EXPECT_NEAR(sq3.lap_duration(), lap + 0.5, 1e-14);
  EXPECT_NEAR(sq3.duration(), 3 * lap + 2 * 0.5, 1e-13);
  p.max_acceleration = 10.0;
  const PkmSquare sq3f(p);
  EXPECT_NEAR(sq3f.lap_duration(), 6.5, 1e-14);
  EXPECT_NEAR(sq3f.duration(), 3 * 6.0 + 2 * 0.5, 1e-13);
}

TEST(PkmPathsSquare, HoldsP1AtRestOutsideTheMotionAndDuringPauses) {
  for (double a_max : {0.2, 10.0}) {
    PkmSquareParams p;
    p.laps = 2;
    p.lap_pause = 0.5;
    p.max_acceleration = a_max;
    const PkmSquare sq(p);
    // the test's own lap time: 6.708 s with the default a_max, 6 s with the speed bound alone
    const double m = expected_motion_duration(p);
    ASSERT_NEAR(sq.motion_duration(), m, 1e-14) << "a_max " << a_max;
    const double t_half = expected_durations(p)[0];
    const Vector3d p1(0.04, 0.0, kPi / 6);
    const double inf = std::numeric_limits<double>::infinity();
    for (double t : {-inf, -3.0, -1e-9, 0.0, m, m + 0.2, m + 0.4999, 2 * m + 0.5, 2 * m + 0.5 + 1e-9,
                     2 * m + 7.0, inf}) {
      const TaskSample s = sq.evaluate(t);
      EXPECT_EIGEN_NEAR(s.position, p1, 1e-16, 0.0) << "a_max " << a_max << ", t = " << t;
      EXPECT_EIGEN_NEAR(s.velocity, Vector3d::Zero(), 1e-15, 0.0) << "a_max " << a_max << ", t = " << t;
      EXPECT_EIGEN_NEAR(s.acceleration, Vector3d::Zero(), 1e-13, 0.0) << "a_max " << a_max << ", t = " << t;
    }
    // and it does move in between: mid first half edge of each lap (the second after the pause),
    // where the speed peaks at 1.875 (0.04 m) / T_half (0.0698 m/s, or 0.1 m/s with a_max = 10)
    for (double t : {t_half / 2, m + 0.5 + t_half / 2}) {
      EXPECT_GT(sq.evaluate(t).velocity.norm(), 0.05) << "a_max " << a_max << ", t = " << t;
      EXPECT_NEAR(sq.evaluate(t).velocity.norm(), 1.875 * 0.04 / t_half, 1e-12) << "a_max " << a_max;
    }
    const TaskSample nan = sq.evaluate(std::numeric_limits<double>::quiet_NaN());
    EXPECT_TRUE(nan.position.array().isNaN().all());
    EXPECT_TRUE(nan.velocity.array().isNaN().all());
    EXPECT_TRUE(nan.acceleration.array().isNaN().all());
  }
}

TEST(PkmPathsSquare, DerivativesMatchCentralDifferencesIncludingAcrossBoundaries) {
  for (const PkmSquareParams& p : square_configurations()) {
    const PkmSquare sq(p);
    const DerivativeBounds bound = square_bounds(sq);
    const std::vector<double> breaks = square_breakpoints(sq);
    const double pmax = sq.waypoints()[0].cwiseAbs().maxCoeff() + p.side;
    // sample times: a non-commensurate grid over the whole motion, and every breakpoint with
    // offsets that put the stencils on one side of it or straddling it
    std::vector<double> times;
    for (double t = -0.3; t < sq.duration() + 0.3; t += 0.00731) times.push_back(t);
    for (double b : breaks) {
      for (double d : {-3e-4, -1e-4, -5e-5, -1e-7, -1e-9, 0.0, 1e-9, 1e-7, 5e-5, 1e-4, 3e-4}) times.push_back(b + d);
    }
    int straddling = 0;
    for (double t : times) {
      const TaskSample s = sq.evaluate(t);
      // velocity: |error| <= h²/6 max|jerk| (p''' is bounded, piecewise continuous) + round-off
      const double hv = 1e-6;
      const Vector3d fd_v = (sq.evaluate(t + hv).position - sq.evaluate(t - hv).position) / (2 * hv);
      EXPECT_EIGEN_NEAR(s.velocity, fd_v, hv * hv / 6 * bound.jerk + 4 * kEps * pmax / hv, 0.0)
          << describe(p) << ", t = " << t;
      // acceleration from the second difference of the position: |error| <= h²/12 max|snap| inside a
      // piece, <= h/3 max|jerk| when the stencil straddles a breakpoint (the jerk jumps there)
      const double ha = 1e-4;
      const bool across = straddles(breaks, t, ha);
      straddling += across ? 1 : 0;
      const Vector3d fd_a =
          (sq.evaluate(t + ha).position - 2.0 * s.position + sq.evaluate(t - ha).position) / (ha * ha);
      const double tol_a = (across ? ha / 3 * bound.jerk : ha * ha / 12 * bound.snap) + 8 * kEps * pmax / (ha * ha);
      EXPECT_EIGEN_NEAR(s.acceleration, fd_a, tol_a, 0.0) << describe(p) << ", t = " << t << ", across " << across;
      // acceleration from the central difference of the analytic velocity, small h: a tight check
      // also across the breakpoints (|error| <= h/2 max|jerk|)
      const double hb = 1e-7;
      const Vector3d fd_va = (sq.evaluate(t + hb).velocity - sq.evaluate(t - hb).velocity) / (2 * hb);
      EXPECT_EIGEN_NEAR(s.acceleration, fd_va, hb / 2 * bound.jerk + 4 * kEps * p.max_speed / hb, 0.0)
          << describe(p) << ", t = " << t;
    }
    EXPECT_GT(straddling, 50) << "the breakpoints were not exercised";
  }
}

TEST(PkmPathsSquare, IsC2AtEveryBoundaryAndAtRestAtTheCorners) {
  for (const PkmSquareParams& p : square_configurations()) {
    const PkmSquare sq(p);
    const DerivativeBounds bound = square_bounds(sq);
    const double d = 1e-9;
    for (double b : square_breakpoints(sq)) {
      const TaskSample at = sq.evaluate(b);
      const TaskSample before = sq.evaluate(b - d);
      const TaskSample after = sq.evaluate(b + d);
      // at a breakpoint the reference is at rest with zero acceleration (a corner, P1, or a hold)
      EXPECT_LT(at.velocity.norm(), 1e-15) << describe(p) << ", t = " << b;
      EXPECT_LT(at.acceleration.norm(), 1e-9) << describe(p) << ", t = " << b;
      // one-sided values within the Taylor bounds over d: |Δa| <= 2 d max|jerk|, |Δv| <= d² max|jerk|
      EXPECT_LT((after.acceleration - before.acceleration).norm(), 2 * d * bound.jerk + 1e-12) << b;
      EXPECT_LT((after.velocity - before.velocity).norm(), 2 * d * d * bound.jerk + 1e-15) << b;
      EXPECT_LT((after.position - before.position).norm(), 1e-15) << b;
    }
    // at each breakpoint the path sits on a waypoint
    for (int k = 0; k < p.laps; ++k) {
      for (std::size_t j = 0; j <= PkmSquare::kNumSegments; ++j) {
        const double t = k * sq.lap_duration() + sq.segment_start_times()[j];
        EXPECT_EIGEN_NEAR(sq.evaluate(t).position, sq.waypoints()[j], 1e-15, 0.0) << k << " " << j;
      }
    }
  }
}

TEST(PkmPathsSquare, PeakSpeedAndAccelerationFollowTheFormulaWithinTheBounds) {
  const double u_star = (3.0 - std::sqrt(3.0)) / 6.0;  // where |s''| peaks (and at 1 - u_star)
  // Uniform grid in u with an even number of steps: u = 1/2 (peak speed) is on it, and the grid is
  // at most du = 1/(2 kSteps) from the acceleration peaks, where |a| falls short of its peak by
  // (|s''''(u*)| / 2 / s''(u*)) du² = 18 du² ≈ 1.1e-10 relative.
  constexpr int kSteps = 200000;
  int speed_bound_segments = 0, acceleration_bound_segments = 0;
  for (const PkmSquareParams& p : square_configurations()) {
    const PkmSquare sq(p);
    const std::array<double, 5> expected_t = expected_durations(p);
    const std::array<double, 5> expected_l = expected_lengths(p);
    double lap_max_speed = 0.0, lap_max_acc = 0.0;
    double formula_max_speed = 0.0, formula_max_acc = 0.0;
    for (std::size_t j = 0; j < PkmSquare::kNumSegments; ++j) {
      const double t0 = sq.segment_start_times()[j];
      const double duration = sq.segment_durations()[j];
      const double length = (sq.waypoints()[j + 1] - sq.waypoints()[j]).norm();
      ASSERT_NEAR(length, expected_l[j], 1e-15) << describe(p) << ", segment " << j;
      ASSERT_NEAR(duration, expected_t[j], 1e-14) << describe(p) << ", segment " << j;
      const Vector3d dir = (sq.waypoints()[j + 1] - sq.waypoints()[j]) / length;
      double vmax = 0.0, amax = 0.0, off_edge = 0.0;
      for (int i = 0; i <= kSteps; ++i) {
        const TaskSample s = sq.evaluate(t0 + duration * (static_cast<double>(i) / kSteps));
        vmax = std::max(vmax, s.velocity.norm());
        amax = std::max(amax, s.acceleration.norm());
        // straight edges: the velocity is along the edge
        off_edge = std::max(off_edge, std::abs(s.velocity.dot(dir) - s.velocity.norm()));
      }
      EXPECT_LE(off_edge, 1e-15) << describe(p) << ", segment " << j;
      // v_peak = 1.875 L / T, a_peak = (10/sqrt 3) L / T², with the test's own T
      const double v_formula = 1.875 * expected_l[j] / expected_t[j];
      const double a_formula = kPeakCurvatureRef * expected_l[j] / (expected_t[j] * expected_t[j]);
      EXPECT_NEAR(vmax, v_formula, 1e-12 * v_formula) << describe(p) << ", segment " << j;
      EXPECT_NEAR(amax, a_formula, 1e-9 * a_formula) << describe(p) << ", segment " << j;
      // at the analytic peak instants
      EXPECT_NEAR(sq.evaluate(t0 + 0.5 * duration).velocity.norm(), v_formula, 1e-12 * v_formula);
      EXPECT_NEAR(sq.evaluate(t0 + u_star * duration).acceleration.norm(), a_formula, 1e-12 * a_formula);
      EXPECT_NEAR(sq.evaluate(t0 + (1 - u_star) * duration).acceleration.norm(), a_formula, 1e-12 * a_formula);
      // within both bounds
      EXPECT_LE(vmax, p.max_speed * (1 + 1e-12)) << describe(p) << ", segment " << j;
      EXPECT_LE(amax, p.max_acceleration * (1 + 1e-9)) << describe(p) << ", segment " << j;
      // and the shortest such T: at least one bound attained, the one the rule picks
      const bool speed_attained = std::abs(vmax - p.max_speed) <= 1e-9 * p.max_speed;
      const bool acc_attained = std::abs(amax - p.max_acceleration) <= 1e-9 * p.max_acceleration;
      EXPECT_TRUE(speed_attained || acc_attained)
          << describe(p) << ", segment " << j << ": v " << vmax << ", a " << amax;
      const bool speed_active =
          1.875 * expected_l[j] / p.max_speed >= std::sqrt(kPeakCurvatureRef * expected_l[j] / p.max_acceleration);
      EXPECT_TRUE(speed_active ? speed_attained : acc_attained) << describe(p) << ", segment " << j;
      (speed_active ? speed_bound_segments : acceleration_bound_segments) += 1;
      lap_max_speed = std::max(lap_max_speed, vmax);
      lap_max_acc = std::max(lap_max_acc, amax);
      formula_max_speed = std::max(formula_max_speed, v_formula);
      formula_max_acc = std::max(formula_max_acc, a_formula);
    }
    EXPECT_NEAR(sq.peak_speed(), formula_max_speed, 1e-12 * formula_max_speed) << describe(p);
    EXPECT_NEAR(sq.peak_acceleration(), formula_max_acc, 1e-12 * formula_max_acc) << describe(p);
    EXPECT_LE(lap_max_speed, sq.peak_speed() * (1 + 1e-12));
    EXPECT_NEAR(lap_max_acc, sq.peak_acceleration(), 1e-9 * sq.peak_acceleration());
    EXPECT_LE(sq.peak_speed(), p.max_speed * (1 + 1e-12));
    EXPECT_LE(sq.peak_acceleration(), p.max_acceleration * (1 + 1e-12));
  }
  // both branches of the max() are exercised
  EXPECT_GT(speed_bound_segments, 0);
  EXPECT_GT(acceleration_bound_segments, 0);

  // The defaults: the acceleration bound is active on all five segments, so the peak acceleration
  // is a_max = 0.2 m/s² and the peak speeds are 0.0698 m/s (half edges) and 0.0987 m/s (edges).
  const PkmSquare sq;
  EXPECT_NEAR(sq.peak_acceleration(), 0.2, 1e-12);
  EXPECT_NEAR(sq.peak_speed(), 0.0987, 1e-4);
  EXPECT_LT(sq.peak_speed(), 0.1 * (1 - 1e-3));
  EXPECT_NEAR(1.875 * 0.04 / sq.segment_durations()[0], 0.0698, 1e-4);
  // With the speed bound alone (T = 1.875 L / v_max, here a_max = 10 m/s²) the edges would peak at
  // ≈0.205 m/s² and the half edges at twice that, 0.411 m/s², above the default a_max; both far below 1 g
  PkmSquareParams speed_only;
  speed_only.max_acceleration = 10.0;
  const PkmSquare fast(speed_only);
  const double a_edge = 5.7735 * 0.08 / (1.5 * 1.5);
  EXPECT_NEAR(a_edge, 0.205, 1e-3);
  EXPECT_NEAR(fast.peak_acceleration(), 2 * a_edge, 1e-4);
  EXPECT_NEAR(fast.peak_acceleration(), 0.411, 1e-3);
  EXPECT_NEAR(fast.peak_speed(), 0.1, 1e-15);
  EXPECT_LT(fast.peak_acceleration(), 9.81 / 20);
}

// ---------------------------------------------------------------------------------------------
// Square: Table 1 test points
// ---------------------------------------------------------------------------------------------

TEST(PkmPathsSquare, TestPointsLieOnThePathAtTheirTimes) {
  for (const PkmSquareParams& p : square_configurations()) {
    const PkmSquare sq(p);
    const auto& pts = sq.test_points();
    for (std::size_t m = 0; m < pts.size(); ++m) {
      std::string expected_label = "P";  // (not "P" + to_string: GCC 12 -Wrestrict false positive)
      expected_label += std::to_string(m + 1);
      EXPECT_EQ(std::string(pts[m].label), expected_label);
      EXPECT_EQ(pts[m].label, pts[m].paper.label);
      for (int k = 0; k < p.laps; ++k) {
        const double t = k * sq.lap_duration() + pts[m].time;
        EXPECT_EIGEN_NEAR(sq.evaluate(t).position, pts[m].position, 1e-12, 0.0)
            << describe(p) << ", " << pts[m].label << ", lap " << k;
      }
      if (m > 0) {
        EXPECT_GT(pts[m].time, pts[m - 1].time) << pts[m].label;
      }
      // the paper's desired point (mm, measurement frame centred at (0, -90) mm) scaled to this square
      const double scale = p.side / 80.0;
      const Vector3d from_paper(p.centre_y + scale * pts[m].paper.desired.y_mm,
                                p.centre_z + scale * (pts[m].paper.desired.z_mm + 90.0), p.beta);
      EXPECT_EIGEN_NEAR(pts[m].position, from_paper, 1e-15, 0.0) << describe(p) << ", " << pts[m].label;
    }
    EXPECT_LT(pts.back().time, sq.motion_duration());
    // counter-clockwise about the centre: successive points turn left
    for (std::size_t m = 0; m < pts.size(); ++m) {
      const Vector3d& a = pts[m].position;
      const Vector3d& b = pts[(m + 1) % pts.size()].position;
      const double cross = (a(0) - p.centre_y) * (b(1) - p.centre_z) - (a(1) - p.centre_z) * (b(0) - p.centre_y);
      EXPECT_GT(cross, 0.0) << pts[m].label;
    }
  }
}

TEST(PkmPathsSquare, TestPointTimesFollowFromTheQuintic) {
  PkmSquareParams speed_only;
  speed_only.max_acceleration = 10.0;
  for (const PkmSquareParams& p : {PkmSquareParams{}, speed_only}) {
    const PkmSquare sq(p);
    const auto& pts = sq.test_points();
    // the test's own durations: 1.07457 s and 1.51967 s by default, 0.75 s and 1.5 s with the speed bound alone
    const std::array<double, 5> t = expected_durations(p);
    const double th = t[0], tf = t[1];
    ASSERT_EQ(t[4], th);
    ASSERT_EQ(t[2], tf);
    ASSERT_EQ(t[3], tf);
    // P1 at the start, corners at the segment ends, mid-edge points at the segment midpoints
    EXPECT_EQ(pts[0].time, 0.0);
    EXPECT_NEAR(pts[1].time, th / 2, 1e-14) << describe(p);                // P2
    EXPECT_NEAR(pts[2].time, th, 1e-14) << describe(p);                    // P3
    EXPECT_NEAR(pts[4].time, th + tf / 2, 1e-14) << describe(p);           // P5
    EXPECT_NEAR(pts[6].time, th + tf, 1e-14) << describe(p);               // P7
    EXPECT_NEAR(pts[8].time, th + 1.5 * tf, 1e-14) << describe(p);         // P9
    EXPECT_NEAR(pts[10].time, th + 2 * tf, 1e-14) << describe(p);          // P11
    EXPECT_NEAR(pts[12].time, th + 2.5 * tf, 1e-14) << describe(p);        // P13
    EXPECT_NEAR(pts[14].time, th + 3 * tf, 1e-14) << describe(p);          // P15
    EXPECT_NEAR(pts[15].time, th + 3 * tf + th / 2, 1e-14) << describe(p);  // P16
    // quarter points: s(u) = 1/4 or 3/4 at u = (t - t_start) / T
    for (std::size_t seg = 0; seg < 3; ++seg) {
      const double start = th + seg * tf;
      const std::size_t first = 3 + 4 * seg;  // P4, P8, P12
      const double u1 = (pts[first].time - start) / tf;
      const double u3 = (pts[first + 2].time - start) / tf;
      EXPECT_NEAR(s_ref(u1), 0.25, 1e-14) << describe(p) << ", " << pts[first].label;
      EXPECT_NEAR(s_ref(u3), 0.75, 1e-14) << describe(p) << ", " << pts[first + 2].label;
      EXPECT_NEAR(u1 + u3, 1.0, 1e-14);
      EXPECT_GT(u1, 0.25);  // slow start: a quarter of the distance takes more than a quarter of the time
      EXPECT_LT(u1, 0.5);
    }
  }
  // the default P16 (end of the lap's last edge plus half the last half edge): 2.68644 + 4.55901 ≈ 6.17 s
  EXPECT_NEAR(PkmSquare{}.test_points()[15].time, 1.5 * 1.07457 + 3 * 1.51967, 1e-4);
}

TEST(PkmPathsTable1, ValuesAreCopiedFromThePaper) {
  ASSERT_EQ(kNiu2015Table1.size(), 16u);
  // spot checks against the OCR text (P6 was "Рб", P8 "Pa", P1 "Pi")
  EXPECT_EQ(kNiu2015Table1[5].label, "P6");
  EXPECT_EQ(kNiu2015Table1[5].smc.beta_deg, -0.97);
  EXPECT_EQ(kNiu2015Table1[5].dntsmc.beta_deg, 0.02);
  EXPECT_EQ(kNiu2015Table1[15].dntsmc.y_mm, 39.42);
  EXPECT_EQ(kNiu2015Table1[7].label, "P8");
  EXPECT_EQ(kNiu2015Table1[7].smc.y_mm, -40.85);
  EXPECT_EQ(kNiu2015Table1[0].smc.y_mm, 40.16);
  EXPECT_EQ(kNiu2015Table1[0].smc.z_mm, -90.53);
  EXPECT_EQ(kNiu2015Table1[0].dntsmc.z_mm, -90.32);
  EXPECT_EQ(kNiu2015Table1[9].smc.y_mm, -38.98);
  EXPECT_EQ(kNiu2015Table1[14].smc.z_mm, -130.99);
  for (const auto& row : kNiu2015Table1) {
    EXPECT_EQ(row.desired.beta_deg, 0.0) << row.label;
    // desired points on the 80 mm square around (0, -90) mm
    const double dy = row.desired.y_mm, dz = row.desired.z_mm + 90.0;
    EXPECT_NEAR(std::max(std::abs(dy), std::abs(dz)), 40.0, 1e-12) << row.label;
  }
  // the table's own maxima |measured - desired| (docs/theory/slider-pkm.md §11): SMC (1.02, 0.99, 0.97 at P6), DNTSMC (0.58, 0.80, 0.24)
  const std::array<std::array<double, 3>, 2> spec = {{{1.02, 0.99, 0.97}, {0.58, 0.80, 0.24}}};
  for (int c = 0; c < 2; ++c) {
    const PaperController ctrl = c == 0 ? PaperController::kSmc : PaperController::kDntsmc;
    std::array<double, 3> worst = {0, 0, 0};
    std::size_t worst_beta = 0;
    for (std::size_t m = 0; m < 16; ++m) {
      const PaperPose e = daectl::trajectories::paper_error(kNiu2015Table1[m], ctrl);
      worst[0] = std::max(worst[0], std::abs(e.y_mm));
      worst[1] = std::max(worst[1], std::abs(e.z_mm));
      if (std::abs(e.beta_deg) > worst[2]) {
        worst[2] = std::abs(e.beta_deg);
        worst_beta = m;
      }
    }
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(worst[a], spec[c][a], 1e-9) << "controller " << c << ", axis " << a;
    if (c == 0) {
      EXPECT_EQ(kNiu2015Table1[worst_beta].label, "P6");
    }
  }
}

TEST(PkmPathsTable1, PaperErrorIsMeasuredMinusDesired) {
  const PkmSquare sq;
  const auto& p10 = sq.test_points()[9];
  const PaperPose e = daectl::trajectories::paper_error(p10, PaperController::kSmc);
  EXPECT_NEAR(e.y_mm, -38.98 + 40.0, 1e-12);
  EXPECT_NEAR(e.z_mm, -110.44 + 110.0, 1e-12);
  EXPECT_NEAR(e.beta_deg, 0.02, 1e-15);
  EXPECT_EIGEN_NEAR(e.to_si(), Vector3d(1.02e-3, -0.44e-3, 0.02 * kPi / 180), 1e-15, 0.0);
  const PaperPose d = daectl::trajectories::paper_error(sq.test_points()[15], PaperController::kDntsmc);
  EXPECT_NEAR(d.y_mm, 39.42 - 40.0, 1e-12);
  EXPECT_NEAR(d.z_mm, -109.78 + 110.0, 1e-12);
  EXPECT_NEAR(d.beta_deg, -0.24, 1e-15);
  static_assert(daectl::trajectories::paper_error(kNiu2015Table1[5], PaperController::kSmc).beta_deg == -0.97);
}

// ---------------------------------------------------------------------------------------------
// Both paths in the SliderPm3 workspace
// ---------------------------------------------------------------------------------------------

struct WorkspaceMargins {
  double serial = 1.0;
  double parallel = 1.0;
  double slider_acceleration = 0.0;
};

template <class Path>
WorkspaceMargins check_workspace(const Path& path, double t_end, const std::string& what) {
  using Model = daectl::models::SliderPm3d;
  const Model model;
  WorkspaceMargins out;
  const double h = 1e-4;
  auto sliders = [&](double t) {
    Model::ActuatorVector qa;
    const auto st = model.try_inverse_kinematics(path.evaluate(t).position, qa);
    EXPECT_EQ(st, daectl::KinematicStatus::kOk) << what << ", t = " << t;
    return qa;
  };
  for (double t = 0.0; t <= t_end; t += 1e-3) {
    const Model::Coordinates q = path.evaluate(t).position;
    Model::ActuatorVector qa;
    EXPECT_EQ(model.try_inverse_kinematics(q, qa), daectl::KinematicStatus::kOk) << what << ", t = " << t;
    EXPECT_EQ(model.check_singularity(q), daectl::KinematicStatus::kOk) << what << ", t = " << t;
    out.serial = std::min(out.serial, model.serial_singularity_measures(q).minCoeff());
    out.parallel = std::min(out.parallel, model.parallel_singularity_measure(q));
    // slider accelerations d²z_i/dt² by second differences of the IK along the path
    const Model::ActuatorVector acc = (sliders(t + h) - 2.0 * sliders(t) + sliders(t - h)) / (h * h);
    out.slider_acceleration = std::max(out.slider_acceleration, acc.cwiseAbs().maxCoeff());
  }
  return out;
}

TEST(PkmPathsWorkspace, BothPathsStayReachableAndRegularForSliderPm3) {
  const PkmCircle circle;
  const PkmSquare square;
  const WorkspaceMargins mc = check_workspace(circle, circle.period(), "circle");
  const WorkspaceMargins ms = check_workspace(square, square.duration(), "square");
  // Margins: legs at most 60° from vertical (w/L >= 0.5) and leg 3 within 60° of the motion of P3
  // (sigma_p >= 0.5) everywhere; the drives stay below the paper's 1 g (Niu2015 §6).
  for (const WorkspaceMargins& m : {mc, ms}) {
    EXPECT_GT(m.serial, 0.5);
    EXPECT_GT(m.parallel, 0.5);
    EXPECT_LT(m.slider_acceleration, 9.81);
  }
  RecordProperty("circle_min_serial", std::to_string(mc.serial));
  RecordProperty("circle_min_parallel", std::to_string(mc.parallel));
  RecordProperty("circle_max_slider_acc", std::to_string(mc.slider_acceleration));
  RecordProperty("square_min_serial", std::to_string(ms.serial));
  RecordProperty("square_min_parallel", std::to_string(ms.parallel));
  RecordProperty("square_max_slider_acc", std::to_string(ms.slider_acceleration));
}

// ---------------------------------------------------------------------------------------------
// Parameter validation
// ---------------------------------------------------------------------------------------------

template <class Construct>
void expect_invalid(Construct construct, const std::string& expected_prefix) {
  try {
    construct();
    ADD_FAILURE() << "no exception, expected \"" << expected_prefix << "...\"";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(expected_prefix, 0), 0u) << "message: " << msg << "\nexpected prefix: " << expected_prefix;
  }
}

TEST(PkmPathsValidation, CircleRejectsEveryInvalidField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::function<void(PkmCircleParams&)> set;
    std::string prefix;
  };
  const std::vector<Case> cases = {
      {[](PkmCircleParams& p) { p.amplitude = -0.01; }, "PkmCircleParams.amplitude = -0.01: must be non-negative and finite"},
      {[&](PkmCircleParams& p) { p.amplitude = nan; }, "PkmCircleParams.amplitude = nan: must be"},
      {[&](PkmCircleParams& p) { p.amplitude = inf; }, "PkmCircleParams.amplitude = inf: must be"},
      {[&](PkmCircleParams& p) { p.omega = inf; }, "PkmCircleParams.omega = inf: must be finite"},
      {[&](PkmCircleParams& p) { p.omega = nan; }, "PkmCircleParams.omega = nan: must be finite"},
      {[&](PkmCircleParams& p) { p.beta = nan; }, "PkmCircleParams.beta = nan: must be finite"},
      {[&](PkmCircleParams& p) { p.centre_y = -inf; }, "PkmCircleParams.centre_y = -inf: must be finite"},
      {[&](PkmCircleParams& p) { p.centre_z = inf; }, "PkmCircleParams.centre_z = inf: must be finite"},
  };
  for (const Case& c : cases) {
    PkmCircleParams p;
    c.set(p);
    expect_invalid([&] { p.validate(); }, c.prefix);
    expect_invalid([&] { (void)PkmCircle(p); }, c.prefix);
  }
  // boundary values that are valid
  PkmCircleParams ok;
  ok.amplitude = 0.0;
  ok.omega = -2.0;
  EXPECT_NO_THROW(PkmCircle{ok});
  EXPECT_NO_THROW(PkmCircle{});
}

TEST(PkmPathsValidation, SquareRejectsEveryInvalidField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::function<void(PkmSquareParams&)> set;
    std::string prefix;
  };
  const std::vector<Case> cases = {
      {[](PkmSquareParams& p) { p.side = 0.0; }, "PkmSquareParams.side = 0: must be positive and finite"},
      {[](PkmSquareParams& p) { p.side = -0.08; }, "PkmSquareParams.side = -0.08: must be positive and finite"},
      {[&](PkmSquareParams& p) { p.side = nan; }, "PkmSquareParams.side = nan: must be"},
      {[&](PkmSquareParams& p) { p.side = inf; }, "PkmSquareParams.side = inf: must be"},
      {[&](PkmSquareParams& p) { p.centre_y = nan; }, "PkmSquareParams.centre_y = nan: must be finite"},
      {[&](PkmSquareParams& p) { p.centre_z = inf; }, "PkmSquareParams.centre_z = inf: must be finite"},
      {[&](PkmSquareParams& p) { p.beta = -inf; }, "PkmSquareParams.beta = -inf: must be finite"},
      {[](PkmSquareParams& p) { p.max_speed = 0.0; }, "PkmSquareParams.max_speed = 0: must be positive and finite"},
      {[](PkmSquareParams& p) { p.max_speed = -0.1; }, "PkmSquareParams.max_speed = -0.1: must be positive and finite"},
      {[&](PkmSquareParams& p) { p.max_speed = inf; }, "PkmSquareParams.max_speed = inf: must be"},
      {[](PkmSquareParams& p) { p.max_acceleration = 0.0; },
       "PkmSquareParams.max_acceleration = 0: must be positive and finite"},
      {[](PkmSquareParams& p) { p.max_acceleration = -1.0; },
       "PkmSquareParams.max_acceleration = -1: must be positive and finite"},
      {[&](PkmSquareParams& p) { p.max_acceleration = nan; },
       "PkmSquareParams.max_acceleration = nan: must be positive and finite"},
      {[&](PkmSquareParams& p) { p.max_acceleration = inf; },
       "PkmSquareParams.max_acceleration = inf: must be positive and finite"},
      {[](PkmSquareParams& p) { p.laps = 0; }, "PkmSquareParams.laps = 0: must be at least 1"},
      {[](PkmSquareParams& p) { p.laps = -3; }, "PkmSquareParams.laps = -3: must be at least 1"},
      {[](PkmSquareParams& p) { p.lap_pause = -0.5; }, "PkmSquareParams.lap_pause = -0.5: must be non-negative and finite"},
      {[&](PkmSquareParams& p) { p.lap_pause = inf; }, "PkmSquareParams.lap_pause = inf: must be"},
      {[](PkmSquareParams& p) {
         p.side = 1e300;
         p.max_speed = 1e-300;
       },
       "PkmSquareParams.max_speed = 1e-300: must be large enough for a finite duration with side = 1e+300 and "
       "max_acceleration = 0.2"},
  };
  for (const Case& c : cases) {
    PkmSquareParams p;
    c.set(p);
    expect_invalid([&] { p.validate(); }, c.prefix);
    expect_invalid([&] { (void)PkmSquare(p); }, c.prefix);
  }
  PkmSquareParams ok;
  ok.laps = 1;
  ok.lap_pause = 0.0;
  ok.beta = -0.3;
  ok.centre_y = -0.01;
  EXPECT_NO_THROW(PkmSquare{ok});
  EXPECT_NO_THROW(PkmSquare{});
  // a_max very large (the speed bound alone) or very small (slow but finite) is valid
  ok.max_acceleration = 1e300;
  EXPECT_NO_THROW(PkmSquare{ok});
  ok.max_acceleration = 1e-6;
  EXPECT_NO_THROW(PkmSquare{ok});
  // a duration that overflows through a_max is rejected too (sqrt(5.7735 side / a_max) = inf)
  PkmSquareParams slow;
  slow.side = 1e300;
  slow.max_acceleration = 1e-300;
  expect_invalid([&] { (void)PkmSquare(slow); }, "PkmSquareParams.");
}

}  // namespace
