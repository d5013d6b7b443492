#pragma once
/// \file
/// Task-space reference paths q_d(t) = [y_d, z_d, β_d] for the redundantly actuated slider PKM
/// `daectl::models::SliderPm3` (docs/theory/slider-pkm.md §10 simulation, §11 experiment; source
/// paper [Niu2015], docs/references.md).
///
/// Each path is a small value type with a validating constructor (a `Params` struct with
/// `validate()` that throws std::invalid_argument "<Type>Params.<field> = <value>: must be …")
/// and a `noexcept`, allocation-free `TaskSample evaluate(t)` returning position, velocity and
/// acceleration with analytic derivatives. Both are C² in time. They are closed-form
/// `ReferenceGenerator<TaskSample>`s (core/reference.hpp): the reference input of the PKM
/// controllers, given to the closed loop (`sim::ClosedLoop`, `sim::simulate`).
///
/// | path | q_d(t) | defaults | source |
/// |---|---|---|---|
/// | `PkmCircle` | (y_c + A sin ωt, z_c + A cos ωt, β0) | A = 0.05 m, ω = π/2 rad/s (period 4 s), β0 = π/6, centre (0, 0) | §10 |
/// | `PkmSquare` | rest-to-rest minimum-jerk edges of a square, counter-clockwise from the middle of the right edge | side 0.08 m, centre (0, 0), β_d = π/6, v_max = 0.1 m/s, a_max = 0.2 m/s² (lap 6.708 s), 1 lap | §11, Niu2015 Table 1 [choice] |
///
/// Units: m, rad, s (SI); q = [y, z, β] in the model frame of SliderPm3 (Z up, Y along B1B2).
/// The paper's Table 1 is reproduced as `kNiu2015Table1` in its own units (mm, mm, degrees).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>
#include <string_view>

#include "daectl/core/reference.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::trajectories {

/// Desired task coordinates of the slider PKM at one instant: q_d = [y_d, z_d, β_d] [m, m, rad],
/// q̇_d [m/s, m/s, rad/s] and q̈_d [m/s², m/s², rad/s²] (SliderPm3::Coordinates layout).
struct TaskSample {
  Vector3d position = Vector3d::Zero();
  Vector3d velocity = Vector3d::Zero();
  Vector3d acceleration = Vector3d::Zero();
};


// =============================================================================================
// Minimum-jerk (quintic) rest-to-rest profile
// =============================================================================================

/// s(u) = 10u³ − 15u⁴ + 6u⁵ and its first two derivatives with respect to u ∈ [0, 1].
/// s(0) = 0, s(1) = 1, s' = s'' = 0 at both ends; symmetric: s(1 − u) = 1 − s(u).
struct MinimumJerkProfile {
  double s = 0.0;    ///< s(u)
  double ds = 0.0;   ///< ds/du = 30u²(1 − u)²
  double dds = 0.0;  ///< d²s/du² = 60u(1 − u)(1 − 2u)
};

/// max ds/du = s'(1/2) = 30/16: a segment of length L and duration T peaks at 1.875 L/T.
inline constexpr double kMinimumJerkPeakRate = 1.875;
/// max |d²s/du²| = |s''((3 ∓ √3)/6)| = 10/√3 ≈ 5.7735: the peak acceleration is 5.7735 L/T².
inline constexpr double kMinimumJerkPeakCurvature = 10.0 / 3.0 * std::numbers::sqrt3;

/// The profile at u (clamped to [0, 1]; NaN gives NaN).
[[nodiscard]] constexpr MinimumJerkProfile minimum_jerk(double u) noexcept {
  if (u < 0.0) u = 0.0;
  if (u > 1.0) u = 1.0;
  const double v = 1.0 - u;
  const double u2 = u * u;
  MinimumJerkProfile p;
  p.s = u2 * u * (10.0 + u * (-15.0 + 6.0 * u));
  p.ds = 30.0 * u2 * v * v;
  p.dds = 60.0 * u * v * (1.0 - 2.0 * u);
  return p;
}

/// The u ∈ [0, 1] with s(u) = s (s clamped to [0, 1]; NaN gives NaN), by bisection down to
/// adjacent doubles (s is strictly increasing on (0, 1)), so |s(u) − s| is at the round-off of
/// the evaluated polynomial (a few ulp, ≲ 1e-15). s = 1/2 gives exactly 1/2. Ill-conditioned
/// near the ends, where s' → 0 (|Δu| ≈ |Δs| / s'(u)).
[[nodiscard]] inline double minimum_jerk_inverse(double s) noexcept {
  if (std::isnan(s)) return std::numeric_limits<double>::quiet_NaN();
  if (s <= 0.0) return 0.0;
  if (s >= 1.0) return 1.0;
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;
    const double sm = minimum_jerk(mid).s;
    if (sm == s) return mid;
    if (sm < s) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return (s - minimum_jerk(lo).s) <= (minimum_jerk(hi).s - s) ? lo : hi;
}

// =============================================================================================
// §10: the simulation circle
// =============================================================================================

/// Parameters of `PkmCircle` (docs/theory/slider-pkm.md (26), Niu2015 §5).
struct PkmCircleParams {
  double amplitude = 0.05;                     ///< A [m] (radius)
  double omega = 0.5 * std::numbers::pi;       ///< ω [rad/s]; period 2π/|ω| = 4 s; the sign sets the direction
  double beta = std::numbers::pi / 6.0;        ///< β0 [rad], constant tilt
  double centre_y = 0.0;                       ///< y_c [m]
  double centre_z = 0.0;                       ///< z_c [m]

  /// Throws std::invalid_argument("PkmCircleParams.<field> = <value>: must be …"): A finite and
  /// ≥ 0 (A = 0 is a fixed point), ω, β0, y_c, z_c finite.
  void validate() const {
    require("PkmCircleParams.amplitude", amplitude, non_negative_finite);
    require("PkmCircleParams.omega", omega, finite_number);
    require("PkmCircleParams.beta", beta, finite_number);
    require("PkmCircleParams.centre_y", centre_y, finite_number);
    require("PkmCircleParams.centre_z", centre_z, finite_number);
  }
};

/// Circle in the YZ plane at constant tilt (docs/theory/slider-pkm.md §10, "chosen to avoid
/// singularities"):
/// \f[
///   q_d = \begin{bmatrix} y_c + A\sin\omega t \\ z_c + A\cos\omega t \\ \beta_0 \end{bmatrix},\quad
///   \dot q_d = A\omega\begin{bmatrix} \cos\omega t \\ -\sin\omega t \\ 0 \end{bmatrix},\quad
///   \ddot q_d = -A\omega^2\begin{bmatrix} \sin\omega t \\ \cos\omega t \\ 0 \end{bmatrix}.
/// \f]
/// Starts at the top (y_c, z_c + A) moving towards +Y (clockwise in the (y, z) plane for ω > 0),
/// not at rest: q̇_d(0) = (Aω, 0, 0). Speed Aω = 0.0785 m/s and acceleration Aω² = 0.123 m/s² for
/// the defaults. With the defaults the whole circle lies in SliderPm3's regular workspace
/// (|y| < 0.153 m; tested).
class PkmCircle {
 public:
  using Params = PkmCircleParams;

  explicit PkmCircle(const Params& p = Params{}) : p_(p) { p_.validate(); }

  [[nodiscard]] TaskSample evaluate(double t) const noexcept {
    const double s = std::sin(p_.omega * t);
    const double c = std::cos(p_.omega * t);
    const double aw = p_.amplitude * p_.omega;
    const double aw2 = aw * p_.omega;
    TaskSample out;
    out.position = Vector3d(p_.centre_y + p_.amplitude * s, p_.centre_z + p_.amplitude * c, p_.beta);
    out.velocity = Vector3d(aw * c, -aw * s, 0.0);
    out.acceleration = Vector3d(-aw2 * s, -aw2 * c, 0.0);
    return out;
  }

  /// 2π/|ω| [s]; +∞ for ω = 0.
  [[nodiscard]] double period() const noexcept {
    return p_.omega != 0.0 ? 2.0 * std::numbers::pi / std::abs(p_.omega) : std::numeric_limits<double>::infinity();
  }

  [[nodiscard]] const Params& params() const noexcept { return p_; }

 private:
  Params p_;
};

// =============================================================================================
// §11: the experiment's square and Niu2015 Table 1
// =============================================================================================

/// One pose as printed in Niu2015 Table 1, in the paper's measurement frame and units.
struct PaperPose {
  double y_mm = 0.0;
  double z_mm = 0.0;
  double beta_deg = 0.0;

  /// Unit conversion only (mm → m, degrees → rad), no change of frame: meaningful for errors
  /// (differences), which are the same in the paper's frame and the model frame.
  [[nodiscard]] Vector3d to_si() const noexcept {
    return {y_mm * 1e-3, z_mm * 1e-3, beta_deg * (std::numbers::pi / 180.0)};
  }
};

/// One row of Niu2015 Table 1 ("Test result"): the desired pose and the poses measured (mean of
/// 20 counter-clockwise runs, binocular vision) under SMC and DNTSMC.
struct Niu2015TestPoint {
  std::string_view label;  ///< "P1" .. "P16"
  PaperPose desired;       ///< y_d, z_d [mm], β_d [deg]
  PaperPose smc;           ///< y', z' [mm], β' [deg] under the conventional SMC
  PaperPose dntsmc;        ///< y, z [mm], β [deg] under the DNTSMC with compensator
};

/// Table 1 of X. Niu, G. Gao, X. Liu, Z. Fang, Int. J. Advanced Robotic Systems, 2015 (the
/// table "Test point Desired Value SMC DNTSMC"). OCR labels restored: "Pi" → P1, "Рб" → P6,
/// "Pa" → P8. Centre (0, −90) mm; the points are 20 mm apart, so the square has an 80 mm side
/// (the text says 60 mm, docs/theory/slider-pkm.md §9 item 7). The table's own maxima of |measured − desired| are
/// SMC (1.02 mm, 0.99 mm, 0.97°) and DNTSMC (0.58 mm, 0.80 mm, 0.24°); the text prints
/// (0.85, 0.99, 0.33) and (0.67, 0.52, 0.24) (§11).
inline constexpr std::array<Niu2015TestPoint, 16> kNiu2015Table1 = {{
    {"P1", {40.00, -90.00, 0}, {40.16, -90.53, 0.07}, {40.02, -90.32, 0.06}},
    {"P2", {40.00, -70.00, 0}, {40.34, -69.80, 0.16}, {40.28, -69.67, 0.12}},
    {"P3", {40.00, -50.00, 0}, {39.62, -50.64, -0.35}, {39.78, -50.42, -0.23}},
    {"P4", {20.00, -50.00, 0}, {19.89, -49.14, -0.14}, {19.82, -49.20, -0.10}},
    {"P5", {0.00, -50.00, 0}, {0.14, -49.68, -0.19}, {0.03, -49.78, -0.21}},
    {"P6", {-20.00, -50.00, 0}, {-20.45, -49.78, -0.97}, {-20.33, -49.69, 0.02}},
    {"P7", {-40.00, -50.00, 0}, {-39.52, -50.13, -0.15}, {-39.54, -50.02, -0.11}},
    {"P8", {-40.00, -70.00, 0}, {-40.85, -69.87, 0.30}, {-40.52, -69.66, 0.22}},
    {"P9", {-40.00, -90.00, 0}, {-40.36, -90.65, 0.03}, {-40.23, -90.52, 0.03}},
    {"P10", {-40.00, -110.00, 0}, {-38.98, -110.44, 0.02}, {-39.78, -110.36, -0.01}},
    {"P11", {-40.00, -130.00, 0}, {-39.64, -129.35, 0.25}, {-39.42, -129.65, 0.21}},
    {"P12", {-20.00, -130.00, 0}, {-20.50, -129.69, -0.16}, {-20.36, -129.78, -0.13}},
    {"P13", {0.00, -130.00, 0}, {0.39, -130.78, 0.02}, {0.42, -130.52, 0.02}},
    {"P14", {20.00, -130.00, 0}, {20.74, -130.64, -0.33}, {20.39, -130.34, -0.23}},
    {"P15", {40.00, -130.00, 0}, {39.66, -130.99, -0.16}, {39.87, -130.48, -0.12}},
    {"P16", {40.00, -110.00, 0}, {40.12, -109.65, -0.22}, {39.42, -109.78, -0.24}},
}};

/// The centre of the paper's square in its measurement frame, (y, z) = (0, −90) mm (§11).
inline constexpr double kNiu2015CentreYmm = 0.0;
inline constexpr double kNiu2015CentreZmm = -90.0;
/// The side of the square spanned by Table 1 [mm] (the text's 60 mm disagrees, §9 item 7).
inline constexpr double kNiu2015SideMm = 80.0;

/// Which controller's column of Table 1.
enum class PaperController { kSmc, kDntsmc };

/// The paper's tracking error at a test point, measured − desired (mm, mm, degrees); e.g. P10 SMC
/// y: −38.98 − (−40) = +1.02 mm. `.to_si()` gives (m, m, rad), comparable with q − q_d.
[[nodiscard]] constexpr PaperPose paper_error(const Niu2015TestPoint& point, PaperController controller) noexcept {
  const PaperPose& m = controller == PaperController::kSmc ? point.smc : point.dntsmc;
  return PaperPose{m.y_mm - point.desired.y_mm, m.z_mm - point.desired.z_mm, m.beta_deg - point.desired.beta_deg};
}

/// Parameters of `PkmSquare` (docs/theory/slider-pkm.md §11 [choice], see PkmSquare).
struct PkmSquareParams {
  double side = 0.08;                    ///< edge length [m] (Table 1: 80 mm; the text's 60 mm is not used)
  double centre_y = 0.0;                 ///< y_c [m] (model frame; the paper's (0, −90 mm) is its measurement frame)
  double centre_z = 0.0;                 ///< z_c [m]
  double beta = std::numbers::pi / 6.0;  ///< β_d [rad], constant (Table 1's 0° is in the measurement frame)
  double max_speed = 0.1;                ///< v_max [m/s], bound on the peak speed of every edge (6 m/min, Niu2015 §6)
  /// a_max [m/s²], bound on the peak acceleration of every edge [choice: 0.2 m/s², the q̈ range on
  /// which the §7 compensator is trained; the paper's 1 g per drive is far above it]
  double max_acceleration = 0.2;
  int laps = 1;                          ///< number of laps, ≥ 1
  double lap_pause = 0.0;                ///< rest at P1 between two laps [s], ≥ 0

  /// Throws std::invalid_argument("PkmSquareParams.<field> = <value>: must be …"): side and
  /// max_speed and max_acceleration finite and > 0, centre and beta finite, laps ≥ 1, lap_pause
  /// finite and ≥ 0, and the total duration finite (the message then names side, the speed and
  /// the acceleration bound).
  void validate() const {
    require("PkmSquareParams.side", side, positive_finite);
    require("PkmSquareParams.centre_y", centre_y, finite_number);
    require("PkmSquareParams.centre_z", centre_z, finite_number);
    require("PkmSquareParams.beta", beta, finite_number);
    require("PkmSquareParams.max_speed", max_speed, positive_finite);
    require("PkmSquareParams.max_acceleration", max_acceleration, positive_finite);
    require("PkmSquareParams.laps", laps, [](double n) { return n >= 1.0; }, "at least 1");
    require("PkmSquareParams.lap_pause", lap_pause, non_negative_finite);
    // a lap takes at most 6 edge times (two half edges at the full edge's time bound):
    // T ≤ 1.875 side / v_max + sqrt(5.7735 side / a_max) per segment
    const double edge = kMinimumJerkPeakRate * side / max_speed + std::sqrt(kMinimumJerkPeakCurvature * side / max_acceleration);
    const double total = laps * 6.0 * edge + (laps - 1) * lap_pause;
    if (!std::isfinite(total)) {
      throw_invalid_parameter("PkmSquareParams.max_speed", max_speed,
                              "large enough for a finite duration with side = " + format_number(side) +
                                  " and max_acceleration = " + format_number(max_acceleration));
    }
  }
};

/// A Table 1 test point on this path: its label, q_d there in the model frame, and the time
/// within a lap at which `evaluate` passes it.
struct PkmSquareTestPoint {
  std::string_view label;   ///< "P1" .. "P16"
  Vector3d position = Vector3d::Zero();  ///< q_d = (y, z, β_d) [m, m, rad], model frame
  double time = 0.0;        ///< [s] from the start of a lap; evaluate(k·lap_duration() + time) is here
  Niu2015TestPoint paper;   ///< the paper's row (desired and measured, mm/deg, measurement frame)
};

/// The square of the experiment (docs/theory/slider-pkm.md §11, Niu2015 §6 and Table 1) as a C²
/// reference for SliderPm3. Design [choice]:
///
/// - **Geometry.** Table 1's 16 points span y ∈ [−40, 40] mm, z ∈ [−130, −50] mm around the
///   paper's centre (0, −90) mm: side 80 mm (the text's 60 mm and its start point (0, 30, −90) mm
///   disagree with the table, §9 item 7; the table is used). In the model frame the square is
///   centred at (y_c, z_c) = (0, 0) by default, inside the box y, z ∈ [−0.07, 0.07] m on which
///   the §7 compensator is trained, with side 0.08 m and β_d = π/6 constant (the table's
///   β_d = 0° is the measurement frame's zero). A paper point (y_p, z_p) mm maps to
///   (y_c, z_c) + side/80 mm · (y_p − 0, z_p + 90) mm.
/// - **Order.** From P1, the middle of the right edge (relative (+side/2, 0)), counter-clockwise
///   in the (y, z) plane as the table numbers it: up to the corner P3, left along the top to P7,
///   down to P11, right along the bottom to P15, up through P16 back to P1. Five segments per lap:
///   P1→P3 (side/2), P3→P7, P7→P11, P11→P15 (side each), P15→P1 (side/2).
/// - **Timing.** Each segment is a rest-to-rest minimum-jerk motion p = a + (b − a) s(u),
///   u = (t − t_j)/T_j, s = 10u³ − 15u⁴ + 6u⁵, with the shortest T_j for which the peak speed
///   1.875 L_j/T_j (at the midpoint) stays ≤ v_max (default 0.1 m/s = 6 m/min, the paper's limit)
///   and the peak acceleration 5.7735 L_j/T_j² stays ≤ a_max (default 0.2 m/s², the range of q̈ on
///   which the §7 compensator is trained; the paper's 1 g per drive is far above it). With the
///   speed bound alone the half edges would peak at 0.411 m/s². Defaults: T = 1.0746 s (half
///   edge, peak 0.0698 m/s), 1.5197 s (edge, peak 0.0987 m/s), 6.708 s per lap (all five
///   segments are acceleration-bound).
/// - **Smoothness.** Velocity and acceleration vanish at every corner and at P1, so the path is C²
///   (continuous acceleration) across segments, laps and the holds; the jerk jumps at the corners.
/// - **Laps.** `laps` laps back to back, with an optional rest of `lap_pause` at P1 between laps.
///   Before t = 0 and after `duration()` the reference holds P1 at rest. NaN t gives NaN.
/// - **Test points.** Mid-edge points (P2, P5, P9, P13, P16) are passed at the midpoint time of
///   their segment (s(1/2) = 1/2); the quarter points (P4, P6, P8, P10, P12, P14) at
///   u = s⁻¹(1/4) ≈ 0.35944 or s⁻¹(3/4) = 1 − s⁻¹(1/4) , computed by bisection at construction.
class PkmSquare {
 public:
  using Params = PkmSquareParams;
  static constexpr std::size_t kNumSegments = 5;
  static constexpr std::size_t kNumTestPoints = 16;

  explicit PkmSquare(const Params& p = Params{}) : p_(p) {
    p_.validate();
    // Segment end points in units of the side, relative to the centre: P1, P3, P7, P11, P15, P1.
    constexpr std::array<std::array<double, 2>, kNumSegments + 1> kCorners = {
        {{0.5, 0.0}, {0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.0}}};
    for (std::size_t j = 0; j <= kNumSegments; ++j) {
      waypoints_[j] = Vector3d(p_.centre_y + p_.side * kCorners[j][0], p_.centre_z + p_.side * kCorners[j][1], p_.beta);
    }
    starts_[0] = 0.0;
    for (std::size_t j = 0; j < kNumSegments; ++j) {
      const double length = (waypoints_[j + 1] - waypoints_[j]).norm();
      // The shortest rest-to-rest quintic within both bounds: speed 1.875 L/T ≤ v_max and
      // acceleration 5.7735 L/T² ≤ a_max.
      durations_[j] = std::max(kMinimumJerkPeakRate * length / p_.max_speed,
                               std::sqrt(kMinimumJerkPeakCurvature * length / p_.max_acceleration));
      starts_[j + 1] = starts_[j] + durations_[j];
      peak_acceleration_ =
          std::max(peak_acceleration_, kMinimumJerkPeakCurvature * length / (durations_[j] * durations_[j]));
      peak_speed_ = std::max(peak_speed_, kMinimumJerkPeakRate * length / durations_[j]);
    }
    motion_duration_ = starts_[kNumSegments];
    lap_duration_ = motion_duration_ + p_.lap_pause;
    duration_ = p_.laps * motion_duration_ + (p_.laps - 1) * p_.lap_pause;

    // Test point m (label P{m+1}) lies m quarter sides along the lap from P1; the segments start at
    // 0, 2, 6, 10, 14 quarter sides and the lap ends at 16.
    constexpr std::array<int, kNumSegments + 1> kQuarterStarts = {0, 2, 6, 10, 14, 16};
    for (std::size_t m = 0; m < kNumTestPoints; ++m) {
      std::size_t j = 0;
      while (kQuarterStarts[j + 1] <= static_cast<int>(m)) ++j;
      const double fraction = static_cast<double>(static_cast<int>(m) - kQuarterStarts[j]) /
                              static_cast<double>(kQuarterStarts[j + 1] - kQuarterStarts[j]);
      PkmSquareTestPoint& tp = test_points_[m];
      tp.paper = kNiu2015Table1[m];
      tp.label = tp.paper.label;
      tp.position = waypoints_[j] + fraction * (waypoints_[j + 1] - waypoints_[j]);
      tp.time = starts_[j] + durations_[j] * minimum_jerk_inverse(fraction);
    }
  }

  /// q_d(t), q̇_d(t), q̈_d(t) (class comment). Allocation-free; holds P1 at rest for t ≤ 0 and
  /// t ≥ duration() (and during the pauses between laps); NaN t gives NaN entries.
  [[nodiscard]] TaskSample evaluate(double t) const noexcept {
    TaskSample out;
    if (std::isnan(t)) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      out.position.setConstant(nan);
      out.velocity.setConstant(nan);
      out.acceleration.setConstant(nan);
      return out;
    }
    out.position = waypoints_[0];
    if (!(t > 0.0) || t >= duration_) return out;
    double lap = std::floor(t / lap_duration_);
    const auto last_lap = static_cast<double>(p_.laps - 1);
    if (lap > last_lap) lap = last_lap;
    if (lap < 0.0) lap = 0.0;
    double tl = t - lap * lap_duration_;
    if (tl < 0.0) tl = 0.0;
    if (tl >= motion_duration_) return out;  // resting at P1 between laps
    std::size_t j = 0;
    while (j + 1 < kNumSegments && tl >= starts_[j + 1]) ++j;
    const double seg_duration = durations_[j];
    const MinimumJerkProfile m = minimum_jerk((tl - starts_[j]) / seg_duration);
    const Vector3d delta = waypoints_[j + 1] - waypoints_[j];
    out.position = waypoints_[j] + m.s * delta;
    out.velocity = (m.ds / seg_duration) * delta;
    out.acceleration = (m.dds / (seg_duration * seg_duration)) * delta;
    return out;
  }

  [[nodiscard]] const Params& params() const noexcept { return p_; }

  /// Moving time of one lap, Σ T_j [s] (6.708 s by default).
  [[nodiscard]] double motion_duration() const noexcept { return motion_duration_; }
  /// Period of the laps: motion_duration() + lap_pause [s].
  [[nodiscard]] double lap_duration() const noexcept { return lap_duration_; }
  /// Time at which the last lap ends: laps · motion_duration() + (laps − 1) · lap_pause [s].
  [[nodiscard]] double duration() const noexcept { return duration_; }

  /// Start times of the five segments within a lap, and the end of the motion as the sixth [s].
  [[nodiscard]] const std::array<double, kNumSegments + 1>& segment_start_times() const noexcept { return starts_; }
  /// Durations T_j = max(1.875 L_j / v_max, √(5.7735 L_j / a_max)) of the five segments [s].
  [[nodiscard]] const std::array<double, kNumSegments>& segment_durations() const noexcept { return durations_; }
  /// q_d at the segment ends: P1, P3, P7, P11, P15, P1 (model frame) [m, m, rad].
  [[nodiscard]] const std::array<Vector3d, kNumSegments + 1>& waypoints() const noexcept { return waypoints_; }

  /// Largest peak speed ‖q̇_d‖ of the segments, ≤ v_max [m/s].
  [[nodiscard]] double peak_speed() const noexcept { return peak_speed_; }
  /// Largest peak ‖q̈_d‖ of the segments, max_j 5.7735 L_j/T_j², ≤ a_max [m/s²].
  [[nodiscard]] double peak_acceleration() const noexcept { return peak_acceleration_; }

  /// The 16 test points of Table 1, P1 .. P16 in lap order.
  [[nodiscard]] const std::array<PkmSquareTestPoint, kNumTestPoints>& test_points() const noexcept {
    return test_points_;
  }

 private:
  Params p_;
  std::array<Vector3d, kNumSegments + 1> waypoints_{};
  std::array<double, kNumSegments + 1> starts_{};
  std::array<double, kNumSegments> durations_{};
  std::array<PkmSquareTestPoint, kNumTestPoints> test_points_{};
  double motion_duration_ = 0.0;
  double lap_duration_ = 0.0;
  double duration_ = 0.0;
  double peak_acceleration_ = 0.0;
  double peak_speed_ = 0.0;
};

/// The paper's error at one of the square's test points (measured − desired, mm, mm, degrees).
[[nodiscard]] constexpr PaperPose paper_error(const PkmSquareTestPoint& point, PaperController controller) noexcept {
  return paper_error(point.paper, controller);
}

static_assert(ReferenceGenerator<PkmCircle, TaskSample>);
static_assert(ReferenceGenerator<PkmSquare, TaskSample>);

}  // namespace daectl::trajectories
