#pragma once
/// \file
/// A pendulum of length L (point mass m, no gravity) whose pivot is driven on a circle of radius
/// R at angular rate ω: p(t) = R (cos ωt, sin ωt); a time-dependent (rheonomic) constraint
/// written against the public concept only. Constraint g(q, t) = ½(|q − p|² − L²),
/// G = (q − p)ᵀ, ∂g/∂t = −(q − p)·ṗ, and the acceleration bias b = |v − ṗ|² − (q − p)·p̈.
/// The mass moving on the circle of radius R + L in phase with the pivot is an exact solution
/// (the rod is radial and its tension supplies the centripetal force): λ = m (R + L) ω² / L.
/// An input force u (B = I) lets a sampled loop push it off that solution.
/// (tests/sim/test_user_models.cpp simulates it against that solution; tests/conformance checks
/// its properties.) Kept apart from point_on_circle.hpp on purpose: it is the time-dependent
/// form of the concept, that one the time-free form (see there).

#include <Eigen/Core>
#include <cmath>

#include "daectl/core/types.hpp"

namespace daectl_test_models {

template <class ScalarType = double>
struct DrivenPendulum {
  using Scalar = ScalarType;
  static constexpr int kNumCoordinates = 2, kNumConstraints = 1, kNumInputs = 2;
  using Q = daectl::Vector<Scalar, 2>;
  double mass = 0.5, length = 0.3, radius = 0.2, omega = 5.0;
  Eigen::Vector2d pivot(double t) const { return radius * Eigen::Vector2d(std::cos(omega * t), std::sin(omega * t)); }
  Eigen::Vector2d pivot_velocity(double t) const { return radius * omega * Eigen::Vector2d(-std::sin(omega * t), std::cos(omega * t)); }
  Eigen::Vector2d pivot_acceleration(double t) const { return -omega * omega * pivot(t); }

  daectl::Matrix<Scalar, 2, 2> mass_matrix(const Q&) const { return daectl::Matrix<Scalar, 2, 2>::Identity() * Scalar(mass); }
  Q bias_forces(const Q&, const Q&) const { return Q::Zero(); }
  daectl::Matrix<Scalar, 2, 2> input_matrix(const Q&) const { return daectl::Matrix<Scalar, 2, 2>::Identity(); }
  daectl::Vector<Scalar, 1> constraints(const Q& q, double t) const {
    const Q r = q - pivot(t).template cast<Scalar>();
    return daectl::Vector<Scalar, 1>(Scalar(0.5) * (r.squaredNorm() - Scalar(length * length)));
  }
  daectl::Matrix<Scalar, 1, 2> constraint_jacobian(const Q& q, double t) const {
    return (q - pivot(t).template cast<Scalar>()).transpose();
  }
  daectl::Vector<Scalar, 1> constraint_time_derivative(const Q& q, double t) const {
    return daectl::Vector<Scalar, 1>(-(q - pivot(t).template cast<Scalar>()).dot(pivot_velocity(t).template cast<Scalar>()));
  }
  daectl::Vector<Scalar, 1> constraint_bias(const Q& q, const Q& v, double t) const {
    const Q r = q - pivot(t).template cast<Scalar>();
    const Q w = v - pivot_velocity(t).template cast<Scalar>();
    return daectl::Vector<Scalar, 1>(w.squaredNorm() - r.dot(pivot_acceleration(t).template cast<Scalar>()));
  }
  template <class T>
  DrivenPendulum<T> cast() const {
    return DrivenPendulum<T>{mass, length, radius, omega};
  }

  /// The exact solution: position, velocity and multiplier at t.
  Eigen::Vector2d exact_position(double t) const { return (radius + length) / radius * pivot(t); }
  Eigen::Vector2d exact_velocity(double t) const { return (radius + length) / radius * pivot_velocity(t); }
  double exact_multiplier() const { return mass * (radius + length) * omega * omega / length; }
};

}  // namespace daectl_test_models
