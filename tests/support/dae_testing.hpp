#pragma once
/// Central-difference iteration matrix ∂F/∂y + c_j ∂F/∂ẏ of a DaeSystem, to check the
/// analytic or AutoDiff `jacobian()` against (the directional derivative of
/// F(y + h e_j, ẏ + c_j h e_j) for each column j).

#include <gtest/gtest.h>

namespace daectl::testing {

template <class System>
::testing::AssertionResult finite_difference_iteration_matrix(System& system, double t, double cj,
                                                              const typename System::StateVector& y,
                                                              const typename System::StateVector& yp,
                                                              typename System::JacobianMatrix& out, double h = 1e-6) {
  for (int j = 0; j < System::kSize; ++j) {
    typename System::StateVector yh = y, yph = yp;
    typename System::StateVector rp = System::StateVector::Zero(), rm = System::StateVector::Zero();
    yh(j) += h;
    yph(j) += cj * h;
    if (system.residual(t, yh, yph, rp) != 0) return ::testing::AssertionFailure() << "residual failed at +h, column " << j;
    yh(j) -= 2 * h;
    yph(j) -= 2 * cj * h;
    if (system.residual(t, yh, yph, rm) != 0) return ::testing::AssertionFailure() << "residual failed at -h, column " << j;
    out.col(j) = (rp - rm) / (2 * h);
  }
  return ::testing::AssertionSuccess();
}

}  // namespace daectl::testing
