#pragma once
/// \file
/// Rigid contact surfaces in the plane of a planar arm: the scalar constraint φ(X) = 0 on the
/// contact point X = (x, y) [m], with its gradient and Hessian (docs/theory/arm-on-wall.md §1, §4).
///
/// A surface is any value type satisfying `daectl::models::PlanarSurface`:
///
/// | member | returns | size |
/// |---|---|---|
/// | `using Scalar` | the scalar type | |
/// | `value(X)` | φ(X) [m]; φ > 0 on the free side, φ = 0 on the surface | scalar |
/// | `gradient(X)` | φ_X = ∂φ/∂X | 1×2 |
/// | `hessian(X)` | φ_XX = ∂²φ/∂X² (symmetric) | 2×2 |
/// | `template <class T> cast() const` | the same surface on scalar T | |
///
/// The multiplier of the arm (models/planar_arm.hpp) is physical only if the constraint is in
/// metres with a unit gradient on the surface, |φ_X| = 1 where φ = 0; both built-in surfaces
/// are normalized that way, and a user surface should be too. The gradient then is the unit
/// normal n̂ pointing into the free side, and λ > 0 means that the arm presses on the surface.
///
/// Built-in surfaces:
/// - `InclinedWall`: the straight wall of ParraVega2001 §6 (docs/theory/arm-on-wall.md §4), default slope angle
///   θ_w = 0.804 rad through (1 m, 0): φ(X) = −sin θ_w (x − x_w) − cos θ_w y, the free side
///   (containing the base for x_w > 0) has φ > 0, n̂ = −(sin θ_w, cos θ_w).
/// - `CircularSurface`: a circle of centre c and radius R,
///   φ(X) = s (|X − c|² − R²)/(2R) with s = +1 when the free side is outside the circle (a
///   round obstacle) and s = −1 when it is inside (a bore). φ is a polynomial, so it is smooth
///   everywhere (also at the centre) and |φ_X| = 1 on the circle; off the circle φ is not the
///   distance, only a defining function of the same zero set.

#include <Eigen/Core>
#include <cmath>
#include <concepts>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "daectl/core/scalar.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::models {


/// The surface interface used by `PlanarArm` (see the file comment).
template <class S>
concept PlanarSurface = requires { typename S::Scalar; } &&
                        requires(const S& s, const Vector<typename S::Scalar, 2>& x) {
                          { s.value(x) } -> std::convertible_to<typename S::Scalar>;
                          { s.gradient(x) } -> std::convertible_to<Matrix<typename S::Scalar, 1, 2>>;
                          { s.hessian(x) } -> std::convertible_to<Matrix<typename S::Scalar, 2, 2>>;
                        };

/// Straight rigid wall in the arm plane (docs/theory/arm-on-wall.md §4).
///
/// The wall line crosses y = 0 at x = x_w (`x_intercept`) with slope −tan θ_w
/// (`slope_angle` θ_w ∈ (0, π)): on the wall y = tan θ_w (x_w − x). The unit normal
/// n̂ = (−sin θ_w, −cos θ_w) points out of the wall toward the side x < x_w at y = 0 (the
/// robot's base for x_w > 0), and
/// \f[ \varphi(X) = \hat n^T X + x_w \sin\theta_w, \quad \varphi_X = \hat n^T, \quad \varphi_{XX} = 0 . \f]
/// In the notation of ParraVega2001 §6, φ = a1 x + b1 y − c1 with a1 = b1·tan θ_w = −sin θ_w,
/// b1 = −cos θ_w, c1 = −x_w sin θ_w. φ is the signed distance from the wall [m].
///
/// Defaults (ParraVega2001 §6 [source]): θ_w = 0.804 rad, x_w = 1 m; the base is 0.7201 m from the
/// wall and the foot of the perpendicular is (0.5186, 0.4997) m.
template <class ScalarT = double>
class InclinedWall {
 public:
  using Scalar = ScalarT;
  using Point = Vector<Scalar, 2>;

  /// Throws std::invalid_argument unless slope_angle ∈ (0, π) and x_intercept is finite.
  explicit InclinedWall(const Scalar& slope_angle = Scalar(0.804), const Scalar& x_intercept = Scalar(1.0))
      : slope_angle_(slope_angle), x_intercept_(x_intercept) {
    require("InclinedWall.slope_angle", slope_angle_, [](double a) { return a > 0.0 && a < std::numbers::pi; },
            "in (0, pi) rad (the wall must cross y = 0 exactly once)");
    require("InclinedWall.x_intercept", x_intercept_, finite_number);
    using std::cos;
    using std::sin;
    normal_ = Point(-sin(slope_angle_), -cos(slope_angle_));
    offset_ = x_intercept_ * sin(slope_angle_);
  }

  const Scalar& slope_angle() const noexcept { return slope_angle_; }
  const Scalar& x_intercept() const noexcept { return x_intercept_; }
  /// n̂ = (−sin θ_w, −cos θ_w): unit normal pointing out of the wall, into the free side.
  const Point& normal() const noexcept { return normal_; }
  /// Unit tangent (−cos θ_w, sin θ_w), pointing "up" the wall (toward increasing y).
  Point tangent() const { return Point(normal_(1), -normal_(0)); }
  /// φ(0) = x_w sin θ_w [m]: the signed distance of the base (origin) from the wall, positive
  /// when the base is on the free side (0.7201 m by default).
  const Scalar& distance_from_origin() const noexcept { return offset_; }
  /// The point of the wall closest to X (the foot of the perpendicular).
  Point closest_point(const Point& x) const { return Point(x - normal_ * value(x)); }

  Scalar value(const Point& x) const { return normal_.dot(x) + offset_; }
  Matrix<Scalar, 1, 2> gradient(const Point&) const { return normal_.transpose(); }
  Matrix<Scalar, 2, 2> hessian(const Point&) const { return Matrix<Scalar, 2, 2>::Zero(); }

  template <class T>
  InclinedWall<T> cast() const {
    return InclinedWall<T>(daectl::scalar_cast<T>(slope_angle_), daectl::scalar_cast<T>(x_intercept_));
  }

 private:
  Scalar slope_angle_;
  Scalar x_intercept_;
  Point normal_;
  Scalar offset_;
};

/// Which side of a closed surface is free (φ > 0).
enum class FreeSide { kOutside, kInside };

/// Circle of centre c and radius R in the arm plane: the example of "any smooth surface a user
/// supplies". φ(X) = s (|X − c|² − R²)/(2R), s = +1 for `FreeSide::kOutside` (default: the arm
/// slides around a round obstacle), s = −1 for `FreeSide::kInside` (inside a bore).
/// φ_X = s (X − c)ᵀ/R (unit on the circle), φ_XX = (s/R) I.
template <class ScalarT = double>
class CircularSurface {
 public:
  using Scalar = ScalarT;
  using Point = Vector<Scalar, 2>;

  /// Throws std::invalid_argument unless the centre is finite and the radius positive and finite.
  CircularSurface(const Point& centre, const Scalar& radius, FreeSide free_side = FreeSide::kOutside)
      : centre_(centre), radius_(radius), free_side_(free_side) {
    require("CircularSurface.centre", centre_, finite_number);
    require("CircularSurface.radius", radius_, positive_finite);
    sign_ = free_side_ == FreeSide::kOutside ? Scalar(1.0) : Scalar(-1.0);
  }

  const Point& centre() const noexcept { return centre_; }
  const Scalar& radius() const noexcept { return radius_; }
  FreeSide free_side() const noexcept { return free_side_; }

  Scalar value(const Point& x) const {
    const Point d = x - centre_;
    return sign_ * (d.squaredNorm() - radius_ * radius_) / (Scalar(2.0) * radius_);
  }
  Matrix<Scalar, 1, 2> gradient(const Point& x) const {
    const Point d = x - centre_;
    return (d * (sign_ / radius_)).transpose();
  }
  Matrix<Scalar, 2, 2> hessian(const Point&) const { return Matrix<Scalar, 2, 2>::Identity() * (sign_ / radius_); }

  template <class T>
  CircularSurface<T> cast() const {
    const Vector<T, 2> c(daectl::scalar_cast<T>(centre_(0)), daectl::scalar_cast<T>(centre_(1)));
    return CircularSurface<T>(c, daectl::scalar_cast<T>(radius_), free_side_);
  }

 private:
  Point centre_;
  Scalar radius_;
  FreeSide free_side_;
  Scalar sign_;
};

static_assert(PlanarSurface<InclinedWall<double>>);
static_assert(PlanarSurface<CircularSurface<double>>);

}  // namespace daectl::models
