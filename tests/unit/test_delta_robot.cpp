// Property tests for daectl::models::DeltaRobot (docs/theory/delta-robot.md §1-§9, §15, §17, §19): the
// Delta-specific ones. G and Ġ v against differences and AutoDiff (scaled and unscaled constraints), M
// symmetric positive definite, the energy balance, the cast's values and the projections reaching
// g = 0 and G v = 0 are checked for every model by tests/conformance/test_conformance.cpp.
#include <Eigen/Core>
#include <Eigen/Dense>
#include <unsupported/Eigen/AutoDiff>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "daectl/core/constrained_model.hpp"
#include "daectl/models/delta_dynamics.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

using daectl::KinematicStatus;
using daectl::models::DeltaRobot;
using daectl::models::DeltaRobotd;
using daectl::models::DeltaRobotParams;
using ReducedDynamics = daectl::models::DeltaReducedDynamics<double>;
using InverseDynamics = daectl::models::DeltaInverseDynamics<double>;
using Model = DeltaRobotd;
using V3 = Model::Vector3;
using M3 = Model::Matrix3;
using S6 = Model::Coordinates;
using M6 = Model::Matrix6;
using M36 = Model::Matrix36;
using M63 = Model::Matrix63;
/// AutoDiff over the six coordinates (the derivatives checked here are with respect to s).
using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;
using ModelAD = DeltaRobot<AD>;
/// The simulator's scalar: derivatives over the 18 GGL unknowns.
using AdGgl = Eigen::AutoDiffScalar<Eigen::Matrix<double, 18, 1>>;

static_assert(daectl::ConstrainedModel<DeltaRobot<double>>);
static_assert(daectl::ConstrainedModel<DeltaRobot<AdGgl>>);
static_assert(daectl::HasPositionProjection<DeltaRobot<double>>);
static_assert(daectl::HasVelocityProjection<DeltaRobot<double>>);
static_assert(daectl::CastableModel<DeltaRobot<double>, AdGgl>);

constexpr double kPi = std::numbers::pi;

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6e", x);
  return buf;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

/// Random reachable poses (those the IK accepts) in a workspace box below the base.
std::vector<V3> random_poses(const Model& model, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-0.45, 0.45);
  std::uniform_real_distribution<double> zd(-1.0, -0.4);
  std::vector<V3> poses;
  int attempts = 0;
  while (static_cast<int>(poses.size()) < count && attempts < 100 * count) {
    ++attempts;
    const V3 p(xy(rng), xy(rng), zd(rng));
    V3 theta;
    if (try_inverse_kinematics(model, p, theta) != KinematicStatus::kOk) continue;
    S6 s;
    s << theta, p;
    if (check_singularity(model, s) != KinematicStatus::kOk) continue;
    poses.push_back(p);
  }
  return poses;
}

/// A consistent state: s on f = 0, v with Phi_s v = 0.
struct State {
  S6 s, v;
};

std::vector<State> random_states(const Model& model, int count, unsigned seed) {
  std::mt19937 rng(seed + 1000);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<State> out;
  for (const V3& p : random_poses(model, count, seed)) {
    State st;
    st.s << inverse_kinematics(model, p), p;
    S6 v0;
    v0 << n01(rng), n01(rng), n01(rng), 0.0, 0.0, 0.0;
    st.v = model.project_velocities(st.s, v0);
    out.push_back(st);
  }
  return out;
}

/// Arbitrary (not necessarily consistent) s and v, for pure derivative checks.
std::vector<State> random_arbitrary_states(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ang(-1.5, 1.5);
  std::uniform_real_distribution<double> pos(-0.5, 0.5);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<State> out;
  for (int k = 0; k < count; ++k) {
    State st;
    st.s << ang(rng), ang(rng), ang(rng), pos(rng), pos(rng), pos(rng) - 0.7;
    for (int i = 0; i < 6; ++i) st.v(i) = n01(rng);
    out.push_back(st);
  }
  return out;
}

/// AutoDiff seeds: s with derivative directions e_0..e_5.
Eigen::Matrix<AD, 6, 1> seed(const S6& s) {
  Eigen::Matrix<AD, 6, 1> out;
  for (int k = 0; k < 6; ++k) {
    out(k) = AD(s(k), 6, k);
  }
  return out;
}

Eigen::Matrix<AD, 6, 1> constant_ad(const S6& v) {
  Eigen::Matrix<AD, 6, 1> out;
  for (int k = 0; k < 6; ++k) out(k) = AD(v(k));
  return out;
}

template <int R>
Eigen::Matrix<double, R, 6> ad_jacobian(const Eigen::Matrix<AD, R, 1>& y) {
  Eigen::Matrix<double, R, 6> out;
  for (int i = 0; i < R; ++i) out.row(i) = y(i).derivatives().template head<6>().transpose();
  return out;
}

template <int R>
Eigen::Matrix<double, R, 1> ad_values(const Eigen::Matrix<AD, R, 1>& y) {
  Eigen::Matrix<double, R, 1> out;
  for (int i = 0; i < R; ++i) out(i) = y(i).value();
  return out;
}

struct Reference {
  V3 p, dp, ddp;
};

/// Figure-eight of §15: x = 0.2 sin(pi t), y = 0.1 sin(2 pi t), z = -0.7.
Reference figure_eight(double t) {
  Reference r;
  r.p = V3(0.2 * std::sin(kPi * t), 0.1 * std::sin(2.0 * kPi * t), -0.7);
  r.dp = V3(0.2 * kPi * std::cos(kPi * t), 0.2 * kPi * std::cos(2.0 * kPi * t), 0.0);
  r.ddp = V3(-0.2 * kPi * kPi * std::sin(kPi * t), -0.4 * kPi * kPi * std::sin(2.0 * kPi * t), 0.0);
  return r;
}

// ------------------------------------------------------------------------------------------
// Parameters
// ------------------------------------------------------------------------------------------

TEST(DeltaRobotParams, DefaultsAndDerivedConstants) {
  const DeltaRobotParams<double> p;
  EXPECT_DOUBLE_EQ(p.upper_arm_length, 0.3);
  EXPECT_DOUBLE_EQ(p.forearm_length, 0.8);
  EXPECT_DOUBLE_EQ(p.base_radius, 0.266);
  EXPECT_DOUBLE_EQ(p.platform_radius, 0.04);
  EXPECT_NEAR(p.actuated_inertia(), 0.0306, 1e-15);
  EXPECT_NEAR(p.moving_platform_mass(), 1.35, 1e-15);
  EXPECT_NEAR(p.gravity_torque_constant(), 1.20663, 1e-12);
  EXPECT_NEAR(p.radius_offset(), 0.226, 1e-15);
  EXPECT_NEAR(p.upper_arm_inertia, p.upper_arm_mass * 0.09 / 3.0, 1e-15);
  EXPECT_NO_THROW(p.validate());
}

TEST(DeltaRobotParams, ValidationNamesFieldAndValue) {
  auto message_of = [](const DeltaRobotParams<double>& p) -> std::string {
    try {
      const Model m(p);
      (void)m;
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  {
    DeltaRobotParams<double> p;
    p.forearm_length = -0.8;
    EXPECT_EQ(message_of(p), "DeltaRobotParams.forearm_length = -0.8: must be positive and finite");
  }
  {
    DeltaRobotParams<double> p;
    p.upper_arm_length = std::numeric_limits<double>::quiet_NaN();
    const std::string msg = message_of(p);
    EXPECT_TRUE(contains(msg, "DeltaRobotParams.upper_arm_length = nan")) << msg;
  }
  {
    DeltaRobotParams<double> p;
    p.base_radius = 0.0;
    EXPECT_TRUE(contains(message_of(p), "DeltaRobotParams.base_radius = 0: must be positive")) << message_of(p);
  }
  {
    DeltaRobotParams<double> p;
    p.platform_mass = -1.5;
    EXPECT_TRUE(contains(message_of(p), "DeltaRobotParams.platform_mass = -1.5: must be non-negative"));
  }
  {
    DeltaRobotParams<double> p;
    p.upper_arm_inertia = std::numeric_limits<double>::infinity();
    EXPECT_TRUE(contains(message_of(p), "DeltaRobotParams.upper_arm_inertia = inf"));
  }
  {
    DeltaRobotParams<double> p;
    p.gravity = -9.81;
    EXPECT_TRUE(contains(message_of(p), "DeltaRobotParams.gravity = -9.81"));
  }
  {
    DeltaRobotParams<double> p;
    p.leg_azimuths[2] = p.leg_azimuths[0] + 2.0 * kPi;
    const std::string msg = message_of(p);
    EXPECT_TRUE(contains(msg, "DeltaRobotParams.leg_azimuths[2] =")) << msg;
    EXPECT_TRUE(contains(msg, "leg_azimuths[0]")) << msg;
  }
  {
    DeltaRobotParams<double> p;
    p.singularity_tolerance = 0.0;
    EXPECT_EQ(message_of(p), "DeltaRobotParams.singularity_tolerance = 0: must be in (0, 1)");
  }
  {
    DeltaRobotParams<double> p;
    p.platform_mass = 0.0;
    p.forearm_end_mass = 0.0;
    EXPECT_TRUE(contains(message_of(p), "DeltaRobotParams.platform_mass = 0")) << message_of(p);
  }
  EXPECT_THROW((void)DeltaRobotParams<double>{}.with_inertia_scale(-1.0), std::invalid_argument);
  EXPECT_THROW((void)DeltaRobotParams<double>{}.with_inertia_scale(std::nan("")), std::invalid_argument);
}

TEST(DeltaRobotParams, InertiaScaleScalesDynamicsOnly) {
  const Model nominal;
  const Model heavy(nominal.params().with_inertia_scale(1.2));
  EXPECT_DOUBLE_EQ(nominal.params().upper_arm_mass, 0.42);  // the original is unchanged
  for (const State& st : random_states(nominal, 10, 7)) {
    EXPECT_EIGEN_NEAR(heavy.mass_matrix(st.s), M6(1.2 * nominal.mass_matrix(st.s)), 1e-14, 1e-14);
    EXPECT_EIGEN_NEAR(heavy.bias_forces(st.s, st.v), S6(1.2 * nominal.bias_forces(st.s, st.v)), 1e-14, 1e-14);
    EXPECT_EIGEN_NEAR(heavy.constraints(st.s), nominal.constraints(st.s), 0.0, 0.0);
    EXPECT_EIGEN_NEAR(heavy.constraint_jacobian(st.s), nominal.constraint_jacobian(st.s), 0.0, 0.0);
    const V3 th = st.s.head<3>();
    const V3 dth = st.v.head<3>();
    const ReducedDynamics a = reduced_dynamics(nominal, th, dth);
    const ReducedDynamics b = reduced_dynamics(heavy, th, dth);
    EXPECT_EIGEN_NEAR(b.mass_matrix, M3(1.2 * a.mass_matrix), 1e-13, 1e-12);
    EXPECT_EIGEN_NEAR(b.coriolis_matrix, M3(1.2 * a.coriolis_matrix), 1e-13, 1e-12);
    EXPECT_EIGEN_NEAR(b.gravity, V3(1.2 * a.gravity), 1e-13, 1e-12);
  }
}

// ------------------------------------------------------------------------------------------
// Kinematics (§7, §19)
// ------------------------------------------------------------------------------------------

TEST(DeltaRobotKinematics, TestVectorsOfSection19) {
  const Model model;
  const V3 th0 = inverse_kinematics(model, V3(0.0, 0.0, -0.7));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(th0(i), 0.292071, 5e-7) << "leg " << i + 1;
  const V3 th1 = inverse_kinematics(model, V3(0.3, 0.0, -0.7));
  EXPECT_NEAR(th1(0), -0.2348, 5e-5);
  EXPECT_NEAR(th1(1), 0.8105, 5e-5);
  EXPECT_NEAR(th1(2), 0.8105, 5e-5);
  // Static torque at (0, 0, -0.7).
  const InverseDynamics id = inverse_dynamics(model, V3(0.0, 0.0, -0.7), V3::Zero(), V3::Zero());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(id.torque(i), -2.7428, 5e-5) << "motor " << i + 1;
}

TEST(DeltaRobotKinematics, InverseThenForwardRoundTrip) {
  const Model model;
  const std::vector<V3> poses = random_poses(model, 500, 42);
  ASSERT_GE(poses.size(), 400u);
  double worst = 0.0;
  for (const V3& p : poses) {
    const V3 theta = inverse_kinematics(model, p);
    S6 s;
    s << theta, p;
    EXPECT_LT(model.constraints(s).cwiseAbs().maxCoeff(), 1e-13);
    V3 p2;
    ASSERT_EQ(try_forward_kinematics(model, theta, p2), KinematicStatus::kOk) << p.transpose();
    worst = std::max(worst, (p2 - p).norm());
    EXPECT_LT((p2 - p).norm(), 1e-12) << "pose " << p.transpose();
    // The reverse direction: IK(FK(theta)) = theta (wrapped to (-pi, pi]).
    const V3 theta2 = inverse_kinematics(model, p2);
    EXPECT_EIGEN_NEAR(theta2, theta, 1e-10, 0.0);
  }
  RecordProperty("worst_round_trip_error_m", sci(worst));
}

TEST(DeltaRobotKinematics, ElbowOutBranchAndPlatformBelowSphereCentres) {
  const Model model;
  for (const V3& p : random_poses(model, 100, 3)) {
    const V3 theta = inverse_kinematics(model, p);
    for (int i = 0; i < 3; ++i) {
      // +acos branch: Phi_a,ii = sqrt(A^2 + B^2) sin(acos(.)) >= 0.
      S6 s;
      s << theta, p;
      EXPECT_GT(model.actuated_constraint_jacobian(s)(i, i), 0.0);
      EXPECT_GT(theta(i), -kPi);
      EXPECT_LE(theta(i), kPi);
      EXPECT_LT(p.z(), sphere_centre(model, i, theta(i)).z());
    }
  }
}

TEST(DeltaRobotKinematics, ElbowAndSphereCentreGeometry) {
  // §1: the elbow B_i is L1 from the motor axis A_i = R (c_i, s_i, 0) and the sphere centre is the
  // elbow shifted by the platform offset, C_i = B_i - r (c_i, s_i, 0); the forearm has length L2.
  const Model model;
  const auto& prm = model.params();
  for (int i = 0; i < 3; ++i) {
    const double alpha = prm.leg_azimuths[static_cast<std::size_t>(i)];
    EXPECT_EQ(model.leg_azimuth_cosines()(i), std::cos(alpha));
    EXPECT_EQ(model.leg_azimuth_sines()(i), std::sin(alpha));
  }
  for (const V3& p : random_poses(model, 50, 5)) {
    const V3 theta = inverse_kinematics(model, p);
    for (int i = 0; i < 3; ++i) {
      const V3 radial(model.leg_azimuth_cosines()(i), model.leg_azimuth_sines()(i), 0.0);
      const V3 b = elbow_position(model, i, theta(i));
      EXPECT_NEAR((b - prm.base_radius * radial).norm(), prm.upper_arm_length, 1e-14);
      EXPECT_EIGEN_NEAR(sphere_centre(model, i, theta(i)), V3(b - prm.platform_radius * radial), 1e-14, 0.0);
      EXPECT_NEAR((p - sphere_centre(model, i, theta(i))).norm(), prm.forearm_length, 1e-12);
    }
  }
}

TEST(DeltaRobotKinematics, UnreachablePoseGivesClearError) {
  const Model model;
  V3 theta;
  EXPECT_EQ(try_inverse_kinematics(model, V3(0.0, 0.0, -1.5), theta), KinematicStatus::kUnreachable);
  EXPECT_EQ(try_inverse_kinematics(model, V3(0.0, 0.0, 0.0), theta), KinematicStatus::kUnreachable);
  try {
    (void)inverse_kinematics(model, V3(0.0, 0.0, -1.5));
    FAIL() << "no exception";
  } catch (const std::domain_error& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(contains(msg, "pose P = (0, 0, -1.5)")) << msg;
    EXPECT_TRUE(contains(msg, "leg 1")) << msg;
    EXPECT_TRUE(contains(msg, "unreachable")) << msg;
  }
  // Far out opposite leg 2 (azimuth 2pi/3 + pi): only leg 2 is too short (its sphere-centre
  // circle is 1.165 m > L1 + L2 away); the message must name leg 2.
  const V3 far_leg2(0.9 * std::cos(-kPi / 3.0), 0.9 * std::sin(-kPi / 3.0), -0.3);
  V3 th;
  EXPECT_EQ(try_inverse_kinematics(model, far_leg2, th), KinematicStatus::kUnreachable);
  EXPECT_TRUE(std::isfinite(th(0)) && std::isnan(th(1)) && std::isfinite(th(2))) << th.transpose();
  try {
    (void)inverse_kinematics(model, far_leg2);
    FAIL() << "no exception";
  } catch (const std::domain_error& e) {
    EXPECT_TRUE(contains(e.what(), "leg 2: unreachable")) << e.what();
  }
  EXPECT_EQ(try_inverse_kinematics(model, V3(std::nan(""), 0.0, -0.7), theta), KinematicStatus::kNotFinite);
  EXPECT_THROW((void)inverse_dynamics(model, V3(0.0, 0.0, -1.5), V3::Zero(), V3::Zero()), std::domain_error);
  InverseDynamics id;
  EXPECT_EQ(try_inverse_dynamics(model, V3(0.0, 0.0, -1.5), V3::Zero(), V3::Zero(), id), KinematicStatus::kUnreachable);
}

TEST(DeltaRobotKinematics, SerialSingularityIsReported) {
  // Leg 1 folded: forearm collinear with the upper arm (theta_1 = -1.2, arm up), the inner
  // workspace boundary, where A^2 + B^2 = C^2. Move inside by delta to stay clear of round-off.
  const Model model;
  const double rho = model.params().radius_offset();
  const double l1 = model.params().upper_arm_length;
  const double l2 = model.params().forearm_length;
  const double th = -1.2;
  const V3 dir(std::cos(th), 0.0, -std::sin(th));
  auto pose = [&](double delta) { return V3(V3(rho, 0.0, 0.0) + (l1 - l2 - delta) * dir); };
  V3 theta;
  ASSERT_EQ(try_inverse_kinematics(model, pose(1e-3), theta), KinematicStatus::kOk);
  EXPECT_EQ(try_inverse_kinematics(model, pose(1e-14), theta), KinematicStatus::kSerialSingular);
  EXPECT_NEAR(theta(0), th, 1e-5);
  try {
    (void)inverse_kinematics(model, pose(1e-14));
    FAIL() << "no exception";
  } catch (const std::domain_error& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(contains(msg, "leg 1")) << msg;
    EXPECT_TRUE(contains(msg, "serial")) << msg;
    EXPECT_TRUE(contains(msg, "pose P = (")) << msg;
  }
  S6 s;
  s << theta, pose(1e-14);
  EXPECT_EQ(check_singularity(model, s), KinematicStatus::kSerialSingular);
  InverseDynamics id;
  EXPECT_EQ(try_inverse_dynamics(model, pose(1e-14), V3::Zero(), V3::Zero(), id), KinematicStatus::kSerialSingular);
  try {
    (void)inverse_dynamics(model, pose(1e-14), V3::Zero(), V3::Zero());
    FAIL() << "no exception";
  } catch (const std::domain_error& e) {
    EXPECT_TRUE(contains(e.what(), "serial")) << e.what();
  }
}

TEST(DeltaRobotKinematics, ParallelSingularityIsReported) {
  // Short forearms (L2 = 0.4) so that all three forearms can be horizontal (coplanar): equal
  // angles with rho + L1 cos theta = L2. Bisect between "no assembly" and "ok" to reach it.
  DeltaRobotParams<double> prm;
  prm.forearm_length = 0.4;
  const Model model(prm);
  const double th_star = std::acos((prm.forearm_length - prm.radius_offset()) / prm.upper_arm_length);
  double lo = th_star - 0.01, hi = th_star + 0.01;
  V3 p;
  ASSERT_EQ(try_forward_kinematics(model, V3::Constant(lo), p), KinematicStatus::kUnreachable);
  ASSERT_EQ(try_forward_kinematics(model, V3::Constant(hi), p), KinematicStatus::kOk);
  double singular = std::nan("");
  for (int it = 0; it < 200 && std::isnan(singular); ++it) {
    const double mid = 0.5 * (lo + hi);
    const KinematicStatus st = try_forward_kinematics(model, V3::Constant(mid), p);
    if (st == KinematicStatus::kParallelSingular) {
      singular = mid;
    } else if (st == KinematicStatus::kOk) {
      hi = mid;
    } else {
      ASSERT_EQ(st, KinematicStatus::kUnreachable);
      lo = mid;
    }
  }
  ASSERT_FALSE(std::isnan(singular)) << "no parallel singularity found between unreachable and ok";
  EXPECT_NEAR(singular, th_star, 1e-9);
  const V3 theta = V3::Constant(singular);
  ASSERT_EQ(try_forward_kinematics(model, theta, p), KinematicStatus::kParallelSingular);
  EXPECT_NEAR(p.z(), -prm.upper_arm_length * std::sin(singular), 1e-6);  // forearms horizontal
  S6 s;
  s << theta, p;
  EXPECT_LT(parallel_singularity_measure(model, s), prm.singularity_tolerance);
  EXPECT_EQ(check_singularity(model, s), KinematicStatus::kParallelSingular);
  EXPECT_EQ(reduced_dynamics(model, theta, V3::Zero()).status, KinematicStatus::kParallelSingular);
  for (auto call : {0, 1}) {
    try {
      if (call == 0) {
        (void)forward_kinematics(model, theta);
      } else {
        (void)model.project_positions(s);
      }
      FAIL() << "no exception";
    } catch (const std::domain_error& e) {
      const std::string msg = e.what();
      EXPECT_TRUE(contains(msg, "theta = (")) << msg;
      EXPECT_TRUE(contains(msg, "parallel")) << msg;
    }
  }
  EXPECT_THROW((void)model.project_velocities(s, S6::Ones()), std::domain_error);
  // No assembly at all.
  try {
    (void)forward_kinematics(model, V3::Zero());
    FAIL() << "no exception";
  } catch (const std::domain_error& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(contains(msg, "models::forward_kinematics: theta = (0, 0, 0) rad: unreachable")) << msg;
  }
  const ReducedDynamics rd = reduced_dynamics(model, V3::Zero(), V3::Zero());
  EXPECT_EQ(rd.status, KinematicStatus::kUnreachable);
  EXPECT_TRUE(std::isnan(rd.mass_matrix(0, 0)));
  V3 q;
  EXPECT_EQ(try_forward_kinematics(Model(), V3(0.1, std::nan(""), 0.2), q), KinematicStatus::kNotFinite);
}

TEST(DeltaRobotKinematics, ProjectionsKeepTheActuatedCoordinates) {
  // The projections are the forward kinematics: θ and θ̇ stay, p and ṗ follow (that they reach
  // g = 0 and G v = 0: the conformance suite).
  const Model model;
  for (const State& st : random_states(model, 50, 11)) {
    S6 s = st.s;
    s.tail<3>() += V3(0.01, -0.02, 0.015);  // off the manifold
    const S6 sp = model.project_positions(s);
    EXPECT_EIGEN_NEAR(sp.head<3>(), s.head<3>(), 0.0, 0.0);
    EXPECT_EIGEN_NEAR(sp, st.s, 1e-12, 0.0);
    S6 v = st.v;
    v.tail<3>() += V3(0.3, 0.1, -0.2);
    const S6 vp = model.project_velocities(sp, v);
    EXPECT_EIGEN_NEAR(vp.head<3>(), v.head<3>(), 0.0, 0.0);
  }
}

// ------------------------------------------------------------------------------------------
// Constraint derivatives (§5)
// ------------------------------------------------------------------------------------------

TEST(DeltaRobotConstraints, ScaledRowsAreUnscaledOverTwoL2) {
  DeltaRobotParams<double> prm;
  prm.scale_constraints = false;
  const Model raw(prm);
  const Model scaled;
  const double k = 1.0 / (2.0 * 0.8);
  for (const State& st : random_arbitrary_states(10, 9)) {
    EXPECT_EIGEN_NEAR(scaled.constraints(st.s), V3(k * raw.constraints(st.s)), 1e-15, 1e-14);
    EXPECT_EIGEN_NEAR(scaled.constraint_jacobian(st.s), M36(k * raw.constraint_jacobian(st.s)), 1e-15, 1e-14);
    EXPECT_EIGEN_NEAR(scaled.constraint_bias(st.s, st.v), V3(k * raw.constraint_bias(st.s, st.v)), 1e-15, 1e-14);
    M36 blocks;
    blocks << raw.actuated_constraint_jacobian(st.s), raw.platform_constraint_jacobian(st.s);
    EXPECT_EIGEN_NEAR(blocks, raw.constraint_jacobian(st.s), 0.0, 0.0);
    // Phi_a is diagonal (f_i depends on theta_i only).
    const M3 pa = scaled.actuated_constraint_jacobian(st.s);
    EXPECT_EQ(pa(0, 1), 0.0);
    EXPECT_EQ(pa(2, 0), 0.0);
  }
}

TEST(DeltaRobotConstraints, JacobianTimeDerivativesMatchFiniteDifferences) {
  const Model model;
  const double h = 1e-6;
  for (const State& st : random_arbitrary_states(30, 8)) {
    const S6 sp = st.s + h * st.v;
    const S6 sm = st.s - h * st.v;
    const M3 fd_a = (model.actuated_constraint_jacobian(sp) - model.actuated_constraint_jacobian(sm)) / (2.0 * h);
    const M3 fd_p = (model.platform_constraint_jacobian(sp) - model.platform_constraint_jacobian(sm)) / (2.0 * h);
    EXPECT_EIGEN_NEAR(model.actuated_constraint_jacobian_derivative(st.s, st.v), fd_a, 1e-8, 1e-7);
    EXPECT_EIGEN_NEAR(model.platform_constraint_jacobian_derivative(st.s, st.v), fd_p, 1e-8, 1e-7);
  }
}

TEST(DeltaRobotConstraints, SecondDerivativesMatchAutoDiff) {
  // (Φ_s and its Ġ v against AutoDiff: the conformance suite.)
  const Model model;
  const ModelAD model_ad = model.cast<AD>();
  for (const State& st : random_arbitrary_states(30, 10)) {
    const Eigen::Matrix<AD, 6, 1> s_ad = seed(st.s);
    const Eigen::Matrix<AD, 6, 1> v_ad = constant_ad(st.v);
    // d(Phi_s v)/ds by AutoDiff.
    const Eigen::Matrix<AD, 3, 1> phiv = model_ad.constraint_jacobian(s_ad) * v_ad;
    const M36 d_phiv = ad_jacobian<3>(phiv);
    EXPECT_EIGEN_NEAR(model.constraint_velocity_jacobian(st.s, st.v), d_phiv, 1e-13, 1e-12);
    // d(Phi_s^T lambda)/ds.
    const V3 lambda(1.3, -0.7, 2.1);
    Eigen::Matrix<AD, 3, 1> lambda_ad;
    for (int i = 0; i < 3; ++i) lambda_ad(i) = AD(lambda(i));
    const Eigen::Matrix<AD, 6, 1> force = model_ad.constraint_jacobian(s_ad).transpose() * lambda_ad;
    const M6 d_force = ad_jacobian<6>(force);
    EXPECT_EIGEN_NEAR(model.constraint_force_jacobian(st.s, lambda), d_force, 1e-13, 1e-12);
    const M6 cfj = model.constraint_force_jacobian(st.s, lambda);
    EXPECT_EIGEN_NEAR(cfj, M6(cfj.transpose()), 0.0, 0.0);
  }
}

TEST(DeltaRobotConstraints, CastPreservesProjectionAndEnergies) {
  // (The members of the model interface on the cast: the conformance suite.) The extras: the
  // parameters back to double, the position projection and the energies on the AutoDiff scalar.
  const Model model;
  const ModelAD model_ad = model.cast<AD>();
  const DeltaRobot<double> back(model_ad.params().cast<double>());
  EXPECT_DOUBLE_EQ(back.params().forearm_length, 0.8);
  for (const State& st : random_states(model, 5, 12)) {
    const Eigen::Matrix<AD, 6, 1> s_ad = constant_ad(st.s);
    const Eigen::Matrix<AD, 6, 1> v_ad = constant_ad(st.v);
    // Position projection on the AutoDiff scalar too.
    const Eigen::Matrix<AD, 6, 1> sp_ad = model_ad.project_positions(s_ad);
    EXPECT_EIGEN_NEAR(ad_values<6>(sp_ad), model.project_positions(st.s), 1e-14, 0.0);
    EXPECT_NEAR(model_ad.kinetic_energy(s_ad, v_ad).value(), model.kinetic_energy(st.s, st.v), 1e-15);
    EXPECT_NEAR(model_ad.potential_energy(s_ad).value(), model.potential_energy(st.s), 1e-14);
  }
  EXPECT_EIGEN_NEAR(model.input_matrix(S6::Zero()), (M63() << M3::Identity(), M3::Zero()).finished(), 0.0, 0.0);
}

// ------------------------------------------------------------------------------------------
// Reduced model (§8)
// ------------------------------------------------------------------------------------------

TEST(DeltaRobotReduced, NullSpaceAndVelocity) {
  const Model model;
  for (const State& st : random_states(model, 50, 13)) {
    const ReducedDynamics rd = reduced_dynamics(model, st.s.head<3>(), st.v.head<3>());
    ASSERT_EQ(rd.status, KinematicStatus::kOk);
    EXPECT_EIGEN_NEAR(rd.platform_position, V3(st.s.tail<3>()), 1e-12, 0.0);
    EXPECT_EIGEN_NEAR(rd.platform_velocity, V3(st.v.tail<3>()), 1e-12, 1e-12);
    M63 r;
    r << M3::Identity(), rd.jacobian;
    const M3 rt_phit = r.transpose() * model.constraint_jacobian(st.s).transpose();
    EXPECT_LT(rt_phit.cwiseAbs().maxCoeff(), 1e-14);
    // Mbar = R^T M R.
    EXPECT_EIGEN_NEAR(rd.mass_matrix, M3(r.transpose() * model.mass_matrix(st.s) * r), 1e-14, 1e-13);
    // gbar = R^T g.
    EXPECT_EIGEN_NEAR(rd.gravity, V3(r.transpose() * model.bias_forces(st.s, st.v)), 1e-13, 1e-13);
  }
}

TEST(DeltaRobotReduced, MassMatrixSymmetricPositiveDefinite) {
  const Model model;
  for (const State& st : random_states(model, 100, 14)) {
    const M3 mb = reduced_dynamics(model, st.s.head<3>(), st.v.head<3>()).mass_matrix;
    EXPECT_EIGEN_NEAR(mb, M3(mb.transpose()), 1e-15, 1e-14);
    // Sylvester: all leading principal minors positive, and >= J_a (Mbar - J_a I = m_E J^T J >= 0).
    EXPECT_GT(mb(0, 0), 0.0);
    EXPECT_GT(mb(0, 0) * mb(1, 1) - mb(0, 1) * mb(1, 0), 0.0);
    EXPECT_GT(mb.determinant(), 0.0);
    const M3 rest = mb - model.params().actuated_inertia() * M3::Identity();
    EXPECT_GE(rest(0, 0), -1e-15);
    EXPECT_GE(rest.determinant(), -1e-12);
  }
}

TEST(DeltaRobotReduced, MbarDotMinusTwoCbarIsSkewSymmetric) {
  const Model model;
  const double h = 1e-6;
  for (const State& st : random_states(model, 50, 15)) {
    const V3 th = st.s.head<3>();
    const V3 dth = st.v.head<3>();
    const ReducedDynamics rd = reduced_dynamics(model, th, dth);
    const M3 mdot = (reduced_dynamics(model, V3(th + h * dth), dth).mass_matrix -
                     reduced_dynamics(model, V3(th - h * dth), dth).mass_matrix) /
                    (2.0 * h);
    const M3 n = mdot - 2.0 * rd.coriolis_matrix;
    const double scale = std::max(1.0, rd.coriolis_matrix.cwiseAbs().maxCoeff());
    EXPECT_LT((n + n.transpose()).cwiseAbs().maxCoeff(), 1e-7 * scale) << "N =\n" << n;
    // Cbar dtheta = m_E J^T (dJ/dt dtheta), with dJ/dt by finite differences.
    const M3 jdot = (reduced_dynamics(model, V3(th + h * dth), dth).jacobian -
                     reduced_dynamics(model, V3(th - h * dth), dth).jacobian) /
                    (2.0 * h);
    EXPECT_EIGEN_NEAR(V3(rd.coriolis_matrix * dth),
                      V3(model.params().moving_platform_mass() * rd.jacobian.transpose() * jdot * dth), 1e-7, 1e-6);
  }
}

TEST(DeltaRobotReduced, GravityIsGradientOfReducedPotential) {
  const Model model;
  const double h = 1e-6;
  for (const State& st : random_states(model, 30, 16)) {
    const V3 th = st.s.head<3>();
    V3 grad;
    for (int k = 0; k < 3; ++k) {
      V3 tp = th, tm = th;
      tp(k) += h;
      tm(k) -= h;
      const S6 sp = model.project_positions((S6() << tp, V3::Zero()).finished());
      const S6 sm = model.project_positions((S6() << tm, V3::Zero()).finished());
      grad(k) = (model.potential_energy(sp) - model.potential_energy(sm)) / (2.0 * h);
    }
    EXPECT_EIGEN_NEAR(reduced_dynamics(model, th, V3::Zero()).gravity, grad, 1e-7, 1e-7);
  }
}

TEST(DeltaRobotReduced, ForwardDynamicsOfKktEqualsReducedModel) {
  // Solve the full KKT system [M Phi^T; Phi 0][a; lambda] = [B u - h; -bias] and compare
  // theta_ddot with Mbar^-1 (u - Cbar dtheta - gbar).
  const Model model;
  std::mt19937 rng(17);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (const State& st : random_states(model, 30, 17)) {
    const V3 u(n01(rng), n01(rng), n01(rng));
    Eigen::Matrix<double, 9, 9> kkt = Eigen::Matrix<double, 9, 9>::Zero();
    kkt.topLeftCorner<6, 6>() = model.mass_matrix(st.s);
    kkt.topRightCorner<6, 3>() = model.constraint_jacobian(st.s).transpose();
    kkt.bottomLeftCorner<3, 6>() = model.constraint_jacobian(st.s);
    Eigen::Matrix<double, 9, 1> rhs;
    rhs << model.input_matrix(st.s) * u - model.bias_forces(st.s, st.v), -model.constraint_bias(st.s, st.v);
    const Eigen::Matrix<double, 9, 1> sol = kkt.partialPivLu().solve(rhs);
    const ReducedDynamics rd = reduced_dynamics(model, st.s.head<3>(), st.v.head<3>());
    const V3 ddth = rd.mass_matrix.partialPivLu().solve(V3(u - rd.coriolis_matrix * st.v.head<3>() - rd.gravity));
    EXPECT_EIGEN_NEAR(V3(sol.head<3>()), ddth, 1e-9, 1e-9);
  }
}

// ------------------------------------------------------------------------------------------
// Inverse dynamics and multipliers (§9)
// ------------------------------------------------------------------------------------------

TEST(DeltaRobotInverseDynamics, TorqueEqualsReducedModelAndKktHolds) {
  for (bool scaled : {true, false}) {
    DeltaRobotParams<double> prm;
    prm.scale_constraints = scaled;
    const Model model(prm);
    std::mt19937 rng(18);
    std::normal_distribution<double> n01(0.0, 1.0);
    for (const V3& p : random_poses(model, 50, 18)) {
      const V3 dp(n01(rng), n01(rng), n01(rng));
      const V3 ddp(5.0 * n01(rng), 5.0 * n01(rng), 5.0 * n01(rng));
      InverseDynamics id;
      ASSERT_EQ(try_inverse_dynamics(model, p, dp, ddp, id), KinematicStatus::kOk);
      const ReducedDynamics rd = reduced_dynamics(model, id.theta, id.dtheta);
      ASSERT_EQ(rd.status, KinematicStatus::kOk);
      const V3 tau_reduced = rd.mass_matrix * id.ddtheta + rd.coriolis_matrix * id.dtheta + rd.gravity;
      const double tol = 1e-10 * std::max(1.0, id.torque.cwiseAbs().maxCoeff());
      EXPECT_EIGEN_NEAR(id.torque, tau_reduced, tol, 1e-9);
      // Velocity and acceleration constraints, and the platform motion.
      S6 s, v, a;
      s << id.theta, p;
      v << id.dtheta, dp;
      a << id.ddtheta, ddp;
      EXPECT_EIGEN_NEAR(rd.platform_velocity, dp, 1e-10, 1e-10);
      EXPECT_LT((model.constraint_jacobian(s) * v).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((model.constraint_jacobian(s) * a + model.constraint_bias(s, v)).cwiseAbs().maxCoeff(), 1e-10);
      // KKT: M a + h + Phi_s^T lambda = B u (all six rows) with the model-interface multipliers.
      const S6 lhs = model.mass_matrix(s) * a + model.bias_forces(s, v) +
                     model.constraint_jacobian(s).transpose() * id.multipliers;
      const S6 rhs = model.input_matrix(s) * id.torque;
      EXPECT_EIGEN_NEAR(lhs, rhs, 1e-10 * std::max(1.0, id.multipliers.cwiseAbs().maxCoeff()), 0.0);
    }
  }
}

TEST(DeltaRobotInverseDynamics, ScaledMultipliersAreRodForces) {
  const Model model;  // scale_constraints = true
  const V3 p(0.05, -0.1, -0.75);
  const InverseDynamics id = inverse_dynamics(model, p, V3::Zero(), V3::Zero());
  S6 s;
  s << id.theta, p;
  V3 force = V3::Zero();
  for (int i = 0; i < 3; ++i) {
    const V3 u_hat = (p - sphere_centre(model, i, id.theta(i))) / model.params().forearm_length;
    force += id.multipliers(i) * u_hat;
    EXPECT_LT(id.multipliers(i), 0.0) << "hanging platform: rod " << i + 1 << " in tension";
  }
  // The rods carry the weight of the platform-side mass m_E.
  EXPECT_EIGEN_NEAR(force, V3(0.0, 0.0, model.params().moving_platform_mass() * 9.81), 1e-12, 1e-12);
  DeltaRobotParams<double> prm;
  prm.scale_constraints = false;
  const InverseDynamics raw = inverse_dynamics(Model(prm), p, V3::Zero(), V3::Zero());
  EXPECT_EIGEN_NEAR(id.multipliers, V3(2.0 * 0.8 * raw.multipliers), 1e-12, 1e-12);
  EXPECT_EIGEN_NEAR(id.torque, raw.torque, 1e-13, 1e-13);
}

TEST(DeltaRobotInverseDynamics, FigureEightTorqueRange) {
  const Model model;
  double umin = 1e300, umax = -1e300, min_serial = 1.0, min_parallel = 1.0;
  for (int k = 0; k <= 4000; ++k) {
    const double t = 2.0 * k / 4000.0;
    const Reference r = figure_eight(t);
    InverseDynamics id;
    ASSERT_EQ(try_inverse_dynamics(model, r.p, r.dp, r.ddp, id), KinematicStatus::kOk) << "t = " << t;
    umin = std::min(umin, id.torque.minCoeff());
    umax = std::max(umax, id.torque.maxCoeff());
    S6 s;
    s << id.theta, r.p;
    min_serial = std::min(min_serial, serial_singularity_measures(model, s).minCoeff());
    min_parallel = std::min(min_parallel, parallel_singularity_measure(model, s));
  }
  // §15: within -3.97 ... -1.63 N m, no motor changes sign (to the printed digits).
  EXPECT_GE(umin, -3.975);
  EXPECT_LE(umax, -1.625);
  EXPECT_LT(umin, -3.965);
  EXPECT_GT(umax, -1.635);
  // "Well clear of both singularity types".
  EXPECT_GT(min_serial, 0.1);
  EXPECT_GT(min_parallel, 0.1);
  RecordProperty("torque_min", sci(umin));
  RecordProperty("torque_max", sci(umax));
  RecordProperty("min_serial_measure", sci(min_serial));
  RecordProperty("min_parallel_measure", sci(min_parallel));
  std::printf("figure-eight: u in [%.5f, %.5f] N m, min serial measure %.4f, min parallel measure %.4f\n", umin, umax,
              min_serial, min_parallel);
}

TEST(DeltaRobotInverseDynamics, EnergyBalanceAlongFigureEight) {
  // d/dt (T + Pi) = dtheta^T u along a consistent motion (the constraint forces do no work).
  const Model model;
  auto energy = [&](double t) {
    const Reference r = figure_eight(t);
    const InverseDynamics id = inverse_dynamics(model, r.p, r.dp, r.ddp);
    S6 s, v;
    s << id.theta, r.p;
    v << id.dtheta, r.dp;
    return model.kinetic_energy(s, v) + model.potential_energy(s);
  };
  const double h = 1e-5;
  for (int k = 0; k < 40; ++k) {
    const double t = 0.05 * k + 0.013;
    const Reference r = figure_eight(t);
    const InverseDynamics id = inverse_dynamics(model, r.p, r.dp, r.ddp);
    const double power = id.dtheta.dot(id.torque);
    const double de = (energy(t + h) - energy(t - h)) / (2.0 * h);
    EXPECT_NEAR(de, power, 1e-7 * std::max(1.0, std::abs(power))) << "t = " << t;
  }
}

TEST(DeltaRobotEnergy, KineticAndPotential) {
  const Model model;
  S6 s, v;
  s << 0.1, 0.2, 0.3, 0.0, 0.0, -0.7;
  v << 1.0, 2.0, 3.0, 0.1, 0.2, 0.3;
  EXPECT_NEAR(model.kinetic_energy(s, v), 0.5 * 0.0306 * 14.0 + 0.5 * 1.35 * 0.14, 1e-15);
  EXPECT_NEAR(model.potential_energy(s), -1.20663 * (std::sin(0.1) + std::sin(0.2) + std::sin(0.3)) + 1.35 * 9.81 * -0.7,
              1e-12);
  // (h = ∂Π/∂s, velocity-free: the conformance suite's energy balance for every v.)
}

}  // namespace
