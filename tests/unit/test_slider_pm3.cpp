// Redundantly actuated 3-DOF slider PKM (docs/theory/slider-pkm.md §1-§4, §12): kinematics,
// Jacobian, force distribution, inertia matrix against an independent body-velocity build,
// Christoffel Coriolis matrix, gravity, the §4.5 sanity values, errors. M symmetric positive
// definite, the energy rate equal to the power of the slider forces and the AutoDiff cast's
// values are checked over the task workspace by the conformance suite
// (tests/conformance/test_conformance.cpp).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Dense>
#include <unsupported/Eigen/AutoDiff>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "daectl/core/constrained_model.hpp"
#include "daectl/models/slider_pm3.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

using daectl::models::SliderPm3;
using daectl::models::SliderPm3Params;
using Model = SliderPm3<double>;
using Q = Model::Coordinates;
using Qa = Model::ActuatorVector;
using AD3 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 3, 1>>;
using AD6 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;

static_assert(daectl::ConstrainedModel<SliderPm3<double>>);
static_assert(daectl::ConstrainedModel<SliderPm3<AD6>>);
static_assert(daectl::CastableModel<SliderPm3<double>, AD6>);
static_assert(SliderPm3<double>::kNumCoordinates == 3 && SliderPm3<double>::kNumConstraints == 0 &&
              SliderPm3<double>::kNumInputs == 4);

const Q kQ0(0.015, 0.035, 0.518);

/// The task workspace box of §7 (y, z in [-0.07, 0.07], beta in pi/6 +- 0.05) on a grid, plus q0.
std::vector<Q> workspace_poses() {
  std::vector<Q> poses;
  for (double y : {-0.07, -0.035, 0.0, 0.035, 0.07}) {
    for (double z : {-0.07, 0.0, 0.07}) {
      for (double b : {-0.05, 0.0, 0.05}) poses.emplace_back(y, z, std::numbers::pi / 6.0 + b);
    }
  }
  poses.push_back(kQ0);
  return poses;
}

Q random_vector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Q(scale * u(rng), scale * u(rng), scale * u(rng));
}

// ---------------------------------------------------------------------------------------------
// Kinematics
// ---------------------------------------------------------------------------------------------

TEST(SliderPm3Kinematics, IkSatisfiesTheLoopEquationsAndZ4IsMinusY) {
  const Model model;
  const SliderPm3Params<double>& p = model.params();
  for (const Q& q : workspace_poses()) {
    Qa qa;
    ASSERT_EQ(model.try_inverse_kinematics(q, qa), daectl::KinematicStatus::kOk) << q.transpose();
    const double y = q(0), z = q(1), b = q(2);
    const double r1 = p.platform_offsets[0], r2 = p.platform_offsets[1], r3 = p.platform_offsets[2];
    const double big_r1 = p.base_offsets[0], big_r2 = p.base_offsets[1], big_r3 = p.base_offsets[2];
    const double l1 = p.leg_lengths[0], l2 = p.leg_lengths[1], l3 = p.leg_lengths[2];
    // §2, Niu2015 eq. 5
    EXPECT_NEAR(std::pow(y - r1 + big_r1, 2) + std::pow(qa(0) - z, 2), l1 * l1, 1e-15);
    EXPECT_NEAR(std::pow(y + r2 - big_r2, 2) + std::pow(qa(1) - z, 2), l2 * l2, 1e-15);
    EXPECT_NEAR(std::pow(r3 * std::cos(b) - big_r3, 2) + std::pow(qa(2) - z - r3 * std::sin(b), 2), l3 * l3, 1e-15);
    EXPECT_EQ(qa(3), -y);
    // '+' branch: the sliders are above their platform joints.
    EXPECT_GT(qa(0), z);
    EXPECT_GT(qa(1), z);
    EXPECT_GT(qa(2), z + r3 * std::sin(b));
    EXPECT_EIGEN_NEAR(model.inverse_kinematics(q), qa, 0.0, 0.0);
  }
}

TEST(SliderPm3Kinematics, JacobianMatchesFiniteDifferencesOfTheIk) {
  const Model model;
  for (const Q& q : workspace_poses()) {
    Eigen::Matrix<double, 4, 3> fd;
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      Q qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      fd.col(j) = (model.inverse_kinematics(qp) - model.inverse_kinematics(qm)) / (2.0 * h);
    }
    EXPECT_EIGEN_NEAR(model.actuator_jacobian(q), fd, 1e-8, 1e-8) << "q = " << q.transpose();
    EXPECT_EIGEN_NEAR(model.input_matrix(q), model.actuator_jacobian(q).transpose(), 0.0, 0.0);
  }
}

TEST(SliderPm3Kinematics, SingularityMeasuresAtTheInitialPose) {
  const Model model;
  EXPECT_EQ(model.check_singularity(kQ0), daectl::KinematicStatus::kOk);
  const Eigen::Vector3d serial = model.serial_singularity_measures(kQ0);
  EXPECT_GT(serial.minCoeff(), 0.8);
  EXPECT_LE(serial.maxCoeff(), 1.0);
  EXPECT_NEAR(model.parallel_singularity_measure(kQ0), 0.599166, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Force distribution (§3)
// ---------------------------------------------------------------------------------------------

TEST(SliderPm3Forces, DistributedForcesReproduceTauAndHaveMinimumNorm) {
  const Model model;
  std::mt19937 rng(7);
  for (const Q& q : workspace_poses()) {
    const Eigen::Matrix<double, 4, 3> j = model.actuator_jacobian(q);
    // Null space of J^T from an SVD (independent of the closed form n = (1, -1, 0, zeta1 - zeta2)).
    const Eigen::JacobiSVD<Eigen::Matrix<double, 4, 3>> svd(j, Eigen::ComputeFullU);
    const Qa null_dir = svd.matrixU().col(3);
    EXPECT_LT((j.transpose() * null_dir).norm(), 1e-14);
    const Qa n = model.internal_force_direction(q);
    EXPECT_NEAR(n.norm(), 1.0, 1e-15);
    EXPECT_LT((j.transpose() * n).norm(), 1e-14);
    EXPECT_NEAR(std::abs(n.dot(null_dir)), 1.0, 1e-13);
    for (int trial = 0; trial < 5; ++trial) {
      const Q tau = random_vector(rng, 300.0);
      Qa f;
      ASSERT_EQ(model.try_force_distribution(q, tau, f), daectl::KinematicStatus::kOk);
      EXPECT_EIGEN_NEAR(j.transpose() * f, tau, 1e-11, 1e-13);
      EXPECT_EIGEN_NEAR(model.force_distribution(q, tau), f, 0.0, 0.0);
      // F is orthogonal to the null space, so every other solution F + s n is longer.
      EXPECT_LT(std::abs(f.dot(null_dir)), 1e-11 * f.norm());
      for (double s : {-50.0, -1.0, -1e-3, 1e-3, 1.0, 50.0}) {
        const Qa other = f + s * null_dir;
        EXPECT_EIGEN_NEAR(j.transpose() * other, tau, 1e-10, 1e-13);
        EXPECT_GT(other.norm(), f.norm()) << "s = " << s;
        EXPECT_NEAR(other.squaredNorm(), f.squaredNorm() + s * s, 1e-9 * (1.0 + f.squaredNorm()));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Inertia, Coriolis, gravity (§4)
// ---------------------------------------------------------------------------------------------

TEST(SliderPm3Dynamics, MassMatrixIsWellConditionedOverTheTaskWorkspace) {
  // (Symmetric positive definite: the conformance suite.) Its smallest eigenvalue stays far
  // from zero over the box.
  const Model model;
  double min_eig = 1e300;
  for (const Q& q : workspace_poses()) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(model.mass_matrix(q));
    min_eig = std::min(min_eig, eig.eigenvalues().minCoeff());
  }
  RecordProperty("min_mass_eigenvalue", std::to_string(min_eig));
  EXPECT_GT(min_eig, 0.1);  // I_p + ... after the z-beta coupling: about 0.2 kg m^2
}

/// Centre-of-mass positions of the 9 point bodies of §4.1 in {B}, built directly from the
/// geometry of §1-§2 (not from the model's Jacobian).
struct BodyPositions {
  std::array<Eigen::Vector3d, 8> p;  // platform, leg 1..3, slider 1..4
};

BodyPositions body_positions(const Model& model, const Q& q) {
  const SliderPm3Params<double>& par = model.params();
  const Qa qa = model.inverse_kinematics(q);
  const double y = q(0), z = q(1), b = q(2);
  const double r1 = par.platform_offsets[0], r2 = par.platform_offsets[1], r3 = par.platform_offsets[2];
  const double big_r1 = par.base_offsets[0], big_r2 = par.base_offsets[1], big_r3 = par.base_offsets[2];
  const Eigen::Vector3d p1(0.0, y - r1, z), p2(0.0, y + r2, z), p3(-r3 * std::cos(b), y, z + r3 * std::sin(b));
  const Eigen::Vector3d b1(0.0, -big_r1, qa(0)), b2(0.0, big_r2, qa(1)), b3(-big_r3, y, qa(2));
  BodyPositions out;
  out.p[0] = Eigen::Vector3d(0.0, y, z);
  out.p[1] = 0.5 * (p1 + b1);
  out.p[2] = 0.5 * (p2 + b2);
  out.p[3] = 0.5 * (p3 + b3);
  out.p[4] = b1;
  out.p[5] = b2;
  out.p[6] = b3;
  out.p[7] = Eigen::Vector3d(0.0, -qa(3), 0.0);  // slider 4 rides along Y with the platform
  return out;
}

TEST(SliderPm3Dynamics, MassMatrixEqualsTheSumOverBodiesOfMJtJ) {
  const Model model;
  const SliderPm3Params<double>& par = model.params();
  const std::array<double, 8> masses = {par.platform_mass,    par.leg_masses[0],    par.leg_masses[1],
                                        par.leg_masses[2],    par.slider_masses[0], par.slider_masses[1],
                                        par.slider_masses[2], par.slider_masses[3]};
  for (const Q& q : workspace_poses()) {
    std::array<Eigen::Matrix3d, 8> jac;
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Q qp = q, qm = q;
      qp(k) += h;
      qm(k) -= h;
      const BodyPositions bp = body_positions(model, qp);
      const BodyPositions bm = body_positions(model, qm);
      for (std::size_t b = 0; b < 8; ++b) jac[b].col(k) = (bp.p[b] - bm.p[b]) / (2.0 * h);
    }
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (std::size_t b = 0; b < 8; ++b) m += masses[b] * jac[b].transpose() * jac[b];
    m(2, 2) += par.platform_inertia;
    EXPECT_EIGEN_NEAR(model.mass_matrix(q), m, 1e-7, 1e-8) << "q = " << q.transpose();
  }
}

TEST(SliderPm3Dynamics, ClosedFormMassPartialsMatchAutoDiff) {
  const Model model;
  const SliderPm3<AD3> ad = model.cast<AD3>();
  for (const Q& q : workspace_poses()) {
    Eigen::Matrix<AD3, 3, 1> qa;
    for (int k = 0; k < 3; ++k) qa(k) = AD3(q(k), 3, k);
    const Eigen::Matrix<AD3, 3, 3> m_ad = ad.mass_matrix(qa);
    const Model::MassPartials d = model.mass_matrix_partials(q);
    for (int k = 0; k < 3; ++k) {
      Eigen::Matrix3d dk;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) dk(i, j) = m_ad(i, j).derivatives()(k);
      }
      EXPECT_EIGEN_NEAR(d[static_cast<std::size_t>(k)], dk, 1e-12, 1e-12) << "k = " << k;
    }
  }
}

TEST(SliderPm3Dynamics, MdotMinusTwoCIsSkewSymmetric) {
  const Model model;
  std::mt19937 rng(11);
  for (const Q& q : workspace_poses()) {
    const Q v = random_vector(rng, 0.5);
    const double h = 1e-6;
    const Eigen::Matrix3d mdot = (model.mass_matrix(q + h * v) - model.mass_matrix(q - h * v)) / (2.0 * h);
    const Eigen::Matrix3d n = mdot - 2.0 * model.coriolis_matrix(q, v);
    EXPECT_EIGEN_NEAR(n + n.transpose(), Eigen::Matrix3d::Zero(), 1e-7, 0.0) << "q = " << q.transpose();
    EXPECT_EIGEN_NEAR(model.bias_forces(q, v), model.coriolis_matrix(q, v) * v + model.gravity_forces(q), 1e-12,
                      1e-14);
  }
  EXPECT_EIGEN_NEAR(model.coriolis_matrix(kQ0, Q::Zero()), Eigen::Matrix3d::Zero(), 0.0, 0.0);
}

TEST(SliderPm3Dynamics, GravityIsTheGradientOfThePotential) {
  const Model model;
  for (const Q& q : workspace_poses()) {
    Q fd;
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Q qp = q, qm = q;
      qp(k) += h;
      qm(k) -= h;
      fd(k) = (model.potential_energy(qp) - model.potential_energy(qm)) / (2.0 * h);
    }
    EXPECT_EIGEN_NEAR(model.gravity_forces(q), fd, 1e-6, 1e-8) << "q = " << q.transpose();
  }
}

// ---------------------------------------------------------------------------------------------
// Sanity values of §4.5 at q0 = (0.015, 0.035, 0.518), to the printed digits
// ---------------------------------------------------------------------------------------------

TEST(SliderPm3Reference, SanityValuesAtTheInitialPose) {
  const Model model;
  EXPECT_EIGEN_NEAR(Model::reference_initial_pose(), kQ0, 0.0, 0.0);
  const Eigen::Matrix3d m = model.mass_matrix(kQ0);
  Eigen::Matrix3d m_ref;
  m_ref << 115.650, -2.6264, 0.0, -2.6264, 78.409, 2.4087, 0.0, 2.4087, 0.27828;
  Eigen::Matrix3d m_half_ulp;  // half a unit in the last printed digit
  m_half_ulp << 5e-4, 5e-5, 0.0, 5e-5, 5e-4, 5e-5, 0.0, 5e-5, 5e-6;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(m(i, j), m_ref(i, j), m_half_ulp(i, j)) << "M(" << i << "," << j << ")";
  }
  const Q g = model.gravity_forces(kQ0);
  EXPECT_NEAR(g(0), -25.765, 5e-4);
  EXPECT_NEAR(g(1), 769.192, 5e-4);
  EXPECT_NEAR(g(2), 23.629, 5e-4);
  const Qa f = model.static_forces(kQ0);
  EXPECT_NEAR(f(0), 251.13, 5e-3);
  EXPECT_NEAR(f(1), 259.75, 5e-3);
  EXPECT_NEAR(f(2), 258.31, 5e-3);
  EXPECT_NEAR(f(3), -8.98, 5e-3);
  EXPECT_EIGEN_NEAR(model.input_matrix(kQ0) * f, g, 1e-11, 0.0);
  // The weight of everything that moves vertically: G2 = g (m_p + sum m_li + m_b1 + m_b2 + m_b3).
  EXPECT_NEAR(g(1), 9.81 * (8.103 + 2 * 10.875 + 8.525 + 2 * 11.815 + 16.401), 1e-10);
  RecordProperty("static_forces_q0", std::to_string(f(0)) + " " + std::to_string(f(1)) + " " + std::to_string(f(2)) +
                                         " " + std::to_string(f(3)));
}

TEST(SliderPm3Reference, TheBetaColumnOfJVanishesInsideThePrintedTiltRange) {
  // Reference §2 says J loses rank only when a leg is horizontal; j3 = dz3/dbeta also vanishes
  // (a parallel singularity) near 54.3 deg although the printed tilt range is -25 ... 90 deg.
  const Model model;
  double lo = 0.6, hi = 1.3;
  ASSERT_GT(model.actuator_jacobian(Q(0.0, 0.0, lo))(2, 2), 0.0);
  ASSERT_LT(model.actuator_jacobian(Q(0.0, 0.0, hi))(2, 2), 0.0);
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (model.actuator_jacobian(Q(0.0, 0.0, mid))(2, 2) > 0.0 ? lo : hi) = mid;
  }
  const double beta_star = 0.5 * (lo + hi);
  RecordProperty("parallel_singular_beta", std::to_string(beta_star));
  EXPECT_NEAR(beta_star, 0.9475085511, 1e-9);
  // IK and M are fine there: the singularity is only in the force transmission.
  const Q q(0.01, 0.02, beta_star);
  Qa qa;
  EXPECT_EQ(model.try_inverse_kinematics(q, qa), daectl::KinematicStatus::kOk);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(model.mass_matrix(q)).eigenvalues().minCoeff(), 0.0);
  EXPECT_EQ(model.check_singularity(q), daectl::KinematicStatus::kParallelSingular);
  Qa f;
  EXPECT_EQ(model.try_force_distribution(q, Q(0.0, 700.0, 20.0), f), daectl::KinematicStatus::kParallelSingular);
  EXPECT_TRUE(f.array().isNaN().all());
  try {
    (void)model.force_distribution(q, Q(0.0, 700.0, 20.0));
    FAIL() << "expected std::domain_error";
  } catch (const std::domain_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("SliderPm3::force_distribution"), std::string::npos) << msg;
    EXPECT_NE(msg.find("parallel"), std::string::npos) << msg;
    EXPECT_NE(msg.find("j3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("0.01, 0.02, 0.94750855"), std::string::npos) << msg;
  }
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

void expect_domain_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected std::domain_error";
  } catch (const std::domain_error& e) {
    const std::string msg = e.what();
    for (const std::string& part : parts) EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' in: " << msg;
  }
}

TEST(SliderPm3Errors, UnreachablePosesNameTheLegAndTheReason) {
  const Model model;
  const Q far_y(0.2, 0.035, 0.518);  // a1 = 0.31574 > L1
  Qa qa;
  EXPECT_EQ(model.try_inverse_kinematics(far_y, qa), daectl::KinematicStatus::kUnreachable);
  EXPECT_TRUE(qa.array().isNaN().all());
  expect_domain_error([&] { (void)model.inverse_kinematics(far_y); },
                      {"SliderPm3::inverse_kinematics", "q = (y, z, beta) = (0.2, 0.035, 0.518)", "leg 1",
                       "unreachable", "0.31574", "L1 = 0.269"});
  const Q far_minus_y(-0.2, 0.0, 0.5);
  EXPECT_EQ(model.try_inverse_kinematics(far_minus_y, qa), daectl::KinematicStatus::kUnreachable);
  expect_domain_error([&] { (void)model.inverse_kinematics(far_minus_y); }, {"leg 2", "unreachable"});
  const Q tilted(0.0, 0.0, 1.7);  // a3 = R3 - r3 cos(1.7) = 0.2258 > L3
  EXPECT_EQ(model.try_inverse_kinematics(tilted, qa), daectl::KinematicStatus::kUnreachable);
  expect_domain_error([&] { (void)model.inverse_kinematics(tilted); },
                      {"leg 3", "unreachable", "R3 - r3 cos(beta)", "L3 = 0.216"});
  expect_domain_error([&] { (void)model.force_distribution(tilted, Q(0.0, 1.0, 0.0)); },
                      {"SliderPm3::force_distribution", "leg 3", "unreachable"});
  EXPECT_EQ(model.check_singularity(tilted), daectl::KinematicStatus::kUnreachable);
  EXPECT_FALSE(model.mass_matrix(tilted).allFinite());  // outside the workspace M is NaN
}

TEST(SliderPm3Errors, HorizontalLegIsASerialSingularity) {
  const Model model;
  const SliderPm3Params<double>& p = model.params();
  // a1 = y - r1 + R1 = L1 (1 - 1e-13): w1/L1 ~ 4.5e-7 < 1e-6.
  const double y = p.leg_lengths[0] * (1.0 - 1e-13) + p.platform_offsets[0] - p.base_offsets[0];
  const Q q(y, 0.0, 0.5);
  Qa qa;
  EXPECT_EQ(model.try_inverse_kinematics(q, qa), daectl::KinematicStatus::kSerialSingular);
  EXPECT_TRUE(qa.allFinite());  // the positions are still written
  EXPECT_NEAR(qa(0), 0.0, 1e-6);
  expect_domain_error([&] { (void)model.inverse_kinematics(q); },
                      {"leg 1", "serial", "horizontal", "w1/L1", "tolerance 1e-06"});
  Qa f;
  EXPECT_EQ(model.try_force_distribution(q, Q(1.0, 1.0, 1.0), f), daectl::KinematicStatus::kSerialSingular);
  EXPECT_EQ(model.check_singularity(q), daectl::KinematicStatus::kSerialSingular);
}

TEST(SliderPm3Errors, NonFiniteInputsAreReported) {
  const Model model;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Qa qa, f;
  EXPECT_EQ(model.try_inverse_kinematics(Q(nan, 0.0, 0.5), qa), daectl::KinematicStatus::kNotFinite);
  EXPECT_EQ(model.try_force_distribution(kQ0, Q(0.0, nan, 0.0), f), daectl::KinematicStatus::kNotFinite);
  EXPECT_EQ(model.check_singularity(Q(0.0, 0.0, std::numeric_limits<double>::infinity())),
            daectl::KinematicStatus::kNotFinite);
}

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

void expect_invalid_params(const SliderPm3Params<double>& p, const std::vector<std::string>& parts) {
  try {
    const Model bad(p);
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const std::string& part : parts) EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' in: " << msg;
  }
}

TEST(SliderPm3Params, ValidationNamesTheFieldAndTheValue) {
  {
    SliderPm3Params<double> p;
    p.platform_mass = -1.5;
    expect_invalid_params(p, {"SliderPm3Params.platform_mass = -1.5", "positive"});
  }
  {
    SliderPm3Params<double> p;
    p.platform_inertia = 0.0;
    expect_invalid_params(p, {"SliderPm3Params.platform_inertia = 0", "positive"});
  }
  {
    SliderPm3Params<double> p;
    p.leg_lengths[2] = 0.0;
    expect_invalid_params(p, {"SliderPm3Params.leg_lengths[2] = 0"});
  }
  {
    SliderPm3Params<double> p;
    p.slider_masses[3] = std::numeric_limits<double>::quiet_NaN();
    expect_invalid_params(p, {"SliderPm3Params.slider_masses[3] = nan", "non-negative"});
  }
  {
    SliderPm3Params<double> p;
    p.leg_masses[1] = -2.0;
    expect_invalid_params(p, {"SliderPm3Params.leg_masses[1] = -2"});
  }
  {
    SliderPm3Params<double> p;
    p.platform_offsets[2] = 0.0;
    expect_invalid_params(p, {"SliderPm3Params.platform_offsets[2] = 0", "beta unactuated"});
  }
  {
    SliderPm3Params<double> p;
    p.base_offsets[0] = -0.1;
    expect_invalid_params(p, {"SliderPm3Params.base_offsets[0] = -0.1"});
  }
  {
    SliderPm3Params<double> p;
    p.singularity_tolerance = 1.5;
    expect_invalid_params(p, {"SliderPm3Params.singularity_tolerance = 1.5", "(0, 1)"});
  }
  {
    SliderPm3Params<double> p;
    p.gravity = -9.81;
    expect_invalid_params(p, {"SliderPm3Params.gravity = -9.81"});
  }
  EXPECT_NO_THROW(SliderPm3Params<double>{}.validate());
}

TEST(SliderPm3Params, InertiaScaleScalesTheDynamicsButNotTheKinematics) {
  const Model nominal;
  const Model heavy(nominal.params().with_inertia_scale(1.25));
  const Q v(0.1, -0.2, 0.05);
  EXPECT_EIGEN_NEAR(heavy.mass_matrix(kQ0), 1.25 * nominal.mass_matrix(kQ0), 1e-12, 1e-14);
  EXPECT_EIGEN_NEAR(heavy.bias_forces(kQ0, v), 1.25 * nominal.bias_forces(kQ0, v), 1e-11, 1e-14);
  EXPECT_EIGEN_NEAR(heavy.static_forces(kQ0), 1.25 * nominal.static_forces(kQ0), 1e-10, 1e-14);
  EXPECT_EIGEN_NEAR(heavy.inverse_kinematics(kQ0), nominal.inverse_kinematics(kQ0), 0.0, 0.0);
  EXPECT_EIGEN_NEAR(heavy.actuator_jacobian(kQ0), nominal.actuator_jacobian(kQ0), 0.0, 0.0);
  EXPECT_THROW((void)nominal.params().with_inertia_scale(0.0), std::invalid_argument);
  EXPECT_THROW((void)nominal.params().with_inertia_scale(std::numeric_limits<double>::infinity()),
               std::invalid_argument);
  try {
    (void)nominal.params().with_inertia_scale(-2.0);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("factor = -2"), std::string::npos) << e.what();
  }
}

TEST(SliderPm3Params, CastToAutoDiffGivesExactDerivatives) {
  // (The cast's values: the conformance suite.) dU/dq = G, dq_a/dq = J and dT/dv = M v by AutoDiff.
  const Model model;
  const SliderPm3<AD6> ad = model.cast<AD6>();
  EXPECT_EQ(ad.params().singularity_tolerance, model.params().singularity_tolerance);
  const Q v(0.05, -0.1, 0.02);
  Eigen::Matrix<AD6, 3, 1> q_ad, v_ad;
  for (int k = 0; k < 3; ++k) {
    q_ad(k) = AD6(kQ0(k), 6, k);
    v_ad(k) = AD6(v(k), 6, 3 + k);
  }
  const AD6 u = ad.potential_energy(q_ad);
  const Eigen::Matrix<AD6, 4, 1> qa = ad.inverse_kinematics(q_ad);
  const AD6 t = ad.kinetic_energy(q_ad, v_ad);
  EXPECT_NEAR(u.value(), model.potential_energy(kQ0), 1e-12);
  EXPECT_NEAR(t.value(), model.kinetic_energy(kQ0, v), 1e-14);
  // dU/dq from AutoDiff is G; dq_a/dq from AutoDiff is J; dT/dv from AutoDiff is M v.
  const Q g = model.gravity_forces(kQ0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(u.derivatives()(k), g(k), 1e-10);
  const Eigen::Matrix<double, 4, 3> j = model.actuator_jacobian(kQ0);
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(qa(i).derivatives()(k), j(i, k), 1e-13);
  }
  const Q mv = model.mass_matrix(kQ0) * v;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(t.derivatives()(3 + k), mv(k), 1e-12);
}

}  // namespace
