// Planar N-link arm on a surface (docs/theory/arm-on-wall.md §1–§5, §7; docs/planar-arm-model.md):
// the arm-specific properties for N = 2 and 6 against an independent Lagrangian (link Jacobians
// by AutoDiff), AutoDiff and finite differences; the reference test vectors of §7; the
// regressor; the surfaces; parameter validation. The properties every model shares (G and J̇_φ q̇
// against differences, M symmetric positive definite, W in G's row space, the energy balance with
// damping and input, the AutoDiff cast) are checked for N = 2, 6 on the wall and N = 3 on a circle
// by the conformance suite (tests/conformance/test_conformance.cpp).
//
// Sizes: N = 2 is the published arm (the closed forms of §3, the regressor, IK); N = 6 has links
// with neighbours on both sides, so every index pattern of the O(N²) recursions (first, middle and
// last link, the pairs j < k with links between them) occurs; N = 3 would run the same loops with
// the same patterns and adds no coverage here (conformance keeps it, on the circle).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/QR>
#include <unsupported/Eigen/AutoDiff>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "daectl/core/constrained_model.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/models/planar_surface.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

using daectl::models::CircularSurface;
using daectl::models::FreeSide;
using daectl::models::InclinedWall;
using daectl::models::PlanarArm;
using daectl::models::PlanarArmParams;

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;
template <int N>
using AdN = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;
template <int N>
using AdGgl = Eigen::AutoDiffScalar<Eigen::Matrix<double, 2 * N + 2, 1>>;

// ---- the model-interface concept holds for double and for the GGL-sized AutoDiff scalar -------
static_assert(daectl::ConstrainedModel<PlanarArm<2>>);
static_assert(daectl::ConstrainedModel<PlanarArm<6>>);
static_assert(daectl::ConstrainedModel<PlanarArm<2, InclinedWall<AdGgl<2>>>>);
static_assert(daectl::ConstrainedModel<PlanarArm<6, InclinedWall<AdGgl<6>>>>);
static_assert(daectl::ConstrainedModel<PlanarArm<3, CircularSurface<AdGgl<3>>>>);
static_assert(daectl::HasConstraintForceMatrix<PlanarArm<6>>);
static_assert(daectl::CastableModel<PlanarArm<6>, AdGgl<6>>);
static_assert(std::is_same_v<decltype(PlanarArm<2>().cast<AdGgl<2>>()), PlanarArm<2, InclinedWall<AdGgl<2>>, AdGgl<2>>>);
static_assert(PlanarArm<6>::kNumCoordinates == 6 && PlanarArm<6>::kNumConstraints == 1 && PlanarArm<6>::kNumInputs == 6);

/// Seeds an AutoDiff vector over its own entries.
template <int N>
Eigen::Matrix<AdN<N>, N, 1> seeded(const Vec<N>& x) {
  Eigen::Matrix<AdN<N>, N, 1> out;
  for (int i = 0; i < N; ++i) out(i) = AdN<N>(x(i), N, i);
  return out;
}
template <int N>
Eigen::Matrix<AdN<N>, N, 1> constant(const Vec<N>& x) {
  Eigen::Matrix<AdN<N>, N, 1> out;
  for (int i = 0; i < N; ++i) out(i) = AdN<N>(x(i), Vec<N>::Zero());
  return out;
}

// ---- an independent Lagrangian: link centres of mass and angular velocities from scratch ------
/// COM of link i (0-based) with relative joint angles q (generic scalar).
template <int N, class S>
Eigen::Matrix<S, 2, 1> com_position(const PlanarArmParams<N>& p, const Eigen::Matrix<S, N, 1>& q, int i) {
  using std::cos;
  using std::sin;
  Eigen::Matrix<S, 2, 1> x(S(0.0), S(0.0));
  S angle(0.0);
  for (int j = 0; j <= i; ++j) {
    angle += q(j);
    const double len = (j < i) ? p.link_length(j) : p.com_distance(j);
    x(0) += len * cos(angle);
    x(1) += len * sin(angle);
  }
  return x;
}

/// H = Σ m_i J_ciᵀ J_ci + I_i ω_iᵀ ω_i with J_ci by AutoDiff (O(N³), independent of the model).
template <int N>
Eigen::Matrix<double, N, N> reference_mass_matrix(const PlanarArmParams<N>& p, const Vec<N>& q) {
  Eigen::Matrix<double, N, N> h = Eigen::Matrix<double, N, N>::Zero();
  const Eigen::Matrix<AdN<N>, N, 1> qa = seeded<N>(q);
  for (int i = 0; i < N; ++i) {
    const Eigen::Matrix<AdN<N>, 2, 1> c = com_position<N>(p, qa, i);
    Eigen::Matrix<double, 2, N> jc;
    jc.row(0) = c(0).derivatives().transpose();
    jc.row(1) = c(1).derivatives().transpose();
    Eigen::Matrix<double, 1, N> omega = Eigen::Matrix<double, 1, N>::Zero();
    omega.head(i + 1).setOnes();
    h += p.link_mass(i) * jc.transpose() * jc + p.com_inertia(i) * omega.transpose() * omega;
  }
  return h;
}

/// Π = g Σ m_i y_ci and its gradient (AutoDiff).
template <int N>
Vec<N> reference_gravity(const PlanarArmParams<N>& p, const Vec<N>& q) {
  const Eigen::Matrix<AdN<N>, N, 1> qa = seeded<N>(q);
  AdN<N> pot(0.0, Vec<N>::Zero());
  for (int i = 0; i < N; ++i) pot += p.gravity * p.link_mass(i) * com_position<N>(p, qa, i)(1);
  return pot.derivatives();
}

/// Non-uniform parameters for any N (so that no symmetry hides an index error).
template <int N>
PlanarArmParams<N> irregular_params() {
  PlanarArmParams<N> p;
  if constexpr (N == 2) {
    p = PlanarArmParams<N>::two_link_paper();
  } else {
    p = PlanarArmParams<N>::uniform();
    for (int i = 0; i < N; ++i) {
      const double f = 1.0 + 0.17 * i - 0.03 * i * i;
      p.link_mass(i) *= f;
      p.link_length(i) *= 2.0 - f;
      p.com_distance(i) = 0.43 * p.link_length(i) + 0.01 * i;
      p.com_inertia(i) *= 0.5 + f;
      p.joint_damping(i) = 0.01 * (i + 1);
    }
  }
  return p;
}

template <class NType>
class PlanarArmProperties : public ::testing::Test {
 public:
  static constexpr int N = NType::value;
  using Arm = PlanarArm<N>;
  using V = Vec<N>;

  PlanarArmProperties() : params(irregular_params<N>()), arm(params) {}

  V random_vector(double scale) {
    V x;
    for (int i = 0; i < N; ++i) x(i) = scale * uniform(rng);
    return x;
  }

  PlanarArmParams<N> params;
  Arm arm;
  std::mt19937 rng{20240601u + N};
  std::uniform_real_distribution<double> uniform{-1.0, 1.0};
  static constexpr int kTrials = 20;
};

using ArmSizes = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 6>>;
TYPED_TEST_SUITE(PlanarArmProperties, ArmSizes);

TYPED_TEST(PlanarArmProperties, MassMatrixMatchesLinkJacobians) {
  // (Symmetric positive definite: the conformance suite.)
  constexpr int N = TestFixture::N;
  for (int t = 0; t < TestFixture::kTrials; ++t) {
    const Vec<N> q = this->random_vector(3.0);
    EXPECT_EIGEN_NEAR(this->arm.mass_matrix(q), reference_mass_matrix<N>(this->params, q), 1e-12, 1e-12);
  }
}

TYPED_TEST(PlanarArmProperties, HdotMinusTwoCIsSkewSymmetric) {
  constexpr int N = TestFixture::N;
  for (int t = 0; t < TestFixture::kTrials; ++t) {
    const Vec<N> q = this->random_vector(3.0), v = this->random_vector(2.0);
    const double dt = 1e-5;
    const Eigen::Matrix<double, N, N> hdot =
        (this->arm.mass_matrix(q + dt * v) - this->arm.mass_matrix(q - dt * v)) / (2.0 * dt);
    const Eigen::Matrix<double, N, N> s = hdot - 2.0 * this->arm.coriolis_matrix(q, v);
    EXPECT_EIGEN_NEAR(s, (-s.transpose()).eval(), 1e-8, 0.0);
  }
}

TYPED_TEST(PlanarArmProperties, CoriolisForcesFollowFromTheLagrangian) {
  // C(q, v) v = Ḣ v − ½ ∂(vᵀ H v)/∂q, with ∂H/∂q_k by AutoDiff of the model's H.
  constexpr int N = TestFixture::N;
  const auto ad_arm = this->arm.template cast<AdN<N>>();
  for (int t = 0; t < TestFixture::kTrials; ++t) {
    const Vec<N> q = this->random_vector(3.0), v = this->random_vector(2.0);
    const Eigen::Matrix<AdN<N>, N, N> h_ad = ad_arm.mass_matrix(seeded<N>(q));
    Eigen::Matrix<double, N, N> hdot;
    Vec<N> grad_t = Vec<N>::Zero();
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        hdot(i, j) = h_ad(i, j).derivatives().dot(v);
        grad_t += 0.5 * v(i) * v(j) * h_ad(i, j).derivatives();
      }
    }
    const Vec<N> expected = hdot * v - grad_t;
    const Vec<N> cv = this->arm.coriolis_matrix(q, v) * v;
    EXPECT_EIGEN_NEAR(cv, expected, 1e-11, 1e-11);
    EXPECT_EIGEN_NEAR(this->arm.coriolis_forces(q, v), cv, 1e-12, 1e-12);
    const Vec<N> h = this->arm.bias_forces(q, v);
    const Vec<N> parts = cv + this->params.joint_damping.cwiseProduct(v) + this->arm.gravity_forces(q);
    EXPECT_EIGEN_NEAR(h, parts, 1e-12, 1e-12);
  }
}

TYPED_TEST(PlanarArmProperties, GravityIsTheGradientOfThePotential) {
  constexpr int N = TestFixture::N;
  const auto ad_arm = this->arm.template cast<AdN<N>>();
  for (int t = 0; t < TestFixture::kTrials; ++t) {
    const Vec<N> q = this->random_vector(3.0);
    const Vec<N> g = this->arm.gravity_forces(q);
    EXPECT_EIGEN_NEAR(g, ad_arm.potential_energy(seeded<N>(q)).derivatives(), 1e-12, 1e-12);
    EXPECT_EIGEN_NEAR(g, reference_gravity<N>(this->params, q), 1e-12, 1e-12);
  }
}

TYPED_TEST(PlanarArmProperties, KinematicJacobiansMatchAutoDiff) {
  // (J_φ, J̇_φ q̇ and φ of the wall and of a circle, and the energy balance: the conformance suite.)
  constexpr int N = TestFixture::N;
  const auto wall_ad = this->arm.template cast<AdN<N>>();
  for (int t = 0; t < TestFixture::kTrials; ++t) {
    const Vec<N> q = this->random_vector(3.0), v = this->random_vector(2.0);
    const Eigen::Matrix<AdN<N>, N, 1> qa = seeded<N>(q);
    // J_x = ∂X/∂q.
    const Eigen::Matrix<AdN<N>, 2, 1> x_ad = wall_ad.forward_kinematics(qa);
    Eigen::Matrix<double, 2, N> jx;
    jx.row(0) = x_ad(0).derivatives().transpose();
    jx.row(1) = x_ad(1).derivatives().transpose();
    EXPECT_EIGEN_NEAR(this->arm.end_effector_jacobian(q), jx, 1e-13, 1e-12);
    // J̇_x = Σ_k ∂J_x/∂q_k v_k.
    const Eigen::Matrix<AdN<N>, 2, N> jx_ad = wall_ad.end_effector_jacobian(qa);
    Eigen::Matrix<double, 2, N> jxdot;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < N; ++j) jxdot(i, j) = jx_ad(i, j).derivatives().dot(v);
    }
    EXPECT_EIGEN_NEAR(this->arm.end_effector_jacobian_derivative(q, v), jxdot, 1e-12, 1e-12);
    const Eigen::Vector2d xb = jxdot * v;
    EXPECT_EIGEN_NEAR(this->arm.end_effector_acceleration_bias(q, v), xb, 1e-12, 1e-12);
  }
}

TYPED_TEST(PlanarArmProperties, ConstraintForceMatrixIsMinusThePseudoInverseTranspose) {
  // (W in G's row space, i.e. no virtual power: the conformance suite.)
  constexpr int N = TestFixture::N;
  for (int t = 0; t < TestFixture::kTrials; ++t) {
    const Vec<N> q = this->random_vector(3.0);
    const Eigen::Matrix<double, 1, N> g = this->arm.constraint_jacobian(q);
    const Eigen::Matrix<double, 1, N> w = this->arm.constraint_force_matrix(q);
    // W Gᵀ = −1: with the same row space (conformance), W = −(G Gᵀ)⁻¹ G exactly.
    EXPECT_NEAR((w * g.transpose())(0), -1.0, 1e-14);
    // Wᵀλ = −J_φ^{T+}λ with the Moore–Penrose pseudo-inverse computed independently.
    const Eigen::MatrixXd pinv = Eigen::MatrixXd(g).completeOrthogonalDecomposition().pseudoInverse();  // N×1
    const double lambda = 17.5;
    const Vec<N> expected = -pinv * lambda;
    const Vec<N> wt = w.transpose() * lambda;
    EXPECT_EIGEN_NEAR(wt, expected, 1e-13, 1e-12);
    EXPECT_EIGEN_NEAR(this->arm.constraint_jacobian_pseudo_inverse_transpose(q), Vec<N>(pinv), 1e-13, 1e-12);
    // The Cartesian contact force reproduces the generalized force J_φ^{T+}λ and is normal.
    const Eigen::Vector2d f = this->arm.contact_force(q, lambda);
    const Vec<N> jt_f = this->arm.end_effector_jacobian(q).transpose() * f;
    EXPECT_EIGEN_NEAR(jt_f, Vec<N>(pinv * lambda), 1e-12, 1e-12);
    EXPECT_NEAR(f.normalized().dot(this->arm.surface().normal()), 1.0, 1e-14);
  }
}

TEST(PlanarArmCast, AutoDiffAndBackToDoubleIsTheSameArm) {
  // (The cast's values and derivatives: the conformance suite.) The round trip gives the double
  // arm type back, with the same parameters.
  const PlanarArm<6> arm(irregular_params<6>());
  const auto back = arm.cast<AdN<6>>().cast<double>();
  static_assert(std::is_same_v<std::remove_cv_t<decltype(back)>, PlanarArm<6>>);
  const Vec<6> q = Vec<6>::LinSpaced(0.3, -0.4);
  EXPECT_EIGEN_NEAR(back.mass_matrix(q), arm.mass_matrix(q), 0.0, 0.0);
  EXPECT_EIGEN_NEAR(back.params().joint_damping, arm.params().joint_damping, 0.0, 0.0);
}

// ---- two-link arm: the reference test vectors of docs/theory/arm-on-wall.md §7 -----------------------------

using Arm2 = PlanarArm<2>;

TEST(PlanarArmTwoLink, DefaultParametersAreTableI) {
  const PlanarArmParams<2> d{}, p = PlanarArmParams<2>::two_link_paper();
  EXPECT_EIGEN_NEAR(d.link_mass, Eigen::Vector2d(10.0, 5.0), 0.0, 0.0);
  EXPECT_EIGEN_NEAR(d.link_length, Eigen::Vector2d(1.10, 0.75), 0.0, 0.0);
  EXPECT_EIGEN_NEAR(d.com_distance, Eigen::Vector2d(0.57, 0.37), 0.0, 0.0);
  EXPECT_EIGEN_NEAR(d.com_inertia, Eigen::Vector2d(1.0, 0.2), 0.0, 0.0);
  EXPECT_EIGEN_NEAR(d.joint_damping, Eigen::Vector2d(0.02, 0.01), 0.0, 0.0);
  EXPECT_EQ(d.gravity, 9.81);
  EXPECT_EIGEN_NEAR(p.link_mass, d.link_mass, 0.0, 0.0);
  EXPECT_EIGEN_NEAR(p.com_inertia, d.com_inertia, 0.0, 0.0);
  Eigen::Matrix<double, 7, 1> theta;
  theta << 10.2990, 0.8845, 2.0350, 109.872, 18.1485, 0.02, 0.01;
  EXPECT_EIGEN_NEAR(Arm2().parameter_vector(), theta, 1e-12, 1e-12);
}

TEST(PlanarArmUniform, DefaultForOtherSizesIsUniformRods) {
  const PlanarArmParams<3> d{};
  const PlanarArmParams<3> u = PlanarArmParams<3>::uniform();
  EXPECT_EIGEN_NEAR(d.link_length, Eigen::Vector3d::Constant(1.85 / 3), 1e-15, 0.0);
  EXPECT_EIGEN_NEAR(d.link_mass, Eigen::Vector3d::Constant(5.0), 1e-15, 0.0);
  EXPECT_EIGEN_NEAR(d.com_distance, Eigen::Vector3d::Constant(1.85 / 6), 1e-15, 0.0);
  EXPECT_EIGEN_NEAR(d.com_inertia, Eigen::Vector3d::Constant(5.0 * (1.85 / 3) * (1.85 / 3) / 12.0), 1e-15, 0.0);
  EXPECT_EIGEN_NEAR(d.joint_damping, Eigen::Vector3d::Constant(0.01), 0.0, 0.0);
  EXPECT_EIGEN_NEAR(u.com_inertia, d.com_inertia, 1e-15, 0.0);
}

TEST(PlanarArmTwoLink, ReferenceTestVectorsOfSection7) {
  const Arm2 arm;
  const InclinedWall<double>& wall = arm.surface();
  const double tw = std::tan(0.804);
  // X_d(0) and q_d(0) by IK.
  const Eigen::Vector2d xd(0.7, tw * 0.3);
  EXPECT_EIGEN_NEAR(xd, Eigen::Vector2d(0.7, 0.311374), 5e-7, 0.0);
  EXPECT_NEAR(wall.value(xd), 0.0, 1e-15);
  const Eigen::Vector2d qd = arm.inverse_kinematics(xd);
  EXPECT_EIGEN_NEAR(qd, Eigen::Vector2d(1.167489, -2.372458), 5e-7, 0.0);
  // q̇_d(0) = J_x⁻¹ Ẋ_d(0), Ẋ_d(0) = (−0.1, 0.1 tan θ_w).
  const Eigen::Matrix2d jx = arm.end_effector_jacobian(qd);
  const Eigen::Vector2d qd_dot = jx.lu().solve(Eigen::Vector2d(-0.1, 0.1 * tw));
  EXPECT_EIGEN_NEAR(qd_dot, Eigen::Vector2d(0.173443, -0.065671), 5e-7, 0.0);
  EXPECT_NEAR((arm.constraint_jacobian(qd) * qd_dot)(0), 0.0, 1e-15);
  // X0 = X_d(0) + 0.05 (−cos θ_w, sin θ_w), q0 by IK.
  const Eigen::Vector2d x0 = xd + 0.05 * wall.tangent();
  EXPECT_EIGEN_NEAR(x0, Eigen::Vector2d(0.665308, 0.347381), 5e-7, 0.0);
  const Eigen::Vector2d q0 = arm.inverse_kinematics(x0);
  EXPECT_EIGEN_NEAR(q0, Eigen::Vector2d(1.228837, -2.393288), 5e-7, 0.0);
  EXPECT_NEAR(arm.constraints(q0)(0), 0.0, 1e-15);
  // J_φ at both poses (J_φ(q_d)_2 = −0.69051250: the printed −0.690513 is correctly rounded).
  EXPECT_EIGEN_NEAR(arm.constraint_jacobian(qd), Eigen::RowVector2d(-0.261450, -0.690513), 5e-7 + 1e-12, 0.0);
  EXPECT_EIGEN_NEAR(arm.constraint_jacobian(q0), Eigen::RowVector2d(-0.211450, -0.701803), 5e-7, 0.0);
  // H(q0), G(q0).
  Eigen::Matrix2d h0;
  h0 << 8.200828, -0.606836, -0.606836, 0.8845;
  EXPECT_EIGEN_NEAR(arm.mass_matrix(q0), h0, 5e-7, 0.0);
  EXPECT_EIGEN_NEAR(arm.gravity_forces(q0), Eigen::Vector2d(44.01707, 7.17329), 5e-6, 0.0);
  // The §3 closed forms themselves (H11, H12, H22, h, G) at a random point.
  const Eigen::Vector2d q(0.3, -1.1), v(0.7, -0.4);
  const double c2 = std::cos(q(1)), s2 = std::sin(q(1));
  Eigen::Matrix2d h;
  h << 10 * 0.57 * 0.57 + 5 * (1.21 + 0.37 * 0.37 + 2 * 1.1 * 0.37 * c2) + 1.2, 5 * (0.37 * 0.37 + 1.1 * 0.37 * c2) + 0.2,
      5 * (0.37 * 0.37 + 1.1 * 0.37 * c2) + 0.2, 5 * 0.37 * 0.37 + 0.2;
  EXPECT_EIGEN_NEAR(arm.mass_matrix(q), h, 1e-13, 1e-13);
  const double hh = -5 * 1.1 * 0.37 * s2;
  Eigen::Matrix2d c;
  c << hh * v(1), hh * (v(0) + v(1)), -hh * v(0), 0.0;
  EXPECT_EIGEN_NEAR(arm.coriolis_matrix(q, v), c, 1e-13, 1e-13);
}

TEST(PlanarArmTwoLink, WallGeometryOfSection4) {
  const InclinedWall<double> wall;
  EXPECT_NEAR(wall.distance_from_origin(), 0.720137, 5e-7);
  EXPECT_NEAR(wall.value(Eigen::Vector2d::Zero()), 0.720137, 5e-7);  // base on the free side
  EXPECT_NEAR(wall.value(Eigen::Vector2d(1.0, 0.0)), 0.0, 1e-15);
  EXPECT_EIGEN_NEAR(wall.normal(), Eigen::Vector2d(-0.720137, -0.693832), 5e-7, 0.0);
  const Eigen::Vector2d foot = wall.closest_point(Eigen::Vector2d::Zero());
  EXPECT_EIGEN_NEAR(foot, Eigen::Vector2d(0.5186, 0.4997), 5e-5, 0.0);
  // At the foot point X ∥ n̂, hence ∂φ/∂q1 = 0 (§4).
  const Arm2 arm;
  EXPECT_NEAR(arm.constraint_jacobian(arm.inverse_kinematics(foot))(0), 0.0, 1e-14);
  // A point beyond the wall has φ < 0.
  EXPECT_LT(wall.value(Eigen::Vector2d(1.2, 0.2)), 0.0);
}

TEST(PlanarArmTwoLink, RegressorReproducesTheDynamics) {
  const Arm2 arm;
  const Eigen::Matrix<double, 7, 1> theta = arm.parameter_vector();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int t = 0; t < 50; ++t) {
    const Eigen::Vector2d q(u(rng), u(rng)), dq(u(rng), u(rng)), v(u(rng), u(rng)), a(u(rng), u(rng));
    const Eigen::Vector2d lhs = arm.regressor(q, dq, v, a) * theta;
    const Eigen::Vector2d rhs = arm.mass_matrix(q) * a + arm.coriolis_matrix(q, dq) * v +
                                arm.params().joint_damping.cwiseProduct(v) + arm.gravity_forces(q);
    EXPECT_EIGEN_NEAR(lhs, rhs, 1e-12, 1e-13);
  }
  // With other parameters too (Θ is recomputed, not a constant).
  PlanarArmParams<2> p = PlanarArmParams<2>::two_link_paper();
  p.link_mass << 3.0, 1.5;
  p.com_inertia << 0.1, 0.05;
  p.gravity = 1.62;
  const Arm2 moon(p);
  const Eigen::Vector2d q(0.4, -0.9), dq(1.0, 2.0), v(-0.5, 0.3), a(0.2, 0.1);
  const Eigen::Vector2d rhs = moon.mass_matrix(q) * a + moon.coriolis_matrix(q, dq) * v +
                              p.joint_damping.cwiseProduct(v) + moon.gravity_forces(q);
  EXPECT_EIGEN_NEAR(Eigen::Vector2d(moon.regressor(q, dq, v, a) * moon.parameter_vector()), rhs, 1e-13, 1e-13);
}

TEST(PlanarArmTwoLink, InverseKinematicsRoundTripAndUnreachablePoses) {
  const Arm2 arm;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> radius(0.36, 1.84), angle(-3.1, 3.1);
  for (int t = 0; t < 50; ++t) {
    const double r = radius(rng), a = angle(rng);
    const Eigen::Vector2d x(r * std::cos(a), r * std::sin(a));
    const Eigen::Vector2d q = arm.inverse_kinematics(x);
    EXPECT_LT(q(1), 0.0);  // elbow branch of §7
    EXPECT_EIGEN_NEAR(arm.forward_kinematics(q), x, 1e-13, 0.0);
  }
  // FK∘IK from the joint side on the same branch.
  const Eigen::Vector2d q(0.8, -1.3);
  EXPECT_EIGEN_NEAR(arm.inverse_kinematics(arm.forward_kinematics(q)), q, 1e-13, 0.0);
  const std::pair<Eigen::Vector2d, std::string> unreachable[] = {{Eigen::Vector2d(2.0, 0.5), "X = (2, 0.5) m"},
                                                                  {Eigen::Vector2d(0.1, 0.2), "X = (0.1, 0.2) m"}};
  for (const auto& [x, name] : unreachable) {
    try {
      (void)arm.inverse_kinematics(x);
      FAIL() << "expected std::domain_error";
    } catch (const std::domain_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_NE(what.find("unreachable"), std::string::npos) << what;
    }
  }
  Eigen::Vector2d keep(9.0, 9.0);
  EXPECT_EQ(arm.try_inverse_kinematics(Eigen::Vector2d(NAN, 0.0), keep), daectl::KinematicStatus::kNotFinite);
  EXPECT_EQ(keep, Eigen::Vector2d(9.0, 9.0));
}

// ---- surfaces ----------------------------------------------------------------------------------

TEST(PlanarSurfaces, DerivativesMatchAutoDiff) {
  using Ad2 = Eigen::AutoDiffScalar<Eigen::Vector2d>;
  const InclinedWall<double> wall(1.1, 0.8);
  const CircularSurface<double> outside(Eigen::Vector2d(0.5, -0.2), 0.4, FreeSide::kOutside);
  const CircularSurface<double> inside(Eigen::Vector2d(0.5, -0.2), 0.4, FreeSide::kInside);
  const Eigen::Vector2d x(0.83, 0.11);
  Eigen::Matrix<Ad2, 2, 1> xa;
  xa << Ad2(x(0), 2, 0), Ad2(x(1), 2, 1);
  auto check = [&](const auto& s, const char* name) {
    const auto sa = s.template cast<Ad2>();
    const Ad2 phi = sa.value(xa);
    EXPECT_NEAR(phi.value(), s.value(x), 1e-15) << name;
    EXPECT_EIGEN_NEAR(s.gradient(x), phi.derivatives().transpose(), 1e-15, 0.0) << name;
    const Eigen::Matrix<Ad2, 1, 2> grad = sa.gradient(xa);
    Eigen::Matrix2d hess;
    hess.row(0) = grad(0).derivatives().transpose();
    hess.row(1) = grad(1).derivatives().transpose();
    EXPECT_EIGEN_NEAR(s.hessian(x), hess, 1e-14, 0.0) << name;
  };
  check(wall, "wall");
  check(outside, "outside");
  check(inside, "inside");
  // Unit gradient on the surface, the free side has φ > 0.
  const Eigen::Vector2d on_circle = Eigen::Vector2d(0.5, -0.2) + 0.4 * Eigen::Vector2d(0.6, 0.8);
  EXPECT_NEAR(outside.value(on_circle), 0.0, 1e-15);
  EXPECT_NEAR(outside.gradient(on_circle).norm(), 1.0, 1e-15);
  EXPECT_GT(outside.value(Eigen::Vector2d(2.0, 2.0)), 0.0);
  EXPECT_LT(inside.value(Eigen::Vector2d(2.0, 2.0)), 0.0);
  EXPECT_GT(inside.value(Eigen::Vector2d(0.5, -0.2)), 0.0);
  EXPECT_NEAR(wall.gradient(x).norm(), 1.0, 1e-15);
  EXPECT_NEAR(wall.value(wall.closest_point(x)), 0.0, 1e-15);
}

template <class F>
std::string invalid_argument_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(PlanarArmValidation, MessagesNameFieldIndexAndValue) {
  PlanarArmParams<2> p = PlanarArmParams<2>::two_link_paper();
  p.link_length(1) = -0.75;
  EXPECT_EQ(invalid_argument_message([&] { Arm2 bad(p); }),
            "PlanarArmParams.link_length[1] = -0.75: must be positive and finite");
  PlanarArmParams<3> p3;
  p3.link_mass(2) = -1.5;
  EXPECT_EQ(invalid_argument_message([&] { PlanarArm<3> bad(p3); }),
            "PlanarArmParams.link_mass[2] = -1.5: must be non-negative and finite");
  p3 = PlanarArmParams<3>{};
  p3.com_inertia(0) = 0.0;
  EXPECT_NE(invalid_argument_message([&] { p3.validate(); }).find("PlanarArmParams.com_inertia[0] = 0: must be positive"),
            std::string::npos);
  p3 = PlanarArmParams<3>{};
  p3.com_distance(1) = NAN;
  EXPECT_EQ(invalid_argument_message([&] { p3.validate(); }), "PlanarArmParams.com_distance[1] = nan: must be finite");
  p3 = PlanarArmParams<3>{};
  p3.joint_damping(2) = -0.01;
  EXPECT_EQ(invalid_argument_message([&] { p3.validate(); }),
            "PlanarArmParams.joint_damping[2] = -0.01: must be non-negative and finite");
  p3 = PlanarArmParams<3>{};
  p3.gravity = INFINITY;
  EXPECT_EQ(invalid_argument_message([&] { p3.validate(); }), "PlanarArmParams.gravity = inf: must be non-negative and finite");
  // Surfaces.
  EXPECT_EQ(invalid_argument_message([] { InclinedWall<double> w(3.5, 1.0); }),
            "InclinedWall.slope_angle = 3.5: must be in (0, pi) rad (the wall must cross y = 0 exactly once)");
  EXPECT_EQ(invalid_argument_message([] { InclinedWall<double> w(0.8, NAN); }), "InclinedWall.x_intercept = nan: must be finite");
  EXPECT_EQ(invalid_argument_message([] { CircularSurface<double> c(Eigen::Vector2d(1.0, 0.0), -0.2); }),
            "CircularSurface.radius = -0.2: must be positive and finite");
  EXPECT_EQ(invalid_argument_message([] { CircularSurface<double> c(Eigen::Vector2d(1.0, INFINITY), 0.2); }),
            "CircularSurface.centre[1] = inf: must be finite");
  // The valid defaults do not throw.
  EXPECT_NO_THROW(PlanarArm<6>{});
  EXPECT_NO_THROW(PlanarArmParams<6>::uniform(2.0, 6.0, 0.1).validate());
}

TEST(PlanarArmValidation, SurfaceOutOfReachIsRejectedNamingTheFieldAndTheDistance) {
  const PlanarArmParams<2> p = PlanarArmParams<2>::two_link_paper();  // reach 0.35 … 1.85 m
  // x_w = 3 m: the wall passes 3 sin(0.804) = 2.160411 m from the base.
  const std::string far = invalid_argument_message([&] { Arm2 bad(p, InclinedWall<double>(0.804, 3.0)); });
  EXPECT_NE(far.find("InclinedWall.x_intercept = 3 m (slope_angle = 0.804 rad): the wall is out of reach: it passes 2.16041"),
            std::string::npos)
      << far;
  EXPECT_NE(far.find("[0.35, 1.85] m"), std::string::npos) << far;
  // The same on the other side of the base (x_w < 0: the base is then behind the wall).
  EXPECT_NE(invalid_argument_message([&] { Arm2 bad(p, InclinedWall<double>(0.804, -3.0)); }).find("out of reach"),
            std::string::npos);
  // The bound is where the contact stops existing at a regular pose: a wall 1 mm inside the
  // reach is accepted and its closest point is reached by IK with J_φ ≠ 0; at the reach (the
  // only contact pose would be the stretched, singular arm) and beyond, it is rejected.
  const double s = std::sin(0.804);
  const Arm2 near_edge(p, InclinedWall<double>(0.804, (1.85 - 1e-3) / s));
  const Eigen::Vector2d foot = near_edge.surface().closest_point(Eigen::Vector2d::Zero());
  daectl::Vector<double, 2> q;
  ASSERT_EQ(near_edge.try_inverse_kinematics(foot, q), daectl::KinematicStatus::kOk);
  EXPECT_GT(near_edge.constraint_jacobian(q).norm(), 1e-3);
  EXPECT_NE(invalid_argument_message([&] { Arm2 bad(p, InclinedWall<double>(0.804, (1.85 + 1e-9) / s)); }).find("out of reach"),
            std::string::npos);
  // N links: reach Σ l = 1.85 m for the uniform default.
  EXPECT_NE(invalid_argument_message([] { PlanarArm<6> bad(PlanarArmParams<6>{}, InclinedWall<double>(0.804, 2.6)); })
                .find("passes 1.87"),
            std::string::npos);
  // Circles: entirely beyond the reach, or entirely inside the hole of radius |l1 − l2| = 0.35 m.
  using CircleArm = PlanarArm<2, CircularSurface<double>>;
  const std::string beyond =
      invalid_argument_message([&] { CircleArm bad(p, CircularSurface<double>(Eigen::Vector2d(3.0, 0.0), 0.5)); });
  EXPECT_NE(beyond.find("CircularSurface.radius = 0.5 m (|centre| = 3 m): the circle is out of reach: its points are 2.5 to 3.5 m"),
            std::string::npos)
      << beyond;
  EXPECT_NE(invalid_argument_message([&] { CircleArm bad(p, CircularSurface<double>(Eigen::Vector2d(0.05, 0.0), 0.2)); })
                .find("0.15 to 0.25 m from the base"),
            std::string::npos);
  EXPECT_NO_THROW(CircleArm(p, CircularSurface<double>(Eigen::Vector2d(0.0, 0.0), 1.0)));
  EXPECT_DOUBLE_EQ(Arm2(p).reach(), 1.85);
  EXPECT_DOUBLE_EQ(Arm2(p).inner_reach(), 0.35);
  EXPECT_DOUBLE_EQ(PlanarArm<6>{}.inner_reach(), 0.0);
}

}  // namespace
