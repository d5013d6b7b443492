#pragma once
/// \file
/// A point mass on a circle of radius r under gravity, with viscous damping and a force input
/// in the plane: the smallest constrained mechanism with an input, written against the public
/// concept only (as a user would), in a castable and in a plain-double variant.
///
/// q = (x, y) [m], g(q) = ½(‖q‖² − r²) = 0, M = m I, h = (c ẋ, c ẏ + m g_0), B = I,
/// Ġ v = ‖v‖².
///
/// Not merged with driven_pendulum.hpp, also a point mass on a circle: this one is the
/// scleronomic form (`constraints(q)`, no t) with gravity and damping and the castable/plain
/// switch; that one the rheonomic form (`constraints(q, t)`, ∂g/∂t ≠ 0) with an exact solution.
/// The two signatures of the concept are what the pair tests. The rank-deficient circle of
/// tests/sim/test_user_models.cpp (`DuplicatedConstraint`) is invalid on purpose and stays there,
/// outside this directory, whose models all pass the conformance suite.

#include <Eigen/Core>

#include "daectl/core/types.hpp"

namespace daectl_test_models {

template <bool kCastable, class ScalarType = double>
struct PointOnCircle {
  using Scalar = ScalarType;
  static constexpr int kNumCoordinates = 2, kNumConstraints = 1, kNumInputs = 2;
  using Q = daectl::Vector<Scalar, 2>;
  double mass = 0.7, radius = 0.4, gravity = 9.81, damping = 0.2;
  daectl::Matrix<Scalar, 2, 2> mass_matrix(const Q&) const { return daectl::Matrix<Scalar, 2, 2>::Identity() * Scalar(mass); }
  Q bias_forces(const Q&, const Q& v) const { return Q(Scalar(damping) * v(0), Scalar(damping) * v(1) + Scalar(mass * gravity)); }
  daectl::Matrix<Scalar, 2, 2> input_matrix(const Q&) const { return daectl::Matrix<Scalar, 2, 2>::Identity(); }
  daectl::Vector<Scalar, 1> constraints(const Q& q) const {
    return daectl::Vector<Scalar, 1>(Scalar(0.5) * (q.squaredNorm() - Scalar(radius * radius)));
  }
  daectl::Matrix<Scalar, 1, 2> constraint_jacobian(const Q& q) const { return q.transpose(); }
  daectl::Vector<Scalar, 1> constraint_bias(const Q&, const Q& v) const { return daectl::Vector<Scalar, 1>(v.squaredNorm()); }
  template <class T>
    requires kCastable
  PointOnCircle<kCastable, T> cast() const {
    return PointOnCircle<kCastable, T>{mass, radius, gravity, damping};
  }
};

}  // namespace daectl_test_models
