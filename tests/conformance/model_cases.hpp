#pragma once
/// \file
/// The per-model part of the conformance suite: for each model that needs one, the instance,
/// a few poses near its constraint manifold and the terms of its energy that the concept does
/// not carry (the potential Π and the power of non-conservative forces). The members are
/// described in tests/conformance/conformance.hpp; what the suite does with them in
/// docs/testing.md ("Model conformance"). A model absent here uses ConformanceCase's defaults.

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "daectl/models/cartesian_pendulum.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/models/planar_surface.hpp"
#include "daectl/models/slider_crank.hpp"
#include "daectl/models/slider_pm3.hpp"
#include "tests/conformance/conformance.hpp"
#include "tests/models/andrews_squeezer.hpp"
#include "tests/models/car_axis.hpp"
#include "tests/models/driven_pendulum.hpp"
#include "tests/models/oscillator.hpp"
#include "tests/models/point_on_circle.hpp"

namespace daectl_conformance {

/// `count` pseudo-random points base + spread · U(−1, 1)ⁿ (the first is base itself).
template <int N>
std::vector<Vector<double, N>> scatter(const Vector<double, N>& base, double spread, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vector<double, N>> out{base};
  while (static_cast<int>(out.size()) < count) {
    Vector<double, N> q = base;
    for (int i = 0; i < N; ++i) q(i) += spread * u(rng);
    out.push_back(q);
  }
  return out;
}

// ---- built-in models ----------------------------------------------------------------------------

/// Delta robot (docs/theory/delta-robot.md), constraints scaled by 1/(2 L2) (the default):
/// s = (θ, p) from the inverse kinematics of platform positions well inside the workspace.
/// Gravity is its only force (Π = potential_energy).
template <>
struct ConformanceCase<daectl::models::DeltaRobot<double>> {
  using Model = daectl::models::DeltaRobot<double>;
  static constexpr const char* kName = "DeltaRobot";
  static Model model() { return Model{}; }
  static std::vector<Model::Coordinates> poses(const Model& m) {
    std::vector<Model::Coordinates> out;
    for (const Model::Vector3& p : {Model::Vector3(0.0, 0.0, -0.7), Model::Vector3(0.12, -0.08, -0.75),
                                    Model::Vector3(-0.2, 0.15, -0.62), Model::Vector3(0.05, 0.25, -0.9)}) {
      Model::Coordinates s;
      s << daectl::models::inverse_kinematics(m, p), p;
      out.push_back(s);
    }
    return out;
  }
};

/// The same robot with unscaled constraints (|p − c_i|² − L2²): other G, b and λ, same motion.
struct DeltaRobotUnscaledCase : ConformanceCase<daectl::models::DeltaRobot<double>> {
  static constexpr const char* kName = "DeltaRobotUnscaled";
  static Model model() {
    daectl::models::DeltaRobotParams<double> p;
    p.scale_constraints = false;
    return Model(p);
  }
};

/// Planar arm on a surface (docs/planar-arm-model.md): Π = potential_energy, joint damping
/// B0 (power −q̇ᵀB0 q̇).
template <class Arm>
struct PlanarArmCaseBase {
  using Model = Arm;
  static double nonconservative_power(const Model& m, const typename Model::Coordinates&, const typename Model::Coordinates& v) {
    return -v.dot(m.params().joint_damping.cwiseProduct(v));
  }
};

/// Two links, ParraVega2001 Table I on the inclined wall: around q0 of docs/theory/arm-on-wall.md §7.
template <>
struct ConformanceCase<daectl::models::PlanarArm<2>> : PlanarArmCaseBase<daectl::models::PlanarArm<2>> {
  static constexpr const char* kName = "PlanarArm2Wall";
  static Model model() { return Model(Model::Params::two_link_paper()); }
  static std::vector<Model::Coordinates> poses(const Model&) {
    return scatter<2>(Model::Coordinates(1.228837, -2.393288), 0.3, 4, 2u);
  }
};

/// Three links of unequal length, mass and damping on a circle (centre (0.9, 0.4) m, radius
/// 0.35 m, free outside): a curved surface (φ_XX ≠ 0) and a middle link.
template <>
struct ConformanceCase<daectl::models::PlanarArm<3, daectl::models::CircularSurface<double>>>
    : PlanarArmCaseBase<daectl::models::PlanarArm<3, daectl::models::CircularSurface<double>>> {
  static constexpr const char* kName = "PlanarArm3Circle";
  static Model model() {
    Model::Params p = Model::Params::uniform();
    p.link_mass << 6.0, 5.0, 3.5;
    p.link_length << 0.75, 0.62, 0.48;
    p.com_distance << 0.33, 0.29, 0.2;
    p.com_inertia << 0.3, 0.18, 0.07;
    p.joint_damping << 0.01, 0.02, 0.03;
    return Model(p, daectl::models::CircularSurface<double>(Eigen::Vector2d(0.9, 0.4), 0.35,
                                                            daectl::models::FreeSide::kOutside));
  }
  static std::vector<Model::Coordinates> poses(const Model&) {
    return scatter<3>(Model::Coordinates(0.9, -0.9, -0.8), 0.3, 4, 3u);
  }
};

/// Six uniform links on the inclined wall, around the folded start pose of the DAE tests.
template <>
struct ConformanceCase<daectl::models::PlanarArm<6>> : PlanarArmCaseBase<daectl::models::PlanarArm<6>> {
  static constexpr const char* kName = "PlanarArm6Wall";
  static Model model() { return Model{}; }
  static std::vector<Model::Coordinates> poses(const Model&) {
    Model::Coordinates base;
    base << 2.1, -0.7, -0.7, -0.7, -0.6, -0.6;
    return scatter<6>(base, 0.2, 4, 6u);
  }
};

/// Slider PKM (docs/theory/slider-pkm.md), unconstrained (m = 0), conservative: the task
/// workspace box (y, z ∈ ±0.07 m, β ∈ π/6 ± 0.05 rad) on a 5 × 3 × 3 grid and the initial pose
/// q0; velocities of 0.3 (m/s, rad/s), those of operation.
template <>
struct ConformanceCase<daectl::models::SliderPm3<double>> {
  using Model = daectl::models::SliderPm3<double>;
  static constexpr const char* kName = "SliderPm3";
  static constexpr double kVelocityScale = 0.3;
  static Model model() { return Model{}; }
  static std::vector<Model::Coordinates> poses(const Model&) {
    std::vector<Model::Coordinates> out{Model::reference_initial_pose()};
    for (const double y : {-0.07, -0.035, 0.0, 0.035, 0.07}) {
      for (const double z : {-0.07, 0.0, 0.07}) {
        for (const double b : {-0.05, 0.0, 0.05}) out.emplace_back(y, z, std::numbers::pi / 6.0 + b);
      }
    }
    return out;
  }
};

/// SUNDIALS' slider-crank: a spring–damper of stiffness k, damping c, rest length l0 between
/// crank and rod, whose length l(q) is given by l² = x² − x (cos p + a cos q) + (1 + a²)/4 +
/// (a/2) cos(p − q), and a constant force F along x on the rod's end (Π_F = −F (x + cos p)).
template <>
struct ConformanceCase<daectl::models::SliderCrank<double>> {
  using Model = daectl::models::SliderCrank<double>;
  static constexpr const char* kName = "SliderCrank";
  static Model model() { return Model{}; }
  static std::vector<Model::Coordinates> poses(const Model&) {
    return scatter<3>(Model::Coordinates(1.5, 1.2, -0.5), 0.5, 4, 7u);
  }
  template <class S>
  static S spring_length(const Model& m, const daectl::Vector<S, 3>& s) {
    using std::cos;
    using std::sqrt;
    const double a = m.params().a;
    const S& q = s(0);
    const S& x = s(1);
    const S& p = s(2);
    return sqrt(x * x - x * (cos(p) + a * cos(q)) + (1.0 + a * a) / 4.0 + a * cos(p - q) / 2.0);
  }
  static double potential(const Model& m, const Model::Coordinates& s) {
    const auto& p = m.params();
    const double l = spring_length(m, s);
    return 0.5 * p.k * (l - p.l0) * (l - p.l0) - p.F * (s(1) + std::cos(s(2)));
  }
  /// −c (dl/dt)², dl/dt by one-direction AutoDiff of l along v.
  static double nonconservative_power(const Model& m, const Model::Coordinates& s, const Model::Coordinates& v) {
    using Ad = Eigen::AutoDiffScalar<daectl::Vector<double, 1>>;
    daectl::Vector<Ad, 3> s_ad;
    for (int i = 0; i < 3; ++i) s_ad(i) = Ad(s(i), daectl::Vector<double, 1>(v(i)));
    const double ldot = spring_length(m, s_ad).derivatives()(0);
    return -m.params().c * ldot * ldot;
  }
};

/// Cartesian pendulum: Π = m g y (its energy at rest).
template <>
struct ConformanceCase<daectl::models::CartesianPendulum<double>> {
  using Model = daectl::models::CartesianPendulum<double>;
  static constexpr const char* kName = "CartesianPendulum";
  static Model model() { return Model{}; }
  static std::vector<Model::Coordinates> poses(const Model& m) { return default_poses<Model>(m); }
  static double potential(const Model& m, const Model::Coordinates& q) { return m.energy(q, Model::Coordinates::Zero()); }
};

// ---- test models (tests/models) ------------------------------------------------------------------

/// Andrews' squeezer: the published q(0) and q(0.03 s) and a pose between them; its forces are
/// the spring (Π = spring_energy(γ)) and the constant drive torque on β (Π = −mom β).
/// Velocities of a few hundred rad/s, those of the published motion (up to 1.4e3 rad/s at 0.03 s).
template <>
struct ConformanceCase<daectl_test_models::AndrewsSqueezer<double>> {
  using Model = daectl_test_models::AndrewsSqueezer<double>;
  static constexpr const char* kName = "AndrewsSqueezer";
  static constexpr double kVelocityScale = 300.0;
  static Model model() { return Model{}; }
  static std::vector<Model::Coordinates> poses(const Model&) {
    return {Model::initial_positions(), Model::reference_positions_at_0_03(),
            Model::Coordinates(0.5 * (Model::initial_positions() + Model::reference_positions_at_0_03()))};
  }
  static double potential(const Model& m, const Model::Coordinates& q) {
    return m.spring_energy(q(Model::kGamma)) - m.params().mom * q(Model::kBeta);
  }
};

/// Car axis: rheonomic constraints and time-dependent spring forces; states around the
/// published q(0) at t = 0, 1.1 and 2.7 s.
template <>
struct ConformanceCase<daectl_test_models::CarAxis<double>> {
  using Model = daectl_test_models::CarAxis<double>;
  static constexpr const char* kName = "CarAxis";
  static constexpr const char* kNoEnergyReason =
      "the right spring is anchored to the moving road point: h depends on t and T + Π is not conserved by the "
      "passive system (its rate includes the road's power)";
  static Model model() { return Model{}; }
  static std::vector<Model::Coordinates> poses(const Model&) { return scatter<4>(Model::initial_positions(), 0.2, 3, 4u); }
  static std::vector<double> times() { return {0.0, 1.1, 2.7}; }
};

/// Point on a circle, castable or plain double: Π = m g₀ y, viscous damping (power −c |v|²).
template <bool kCastable>
struct ConformanceCase<daectl_test_models::PointOnCircle<kCastable>> {
  using Model = daectl_test_models::PointOnCircle<kCastable>;
  static constexpr const char* kName = kCastable ? "PointOnCircle" : "PointOnCirclePlainDouble";
  static Model model() { return Model{}; }
  static std::vector<typename Model::Q> poses(const Model& m) { return default_poses<Model>(m); }
  static double potential(const Model& m, const typename Model::Q& q) { return m.mass * m.gravity * q(1); }
  static double nonconservative_power(const Model& m, const typename Model::Q&, const typename Model::Q& v) {
    return -m.damping * v.squaredNorm();
  }
};

/// m ẍ + c ẋ + k x = u: Π = ½ k x², damping power −c ẋ².
template <>
struct ConformanceCase<daectl_test_models::Oscillator<double>> {
  using Model = daectl_test_models::Oscillator<double>;
  static constexpr const char* kName = "Oscillator";
  static Model model() { return Model{}; }
  static std::vector<Model::Q> poses(const Model& m) { return default_poses<Model>(m); }
  static double potential(const Model& m, const Model::Q& q) { return 0.5 * m.stiffness * q(0) * q(0); }
  static double nonconservative_power(const Model& m, const Model::Q&, const Model::Q& v) { return -m.damping * v(0) * v(0); }
};

/// Pendulum on a driven pivot: no applied force (Π = 0); the moving constraint does work.
template <>
struct ConformanceCase<daectl_test_models::DrivenPendulum<double>> {
  using Model = daectl_test_models::DrivenPendulum<double>;
  static constexpr const char* kName = "DrivenPendulum";
  static Model model() { return Model{}; }
  static std::vector<Model::Q> poses(const Model& m) { return default_poses<Model>(m); }
  static double potential(const Model&, const Model::Q&) { return 0.0; }
};

}  // namespace daectl_conformance
