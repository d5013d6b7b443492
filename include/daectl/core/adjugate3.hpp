#pragma once
/// \file
/// The adjugate of a 3×3 matrix and the determinant from it: the closed-form inverse
/// A⁻¹ = adj(A) / det(A) that the 3×3 solves of the models use (Delta: the platform block of
/// the constraint Jacobian; slider PKM: JᵀJ). Scalar-generic (double or Eigen AutoDiff), no
/// pivoting and no branch, so a Jacobian through it is exact; the caller decides what a small
/// determinant means (a singularity measure), since nothing here guards against it.

#include <Eigen/Core>

namespace daectl {

/// adj(m), the transposed cofactor matrix: m · adj(m) = det(m) I.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> adjugate3(const Eigen::Matrix<Scalar, 3, 3>& m) {
  Eigen::Matrix<Scalar, 3, 3> adj;
  adj(0, 0) = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
  adj(0, 1) = m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2);
  adj(0, 2) = m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1);
  adj(1, 0) = m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2);
  adj(1, 1) = m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0);
  adj(1, 2) = m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2);
  adj(2, 0) = m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0);
  adj(2, 1) = m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1);
  adj(2, 2) = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
  return adj;
}

/// det(m) by the first row of m against the first column of its adjugate (no extra products).
template <class Scalar>
Scalar determinant_from_adjugate3(const Eigen::Matrix<Scalar, 3, 3>& m, const Eigen::Matrix<Scalar, 3, 3>& adj) {
  return m(0, 0) * adj(0, 0) + m(0, 1) * adj(1, 0) + m(0, 2) * adj(2, 0);
}

}  // namespace daectl
