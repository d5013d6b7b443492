#pragma once
/// \file
/// m ẍ + c ẋ + k x = u: the smallest model, n = 1 with no constraint (m = 0) and one input,
/// written against the public concept only (tests/sim/test_user_models.cpp checks a sampled PID
/// on it against the exact discrete loop; tests/conformance checks its properties).

#include <Eigen/Core>

#include "daectl/core/types.hpp"

namespace daectl_test_models {

template <class ScalarType = double>
struct Oscillator {
  using Scalar = ScalarType;
  static constexpr int kNumCoordinates = 1, kNumConstraints = 0, kNumInputs = 1;
  using Q = daectl::Vector<Scalar, 1>;
  double mass = 2.0, damping = 0.3, stiffness = 8.0;
  daectl::Matrix<Scalar, 1, 1> mass_matrix(const Q&) const { return daectl::Matrix<Scalar, 1, 1>::Constant(Scalar(mass)); }
  Q bias_forces(const Q& q, const Q& v) const { return Q(damping * v(0) + stiffness * q(0)); }
  daectl::Matrix<Scalar, 1, 1> input_matrix(const Q&) const { return daectl::Matrix<Scalar, 1, 1>::Constant(Scalar(1)); }
  daectl::Vector<Scalar, 0> constraints(const Q&) const { return {}; }
  daectl::Matrix<Scalar, 0, 1> constraint_jacobian(const Q&) const { return {}; }
  daectl::Vector<Scalar, 0> constraint_bias(const Q&, const Q&) const { return {}; }
  template <class T>
  Oscillator<T> cast() const {
    return Oscillator<T>{mass, damping, stiffness};
  }
};

}  // namespace daectl_test_models
