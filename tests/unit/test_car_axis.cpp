// The car axis problem as a user model with rheonomic constraints (tests/models/car_axis.hpp):
// the concept, h against the spring–gravity potential, M = k I, and the test set's published
// data (consistent initial values, the KKT system at t = 0, the reference solution at t = 3).
// h depends on time explicitly and is supplied only as bias_forces(q, v, t). G against
// differences of g in q, ∂g/∂t against differences in t, the acceleration bias b against the
// derivative of the velocity constraint, M symmetric positive definite and the AutoDiff cast are
// checked by the conformance suite (tests/conformance/test_conformance.cpp).
//
// Every tolerance below is an error bound derived from the quantities it bounds (truncation of
// the difference quotient from bounds on the higher derivatives, rounding of the evaluation,
// rounding of the published digits to double), computed in the test; the one exception, the
// multipliers at t = 3, is a stated requirement and says so.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "daectl/core/constrained_model.hpp"
#include "tests/models/car_axis.hpp"

namespace {

using daectl_test_models::CarAxis;
using daectl_test_models::CarAxisParams;
using Model = CarAxis<double>;
using Q = Model::Coordinates;
using Vec2 = daectl::Vector<double, 2>;
using Vec6 = daectl::Vector<double, 6>;
using Mat24 = daectl::Matrix<double, 2, 4>;
using Mat44 = daectl::Matrix<double, 4, 4>;
using Mat66 = daectl::Matrix<double, 6, 6>;
/// The scalar the simulator's Jacobian uses (AutoDiff over the n = 4 coordinates).
using AD4 = Eigen::AutoDiffScalar<daectl::Vector<double, 4>>;

static_assert(daectl::ConstrainedModel<CarAxis<double>>);
static_assert(daectl::ConstrainedModel<CarAxis<AD4>>);
static_assert(daectl::CastableModel<CarAxis<double>, AD4>);
static_assert(daectl::check_constrained_model<CarAxis<double>>());
// The forces are time-dependent and come only in the three-argument form.
template <class M>
concept HasTimeFreeForces = requires(const M& model, const typename M::Coordinates& q) { model.bias_forces(q, q); };
static_assert(daectl::HasTimeDependentForces<CarAxis<double>>);
static_assert(daectl::HasTimeDependentForces<CarAxis<AD4>>);
static_assert(!HasTimeFreeForces<CarAxis<double>> && !HasTimeFreeForces<CarAxis<AD4>>);
static_assert(daectl::kHasTimeDependentConstraints<CarAxis<double>>);
static_assert(daectl::kHasTimeDependentConstraints<CarAxis<AD4>>);
static_assert(!daectl::HasConstraintForceMatrix<CarAxis<double>>);
static_assert(Model::kNumCoordinates == 4 && Model::kNumConstraints == 2 && Model::kNumInputs == 0);

constexpr double kEps = std::numeric_limits<double>::epsilon();
/// Rounding of one evaluation of a short expression: a few ulps (libm sin/cos/sqrt ≤ 1 ulp, a
/// handful of products and sums) of the sum of the magnitudes of its terms.
constexpr double kRoundingUlps = 8.0;

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", x);
  return buf;
}

// ---- bounds on the road point's time derivatives -------------------------------------------------
//
// yb = r sin(w t): |yb^(k)| ≤ r w^k.
// xb = L sqrt(1 − ρ² sin²(w t)), ρ = r/L < 1. With the binomial series sqrt(1 − x) =
// Σ_j c_j x^j (|c_j| = |binom(1/2, j)|, uniformly convergent for x ≤ ρ² < 1) and
// sin^(2j)(θ) = Σ_m a_m e^{imθ}, |m| ≤ 2j, Σ|a_m| = 1, every term is differentiated termwise:
// |xb^(k)| ≤ L Σ_{j≥1} |c_j| ρ^(2j) (2 j w)^k for k ≥ 1.

double yb_derivative_bound(const CarAxisParams& p, int k) { return p.r * std::pow(p.w, k); }

double xb_derivative_bound(const CarAxisParams& p, int k) {
  if (k == 0) return p.L;
  const double rho2 = (p.r / p.L) * (p.r / p.L);
  double c = 0.5, power = rho2, sum = 0.0;
  for (int j = 1; j <= 60; ++j) {
    sum += c * power * std::pow(2.0 * j * p.w, k);
    c *= (j - 0.5) / (j + 1.0);  // |binom(1/2, j + 1)| = |binom(1/2, j)| (j − 1/2)/(j + 1)
    power *= rho2;
  }
  return p.L * sum;
}

// ---- test states ----------------------------------------------------------------------------------

struct State {
  std::string name;
  double t;
  Q q, v, a;  // a: an acceleration, arbitrary for the identities, consistent where stated
};

/// The published states (t = 0 with its consistent accelerations, t = 3 with an arbitrary a)
/// and deterministic pseudo-random states off the constraint manifold (h and M are identities
/// in (q, v, t), valid everywhere).
std::vector<State> test_states() {
  std::vector<State> states;
  states.push_back(
      {"initial", 0.0, Model::initial_positions(), Model::initial_velocities(), Model::initial_accelerations()});
  const auto ref = Model::reference_at_3();
  states.push_back({"reference", ref.t, ref.positions, ref.velocities, Q(0.3, -0.7, 1.1, -0.4)});
  std::mt19937 rng(20080201u);
  std::uniform_real_distribution<double> pos(-0.2, 0.2), vel(-1.0, 1.0), acc(-2.0, 2.0), time(0.0, 3.0);
  for (int s = 0; s < 6; ++s) {
    State st{"random" + std::to_string(s), time(rng), Model::initial_positions(), Q::Zero(), Q::Zero()};
    for (int i = 0; i < 4; ++i) {
      st.q(i) += pos(rng);
      st.v(i) = vel(rng);
      st.a(i) = acc(rng);
    }
    states.push_back(st);
  }
  return states;
}

// ---- rounding scales of g --------------------------------------------------------------------------

/// Magnitude scale of the terms of g_i near q (|q_j| widened by the step h), for rounding
/// bounds: g1 = xl xb + yl yb, g2 = dx² + dy² − L².
Vec2 constraint_term_scale(const Model& model, const Q& q, double t, double h) {
  const auto rp = model.road(t);
  const auto& p = model.params();
  const double ax = std::abs(q(0)) + h, ay = std::abs(q(1)) + h;
  const double dx = std::abs(q(0) - q(2)) + 2 * h, dy = std::abs(q(1) - q(3)) + 2 * h;
  const double sx = std::abs(q(0)) + std::abs(q(2)) + 2 * h, sy = std::abs(q(1)) + std::abs(q(3)) + 2 * h;
  // Row 2 includes the rounding of the inputs q ± h (|∂g2/∂q_j| ε |q_j|).
  return Vec2(ax * std::abs(rp.xb) + ay * std::abs(rp.yb), 2.0 * (dx * sx + dy * sy) + p.L * p.L);
}

// ---- h = ∇V ---------------------------------------------------------------------------------------------

/// The potential of the applied forces, written independently of the model: two springs of
/// unit stiffness and rest length L0 (left: origin to the left wheel; right: road point to the
/// right wheel) and gravity k g on both wheels: V = ½ (Ll − L0)² + ½ (Lr − L0)² + k g (yl + yr).
/// The test set's F is −∇V, so h = −F = ∇V.
template <class S>
S potential(const CarAxisParams& p, const daectl::Vector<S, 4>& q, double xb, double yb) {
  using std::sqrt;
  const S ll = sqrt(q(0) * q(0) + q(1) * q(1));
  const S lr = sqrt((q(2) - xb) * (q(2) - xb) + (q(3) - yb) * (q(3) - yb));
  return 0.5 * (ll - p.L0) * (ll - p.L0) + 0.5 * (lr - p.L0) * (lr - p.L0) + p.k() * p.g * (q(1) + q(3));
}

TEST(CarAxis, BiasForcesAreTheGradientOfTheSpringAndGravityPotential) {
  // ∇V by AutoDiff (exact up to rounding) against bias_forces(q, v, t); h does not depend on v.
  // Rounding: a few ulps of the term magnitudes |L0 − L·|/L· |component| + k g.
  const Model model;
  const auto& p = model.params();
  for (const State& s : test_states()) {
    const auto rp = model.road(s.t);
    daectl::Vector<AD4, 4> q_ad;
    for (int j = 0; j < 4; ++j) q_ad(j) = AD4(s.q(j), 4, j);
    const AD4 v_ad = potential(p, q_ad, rp.xb, rp.yb);
    const Q h = model.bias_forces(s.q, s.v, s.t);
    EXPECT_EQ(h, model.bias_forces(s.q, Q::Zero(), s.t)) << s.name;
    const double ll = std::hypot(s.q(0), s.q(1)), lr = std::hypot(s.q(2) - rp.xb, s.q(3) - rp.yb);
    const double scale = (1.0 + p.L0 / std::min(ll, lr)) * (s.q.cwiseAbs().maxCoeff() + p.L) + p.k() * p.g;
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(h(j), v_ad.derivatives()(j), kRoundingUlps * kEps * scale) << s.name << ": h(" << j << ")";
  }
}

// ---- M ------------------------------------------------------------------------------------------------------

TEST(CarAxis, MassMatrixIsKTimesTheIdentity) {
  // (Symmetric positive definite: the conformance suite.)
  const Model model;
  for (const State& s : test_states()) {
    EXPECT_EQ(model.mass_matrix(s.q), (model.params().k() * Mat44::Identity()).eval()) << s.name;  // K = (M ε²/2) I
  }
  EXPECT_EQ(model.params().k(), 10.0 * 1e-2 * 1e-2 / 2.0);
  EXPECT_EQ(model.input_matrix(Q::Zero()).rows(), 4);
  EXPECT_EQ(model.input_matrix(Q::Zero()).cols(), 0);
}

// ---- the published data ------------------------------------------------------------------------------------

/// Bounds for |g(q, t)| and |G v + ∂g/∂t| at a state whose components are the published decimal
/// values rounded to double (relative error ≤ ε/2 each): a few ulps of the term magnitudes,
/// with the road functions' argument rounding (≤ ε w |t| absolute) included for row 1.
struct ResidualBounds {
  Vec2 position, velocity;
};
ResidualBounds residual_bounds(const Model& model, const Q& q, const Q& v, double t) {
  const auto& p = model.params();
  const auto rp = model.road(t);
  const Vec2 gs = constraint_term_scale(model, q, t, 0.0);
  const double targ = 1.0 + (p.w + 1.0) * std::abs(t);
  const double ax = std::abs(q(0)), ay = std::abs(q(1));
  const double dx = std::abs(q(0) - q(2)), dy = std::abs(q(1) - q(3));
  const double du = std::abs(v(0) - v(2)), dw = std::abs(v(1) - v(3));
  const double sx = std::abs(q(0)) + std::abs(q(2)), sy = std::abs(q(1)) + std::abs(q(3));
  const double su = std::abs(v(0)) + std::abs(v(2)), sw = std::abs(v(1)) + std::abs(v(3));
  ResidualBounds b;
  b.position = kRoundingUlps * kEps * Vec2((ax * p.L + ay * p.r) * targ + gs(0), gs(1));
  const double v1 = (p.L + xb_derivative_bound(p, 1)) * (std::abs(v(0)) + ax) +
                    (p.r + yb_derivative_bound(p, 1)) * (std::abs(v(1)) + ay);
  b.velocity = kRoundingUlps * kEps *
               Vec2(v1 * targ + std::abs(rp.xb * v(0)) + std::abs(rp.yb * v(1)),
                    2.0 * ((dx + sx) * (du + su) + (dy + sy) * (dw + sw)));
  return b;
}

TEST(CarAxis, PublishedInitialValuesAreConsistent) {
  // (0, L0, L, L0), (−L0/L, 0, −L0/L, 0), λ = 0 at t = 0: g = (0·1 + L0·0, L² − L²) = 0 and
  // G v + ∂g/∂t = (1·(−L0/L) + L0·(r w), 2 (−L)(−L0/L + L0/L)) = 0 (r w = 1).
  const Model model;
  const Q q0 = Model::initial_positions(), v0 = Model::initial_velocities();
  EXPECT_EQ(q0, Q(0.0, 0.5, 1.0, 0.5));
  EXPECT_EQ(v0, Q(-0.5, 0.0, -0.5, 0.0));
  EXPECT_EQ(Model::initial_multipliers(), Vec2::Zero());
  const ResidualBounds bound = residual_bounds(model, q0, v0, 0.0);
  const Vec2 g = model.constraints(q0, 0.0);
  const Vec2 gv = model.constraint_jacobian(q0, 0.0) * v0 + model.constraint_time_derivative(q0, 0.0);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LE(std::abs(g(i)), bound.position(i)) << "g(" << i << ")";
    EXPECT_LE(std::abs(gv(i)), bound.velocity(i)) << "(G v + dg/dt)(" << i << ")";
  }
}

TEST(CarAxis, PublishedReferenceAtThreeSatisfiesPositionAndVelocityConstraints) {
  // The 21-digit reference (computed by the test set in quadruple precision) rounded to double:
  // the constraint residuals are bounded by the rounding of its digits and of the evaluation.
  const Model model;
  const auto ref = Model::reference_at_3();
  EXPECT_EQ(ref.t, 3.0);
  EXPECT_EQ(ref.multipliers, (-ref.testset_multipliers).eval());
  const ResidualBounds bound = residual_bounds(model, ref.positions, ref.velocities, ref.t);
  const Vec2 g = model.constraints(ref.positions, ref.t);
  const Vec2 gv = model.constraint_jacobian(ref.positions, ref.t) * ref.velocities +
                  model.constraint_time_derivative(ref.positions, ref.t);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LE(std::abs(g(i)), bound.position(i)) << "g(" << i << ") = " << g(i);
    EXPECT_LE(std::abs(gv(i)), bound.velocity(i)) << "(G v + dg/dt)(" << i << ") = " << gv(i);
  }
  ::testing::Test::RecordProperty("reference_g", sci(g.cwiseAbs().maxCoeff()));
  ::testing::Test::RecordProperty("reference_Gv_plus_gt", sci(gv.cwiseAbs().maxCoeff()));
}

/// The KKT system [M Gᵀ; G 0] [a; λ] = [−h; −b]. Because M = k I, eliminating a is exact:
/// (G Gᵀ) λ = k b − G h and a = −(h + Gᵀλ)/k. First-order componentwise rounding bounds
/// (Oettli–Prager style): with S = G Gᵀ and r = k b − G h evaluated to within
/// kRoundingUlps ε (k|b| + |G||h|) and kRoundingUlps ε |G||G|ᵀ, and the 2×2 solve backward
/// stable, |δλ| ≤ |S⁻¹| kRoundingUlps ε (k|b| + |G||h| + |G||G|ᵀ|λ|) and
/// |δa| ≤ (kRoundingUlps ε (|h| + |G|ᵀ|λ|) + |G|ᵀ|δλ|)/k.
struct KktSolution {
  Q a, a_bound;
  Vec2 lambda, lambda_bound;
};
KktSolution solve_kkt(const Model& model, const Q& q, const Q& v, double t, const Q& h) {
  const double k = model.params().k();
  const Mat24 jac = model.constraint_jacobian(q, t);
  const Vec2 b = model.constraint_bias(q, v, t);
  const daectl::Matrix<double, 2, 2> schur = jac * jac.transpose();
  const daectl::Matrix<double, 2, 2> schur_inv = schur.inverse();
  KktSolution out;
  out.lambda = schur.partialPivLu().solve(k * b - jac * h);
  out.a = -(h + jac.transpose() * out.lambda) / k;
  const Mat24 abs_jac = jac.cwiseAbs();
  const Vec2 residual_scale =
      k * b.cwiseAbs() + abs_jac * h.cwiseAbs() + abs_jac * abs_jac.transpose() * out.lambda.cwiseAbs();
  out.lambda_bound = schur_inv.cwiseAbs() * (kRoundingUlps * kEps * residual_scale);
  out.a_bound = (kRoundingUlps * kEps * (h.cwiseAbs() + abs_jac.transpose() * out.lambda.cwiseAbs()) +
                 abs_jac.transpose() * out.lambda_bound) /
                k;
  return out;
}

/// The same system assembled as the 6×6 KKT matrix and solved by LU with partial pivoting
/// (backward stable): |δx| ≤ κ₂(A) kRoundingUlps 6 ε (‖x‖₂ + ‖rhs‖₂/‖A‖₂), normwise.
void expect_full_kkt_agrees(const Model& model, const Q& q, const Q& v, double t, const Q& h, const KktSolution& sol,
                            const char* where) {
  Mat66 kkt = Mat66::Zero();
  const Mat24 jac = model.constraint_jacobian(q, t);
  kkt.topLeftCorner<4, 4>() = model.mass_matrix(q);
  kkt.topRightCorner<4, 2>() = jac.transpose();
  kkt.bottomLeftCorner<2, 4>() = jac;
  Vec6 rhs;
  rhs << -h, -model.constraint_bias(q, v, t);
  const Vec6 x = kkt.partialPivLu().solve(rhs);
  const Eigen::JacobiSVD<Mat66> svd(kkt);
  const double smax = svd.singularValues()(0), smin = svd.singularValues()(5);
  const double bound = smax / smin * kRoundingUlps * 6.0 * kEps * (x.norm() + rhs.norm() / smax);
  Vec6 eliminated;
  eliminated << sol.a, sol.lambda;
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(x(i), eliminated(i), bound + (i < 4 ? sol.a_bound(i) : sol.lambda_bound(i - 4)))
        << where << ": [a; λ](" << i << ")";
  ::testing::Test::RecordProperty(std::string("kkt_condition_") + where, sci(smax / smin));
}

TEST(CarAxis, KktSystemAtZeroReproducesThePublishedInitialAccelerationsAndMultipliers) {
  // The test set's init: λ(0) = 0 and p''(0) = K⁻¹ f = (0, −g, 0, −g). h is taken through the
  // library's dispatch daectl::bias_forces(model, q, v, t), as the simulator does.
  const Model model;
  const Q q0 = Model::initial_positions(), v0 = Model::initial_velocities();
  const Q a0 = Model::initial_accelerations();
  const Vec2 lambda0 = Model::initial_multipliers();
  const Q h = daectl::bias_forces(model, q0, v0, 0.0);
  EXPECT_EQ(h, model.bias_forces(q0, v0, 0.0));
  const KktSolution sol = solve_kkt(model, q0, v0, 0.0, h);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(sol.a(i), a0(i), sol.a_bound(i)) << "a(" << i << ")";
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(sol.lambda(i), lambda0(i), sol.lambda_bound(i)) << "λ(" << i << ")";
  expect_full_kkt_agrees(model, q0, v0, 0.0, h, sol, "t0");
}

TEST(CarAxis, KktSystemAtThreeReproducesThePublishedMultipliers) {
  // λ(t) of the index-3 DAE is the KKT solution at (q(t), v(t), t), so the published (q, v) at
  // t = 3 determine λ(3), to be compared with the published λ (sign-converted). This checks h,
  // b, G and the sign convention against independent published data.
  //
  // Tolerance: the test set does not state the accuracy of its reference multipliers (an
  // index-3 component), and the rounding of the published q, v to double moves the KKT λ by
  // far less than 1e-15 relative. We require 10 of the 21 published digits (relative 1e-10)
  // plus the rounding bound of the solve: a stated requirement, not a derived bound, and far
  // below the O(|λ|) change that any sign, factor or missing term causes. The measured
  // agreement is printed.
  const Model model;
  const auto ref = Model::reference_at_3();
  const Q h = daectl::bias_forces(model, ref.positions, ref.velocities, ref.t);
  EXPECT_EQ(h, model.bias_forces(ref.positions, ref.velocities, ref.t));
  const KktSolution sol = solve_kkt(model, ref.positions, ref.velocities, ref.t, h);
  for (int i = 0; i < 2; ++i) {
    const double published = ref.multipliers(i);
    const double err = std::abs(sol.lambda(i) - published);
    EXPECT_LE(err, 1e-10 * std::abs(published) + sol.lambda_bound(i))
        << "λ(" << i << ") from the KKT system " << sol.lambda(i) << ", published (daectl sign) " << published;
    std::printf(
        "car axis t = 3: lambda_%d KKT %.17e published(daectl sign) %.17e  rel. diff %.2e  (rounding bound %.1e)\n",
        i + 1, sol.lambda(i), published, err / std::abs(published), sol.lambda_bound(i));
  }
  std::printf("car axis t = 3: accelerations from the KKT system: %.10e %.10e %.10e %.10e\n", sol.a(0), sol.a(1),
              sol.a(2), sol.a(3));
  expect_full_kkt_agrees(model, ref.positions, ref.velocities, ref.t, h, sol, "t3");
}

}  // namespace
