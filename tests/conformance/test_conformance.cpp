// Model conformance: every model of the library and of the tests checked the same way against
// computations that do not use the member under test (docs/testing.md, "Model conformance").
//
//   ConsistentStatesAreRegular   the case's states satisfy g = 0 and G v + ∂g/∂t = 0; G has full rank
//   ConstraintJacobian…          G = ∂g/∂q against central differences of g
//   ConstraintTimeDerivative…    ∂g/∂t against central differences of g in t (rheonomic models)
//   ConstraintBias…              b = d/ds (G v + ∂g/∂t) along (q + s v, t + s): Ġ v (+ 2 (∂G/∂t) v + ∂²g/∂t²)
//   MassMatrix…                  M exactly symmetric, positive definite (LDLᵀ pivots)
//   ConstraintForce…             W δv = 0 for every δv with G δv = 0 (no virtual power); W of full rank
//   PassiveEnergyBalance         u = 0: d/dt (½ vᵀM v + Π) = −vᵀWᵀλ + P_nc along the KKT motion,
//                                and = P_nc without the constraints for any v
//   InputPower                   the same with a random u: the rate gains vᵀ B u
//   CastModel…                   cast<AutoDiff>() gives the same values; its derivatives are G and Ġ v
//   OwnProjections…              project_positions / project_velocities (when present) reach g = 0, G v = 0
//
// Every tolerance is an error bound computed from the quantities it bounds: for a difference
// quotient, its Richardson truncation estimate plus rounding (tests/support/finite_differences.hpp);
// for an identity evaluated in floating point, kRoundingUlps ε per term times the magnitudes of the
// terms (|A| |x| for a product A x). A wrong member changes the compared quantities by O(their size).
//
// Adding a model: one line in AllModels below (and, if Model{} or poses in [−1, 1]ⁿ do not suit it,
// or to give its energy, a ConformanceCase in model_cases.hpp).
//
// Compile time: the checks are plain functions on dynamic-size vectors (conformance.hpp, "the view");
// the typed tests only build the view of their model and call them.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/conformance/conformance.hpp"
#include "tests/conformance/model_cases.hpp"
#include "tests/support/finite_differences.hpp"

namespace daectl_conformance {
namespace {

// clang-format off
using AllModels = ::testing::Types<
    daectl::models::DeltaRobot<double>,
    DeltaRobotUnscaledCase,
    daectl::models::PlanarArm<2>,
    daectl::models::PlanarArm<3, daectl::models::CircularSurface<double>>,
    daectl::models::PlanarArm<6>,
    daectl::models::SliderPm3<double>,
    daectl::models::SliderCrank<double>,
    daectl::models::CartesianPendulum<double>,
    daectl_test_models::AndrewsSqueezer<double>,
    daectl_test_models::CarAxis<double>,
    daectl_test_models::PointOnCircle<true>,
    daectl_test_models::PointOnCircle<false>,
    daectl_test_models::Oscillator<double>,
    daectl_test_models::DrivenPendulum<double>>;
// clang-format on

using daectl::testing::central_difference;
using daectl::testing::kCentralStep;
using daectl::testing::kEps;
using daectl::testing::kRoundingUlps;

// ---- small dense algebra on dynamic sizes (plain loops) ------------------------------------------

/// |A| |x|: the magnitude of the terms of A x, the scale of its rounding.
VectorXd abs_product(const MatrixXd& a, const VectorXd& x) { return a.cwiseAbs() * x.cwiseAbs(); }

double max_abs(const MatrixXd& a) { return a.size() > 0 ? a.cwiseAbs().maxCoeff() : 0.0; }

/// LU with partial pivoting (Gaussian elimination, [GolubVanLoan2013] Algorithm 3.4.1).
class Lu {
 public:
  explicit Lu(const MatrixXd& a) : lu_(a), pivots_(a.rows()) {
    const Eigen::Index k_max = lu_.rows();
    for (Eigen::Index k = 0; k < k_max; ++k) {
      Eigen::Index p = k;
      for (Eigen::Index i = k + 1; i < k_max; ++i) {
        if (std::abs(lu_(i, k)) > std::abs(lu_(p, k))) p = i;
      }
      pivots_[k] = p;
      lu_.row(k).swap(lu_.row(p));
      min_pivot_ = std::min(min_pivot_, std::abs(lu_(k, k)));
      if (lu_(k, k) == 0.0) continue;
      for (Eigen::Index i = k + 1; i < k_max; ++i) {
        lu_(i, k) /= lu_(k, k);
        for (Eigen::Index j = k + 1; j < k_max; ++j) lu_(i, j) -= lu_(i, k) * lu_(k, j);
      }
    }
  }
  /// a⁻¹ b (b with any number of columns).
  MatrixXd solve(MatrixXd b) const {
    const Eigen::Index k_max = lu_.rows();
    for (Eigen::Index k = 0; k < k_max; ++k) b.row(k).swap(b.row(pivots_[k]));
    for (Eigen::Index c = 0; c < b.cols(); ++c) {
      for (Eigen::Index j = 0; j < k_max; ++j) {
        for (Eigen::Index i = j + 1; i < k_max; ++i) b(i, c) -= lu_(i, j) * b(j, c);
      }
      for (Eigen::Index j = k_max - 1; j >= 0; --j) {
        b(j, c) /= lu_(j, j);
        for (Eigen::Index i = 0; i < j; ++i) b(i, c) -= lu_(i, j) * b(j, c);
      }
    }
    return b;
  }
  /// a⁻¹ b with one step of iterative refinement.
  VectorXd solve_refined(const MatrixXd& a, const VectorXd& b) const {
    VectorXd x = solve(b);
    x += solve(b - a * x);
    return x;
  }
  double min_abs_pivot() const { return min_pivot_; }

 private:
  MatrixXd lu_;
  std::vector<Eigen::Index> pivots_;
  double min_pivot_ = std::numeric_limits<double>::infinity();
};

/// Smallest pivot of the LDLᵀ factorization without pivoting (a symmetric matrix is positive
/// definite iff every pivot is positive: they are the ratios of consecutive leading minors).
double ldlt_min_pivot(const MatrixXd& a) {
  const Eigen::Index n = a.rows();
  MatrixXd l = MatrixXd::Identity(n, n);
  VectorXd d(n);
  double smallest = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < n; ++j) {
    double dj = a(j, j);
    for (Eigen::Index k = 0; k < j; ++k) dj -= l(j, k) * l(j, k) * d(k);
    d(j) = dj;
    smallest = std::min(smallest, dj);
    if (!(dj > 0.0)) return smallest;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = a(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= l(i, k) * l(j, k) * d(k);
      l(i, j) = s / dj;
    }
  }
  return smallest;
}

/// The minimum-norm x with G x = r, Gᵀ(G Gᵀ)⁻¹ r, refined once.
VectorXd minimum_norm_solution(const MatrixXd& g, const VectorXd& r) {
  const MatrixXd ggt = g * g.transpose();
  const Lu lu(ggt);
  VectorXd x = g.transpose() * lu.solve(r);
  x += g.transpose() * lu.solve(r - g * x);
  return x;
}

// ---- consistent states ---------------------------------------------------------------------------

struct State {
  VectorXd q, v;
  double t = 0.0;
};

/// The rounding scale of the terms of g_i near q: (1 + ‖q‖∞) ‖G_i‖₁ (to first order g_i is a sum
/// of terms ∂g_i/∂q_j times coordinates of magnitude ≤ 1 + ‖q‖∞).
VectorXd constraint_term_scale(const ModelView& mv, const VectorXd& q, double t) {
  return (1.0 + q.cwiseAbs().maxCoeff()) * (mv.constraint_jacobian(q, t).cwiseAbs() * VectorXd::Ones(mv.n));
}

/// Gauss–Newton onto g(q, t) = 0 until the step is at rounding level; false if it does not
/// converge in 50 iterations.
bool project_positions(const ModelView& mv, VectorXd& q, double t) {
  if (mv.m == 0) return true;
  for (int it = 0; it < 50; ++it) {
    const VectorXd dq = minimum_norm_solution(mv.constraint_jacobian(q, t), mv.constraints(q, t));
    if (!dq.allFinite()) return false;
    q -= dq;
    if (dq.cwiseAbs().maxCoeff() <= 4.0 * kEps * (1.0 + q.cwiseAbs().maxCoeff())) return true;
  }
  return false;
}

/// The nearest v with G v + ∂g/∂t = 0 (the homogeneous G v = 0 when `homogeneous`).
VectorXd project_velocities(const ModelView& mv, const VectorXd& q, VectorXd v, double t, bool homogeneous = false) {
  if (mv.m == 0) return v;
  const MatrixXd g = mv.constraint_jacobian(q, t);
  const VectorXd gt = homogeneous ? VectorXd::Zero(mv.m) : mv.constraint_time_derivative(q, t);
  for (int it = 0; it < 2; ++it) v -= minimum_norm_solution(g, g * v + gt);
  return v;
}

VectorXd random_vector(std::mt19937& rng, int n, double scale) {
  std::normal_distribution<double> normal(0.0, scale);
  VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = normal(rng);
  return v;
}

/// The case's poses projected onto the constraints at each of its times, each with a random
/// velocity projected onto the velocity constraint (poses that do not converge are dropped).
std::vector<State> sample_states(const ModelView& mv) {
  std::mt19937 rng(19937u);
  std::vector<State> out;
  for (const VectorXd& pose : mv.poses) {
    for (const double t : mv.times) {
      State s;
      s.t = t;
      s.q = pose;
      if (!project_positions(mv, s.q, t)) continue;
      s.v = project_velocities(mv, s.q, random_vector(rng, mv.n, mv.velocity_scale), t);
      out.push_back(s);
    }
  }
  return out;
}

// ---- the checks ----------------------------------------------------------------------------------

/// The largest error/bound ratio of a check, recorded as the test's property
/// "worst_error_over_bound" (how far below its bound a model is; 1 would fail).
class WorstRatio {
 public:
  double operator()(double err, double bound) {
    worst_ = std::max(worst_, bound > 0.0 ? err / bound : (err > 0.0 ? std::numeric_limits<double>::infinity() : 0.0));
    return err;
  }
  /// Recorded instead of the ratio (a check that is an identity for this model).
  void note(const std::string& text) { note_ = text; }
  ~WorstRatio() {
    std::ostringstream os;
    os.precision(3);
    os << std::scientific << worst_;
    ::testing::Test::RecordProperty("worst_error_over_bound", note_.empty() ? os.str() : note_);
  }

 private:
  double worst_ = 0.0;
  std::string note_;
};

std::string where(const State& s) {
  std::ostringstream os;
  os << " at q = (" << s.q.transpose() << "), v = (" << s.v.transpose() << "), t = " << s.t;
  return os.str();
}

void check_states_are_regular(const ModelView& mv, const std::vector<State>& states) {
  ASSERT_GE(states.size(), 3u) << "the case's poses did not project onto the constraints";
  for (const State& s : states) {
    ASSERT_TRUE(s.q.allFinite() && s.v.allFinite() && mv.mass_matrix(s.q).allFinite()) << where(s);
    if (mv.m == 0) continue;
    // Gauss–Newton stopped at a step ≤ 4 ε (1 + ‖q‖∞), so |g| is within the rounding of g plus
    // |G| times that step; the projected v leaves the rounding of G v + ∂g/∂t.
    const MatrixXd g = mv.constraint_jacobian(s.q, s.t);
    const VectorXd gt = mv.constraint_time_derivative(s.q, s.t);
    const VectorXd g_bound = (kRoundingUlps + 4.0) * kEps * constraint_term_scale(mv, s.q, s.t);
    const VectorXd gv_bound = kRoundingUlps * mv.n * kEps * (abs_product(g, s.v) + gt.cwiseAbs());
    const VectorXd residual = mv.constraints(s.q, s.t), velocity_residual = g * s.v + gt;
    for (int i = 0; i < mv.m; ++i) {
      EXPECT_LE(std::abs(residual(i)), g_bound(i)) << "g(" << i << ")" << where(s);
      EXPECT_LE(std::abs(velocity_residual(i)), gv_bound(i)) << "(G v + dg/dt)(" << i << ")" << where(s);
    }
    // Regular: the smallest pivot of G Gᵀ ≥ 1e-6 ‖G‖²max, i.e. G's singular values within about
    // three decades of each other, so that the KKT solves below lose at most a few digits to
    // conditioning (their bounds are a posteriori, from residuals, but assume a usable solve).
    const double gmax = max_abs(g);
    EXPECT_GT(Lu(g * g.transpose()).min_abs_pivot(), 1e-6 * gmax * gmax) << "G is (nearly) rank deficient" << where(s);
  }
}

void check_constraint_jacobian(const ModelView& mv, const std::vector<State>& states) {
  WorstRatio worst;
  for (const State& s : states) {
    const MatrixXd g = mv.constraint_jacobian(s.q, s.t);
    const VectorXd scale = constraint_term_scale(mv, s.q, s.t);
    for (int j = 0; j < mv.n; ++j) {
      const auto g_along = [&](double h) {
        VectorXd q = s.q;
        q(j) += h;
        return mv.constraints(q, s.t);
      };
      const auto fd = central_difference(g_along, kCentralStep * std::max(1.0, std::abs(s.q(j))), scale);
      for (int i = 0; i < mv.m; ++i) {
        EXPECT_LE(worst(std::abs(g(i, j) - fd.value(i)), fd.bound(i)), fd.bound(i))
            << "G(" << i << ", " << j << ") = " << g(i, j) << ", difference quotient " << fd.value(i) << where(s);
      }
    }
  }
}

void check_constraint_time_derivative(const ModelView& mv, const std::vector<State>& states) {
  WorstRatio worst;
  for (const State& s : states) {
    const VectorXd gt = mv.constraint_time_derivative(s.q, s.t);
    // Terms of g: those in q, and the time-dependent ones, whose argument t + h rounds by
    // ≤ ε |t| (a change ≤ ε |t| |∂g/∂t|).
    const VectorXd scale = constraint_term_scale(mv, s.q, s.t) + (1.0 + std::abs(s.t)) * gt.cwiseAbs();
    const auto g_at = [&](double h) { return mv.constraints(s.q, s.t + h); };
    const auto fd = central_difference(g_at, kCentralStep * std::max(1.0, std::abs(s.t)), scale);
    for (int i = 0; i < mv.m; ++i) {
      EXPECT_LE(worst(std::abs(gt(i) - fd.value(i)), fd.bound(i)), fd.bound(i))
          << "dg/dt(" << i << ") = " << gt(i) << ", difference quotient " << fd.value(i) << where(s);
    }
  }
}

/// Along q(s) = q + s v, t(s) = t + s (v fixed: zero acceleration) the velocity constraint
/// c(s) = G(q(s), t(s)) v + ∂g/∂t(q(s), t(s)) has c'(0) = Ġ v + 2 (∂G/∂t) v + ∂²g/∂t² = b (Ġ v
/// for a scleronomic model, whose t stays fixed). At the consistent v and at a random one (b is
/// an identity in v).
void check_constraint_bias(const ModelView& mv, const std::vector<State>& states) {
  WorstRatio worst;
  std::mt19937 rng(5u);
  for (const State& s : states) {
    for (const VectorXd& v : {s.v, random_vector(rng, mv.n, mv.velocity_scale)}) {
      const VectorXd b = mv.constraint_bias(s.q, v, s.t);
      const double speed = std::max(1.0, v.cwiseAbs().maxCoeff());
      const auto c = [&](double h) {
        const VectorXd q = s.q + h * v;
        const double t = mv.rheonomic ? s.t + h : s.t;
        return VectorXd(mv.constraint_jacobian(q, t) * v + mv.constraint_time_derivative(q, t));
      };
      // Terms of c: |G| |v| and |∂g/∂t|; the rounding of q + h v (≤ ε (1 + ‖q‖∞)) changes them
      // at their rate, ≤ speed times the same magnitudes per unit of s.
      const VectorXd scale = (1.0 + s.q.cwiseAbs().maxCoeff() + std::abs(s.t)) * speed *
                             (abs_product(mv.constraint_jacobian(s.q, s.t), v) +
                              mv.constraint_time_derivative(s.q, s.t).cwiseAbs());
      const auto fd = central_difference(c, kCentralStep / speed, scale);
      for (int i = 0; i < mv.m; ++i) {
        EXPECT_LE(worst(std::abs(b(i) - fd.value(i)), fd.bound(i)), fd.bound(i))
            << "b(" << i << ") = " << b(i) << ", d/ds (G v + dg/dt) = " << fd.value(i) << " for v = (" << v.transpose()
            << ")" << where(s);
      }
    }
  }
}

/// Exactly symmetric (every model builds it so; the Lagrangian form assumes it), and every LDLᵀ
/// pivot above the factorization's rounding, kRoundingUlps n ε max M_ii (the backward error of
/// Cholesky is a few n ε |M|: below that a pivot is indistinguishable from that of a singular M).
void check_mass_matrix(const ModelView& mv, const std::vector<State>& states) {
  for (const State& s : states) {
    const MatrixXd mass = mv.mass_matrix(s.q);
    EXPECT_EQ(max_abs(mass - mass.transpose()), 0.0) << "M is not symmetric" << where(s) << ":\n" << mass;
    EXPECT_GT(ldlt_min_pivot(mass), kRoundingUlps * mv.n * kEps * mass.diagonal().cwiseAbs().maxCoeff())
        << "M is not positive definite" << where(s) << ":\n" << mass;
  }
}

/// W δv = 0 for every δv with G δv = 0: W = T G with T = W Gᵀ(G Gᵀ)⁻¹ invertible (W has G's row
/// space; the default W is G). δv: random, projected onto null(G), and (scleronomic) the
/// state's own v, so that vᵀWᵀλ = 0 for any λ along the motion. The computed G δv is at
/// rounding level and W δv = T (G δv) up to the rounding of the product:
///   |W δv| ≤ |T| (|G δv| + kRoundingUlps n ε |G| |δv|) + kRoundingUlps n ε |W| |δv|.
/// T's smallest pivot must exceed √ε of its largest entry (else λ would not be determined).
void check_constraint_force(const ModelView& mv, const std::vector<State>& states) {
  std::mt19937 rng(11u);
  WorstRatio worst;
  const double ulps = kRoundingUlps * mv.n * kEps;
  for (const State& s : states) {
    const MatrixXd g = mv.constraint_jacobian(s.q, s.t), w = mv.constraint_force_matrix(s.q, s.t);
    const MatrixXd t = Lu(g * g.transpose()).solve(g * w.transpose()).transpose();
    EXPECT_GT(Lu(t).min_abs_pivot(), std::sqrt(kEps) * max_abs(t)) << "W has not full row rank" << where(s) << ": W =\n" << w;
    std::vector<VectorXd> directions;
    for (int k = 0; k < 3; ++k) directions.push_back(project_velocities(mv, s.q, random_vector(rng, mv.n, 1.0), s.t, true));
    if (!mv.rheonomic) directions.push_back(s.v);
    for (const VectorXd& dv : directions) {
      const VectorXd gdv = g * dv, wdv = w * dv;
      const VectorXd bound = abs_product(t, gdv.cwiseAbs() + ulps * abs_product(g, dv)) + ulps * abs_product(w, dv);
      for (int i = 0; i < mv.m; ++i) {
        // With W = G the bound contains |W dv| itself: the check only confirms the projection.
        if (w == g) {
          worst.note("W = G");
        } else {
          worst(std::abs(wdv(i)), bound(i));
        }
        EXPECT_LE(std::abs(wdv(i)), bound(i)) << "(W dv)(" << i << ") with G dv = (" << gdv.transpose() << ")" << where(s)
                                              << ": W =\n" << w << "\nG =\n" << g;
      }
    }
  }
}

/// [M Wᵀ; G 0] [a; λ] = [B u − h; −b] (or, `constrained` false, M a = B u − h), solved by LU with
/// one refinement step; with r = M a + Wᵀλ + h − B u evaluated afterwards and its term scale.
struct Motion {
  VectorXd a, lambda, residual, residual_scale;
};

Motion solve_motion(const ModelView& mv, const State& s, const VectorXd& v, const VectorXd& u, bool constrained) {
  const int n = mv.n, m = constrained ? mv.m : 0;
  const MatrixXd mass = mv.mass_matrix(s.q), b = mv.input_matrix(s.q);
  const MatrixXd w = mv.constraint_force_matrix(s.q, s.t);
  const VectorXd h = mv.bias_forces(s.q, v, s.t);
  MatrixXd k = MatrixXd::Zero(n + m, n + m);
  VectorXd rhs(n + m);
  k.topLeftCorner(n, n) = mass;
  rhs.head(n) = b * u - h;
  if (m > 0) {
    k.topRightCorner(n, m) = w.transpose();
    k.bottomLeftCorner(m, n) = mv.constraint_jacobian(s.q, s.t);
    rhs.tail(m) = -mv.constraint_bias(s.q, v, s.t);
  }
  const VectorXd x = Lu(k).solve_refined(k, rhs);
  Motion out;
  out.a = x.head(n);
  out.lambda = m > 0 ? VectorXd(x.tail(m)) : VectorXd::Zero(mv.m);
  out.residual = mass * out.a + w.transpose() * out.lambda + h - b * u;
  out.residual_scale = abs_product(mass, out.a) + abs_product(w.transpose(), out.lambda) + h.cwiseAbs() + abs_product(b, u);
  return out;
}

/// d/ds (½ v(s)ᵀ M(q(s)) v(s) + Π(q(s))) along q(s) = q + s v, v(s) = v + s a against the power
/// vᵀ(B u − Wᵀλ) + P_nc(q, v).
///
/// With the computed (a, λ), vᵀ M a = vᵀ(B u − h − Wᵀλ) + vᵀ r exactly (r the residual of the
/// first n rows), so the exact rate along the computed a minus the power is vᵀ r plus the model's
/// own error ½ vᵀṀ v + vᵀ∂Π/∂q − vᵀh − P_nc, zero for a correct model. The bound: the difference
/// quotient's, plus |v|ᵀ(|r| + its rounding), plus the rounding of the power,
/// kRoundingUlps n ε (|v|ᵀ|B||u| + |v|ᵀ|Wᵀ||λ| + |P_nc|).
void expect_energy_rate_is_the_power(const ModelView& mv, const State& s, const VectorXd& v, const VectorXd& u,
                                     bool constrained, WorstRatio& worst) {
  const char* what = constrained ? "with the constraints (KKT accelerations)" : "without the constraints";
  const Motion mo = solve_motion(mv, s, v, u, constrained);
  const auto energy = [&](double h) {
    const VectorXd q = s.q + h * v, vh = v + h * mo.a;
    return VectorXd::Constant(1, 0.5 * vh.dot(mv.mass_matrix(q) * vh) + mv.potential(q));
  };
  const MatrixXd mass = mv.mass_matrix(s.q), b = mv.input_matrix(s.q), w = mv.constraint_force_matrix(s.q, s.t);
  const double ulps = kRoundingUlps * mv.n * kEps;
  // Terms of E: those of T, ½ |v|ᵀ|M||v|, and of Π, whose gradient is h(q, 0) (up to constant
  // non-conservative forces, which only enlarge the scale) times coordinates ≤ 1 + ‖q‖∞.
  const double scale = 0.5 * v.cwiseAbs().dot(abs_product(mass, v)) + std::abs(mv.potential(s.q)) +
                       (1.0 + s.q.cwiseAbs().maxCoeff()) * mv.bias_forces(s.q, VectorXd::Zero(mv.n), s.t).cwiseAbs().sum();
  const double speed = std::max(1.0, v.cwiseAbs().maxCoeff());
  const auto fd = central_difference(energy, kCentralStep / speed, VectorXd::Constant(1, scale));
  const double p_nc = mv.nonconservative_power(s.q, v);
  const double constraint_power = constrained ? v.dot(w.transpose() * mo.lambda) : 0.0;
  const double power = v.dot(b * u) - constraint_power + p_nc;
  const double bound = fd.bound(0) + v.cwiseAbs().dot(mo.residual.cwiseAbs() + ulps * mo.residual_scale) +
                       ulps * (v.cwiseAbs().dot(abs_product(b, u)) +
                               (constrained ? v.cwiseAbs().dot(abs_product(w.transpose(), mo.lambda)) : 0.0) + std::abs(p_nc));
  EXPECT_LE(worst(std::abs(fd.value(0) - power), bound), bound)
      << what << ": dE/dt = " << fd.value(0) << " but vᵀ(B u − Wᵀλ) + P_nc = " << power << " (vᵀWᵀλ = " << constraint_power
      << ", P_nc = " << p_nc << ") for v = (" << v.transpose() << "), u = (" << u.transpose() << ")" << where(s);
  if (mv.own_kinetic_energy) {
    // The model's own kinetic energy is ½ vᵀ M v (the definition of M).
    EXPECT_NEAR(mv.own_kinetic_energy(s.q, v), 0.5 * v.dot(mass * v), ulps * v.cwiseAbs().dot(abs_product(mass, v)))
        << "kinetic_energy(q, v) vs ½ vᵀ M v" << where(s);
  }
}

/// At every state: with the constraints (consistent v, KKT accelerations) and without them
/// (M a = B u − h and an arbitrary v: M, h and Π alone must balance for every velocity).
void check_energy_balance(const ModelView& mv, const std::vector<State>& states, bool with_input) {
  std::mt19937 rng(with_input ? 17u : 13u);
  WorstRatio worst;
  for (const State& s : states) {
    VectorXd u = VectorXd::Zero(mv.nu);
    if (with_input) {
      // Inputs of the size of the other forces: |u| ~ (1 + |h|) / (1 + |B|).
      const double size = (1.0 + mv.bias_forces(s.q, s.v, s.t).cwiseAbs().maxCoeff()) / (1.0 + max_abs(mv.input_matrix(s.q)));
      u = random_vector(rng, mv.nu, size);
    }
    expect_energy_rate_is_the_power(mv, s, s.v, u, true, worst);
    expect_energy_rate_is_the_power(mv, s, random_vector(rng, mv.n, mv.velocity_scale), u, false, worst);
  }
}

/// Values of the cast model against the double model: the same expressions on the value parts,
/// only the order of Eigen's (vectorized) sums may differ: ≤ kRoundingUlps (size + 1) ε of the
/// magnitude of the terms of each row, `row_scale` (default: the largest entry; for g, b and h,
/// which cancel to ≈ 0, the term scales of the checks above).
void expect_values(const MatrixXd& ad, const MatrixXd& x, const char* what, const State& s, VectorXd row_scale = VectorXd()) {
  ASSERT_EQ(ad.rows(), x.rows()) << what;
  ASSERT_EQ(ad.cols(), x.cols()) << what;
  if (row_scale.size() == 0) row_scale = VectorXd::Constant(x.rows(), max_abs(x));
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const double bound = kRoundingUlps * static_cast<double>(x.size() + 1) * kEps * row_scale(i);
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
      EXPECT_NEAR(ad(i, j), x(i, j), bound) << what << "(" << i << ", " << j << ") of cast<AutoDiff>()" << where(s);
    }
  }
}

/// The simulator's Jacobian comes from cast<AutoDiff>() (docs/model-interface.md): the cast
/// model gives the same values, and its derivatives of g and of G v along v are G and (for a
/// scleronomic model; t is not an AutoDiff variable) Ġ v = b. Those are rounding-level
/// comparisons, bounded by kRoundingUlps n ε times the term scales of the difference-quotient
/// checks (without their 1/h).
void check_cast(const ModelView& mv, const std::vector<State>& states) {
  const double ulps = kRoundingUlps * mv.n * kEps;
  for (const State& s : states) {
    const CastEvaluation c = mv.cast(s.q, s.v, s.t);
    const MatrixXd mass = mv.mass_matrix(s.q), g = mv.constraint_jacobian(s.q, s.t);
    const VectorXd h = mv.bias_forces(s.q, s.v, s.t), b = mv.constraint_bias(s.q, s.v, s.t);
    const VectorXd gt = mv.constraint_time_derivative(s.q, s.t);
    const double speed = std::max(1.0, s.v.cwiseAbs().maxCoeff()), reach = 1.0 + s.q.cwiseAbs().maxCoeff() + std::abs(s.t);
    // Term scales: h = C v + (forces at rest), C v of size |M| |v| speed; b of size |G| |v| speed;
    // g and dg/dt those of the difference-quotient checks.
    const VectorXd h_scale = h.cwiseAbs() + mv.bias_forces(s.q, VectorXd::Zero(mv.n), s.t).cwiseAbs() +
                             reach * speed * abs_product(mass, s.v);
    const VectorXd b_scale = b.cwiseAbs() + reach * speed * (abs_product(g, s.v) + gt.cwiseAbs());
    const VectorXd g_scale = constraint_term_scale(mv, s.q, s.t);
    expect_values(c.mass, mass, "M", s);
    expect_values(c.bias, h, "h", s, h_scale);
    expect_values(c.input, mv.input_matrix(s.q), "B", s);
    expect_values(c.g, mv.constraints(s.q, s.t), "g", s, g_scale);
    expect_values(c.jacobian, g, "G", s);
    expect_values(c.bias_b, b, "b", s, b_scale);
    expect_values(c.force_matrix, mv.constraint_force_matrix(s.q, s.t), "W", s);
    expect_values(c.time_derivative, gt, "dg/dt", s, (g_scale + reach * gt.cwiseAbs()).eval());
    const VectorXd g_bound = ulps * constraint_term_scale(mv, s.q, s.t);
    for (int i = 0; i < mv.m; ++i) {
      for (int j = 0; j < mv.n; ++j) {
        EXPECT_NEAR(c.dg_dq(i, j), g(i, j), g_bound(i)) << "dg/dq by AutoDiff vs G(" << i << ", " << j << ")" << where(s);
      }
    }
    if (!mv.rheonomic) {
      for (int i = 0; i < mv.m; ++i) {
        EXPECT_NEAR(c.dgv_ds(i), b(i), ulps * b_scale(i)) << "d/ds G(q + s v) v by AutoDiff vs b(" << i << ")" << where(s);
      }
    }
  }
}

/// The optional members replace the simulator's Gauss–Newton projections and must do its job:
/// from q off the manifold (a 1e-3 perturbation) to g = 0 within the rounding of g (as in
/// check_states_are_regular), from any v to G v = 0 within the rounding of G v; and a consistent v
/// comes back unchanged up to the rounding of G v over G's smallest singular value (≥ 1e-3 ‖G‖ at
/// these regular states): 1e-8 ‖v‖ leaves four orders for that, a projection that alters
/// consistent velocities alters them by O(‖v‖).
void check_own_projections(const ModelView& mv, const std::vector<State>& states) {
  std::mt19937 rng(23u);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (const State& s : states) {
    VectorXd dq(mv.n), dv(mv.n);
    for (int i = 0; i < mv.n; ++i) {
      dq(i) = u(rng);
      dv(i) = 1e3 * u(rng);
    }
    if (mv.own_project_positions) {
      const VectorXd q = mv.own_project_positions(s.q + dq);
      const VectorXd g = mv.constraints(q, s.t), bound = (kRoundingUlps + 4.0) * kEps * constraint_term_scale(mv, q, s.t);
      for (int i = 0; i < mv.m; ++i) EXPECT_LE(std::abs(g(i)), bound(i)) << "g(project_positions(q))(" << i << ")" << where(s);
    }
    if (mv.own_project_velocities) {
      const MatrixXd g = mv.constraint_jacobian(s.q, s.t);
      const VectorXd v = mv.own_project_velocities(s.q, s.v + dv);
      const VectorXd gv = g * v, bound = kRoundingUlps * mv.n * kEps * abs_product(g, v);
      for (int i = 0; i < mv.m; ++i) EXPECT_LE(std::abs(gv(i)), bound(i)) << "(G project_velocities(v))(" << i << ")" << where(s);
      EXPECT_LE((mv.own_project_velocities(s.q, s.v) - s.v).cwiseAbs().maxCoeff(), 1e-8 * s.v.cwiseAbs().maxCoeff())
          << "project_velocities changed a consistent v" << where(s);
    }
  }
}

// ---- the typed suite -----------------------------------------------------------------------------

template <class T>
class Conformance : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    view_ = new ModelView(make_view<CaseOf<T>>());
    states_ = new std::vector<State>(sample_states(*view_));
  }
  static void TearDownTestSuite() {
    delete states_;
    delete view_;
    states_ = nullptr;
    view_ = nullptr;
  }
  static const ModelView& view() { return *view_; }
  static const std::vector<State>& states() { return *states_; }

 private:
  static inline ModelView* view_ = nullptr;
  static inline std::vector<State>* states_ = nullptr;
};

TYPED_TEST_SUITE(Conformance, AllModels, CaseNames);

TYPED_TEST(Conformance, ConsistentStatesAreRegular) { check_states_are_regular(this->view(), this->states()); }

TYPED_TEST(Conformance, ConstraintJacobianMatchesCentralDifferences) {
  if (this->view().m == 0) GTEST_SKIP() << "no constraints";
  check_constraint_jacobian(this->view(), this->states());
}

TYPED_TEST(Conformance, ConstraintTimeDerivativeMatchesCentralDifferences) {
  if (!this->view().rheonomic) GTEST_SKIP() << "scleronomic: dg/dt = 0 by construction";
  check_constraint_time_derivative(this->view(), this->states());
}

TYPED_TEST(Conformance, ConstraintBiasIsTheTimeDerivativeOfTheVelocityConstraint) {
  if (this->view().m == 0) GTEST_SKIP() << "no constraints";
  check_constraint_bias(this->view(), this->states());
}

TYPED_TEST(Conformance, MassMatrixIsSymmetricPositiveDefinite) { check_mass_matrix(this->view(), this->states()); }

TYPED_TEST(Conformance, ConstraintForceDoesNoVirtualWork) {
  if (this->view().m == 0) GTEST_SKIP() << "no constraints";
  check_constraint_force(this->view(), this->states());
}

TYPED_TEST(Conformance, PassiveEnergyBalance) {
  if (!this->view().potential) GTEST_SKIP() << this->view().no_energy_reason;
  check_energy_balance(this->view(), this->states(), false);
}

TYPED_TEST(Conformance, InputPower) {
  if (this->view().nu == 0) GTEST_SKIP() << "no inputs";
  if (!this->view().potential) GTEST_SKIP() << this->view().no_energy_reason;
  check_energy_balance(this->view(), this->states(), true);
}

TYPED_TEST(Conformance, CastModelAgreesWithTheDoubleModelAndDifferentiatesToGAndB) {
  if (!this->view().cast) GTEST_SKIP() << "no cast<T>(): the simulator differentiates this model numerically";
  check_cast(this->view(), this->states());
}

TYPED_TEST(Conformance, OwnProjectionsLandOnTheConstraints) {
  if (!this->view().own_project_positions && !this->view().own_project_velocities) {
    GTEST_SKIP() << "no projections of its own (the simulator's Gauss-Newton is used)";
  }
  check_own_projections(this->view(), this->states());
}

}  // namespace
}  // namespace daectl_conformance
