// DenseLu<N> (the simulator's small dense LU) and the rank diagnosis of a constraint Jacobian.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "daectl/core/adjugate3.hpp"
#include "daectl/core/dense_lu.hpp"
#include "daectl/sim/consistent_ic.hpp"

namespace {

using daectl::DenseLu;
using daectl::Matrix;
using daectl::Vector;

constexpr double kEps = 2.220446049250313e-16;

// A fixed, reproducible dense matrix with no structure (entries from a linear congruential
// sequence in [-1, 1]) plus `shift` on the diagonal.
template <int N>
Matrix<double, N, N> scrambled_matrix(double shift) {
  Matrix<double, N, N> a;
  unsigned state = 12345u;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      state = state * 1103515245u + 12345u;
      a(i, j) = static_cast<double>((state >> 8) % 20001u) / 10000.0 - 1.0;
    }
  }
  return a + shift * Matrix<double, N, N>::Identity();
}

TEST(DenseLu, RecoversAKnownSolutionToTheConditionBound) {
  constexpr int n = 9;
  const Matrix<double, n, n> a = scrambled_matrix<n>(0.5);
  Vector<double, n> x_true;
  for (int i = 0; i < n; ++i) x_true(i) = std::pow(-1.0, i) * (1.0 + 0.25 * i);
  const Vector<double, n> b = a * x_true;
  const Vector<double, n> x = DenseLu<n>(a).solve(b);
  // Backward stability of partial pivoting: the residual is a few ε‖A‖‖x‖ (growth factor
  // small for this matrix); the forward error is bounded by cond(A) times that.
  const double residual = (a * x - b).cwiseAbs().maxCoeff();
  EXPECT_LT(residual, 100.0 * kEps * a.cwiseAbs().rowwise().sum().maxCoeff() * x.cwiseAbs().maxCoeff());
  EXPECT_LT((x - x_true).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(DenseLu, PivotsPastAZeroLeadingEntry) {
  Matrix<double, 3, 3> a;
  a << 0.0, 2.0, 1.0,  //
      1.0, 0.0, 0.0,   //
      0.0, 1.0, 3.0;
  const Vector<double, 3> x = DenseLu<3>(a).solve(Vector<double, 3>(1.0, 2.0, 3.0));
  // By hand: x0 = 2; 2 x1 + x2 = 1 and x1 + 3 x2 = 3 give x1 = 0, x2 = 1.
  EXPECT_NEAR(x(0), 2.0, 1e-15);
  EXPECT_NEAR(x(1), 0.0, 1e-15);
  EXPECT_NEAR(x(2), 1.0, 1e-15);
}

TEST(DenseLu, ReportsAnExactlySingularMatrixByAZeroPivot) {
  Matrix<double, 3, 3> a;
  a << 1.0, 2.0, 3.0,  //
      2.0, 4.0, 6.0,   // twice row 0
      1.0, 0.0, 1.0;
  EXPECT_EQ(DenseLu<3>(a).min_abs_pivot(), 0.0);
  EXPECT_GT(DenseLu<3>(scrambled_matrix<3>(2.0)).min_abs_pivot(), 0.1);
}

TEST(DenseLu, SolvesSeveralRightHandSidesLikeOneAtATime) {
  constexpr int n = 5;
  const Matrix<double, n, n> a = scrambled_matrix<n>(1.0);
  Matrix<double, n, 3> b;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < n; ++i) b(i, c) = std::sin(1.0 + i + 7.0 * c);
  }
  const DenseLu<n> lu(a);
  const Matrix<double, n, 3> x = lu.solve(b);
  for (int c = 0; c < 3; ++c) {
    const Vector<double, n> column = lu.solve(Vector<double, n>(b.col(c)));
    EXPECT_EQ(x.col(c), column) << "column " << c;
  }
  EXPECT_LT((a * x - b).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(RankDeficiencyDetail, NamesTheDependentRowAndTheRank) {
  Matrix<double, 3, 4> g;
  g << 1.0, 0.0, 2.0, 0.0,  //
      0.0, 1.0, 0.0, 0.0,   //
      0.0, 0.0, 0.0, 3.0;
  EXPECT_EQ(daectl::sim::detail::rank_deficiency_detail(g), "");
  g.row(1) = 2.0 * g.row(0);  // row 1 now depends on row 0
  const std::string detail = daectl::sim::detail::rank_deficiency_detail(g);
  EXPECT_NE(detail.find("rank 2 of 3"), std::string::npos) << detail;
  // The larger of rows 0 and 1 is kept, the smaller one named.
  EXPECT_NE(detail.find("row(s) 0 (0-based)"), std::string::npos) << detail;
}

TEST(RankDeficiencyDetail, TreatsRowsWithinTheThresholdAsDependent) {
  Matrix<double, 2, 3> g;
  g << 1.0, 2.0, 3.0,  //
      1.0, 2.0, 3.0 + 1e-12;  // independent only at the 1e-13 relative level
  EXPECT_NE(daectl::sim::detail::rank_deficiency_detail(g).find("rank 1 of 2"), std::string::npos);
  g(1, 2) = 3.0 + 1e-6;
  EXPECT_EQ(daectl::sim::detail::rank_deficiency_detail(g), "");
}

TEST(Adjugate3, TimesTheMatrixIsTheDeterminantTimesIdentity) {
  Eigen::Matrix3d m;
  m << 2.0, -1.0, 0.5, 0.3, 4.0, -2.0, 1.5, 0.7, 3.0;
  const Eigen::Matrix3d adj = daectl::adjugate3(m);
  const double det = daectl::determinant_from_adjugate3(m, adj);
  // det by cofactors along row 0, by hand: 2 (12 + 1.4) + (0.9 + 3) + 0.5 (0.21 - 6) = 27.805.
  EXPECT_NEAR(det, 27.805, 1e-13);
  EXPECT_LT((m * adj - det * Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((adj * m - det * Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-13);
  Eigen::Matrix3d singular = m;
  singular.row(2) = singular.row(0) + 2.0 * singular.row(1);
  EXPECT_NEAR(daectl::determinant_from_adjugate3(singular, daectl::adjugate3(singular)), 0.0, 1e-13);
}

}  // namespace
