// Private to daectl (a detail/ header, not API): the least-squares solver of the RBF training.
#pragma once
/// \file
/// Least squares by an unblocked Householder QR of the augmented matrix [A | B].

#include <Eigen/Core>
#include <Eigen/Householder>

namespace daectl::approximation::detail {

/// Solves min_X ‖A X − B‖_F for the augmented matrix `ab` = [A | B] (A: its first `cols`
/// columns, full column rank, at least `cols` rows; B: the rest) and writes X (cols × B's
/// columns) into `x`. `ab` is overwritten: the reflections triangularize A in place and apply
/// Qᵀ to B as a by-product, so Qᵀ is never formed; then R X = (QᵀB)_top.
///
/// Unblocked on purpose: Eigen 3.4's blocked Householder code draws a false
/// -Wmaybe-uninitialized from GCC 12 that no pragma here can silence; the cost difference at
/// the sizes of an RBF fit is small (measured in benchmarks/bench_rbf.cpp).
template <class Solution>
void householder_least_squares(Eigen::MatrixXd& ab, Eigen::Index cols, Solution& x) {
  Eigen::VectorXd work(ab.cols());
  for (Eigen::Index k = 0; k < cols; ++k) {
    const Eigen::Index len = ab.rows() - k;
    double tau = 0.0, beta = 0.0;
    ab.col(k).tail(len).makeHouseholderInPlace(tau, beta);
    ab.bottomRightCorner(len, ab.cols() - k - 1).applyHouseholderOnTheLeft(ab.col(k).tail(len - 1), tau, work.data());
    ab(k, k) = beta;
  }
  x = ab.topLeftCorner(cols, cols).triangularView<Eigen::Upper>().solve(ab.topRightCorner(cols, ab.cols() - cols));
}

}  // namespace daectl::approximation::detail
