#pragma once
/// \file
/// Cartesian pendulum: a point mass on a massless rod, in Cartesian coordinates with one
/// holonomic constraint (docs/theory/ggl-sampled-loop.md §11.1). It is written the way a user writes a model
/// for daectl: a small value type that satisfies `daectl::ConstrainedModel`.
///
/// | index | symbol | unit |
/// |---|---|---|
/// | q0, q1 | x, y (y up) | m |
/// | v0, v1 | ẋ, ẏ | m/s |
/// | λ | rod tension per unit mass, with c(q) = ½(x² + y² − L²) | N/kg/m |
///
/// Equations: M v̇ + (0, m g) + Gᵀλ = 0, c(q) = 0, G = (x, y). With unit mass and length,
/// released from the horizontal at rest, the multiplier equals the tension per unit mass
/// λ = (|v|² − g y)/L² = −3 g y. For g = 4 K(1/√2)² = 13.7503716… the period is exactly 2 s.

#include <cmath>
#include <stdexcept>
#include <string>

#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::models {

template <class Scalar = double>
struct CartesianPendulumParams {
  Scalar mass = 1.0;    ///< [kg]
  Scalar length = 1.0;  ///< [m]
  /// [m/s²]; the default makes the period from the horizontal release exactly 2 s.
  Scalar gravity = 13.750371636040745654980191559621114395801712;

  /// Throws std::invalid_argument("CartesianPendulumParams.<field> = <value>: must be positive and finite").
  void validate() const {
    require("CartesianPendulumParams.mass", mass, positive_finite);
    require("CartesianPendulumParams.length", length, positive_finite);
    require("CartesianPendulumParams.gravity", gravity, positive_finite);
  }
  template <class T>
  CartesianPendulumParams<T> cast() const {
    return {T(mass), T(length), T(gravity)};
  }
};

template <class ScalarType = double>
class CartesianPendulum {
 public:
  using Scalar = ScalarType;
  using Params = CartesianPendulumParams<Scalar>;
  static constexpr int kNumCoordinates = 2;
  static constexpr int kNumConstraints = 1;
  static constexpr int kNumInputs = 0;
  using Coordinates = Vector<Scalar, 2>;

  explicit CartesianPendulum(const Params& p = Params{}) : params_(p) { params_.validate(); }
  const Params& params() const noexcept { return params_; }

  Matrix<Scalar, 2, 2> mass_matrix(const Coordinates&) const {
    return Matrix<Scalar, 2, 2>::Identity() * params_.mass;
  }
  Coordinates bias_forces(const Coordinates&, const Coordinates&) const {
    return Coordinates(Scalar(0), params_.mass * params_.gravity);
  }
  Matrix<Scalar, 2, 0> input_matrix(const Coordinates&) const { return {}; }
  Vector<Scalar, 1> constraints(const Coordinates& q) const {
    return Vector<Scalar, 1>(Scalar(0.5) * (q.squaredNorm() - params_.length * params_.length));
  }
  Matrix<Scalar, 1, 2> constraint_jacobian(const Coordinates& q) const { return q.transpose(); }
  /// Ġ v = |v|².
  Vector<Scalar, 1> constraint_bias(const Coordinates&, const Coordinates& v) const {
    return Vector<Scalar, 1>(v.squaredNorm());
  }

  template <class T>
  CartesianPendulum<T> cast() const {
    return CartesianPendulum<T>(params_.template cast<T>());
  }

  Scalar energy(const Coordinates& q, const Coordinates& v) const {
    return Scalar(0.5) * params_.mass * v.squaredNorm() + params_.mass * params_.gravity * q(1);
  }

 private:
  Params params_;
};

}  // namespace daectl::models
