// Andrews' squeezing mechanism as a user model (tests/models/andrews_squeezer.hpp): the concept,
// h against the Coriolis terms of M and the spring potential, and the test set's published
// consistent initial values (g(q0) = 0, and the KKT system at t = 0 reproduces w(0) and λ(0)).
// G and Ġ v against differences and AutoDiff, M symmetric positive definite and the energy
// balance are checked by the conformance suite (tests/conformance/test_conformance.cpp).
//
// Every tolerance below is an error bound derived from the quantities it bounds (truncation of
// the difference quotient, rounding of the evaluation, the printed digits of the published
// data); the bound is computed in the test and the measured error is recorded next to it.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <tuple>

#include "daectl/core/constrained_model.hpp"
#include "tests/models/andrews_squeezer.hpp"

namespace {

using daectl_test_models::AndrewsSqueezer;
using Model = AndrewsSqueezer<double>;
using Q = Model::Coordinates;
using Vec6 = daectl::Vector<double, 6>;
using Mat67 = daectl::Matrix<double, 6, 7>;
using AD7 = Eigen::AutoDiffScalar<daectl::Vector<double, 7>>;

static_assert(daectl::ConstrainedModel<AndrewsSqueezer<double>>);
static_assert(daectl::ConstrainedModel<AndrewsSqueezer<AD7>>);
static_assert(daectl::CastableModel<AndrewsSqueezer<double>, AD7>);
static_assert(daectl::check_constrained_model<AndrewsSqueezer<double>>());
static_assert(!daectl::kHasTimeDependentConstraints<AndrewsSqueezer<double>>);
static_assert(Model::kNumCoordinates == 7 && Model::kNumConstraints == 6 && Model::kNumInputs == 0);

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// "1.23e-04": for RecordProperty (std::to_string would print 0.000000).
std::string sci(double x) {
  std::ostringstream os;
  os.precision(3);
  os << std::scientific << x;
  return os.str();
}
/// Rounding of one evaluation of a short sum of products of sines and cosines: a few ulps per
/// term (libm sin/cos ≤ 1 ulp, one product, one sum each) of the sum of the term magnitudes.
constexpr double kRoundingUlps = 8.0;

/// Sum of the amplitudes of the trigonometric terms of each g_i [m]: g_i and every derivative
/// of g_i along a direction in which each angle argument changes at rate ≤ ω are bounded by
/// A_i ω^k (each argument is one angle or the sum of two).
Vec6 trig_amplitudes(const Model& model) {
  const auto& p = model.params();
  const double common = p.rr + p.d;
  Vec6 a;
  a << common + p.ss, common + p.ss, common + p.e + p.zt, common + p.e + p.zt, common + p.zf + p.u, common + p.zf + p.u;
  return a;
}
/// Magnitude of the constant term of each g_i [m].
Vec6 constant_terms(const Model& model) {
  const auto& p = model.params();
  Vec6 c;
  c << std::abs(p.xb), std::abs(p.yb), std::abs(p.xa), std::abs(p.ya), std::abs(p.xa), std::abs(p.ya);
  return c;
}

/// A generic pose (not on the constraint manifold: h is an identity in q).
Q generic_pose() {
  Q q;
  q << 0.7, -1.3, 0.25, 2.1, -0.4, 1.9, -2.6;
  return q;
}
Q generic_velocity() {
  Q v;
  v << 1.5, -0.8, 2.2, -1.7, 0.6, 3.1, -2.4;
  return v;
}

// ---- h(q, v) = −f ---------------------------------------------------------------------------------

TEST(AndrewsSqueezer, VelocityTermsOfTheBiasAreTheChristoffelTermsOfTheMassMatrix) {
  // Lagrange: h(q, v) − h(q, 0) = Ṁ v − ½ ∂(vᵀ M v)/∂q, i.e.
  // c_i = Σ_jk (∂M_ij/∂q_k − ½ ∂M_jk/∂q_i) v_j v_k, with ∂M/∂q from the AutoDiff cast (exact
  // up to rounding). This checks the transcription of f_1, f_2, f_4 … f_7 against M.
  const Model model;
  const auto ad = model.cast<AD7>();
  for (const auto& [q, v, where] : {std::tuple{Model::reference_positions_at_0_03(), Model::reference_velocities_at_0_03(), "reference"},
                                    std::tuple{generic_pose(), generic_velocity(), "generic"}}) {
    daectl::Vector<AD7, 7> q_ad;
    for (int j = 0; j < 7; ++j) q_ad(j) = AD7(q(j), 7, j);
    const daectl::Matrix<AD7, 7, 7> m_ad = ad.mass_matrix(q_ad);
    Q c = Q::Zero(), scale = Q::Zero();
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        for (int k = 0; k < 7; ++k) {
          const double term = (m_ad(i, j).derivatives()(k) - 0.5 * m_ad(j, k).derivatives()(i)) * v(j) * v(k);
          c(i) += term;
          scale(i) += (std::abs(m_ad(i, j).derivatives()(k)) + 0.5 * std::abs(m_ad(j, k).derivatives()(i))) *
                      std::abs(v(j) * v(k));
        }
      }
    }
    const Q h_v = model.bias_forces(q, v) - model.bias_forces(q, Q::Zero());
    const Q h0 = model.bias_forces(q, Q::Zero());
    for (int i = 0; i < 7; ++i) {
      // Rounding of both sides: a few ulps of the term magnitudes, and of the subtracted h(q, 0).
      const double bound = 4.0 * kRoundingUlps * kEps * (scale(i) + std::abs(h0(i)));
      EXPECT_NEAR(h_v(i), c(i), bound) << where << ", component " << i;
    }
  }
}

TEST(AndrewsSqueezer, BiasAtRestIsTheDriveTorqueAndTheSpringTorque) {
  // h(q, 0) = −(mom, 0, −dV/dγ, 0, 0, 0, 0) with V = c0 (L − l0)² / 2 the spring energy;
  // dV/dγ from the AutoDiff cast of V.
  const Model model;
  const auto& p = model.params();
  const auto ad = model.cast<Eigen::AutoDiffScalar<daectl::Vector<double, 1>>>();
  for (const Q& q : {Model::initial_positions(), Model::reference_positions_at_0_03(), generic_pose()}) {
    const Eigen::AutoDiffScalar<daectl::Vector<double, 1>> gamma(q(Model::kGamma), 1, 0);
    const double dv_dgamma = ad.spring_energy(gamma).derivatives()(0);
    const Q h = model.bias_forces(q, Q::Zero());
    // |F| ≤ c0 (L + l0) with L ≤ |B − C| + sc + sd, |∂D/∂γ| ≤ sc + sd: the scale of both torques.
    const double reach = std::hypot(p.xb - p.xc, p.yb - p.yc) + p.sc + p.sd;
    const double bound = 4.0 * kRoundingUlps * kEps * p.c0 * (reach + p.l0) * (p.sc + p.sd);
    EXPECT_NEAR(h(0), -p.mom, kEps * p.mom);
    EXPECT_EQ(h(1), 0.0);
    EXPECT_NEAR(h(2), dv_dgamma, bound);
    for (int i = 3; i < 7; ++i) EXPECT_EQ(h(i), 0.0) << i;
  }
}

// ---- the published consistent initial values ------------------------------------------------

TEST(AndrewsSqueezer, InitialPositionsSatisfyTheLoopConstraints) {
  // The test set prints q(0) with 30 digits, so the data allow |g| ~ 1e-30 m; what limits the
  // check is double precision: the rounding of q(0) to double (|G| ε |q|) and of the
  // evaluation of g (kRoundingUlps ε (A_i + |c_i|)), ≈ 1e-16 m for these 0.1 m terms.
  const Model model;
  const Q q0 = Model::initial_positions();
  const Vec6 g = model.constraints(q0);
  const Mat67 jac = model.constraint_jacobian(q0);
  const Vec6 scale = trig_amplitudes(model) + constant_terms(model);
  for (int i = 0; i < 6; ++i) {
    const double bound = kRoundingUlps * kEps * scale(i) + kEps * (jac.row(i).cwiseAbs() * q0.cwiseAbs())(0);
    EXPECT_LE(std::abs(g(i)), bound) << "g(" << i << ")";
  }
  ::testing::Test::RecordProperty("initial_constraint_residual_m", sci(g.cwiseAbs().maxCoeff()));
  // Velocities are zero, so G v = 0 trivially; the published q(0) satisfies Φ = −Ω.
  EXPECT_EQ(q0(Model::kPhi), -q0(Model::kOmega));
}

TEST(AndrewsSqueezer, ReferencePositionsAtT003SatisfyTheConstraintsToTheirPrintedDigits) {
  // The reference is printed with 16 significant digits: each q_j is known to half a unit in
  // its last printed place, 5·10^(floor(log10|q_j|) − 16), so |g_i| ≤ Σ_j |G_ij| δq_j (+ the
  // rounding of the evaluation). PSIDE's own error (rtol = atol = 1e-14 on the index-3
  // formulation, whose Newton iteration enforces g = 0) is a second contribution that the
  // printed digits do not show; it is bounded here by 1e-14 |q_j| (its position tolerance).
  //
  // G v = 0 is not asserted: in the index-3 formulation the velocity constraint is hidden and
  // holds only to the (lower) accuracy of the velocities, which the test set does not state
  // (its scd uses the positions only). It is recorded: |G v| ≈ 1e-9 m/s against
  // |G| |v| ≈ 1e2 m/s, a relative 1e-11.
  const Model model;
  const Q q = Model::reference_positions_at_0_03();
  const Q v = Model::reference_velocities_at_0_03();
  Q dq;
  for (int j = 0; j < 7; ++j) dq(j) = 5.0 * std::pow(10.0, std::floor(std::log10(std::abs(q(j)))) - 16.0) + 1e-14 * std::abs(q(j));
  const Mat67 jac = model.constraint_jacobian(q);
  const Vec6 scale = trig_amplitudes(model) + constant_terms(model);
  const Vec6 g = model.constraints(q);
  for (int i = 0; i < 6; ++i) {
    const double g_bound = kRoundingUlps * kEps * scale(i) + (jac.row(i).cwiseAbs() * dq)(0);
    EXPECT_LE(std::abs(g(i)), g_bound) << "g(" << i << ")";
  }
  const Vec6 gv = jac * v;
  const Vec6 gv_scale = jac.cwiseAbs() * v.cwiseAbs();
  ::testing::Test::RecordProperty("reference_constraint_residual_m", sci(g.cwiseAbs().maxCoeff()));
  ::testing::Test::RecordProperty("reference_velocity_constraint_residual_m_per_s", sci(gv.cwiseAbs().maxCoeff()));
  ::testing::Test::RecordProperty("reference_velocity_constraint_relative",
                                  sci((gv.cwiseAbs().array() / gv_scale.array()).maxCoeff()));
}

TEST(AndrewsSqueezer, KktSystemAtRestReproducesThePublishedAccelerationsAndMultipliers) {
  // [M Gᵀ; G 0] [a; λ] = [−h; −Ġ v] at t = 0 (v = 0) against the test set's w(0) and λ(0)
  // (printed with 30 digits: exact in double up to their own rounding). With W = G and
  // h = −f, daectl's λ is the test set's λ, sign included.
  const Model model;
  const Q q0 = Model::initial_positions();
  const Q v0 = Model::initial_velocities();
  constexpr int k = 13;
  daectl::Matrix<double, k, k> kkt = daectl::Matrix<double, k, k>::Zero();
  daectl::Vector<double, k> rhs;
  kkt.topLeftCorner<7, 7>() = model.mass_matrix(q0);
  kkt.topRightCorner<7, 6>() = model.constraint_jacobian(q0).transpose();
  kkt.bottomLeftCorner<6, 7>() = model.constraint_jacobian(q0);
  rhs.head<7>() = -model.bias_forces(q0, v0);
  rhs.tail<6>() = -model.constraint_bias(q0, v0);
  daectl::Vector<double, k> published;
  published.head<7>() = Model::initial_accelerations();
  published.tail<6>() = Model::initial_multipliers();

  // Backward error: the published values satisfy the equations up to the rounding of the
  // data and of the evaluation, kRoundingUlps ε (|K| |x| + |b|) per row (q(0) is itself
  // rounded, which perturbs K and b by the same relative order).
  const daectl::Vector<double, k> scale = kkt.cwiseAbs() * published.cwiseAbs() + rhs.cwiseAbs();
  const daectl::Vector<double, k> residual = kkt * published - rhs;
  for (int i = 0; i < k; ++i) {
    EXPECT_LE(std::abs(residual(i)), kRoundingUlps * kEps * scale(i)) << "row " << i << " of the KKT system";
  }

  // Forward error: our solution differs from the published one by at most
  // |K⁻¹| (kRoundingUlps ε (|K| |x| + |b|)) componentwise (Skeel's bound; the LU solve adds an
  // error of the same form).
  const Eigen::FullPivLU<daectl::Matrix<double, k, k>> lu(kkt);
  ASSERT_EQ(lu.rank(), k);
  const daectl::Vector<double, k> x = lu.solve(rhs);
  const daectl::Matrix<double, k, k> kinv = lu.inverse();
  const daectl::Vector<double, k> forward_bound = 2.0 * kinv.cwiseAbs() * (kRoundingUlps * kEps * scale);
  for (int i = 0; i < k; ++i) {
    EXPECT_LE(std::abs(x(i) - published(i)), forward_bound(i))
        << (i < 7 ? "acceleration " : "multiplier ") << (i < 7 ? i : i - 7) << ": " << x(i) << " vs " << published(i);
  }
  ::testing::Test::RecordProperty("kkt_acceleration_max_rel_error",
                                  sci(((x.head<7>() - published.head<7>()).cwiseAbs().maxCoeff()) /
                                                 published.head<7>().cwiseAbs().maxCoeff()));
  ::testing::Test::RecordProperty("kkt_multiplier_max_rel_error",
                                  sci(((x.tail<6>() - published.tail<6>()).cwiseAbs().maxCoeff()) /
                                                 published.tail<6>().cwiseAbs().maxCoeff()));
  // Both λ have the same sign as the test set's (a sign error would show as ≈ 2 |λ|).
  EXPECT_GT(x(7), 0.0);
  EXPECT_LT(x(8), 0.0);
}

}  // namespace
