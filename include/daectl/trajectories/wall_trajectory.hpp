#pragma once
/// \file
/// Desired motion of the two-link arm on the inclined wall and the desired contact force
/// (docs/theory/arm-on-wall.md §7, (30)–(32)).
///
/// x_d(t) = x0 − A sin(ω t), y_d(t) = y0 + B sin(ω t) (the form printed in ParraVega2001 §6) with,
/// by default, y0 = tan θ_w (x_w − x0) and B = A tan θ_w, i.e. y_d = tan θ_w (x_w − x_d): X_d
/// stays on the wall φ(X) = 0; λ_d(t) = λ0 + λ1 cos(ω_λ t). Joint references by IK on the
/// elbow branch: q̇_d = J_x⁻¹ Ẋ_d, q̈_d = J_x⁻¹ (Ẍ_d − J̇_x q̇_d); they satisfy φ(q_d) = 0 and
/// J_φ q̇_d = 0, which the controller requires (docs/theory/arm-on-wall.md §1 "desired trajectories
/// consistent with φ", §7).
///
/// The constructor rejects (std::invalid_argument naming the field, the value and the first
/// time t ∈ [0, 2π/|ω|) where it happens) a path that
/// - leaves the wall: |φ(X_d(t))| > `on_wall_tolerance` (possible only with an explicit y0 or B);
/// - leaves the reachable annulus |l1 − l2| ≤ |X_d| ≤ l1 + l2;
/// - comes near a singular configuration of the IK: |sin q2d| = |det J_x|/(l1 l2) below
///   `singularity_margin` (the elbow stretched or folded, where q̇_d = J_x⁻¹ Ẋ_d blows up).
/// All three are exact: X_d(t) = P0 + s D with s = sin ωt ∈ [−1, 1], so φ(X_d) is affine in
/// s and |X_d|² quadratic, and cos q2d is monotone in |X_d|².
///
/// | member of `ArmWallReference` | symbol | unit |
/// |---|---|---|
/// | `position`, `velocity`, `acceleration` | q_d, q̇_d, q̈_d | rad, rad/s, rad/s² |
/// | `cartesian`, `cartesian_velocity` | X_d, Ẋ_d | m, m/s |
/// | `force`, `force_rate` | λ_d, λ̇_d | model units of λ (N·m² for the wall of §4), per s |
///
/// `evaluate(t, out)` is `noexcept`, allocation-free and reports a failure as a
/// `KinematicStatus`: a `ReferenceGenerator<ArmWallReference>` (core/reference.hpp), the
/// reference input of `controllers::TsmForcePosition`. `describe_failure(t)` says why it fails
/// at t; `at(t)` is the throwing convenience for set-up code and tests.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "daectl/core/dense_lu.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/models/planar_surface.hpp"

namespace daectl::trajectories {

struct ArmWallReference {
  Vector<double, 2> position = Vector<double, 2>::Zero();
  Vector<double, 2> velocity = Vector<double, 2>::Zero();
  Vector<double, 2> acceleration = Vector<double, 2>::Zero();
  Vector<double, 2> cartesian = Vector<double, 2>::Zero();
  Vector<double, 2> cartesian_velocity = Vector<double, 2>::Zero();
  double force = 0.0;
  double force_rate = 0.0;
};

struct WallTrajectoryParams {
  double x0 = 0.7;             ///< centre of the stroke along x [m] [reconstructed]
  double amplitude = 0.1;      ///< A [m] [reconstructed]
  double omega = 1.0;          ///< ω [rad/s]
  double force_offset = 20.0;  ///< λ0 [source: λ_d = 20 + cos 5t]
  double force_amplitude = 1.0;
  double force_omega = 5.0;
  /// y0 of y_d = y0 + B sin ωt [m]; NaN (default): on the wall, tan θ_w (x_w − x0).
  double y0 = std::numeric_limits<double>::quiet_NaN();
  /// B of y_d = y0 + B sin ωt [m]; NaN (default): on the wall, A tan θ_w.
  double y_amplitude = std::numeric_limits<double>::quiet_NaN();
  /// Largest accepted |φ(X_d(t))| [m] [choice: the 1e-9 m constraint-residual target of the
  /// closed loop, below which an off-wall reference would not be visible in the tracking].
  double on_wall_tolerance = 1e-9;
  /// Smallest accepted |sin q2d| along the path [choice: 0.05, the elbow at least 2.9° from
  /// stretched or folded; |det J_x| = l1 l2 |sin q2d|]. On the default task |sin q2d| ≥ 0.66.
  double singularity_margin = 0.05;

  /// Throws std::invalid_argument("WallTrajectoryParams.<field> = <value>: must be …").
  void validate() const {
    require("WallTrajectoryParams.x0", x0, finite_number);
    require("WallTrajectoryParams.amplitude", amplitude, non_negative_finite);
    require("WallTrajectoryParams.omega", omega, finite_number);
    require("WallTrajectoryParams.force_offset", force_offset, finite_number);
    require("WallTrajectoryParams.force_amplitude", force_amplitude, finite_number);
    require("WallTrajectoryParams.force_omega", force_omega, finite_number);
    const Requirement finite_or_on_wall{[](double v) { return !std::isinf(v); }, "finite (or NaN: on the wall)"};
    require("WallTrajectoryParams.y0", y0, finite_or_on_wall);
    require("WallTrajectoryParams.y_amplitude", y_amplitude, finite_or_on_wall);
    require("WallTrajectoryParams.on_wall_tolerance", on_wall_tolerance, non_negative_finite);
    require("WallTrajectoryParams.singularity_margin", singularity_margin,
            [](double v) { return v >= 0.0 && v < 1.0; }, "in [0, 1)");
  }
};

/// The reference of §7 for a two-link arm on an `InclinedWall`.
class WallTrajectory {
 public:
  using Arm = models::PlanarArm<2, models::InclinedWall<double>, double>;

  /// Throws std::invalid_argument for bad parameters and for a path that leaves the wall,
  /// leaves the workspace or comes near an IK singularity (file comment), naming the field,
  /// the value, the time and the point.
  WallTrajectory(const Arm& arm, WallTrajectoryParams p = {}) : arm_(arm), p_(p) {
    p_.validate();
    const double slope = std::tan(arm_.surface().slope_angle());
    y0_ = std::isnan(p_.y0) ? slope * (arm_.surface().x_intercept() - p_.x0) : p_.y0;
    y_amplitude_ = std::isnan(p_.y_amplitude) ? slope * p_.amplitude : p_.y_amplitude;
    check_path();
  }

  [[nodiscard]] KinematicStatus evaluate(double t, ArmWallReference& out) const noexcept {
    const double s = std::sin(p_.omega * t), c = std::cos(p_.omega * t);
    Vector<double, 2> ddx;
    if (on_wall_by_construction()) {
      // y_d = tan θ_w (x_w − x_d) evaluated as such: φ(X_d) = 0 to round-off at every t.
      const double slope = std::tan(arm_.surface().slope_angle());
      const double xd = p_.x0 - p_.amplitude * s;
      const double dxd = -p_.amplitude * p_.omega * c;
      const double ddxd = p_.amplitude * p_.omega * p_.omega * s;
      out.cartesian = Vector<double, 2>(xd, slope * (arm_.surface().x_intercept() - xd));
      out.cartesian_velocity = Vector<double, 2>(dxd, -slope * dxd);
      ddx = Vector<double, 2>(ddxd, -slope * ddxd);
    } else {
      out.cartesian = centre() + s * stroke();
      out.cartesian_velocity = (p_.omega * c) * stroke();
      ddx = (-p_.omega * p_.omega * s) * stroke();
    }
    const KinematicStatus st = arm_.try_inverse_kinematics(out.cartesian, out.position);
    if (st != KinematicStatus::kOk) return st;
    const Matrix<double, 2, 2> jx = arm_.end_effector_jacobian(out.position);
    if (!(std::abs(jx(0, 0) * jx(1, 1) - jx(0, 1) * jx(1, 0)) > 1e-9)) return KinematicStatus::kSerialSingular;
    const DenseLu<2> lu(jx);
    out.velocity = lu.solve(out.cartesian_velocity);
    const Matrix<double, 2, 2> jxd = arm_.end_effector_jacobian_derivative(out.position, out.velocity);
    out.acceleration = lu.solve(Vector<double, 2>(ddx - jxd * out.velocity));
    out.force = p_.force_offset + p_.force_amplitude * std::cos(p_.force_omega * t);
    out.force_rate = -p_.force_amplitude * p_.force_omega * std::sin(p_.force_omega * t);
    return KinematicStatus::kOk;
  }

  /// Throwing form: std::domain_error naming t, X_d and the reason (`describe_failure`).
  [[nodiscard]] ArmWallReference at(double t) const {
    ArmWallReference out;
    if (evaluate(t, out) != KinematicStatus::kOk) {
      std::ostringstream os;
      os << "wall reference unreachable at t = " << t << " s: " << describe_failure(t);
      throw std::domain_error(os.str());
    }
    return out;
  }

  /// Why `evaluate` fails at t, e.g. "X_d = (1.9, -0.8) m: unreachable"; "ok" where it does not.
  [[nodiscard]] std::string describe_failure(double t) const {
    ArmWallReference out;
    const KinematicStatus st = evaluate(t, out);
    if (st == KinematicStatus::kOk) return std::string(to_string(st));
    return "X_d = " + format_vector(out.cartesian) + " m: " + std::string(to_string(st));
  }

  [[nodiscard]] const WallTrajectoryParams& params() const noexcept { return p_; }
  /// Period of the path, 2π/|ω| [s] (+inf for ω = 0).
  [[nodiscard]] double period() const noexcept {
    return p_.omega != 0.0 ? 2.0 * std::numbers::pi / std::abs(p_.omega) : std::numeric_limits<double>::infinity();
  }

 private:
  [[nodiscard]] bool on_wall_by_construction() const noexcept { return std::isnan(p_.y0) && std::isnan(p_.y_amplitude); }
  /// X_d(t) = P0 + sin(ωt) D [m] with P0 = (x0, y0), D = (−A, B).
  [[nodiscard]] Vector<double, 2> centre() const noexcept { return {p_.x0, y0_}; }
  [[nodiscard]] Vector<double, 2> stroke() const noexcept { return {-p_.amplitude, y_amplitude_}; }
  /// Does the path move at all (s = sin ωt spans [−1, 1]) or stay at P0 (s = 0)?
  [[nodiscard]] bool moves() const noexcept { return p_.omega != 0.0 && stroke().squaredNorm() > 0.0; }

  /// The first t ∈ [0, 2π/|ω|) with sin(ωt) = s (0 for a path at rest).
  [[nodiscard]] double first_time_with_sine(double s) const noexcept {
    if (!moves()) return 0.0;
    const double target = p_.omega > 0.0 ? s : -s;  // sin(ωt) = s ⇔ sin(|ω|t) = target
    const double a = std::asin(std::clamp(target, -1.0, 1.0));
    const double two_pi = 2.0 * std::numbers::pi;
    const double first = a >= 0.0 ? a : a + two_pi;   // the branch a (mod 2π)
    const double second = std::numbers::pi - a;        // the branch π − a, already in (0, 2π)
    return std::min(first, second) / std::abs(p_.omega);
  }

  [[noreturn]] void reject(const std::string& what, double s) const {
    const double t = first_time_with_sine(s);
    const Vector<double, 2> x = centre() + s * stroke();
    std::ostringstream os;
    os.precision(10);
    os << "WallTrajectoryParams: " << what << " at t = " << t << " s";
    if (moves()) os << " (and every " << period() << " s)";
    os << ": X_d = " << format_vector(x) << " m (x0 = " << p_.x0 << " m, amplitude = " << p_.amplitude
       << " m, y0 = " << y0_ << " m, y_amplitude = " << y_amplitude_ << " m)";
    throw std::invalid_argument(os.str());
  }

  /// The three path checks of the file comment, exact over s = sin ωt ∈ [−1, 1].
  void check_path() const {
    const double s_lo = moves() ? -1.0 : 0.0, s_hi = moves() ? 1.0 : 0.0;
    // φ(P0 + s D) is affine in s: its extremes are at the ends.
    for (double s : {s_lo, s_hi}) {
      const double phi = arm_.surface().value(Vector<double, 2>(centre() + s * stroke()));
      if (!(std::abs(phi) <= p_.on_wall_tolerance)) {
        std::ostringstream os;
        os.precision(10);
        os << "desired path off the wall: phi(X_d) = " << phi << " m, |phi| above on_wall_tolerance = " << p_.on_wall_tolerance
           << " m";
        reject(os.str(), s);
      }
    }
    // |P0 + s D|² is quadratic in s: extremes at the ends and at the vertex s* = −P0·D/|D|².
    double s_near = s_lo, s_far = s_lo;
    auto consider = [&](double s) {
      const double r = (centre() + s * stroke()).norm();
      if (r < (centre() + s_near * stroke()).norm()) s_near = s;
      if (r > (centre() + s_far * stroke()).norm()) s_far = s;
    };
    consider(s_hi);
    if (moves()) consider(std::clamp(-centre().dot(stroke()) / stroke().squaredNorm(), -1.0, 1.0));
    const double l1 = arm_.params().link_length(0), l2 = arm_.params().link_length(1);
    for (double s : {s_near, s_far}) {
      const double r = (centre() + s * stroke()).norm();
      const double cos_q2 = (r * r - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
      std::ostringstream os;
      os.precision(10);
      if (!(cos_q2 >= -1.0 && cos_q2 <= 1.0)) {
        os << "desired path out of reach: |X_d| = " << r << " m outside the reachable annulus [" << std::abs(l1 - l2) << ", "
           << l1 + l2 << "] m";
        reject(os.str(), s);
      }
      const double sin_q2 = std::sqrt(std::max(0.0, 1.0 - cos_q2 * cos_q2));
      if (sin_q2 < p_.singularity_margin) {
        os << "desired path through a near-singular configuration of the IK (elbow " << (cos_q2 > 0.0 ? "stretched" : "folded")
           << "): |sin q2d| = " << sin_q2 << " below singularity_margin = " << p_.singularity_margin << ", |X_d| = " << r
           << " m";
        reject(os.str(), s);
      }
    }
  }

  Arm arm_;
  WallTrajectoryParams p_;
  double y0_ = 0.0;
  double y_amplitude_ = 0.0;
};

}  // namespace daectl::trajectories
