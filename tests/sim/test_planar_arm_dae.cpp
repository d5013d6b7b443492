// Planar N-link arm on the inclined wall under IDA (GGL form; docs/theory/arm-on-wall.md §1, §4, §9.4;
// docs/theory/ggl-sampled-loop.md §2, §4; docs/planar-arm-model.md): for N = 2 and 6 the passive arm
// keeps the energy balance E(t) − E(0) + ∫ q̇ᵀB0 q̇ dt = 0 and the constraint, the multiplier is
// the KKT value along the motion, and for a static arm pressed (or pulled) by a joint torque
// λ is the KKT value with the documented sign (λ > 0 presses on the wall).
//
// Compile time (docs/testing.md, "Compile time per translation unit"): every simulated model
// type instantiates the whole integrator with its AutoDiff Jacobian, so each size here has one:
// the arm with the dissipated-energy coordinate (WithDissipatedEnergy), whose arm blocks,
// constraint and W are the arm's own; the plain GglSystem<PlanarArm<2>> is simulated by
// test_arm_force_position.cpp and benchmarks/bench_arm.cpp. Sizes: N = 2 starts by the
// inverse kinematics of §7, N = 6 from a folded pose projected onto the wall, with links between
// others (the general O(N²) terms); N = 3 took the same paths as N = 6. The instantaneous
// properties of the arm for N = 2, 3, 6 (G, J̇_φ q̇, the energy rate) are in tests/conformance.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "daectl/core/constrained_model.hpp"
#include "daectl/core/dense_lu.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/models/planar_surface.hpp"
#include "daectl/sim/consistent_ic.hpp"
#include "daectl/sim/ggl_system.hpp"
#include "daectl/sim/ida_stepper.hpp"
#include "tests/support/eigen_testing.hpp"
#include "tests/support/dae_testing.hpp"

namespace {

using daectl::models::InclinedWall;
using daectl::models::PlanarArm;
using daectl::models::PlanarArmParams;

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;

/// Integrator settings of every run here: rtol 1e-10, atol_q 1e-11 rad, atol_v 1e-9 rad/s.
/// λ reaches 1e3…4e3 N m² while the arm falls. λ and μ have no tolerance of their own: their
/// Newton weights are the library's index-aware ones (docs/ida-sampled-loops.md, "Default
/// settings"). With fixed atol_λ = atol_μ ≈ rtol × λ_scale a few runs (depending on 1e-13
/// changes of the start pose) stalled with IDA_CONV_FAIL or IDA_TOO_MUCH_WORK.
constexpr double kRtol = 1e-10;
/// Output period [s]. Every output is an IDA stop time; 10 ms (not 1 ms) keeps the step-size
/// sequence smooth, which the index-2 multiplier needs (docs/planar-arm-model.md).
constexpr double kSample = 1e-2;
constexpr double kDuration = 2.0;

template <class Model>
struct GglRun {
  static constexpr int n = Model::kNumCoordinates;
  using System = daectl::sim::GglSystem<Model>;
  using Stepper = daectl::sim::IdaStepper<System>;
  static_assert(daectl::sim::DaeSystem<System>);
  static_assert(System::kSize == 2 * n + 2);

  static Stepper make(const Model& model, const Vec<n>& q_guess, const Vec<Model::kNumInputs>& u) {
    daectl::sim::IdaSettings settings;
    settings.relative_tolerance = kRtol;
    settings.initial_step = 1e-6;
    settings.max_steps_per_call = 100000;
    Stepper stepper(System(model), settings);
    stepper.system().set_held_input(u);
    typename System::StateVector y, yp;
    daectl::sim::consistent_state(stepper.system(), 0.0, q_guess, Vec<n>::Zero(), daectl::Vector<double, 0>{}, y, yp);
    daectl::sim::GglTolerances tol;
    tol.position = 1e-11;
    tol.velocity = 1e-9;
    stepper.initialize(0.0, y, yp, stepper.system().absolute_tolerances(tol, kRtol, y));
    return stepper;
  }
};

/// The arm plus one bookkeeping coordinate z with unit mass and z̈ = q̇ᵀB0 q̇ (bias −q̇ᵀB0 q̇),
/// so that ż(t) = D(t) = ∫₀ᵗ q̇ᵀB0 q̇ dt is integrated by IDA with the arm, to the solver
/// tolerance, instead of by a quadrature over the output samples. The arm's blocks, its
/// constraint and its W are unchanged (z enters nothing else).
template <class Arm>
class WithDissipatedEnergy {
 public:
  using Scalar = typename Arm::Scalar;
  static constexpr int na = Arm::kNumCoordinates;
  static constexpr int kNumCoordinates = na + 1;
  static constexpr int kNumConstraints = 1;
  static constexpr int kNumInputs = na;
  using Coordinates = Eigen::Matrix<Scalar, na + 1, 1>;
  using ArmCoordinates = Eigen::Matrix<Scalar, na, 1>;

  explicit WithDissipatedEnergy(const Arm& arm) : arm_(arm) {}
  const Arm& arm() const { return arm_; }

  Eigen::Matrix<Scalar, na + 1, na + 1> mass_matrix(const Coordinates& q) const {
    Eigen::Matrix<Scalar, na + 1, na + 1> m = Eigen::Matrix<Scalar, na + 1, na + 1>::Zero();
    m.template topLeftCorner<na, na>() = arm_.mass_matrix(head(q));
    m(na, na) = Scalar(1.0);
    return m;
  }
  Coordinates bias_forces(const Coordinates& q, const Coordinates& v) const {
    const ArmCoordinates va = head(v);
    Coordinates h;
    h.template head<na>() = arm_.bias_forces(head(q), va);
    h(na) = -va.dot(arm_.params().joint_damping.cwiseProduct(va));
    return h;
  }
  Eigen::Matrix<Scalar, na + 1, na> input_matrix(const Coordinates& q) const {
    Eigen::Matrix<Scalar, na + 1, na> b = Eigen::Matrix<Scalar, na + 1, na>::Zero();
    b.template topRows<na>() = arm_.input_matrix(head(q));
    return b;
  }
  Eigen::Matrix<Scalar, 1, 1> constraints(const Coordinates& q) const { return arm_.constraints(head(q)); }
  Eigen::Matrix<Scalar, 1, na + 1> constraint_jacobian(const Coordinates& q) const { return pad(arm_.constraint_jacobian(head(q))); }
  Eigen::Matrix<Scalar, 1, 1> constraint_bias(const Coordinates& q, const Coordinates& v) const {
    return arm_.constraint_bias(head(q), head(v));
  }
  Eigen::Matrix<Scalar, 1, na + 1> constraint_force_matrix(const Coordinates& q) const {
    return pad(arm_.constraint_force_matrix(head(q)));
  }
  template <class T>
  auto cast() const {
    using ArmT = decltype(arm_.template cast<T>());
    return WithDissipatedEnergy<ArmT>(arm_.template cast<T>());
  }

 private:
  static ArmCoordinates head(const Coordinates& x) { return x.template head<na>(); }
  static Eigen::Matrix<Scalar, 1, na + 1> pad(const Eigen::Matrix<Scalar, 1, na>& row) {
    Eigen::Matrix<Scalar, 1, na + 1> out;
    out << row, Scalar(0.0);
    return out;
  }
  Arm arm_;
};

static_assert(daectl::ConstrainedModel<WithDissipatedEnergy<PlanarArm<3>>>);
static_assert(daectl::HasConstraintForceMatrix<WithDissipatedEnergy<PlanarArm<3>>>);

/// Start pose on the wall: N = 2 by IK at X0 of §7 (5 cm up the wall from X_d(0)); N > 2 a
/// folded pose near the wall projected onto it by Gauss–Newton (daectl::sim::project_positions).
template <int N>
Vec<N> start_pose(const PlanarArm<N>& arm) {
  if constexpr (N == 2) {
    const Eigen::Vector2d xd(0.7, std::tan(0.804) * 0.3);
    return arm.inverse_kinematics(Eigen::Vector2d(xd + 0.05 * arm.surface().tangent()));
  } else {
    Vec<N> guess;
    if constexpr (N == 3) {
      guess << 1.9, -1.5, -1.3;
    } else {
      guess << 2.1, -0.7, -0.7, -0.7, -0.6, -0.6;
    }
    return daectl::sim::project_positions(arm, guess);
  }
}

/// λ from the KKT system of docs/theory/arm-on-wall.md §9.1, written independently of the library:
/// [H, −J_φ^{T+}; J_φ, 0] [q̈; λ] = [U − C q̇ − B0 q̇ − G; −J̇_φ q̇], with J̇_φ q̇ = φ_X J̇_x q̇ (wall: φ_XX = 0).
template <int N>
double kkt_multiplier(const PlanarArm<N>& arm, const Vec<N>& q, const Vec<N>& v, const Vec<N>& u) {
  Eigen::Matrix<double, N + 1, N + 1> k = Eigen::Matrix<double, N + 1, N + 1>::Zero();
  const Eigen::Matrix<double, 1, N> jphi = arm.constraint_jacobian(q);
  k.template topLeftCorner<N, N>() = arm.mass_matrix(q);
  k.template topRightCorner<N, 1>() = -jphi.transpose() / jphi.squaredNorm();
  k.template bottomLeftCorner<1, N>() = jphi;
  Eigen::Matrix<double, N + 1, 1> rhs;
  rhs.template head<N>() = u - arm.coriolis_matrix(q, v) * v - arm.params().joint_damping.cwiseProduct(v) -
                           arm.gravity_forces(q);
  rhs(N) = -(arm.end_effector_jacobian_derivative(q, v).transpose() * arm.surface().gradient(arm.forward_kinematics(q)).transpose())
                .dot(v);
  return daectl::DenseLu<N + 1>(k).solve(rhs)(N);  // partial pivoting, as Eigen's partialPivLu
}

struct RunReport {
  double max_balance_error = 0.0;        ///< max_t |E(t) − E(0) + D(t)| [J]
  double dissipated = 0.0;               ///< D(T) [J]
  double max_kinetic = 0.0;              ///< max_t T(t) [J]
  double max_constraint = 0.0;           ///< max_t |φ| [m]
  double max_velocity_constraint = 0.0;  ///< max_t |J_φ q̇| [m/s]
  double max_multiplier_error = 0.0;     ///< max_t |λ − λ_KKT| / (1 + |λ_KKT|)
  double max_abs_multiplier = 0.0;       ///< max_t |λ| [N m²]
  long steps = 0;
  bool completed = false;
};

/// The simulated model of every test here: the arm with its dissipated energy as coordinate z.
template <int N>
using ArmWithD = WithDissipatedEnergy<PlanarArm<N>>;

/// q0 of the arm with z(0) = 0.
template <int N>
Vec<N + 1> with_zero_dissipation(const Vec<N>& q) {
  Vec<N + 1> out;
  out << q, 0.0;
  return out;
}

/// Passive run (U = 0) of the arm with the dissipated-energy state.
template <int N>
RunReport passive_run(const PlanarArmParams<N>& params) {
  const PlanarArm<N> arm(params);
  const Vec<N> q0 = start_pose(arm);
  RunReport rep;
  auto run = [&](auto model, const auto& q_start) {
    using Model = decltype(model);
    using System = typename GglRun<Model>::System;
    auto stepper = GglRun<Model>::make(model, q_start, Vec<N>::Zero());
    auto energy = [&](const auto& y) {
      const Vec<N> q = y.template segment<N>(System::kQ), v = y.template segment<N>(System::kV);
      return arm.total_energy(q, v);
    };
    const double e0 = energy(stepper.y());
    const int n_samples = static_cast<int>(std::lround(kDuration / kSample));
    for (int k = 1; k <= n_samples; ++k) {
      const auto r = stepper.advance_to(k * kSample);
      EXPECT_TRUE(r.ok()) << stepper.failure_message(r);
      if (!r.ok()) return;
      const auto y = stepper.y();
      const Vec<N> q = y.template segment<N>(System::kQ), v = y.template segment<N>(System::kV);
      const double dissipated = y(System::kV + N);  // ż = D
      const double lambda = y(System::kLambda);
      const double lambda_kkt = kkt_multiplier<N>(arm, q, v, Vec<N>::Zero());
      rep.dissipated = dissipated;
      rep.max_balance_error = std::max(rep.max_balance_error, std::abs(energy(y) - e0 + dissipated));
      rep.max_kinetic = std::max(rep.max_kinetic, arm.kinetic_energy(q, v));
      rep.max_constraint = std::max(rep.max_constraint, stepper.system().constraint_residual(k * kSample, y));
      rep.max_velocity_constraint = std::max(rep.max_velocity_constraint, stepper.system().velocity_constraint_residual(k * kSample, y));
      rep.max_multiplier_error = std::max(rep.max_multiplier_error, std::abs(lambda - lambda_kkt) / (1.0 + std::abs(lambda_kkt)));
      rep.max_abs_multiplier = std::max(rep.max_abs_multiplier, std::abs(lambda));
    }
    rep.steps = stepper.statistics().steps;
    rep.completed = true;
  };
  run(ArmWithD<N>(arm), with_zero_dissipation<N>(q0));
  return rep;
}

template <class NType>
class PlanarArmDae : public ::testing::Test {
 public:
  static constexpr int N = NType::value;
  static std::string fmt(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    return buf;
  }
  static void record(const std::string& prefix, const RunReport& r) {
    ::testing::Test::RecordProperty(prefix + "_energy_balance_error_J", fmt(r.max_balance_error));
    ::testing::Test::RecordProperty(prefix + "_dissipated_J", fmt(r.dissipated));
    ::testing::Test::RecordProperty(prefix + "_constraint_residual_m", fmt(r.max_constraint));
    const std::string balance = fmt(r.max_balance_error) + " J, D(2 s) = " + fmt(r.dissipated) + " J";
    std::printf("[ measured ] N = %d %s: |E - E0 + D| <= %s, max T = %.4g J, |phi| <= %.2g m, |Jphi v| <= %.2g m/s, "
                "|lambda - lambda_KKT|/(1 + |lambda_KKT|) <= %.2g, max|lambda| = %.4g N m^2, %ld steps\n",
                N, prefix.c_str(), balance.c_str(), r.max_kinetic, r.max_constraint, r.max_velocity_constraint,
                r.max_multiplier_error, r.max_abs_multiplier, r.steps);
  }
  /// Bound on the energy-balance error: 1e-7 of the energy scale max T (1000 rtol; the
  /// measured errors are 10…100 times smaller, the margin covers other compilers and libm).
  static double energy_bound(const RunReport& r) { return 1e-7 * std::max(1.0, r.max_kinetic); }
};

using ArmSizes = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 6>>;
TYPED_TEST_SUITE(PlanarArmDae, ArmSizes);

TYPED_TEST(PlanarArmDae, DampedArmKeepsTheEnergyBalance) {
  constexpr int N = TestFixture::N;
  // Default parameters with B0 = 0.5 N m s/rad per joint [test choice], so that D(T) is a
  // sizeable part of the energy, and with the default (ParraVega2001 Table I / uniform) damping.
  PlanarArmParams<N> strong;
  strong.joint_damping.setConstant(0.5);
  for (const auto& [params, name] : {std::pair{strong, "strong_damping"}, std::pair{PlanarArmParams<N>{}, "default_damping"}}) {
    const RunReport r = passive_run<N>(params);
    TestFixture::record(name, r);
    EXPECT_TRUE(r.completed) << name;
    EXPECT_GT(r.dissipated, 1e4 * TestFixture::energy_bound(r)) << name;
    EXPECT_LE(r.max_balance_error, TestFixture::energy_bound(r)) << name;
    EXPECT_LE(r.max_constraint, 1e-9) << name;
    EXPECT_LE(r.max_velocity_constraint, 1e-8) << name;
  }
}

TYPED_TEST(PlanarArmDae, UndampedArmConservesEnergyAndStaysOnTheWall) {
  constexpr int N = TestFixture::N;
  PlanarArmParams<N> p;
  p.joint_damping.setZero();
  const RunReport r = passive_run<N>(p);
  TestFixture::record("undamped", r);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.dissipated, 0.0);  // z̈ = q̇ᵀB0 q̇ = 0: the bookkeeping coordinate stays at rest
  EXPECT_LE(r.max_balance_error, TestFixture::energy_bound(r));
  EXPECT_LE(r.max_constraint, 1e-9);
  EXPECT_LE(r.max_velocity_constraint, 1e-8);
}

TYPED_TEST(PlanarArmDae, DampedArmMultiplierIsTheKktValue) {
  // The arm with the default damping: λ along the motion against the KKT value from (q, q̇).
  // λ is algebraic (index 2) and outside IDA's error test; its error is set by the BDF history,
  // not by rtol (measured ≤ 1e-3 relative, docs/planar-arm-model.md).
  constexpr int N = TestFixture::N;
  const RunReport r = passive_run<N>(PlanarArmParams<N>{});
  TestFixture::record("multiplier_default_damping", r);
  EXPECT_TRUE(r.completed);
  EXPECT_LE(r.max_constraint, 1e-9);
  EXPECT_LE(r.max_velocity_constraint, 1e-8);
  EXPECT_LE(r.max_multiplier_error, 1e-2);
}

TYPED_TEST(PlanarArmDae, MultiplierIsTheContactForceOfAStaticArmPressedOnTheWall) {
  // U = G(q0) − J_φᵀ f pushes the end effector into the wall with the Cartesian force −n̂ f;
  // the arm then stays at rest and the wall pushes back with n̂ f: λ = f J_φ J_φᵀ > 0. With
  // the opposite torque (pulling, f < 0) λ < 0 (bilateral contact).
  constexpr int N = TestFixture::N;
  using Run = GglRun<ArmWithD<N>>;
  using System = typename Run::System;
  const PlanarArm<N> arm;
  const Vec<N> q0 = start_pose(arm);
  const Eigen::Matrix<double, 1, N> jphi = arm.constraint_jacobian(q0);
  for (const double f : {30.0, -12.0}) {
    const Vec<N> u = arm.gravity_forces(q0) - jphi.transpose() * f;
    auto stepper = Run::make(ArmWithD<N>(arm), with_zero_dissipation<N>(q0), u);
    const double expected = f * jphi.squaredNorm();
    const double lambda0 = stepper.y()(System::kLambda);
    EXPECT_NEAR(lambda0, expected, 1e-12 * std::abs(expected)) << "f = " << f;
    EXPECT_NEAR(lambda0, kkt_multiplier<N>(arm, q0, Vec<N>::Zero(), u), 1e-12 * std::abs(expected)) << "f = " << f;
    EXPECT_EQ(lambda0 > 0.0, f > 0.0) << "documented sign: lambda > 0 presses on the wall";
    EXPECT_EIGEN_NEAR(stepper.yp().template segment<N>(System::kV), Vec<N>::Zero(), 1e-12, 0.0);
    // The Cartesian contact force is the wall's reaction n̂ f.
    EXPECT_EIGEN_NEAR(arm.contact_force(q0, lambda0), Eigen::Vector2d(arm.surface().normal() * f), 1e-12, 1e-12);
    // It stays so under IDA.
    const auto r = stepper.advance_to(0.5);
    ASSERT_TRUE(r.ok()) << stepper.failure_message(r);
    EXPECT_EIGEN_NEAR(stepper.y().template segment<N>(System::kQ), q0, 1e-9, 0.0) << "f = " << f;
    EXPECT_NEAR(stepper.y()(System::kLambda), expected, 1e-7 * std::abs(expected)) << "f = " << f;
  }
}

TYPED_TEST(PlanarArmDae, AutoDiffIterationMatrixMatchesFiniteDifferences) {
  constexpr int N = TestFixture::N;
  using System = typename GglRun<ArmWithD<N>>::System;
  PlanarArmParams<N> p;
  p.joint_damping.setConstant(0.3);
  System system{ArmWithD<N>(PlanarArm<N>(p))};
  Vec<N> u;
  for (int i = 0; i < N; ++i) u(i) = 3.0 - i;
  system.set_held_input(u);
  typename System::StateVector y, yp;
  for (int i = 0; i < System::kSize; ++i) {
    y(i) = 0.3 + 0.1 * i - 0.02 * i * i;
    yp(i) = -0.5 + 0.07 * i;
  }
  const double cj = 300.0;
  typename System::JacobianMatrix jac, fd;
  ASSERT_EQ(system.jacobian(0.0, cj, y, yp, jac), 0);
  ASSERT_TRUE(daectl::testing::finite_difference_iteration_matrix(system, 0.0, cj, y, yp, fd));
  EXPECT_EIGEN_NEAR(jac, fd, 1e-6, 1e-7);
}

}  // namespace
