#pragma once
/// \file
/// Private to daectl (not API): the closed-form kinematics of the Delta robot behind
/// daectl/models/delta_robot.hpp (`constraints`, `project_positions`, `project_velocities`),
/// daectl/models/delta_kinematics.hpp and daectl/models/delta_dynamics.hpp: the sphere centres,
/// one IK leg, the FK by sphere intersection, the parallel measure, the error texts, and small
/// 3x3 helpers. docs/theory/delta-robot.md §1, §6, §7.
///
/// Only a declaration of DeltaRobot is needed here (every use of the robot depends on the
/// template parameter), so delta_robot.hpp can include this header before defining the class.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "daectl/core/adjugate3.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::models {

template <class ScalarT>
class DeltaRobot;

namespace detail {

template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!daectl::is_finite(m(i, j))) return false;
    }
  }
  return true;
}

/// Inverse of a 3x3 matrix by the adjugate; det receives the determinant.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> inverse3(const Eigen::Matrix<Scalar, 3, 3>& m, Scalar& det) {
  const Eigen::Matrix<Scalar, 3, 3> adj = adjugate3(m);
  det = determinant_from_adjugate3(m, adj);
  return adj / det;
}

template <class Scalar>
Scalar det3(const Eigen::Matrix<Scalar, 3, 3>& m) {
  return m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) - m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
         m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
}

template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> cross3(const Eigen::Matrix<Scalar, 3, 1>& a, const Eigen::Matrix<Scalar, 3, 1>& b) {
  return Eigen::Matrix<Scalar, 3, 1>(a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0));
}

/// C_i(theta_i) = (a_i c_i, a_i s_i, -L1 sin theta_i), a_i = rho + L1 cos theta_i (§1).
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> delta_sphere_centre(const DeltaRobot<Scalar>& robot, int i, const Scalar& theta_i) {
  using std::cos;
  using std::sin;
  const auto& prm = robot.params();
  const Scalar a = prm.radius_offset() + prm.upper_arm_length * cos(theta_i);
  return Eigen::Matrix<Scalar, 3, 1>(a * robot.leg_azimuth_cosines()(i), a * robot.leg_azimuth_sines()(i),
                                     -prm.upper_arm_length * sin(theta_i));
}

/// sigma_p = |det Phi_p| / (8 prod_i |P - C_i|) from a Phi_p already computed at s.
// [[gnu::flatten]]: one sincos per θ_i in the inlined sphere centres (delta_dynamics.hpp says why).
template <class Scalar>
[[gnu::flatten]] double delta_parallel_measure(const DeltaRobot<Scalar>& robot, const Eigen::Matrix<Scalar, 6, 1>& s,
                              const Eigen::Matrix<Scalar, 3, 3>& phi_p) {
  const Eigen::Matrix<Scalar, 3, 1> p = s.template tail<3>();
  double denom = 8.0;
  for (int i = 0; i < 3; ++i) denom *= daectl::scalar_value((p - delta_sphere_centre(robot, i, s(i))).norm());
  if (!(denom > 0.0)) return 0.0;
  return std::abs(daectl::scalar_value(det3(phi_p))) / denom;
}

/// One leg of the IK. info: |C|/sqrt(A^2+B^2) when unreachable, the serial measure otherwise.
template <class Scalar>
KinematicStatus delta_ik_leg(const DeltaRobot<Scalar>& robot, int i, const Eigen::Matrix<Scalar, 3, 1>& p,
                             Scalar& theta, double& info) noexcept {
  using std::acos;
  using std::atan2;
  using std::sqrt;
  const auto& prm = robot.params();
  const Scalar nan(std::numeric_limits<double>::quiet_NaN());
  theta = nan;
  for (int k = 0; k < 3; ++k) {
    if (!daectl::is_finite(p(k))) return KinematicStatus::kNotFinite;
  }
  const Scalar l1 = prm.upper_arm_length;
  const Scalar l2 = prm.forearm_length;
  const Scalar rho = prm.radius_offset();
  const Scalar w = p(0) * robot.leg_azimuth_cosines()(i) + p(1) * robot.leg_azimuth_sines()(i);
  const Scalar a = 2.0 * l1 * (rho - w);
  const Scalar b = 2.0 * l1 * p(2);
  const Scalar c = rho * rho - 2.0 * rho * w + p.squaredNorm() + l1 * l1 - l2 * l2;
  const Scalar n2 = a * a + b * b;
  if (!(daectl::scalar_value(n2) > 0.0)) {
    // P on the line where every elbow angle gives the same distance: a circle of solutions
    // (serial singular) if C = 0, none otherwise.
    info = std::numeric_limits<double>::infinity();
    if (daectl::scalar_value(c) == 0.0) {
      theta = Scalar(0.0);
      info = 0.0;
      return KinematicStatus::kSerialSingular;
    }
    return KinematicStatus::kUnreachable;
  }
  const Scalar n = sqrt(n2);
  const Scalar k = -c / n;
  if (!(std::abs(daectl::scalar_value(k)) <= 1.0)) {
    info = std::abs(daectl::scalar_value(k));
    return KinematicStatus::kUnreachable;
  }
  theta = atan2(b, a) + acos(k);
  if (daectl::scalar_value(theta) > std::numbers::pi) theta -= 2.0 * std::numbers::pi;
  // Serial measure at the solution: |Phi_a,ii| / (2 L1 |P - C_i|).
  {
    using std::cos;
    using std::sin;
    const double phi = daectl::scalar_value(2.0 * l1 * ((rho - w) * sin(theta) - p(2) * cos(theta)));
    const double len = daectl::scalar_value((p - delta_sphere_centre(robot, i, theta)).norm());
    info = std::abs(phi) / (2.0 * daectl::scalar_value(l1) * len);
  }
  if (!std::isfinite(daectl::scalar_value(theta))) return KinematicStatus::kNotFinite;
  if (!(info >= prm.singularity_tolerance)) return KinematicStatus::kSerialSingular;
  return KinematicStatus::kOk;
}

/// FK (§7.2). info: Z^2 [m^2] when unreachable, the parallel measure otherwise.
template <class Scalar>
KinematicStatus delta_fk(const DeltaRobot<Scalar>& robot, const Eigen::Matrix<Scalar, 3, 1>& theta,
                         Eigen::Matrix<Scalar, 3, 1>& p, double& info) noexcept {
  using std::sqrt;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  const auto& prm = robot.params();
  const Scalar nan(std::numeric_limits<double>::quiet_NaN());
  p.setConstant(nan);
  for (int k = 0; k < 3; ++k) {
    if (!daectl::is_finite(theta(k))) return KinematicStatus::kNotFinite;
  }
  const Scalar l2 = prm.forearm_length;
  const double tol = prm.singularity_tolerance;
  const double l2d = daectl::scalar_value(l2);
  const Vector3 c1 = delta_sphere_centre(robot, 0, theta(0));
  const Vector3 c2 = delta_sphere_centre(robot, 1, theta(1));
  const Vector3 c3 = delta_sphere_centre(robot, 2, theta(2));
  const Vector3 e21 = c2 - c1;
  const Vector3 e31 = c3 - c1;
  const Scalar d = e21.norm();
  if (!(daectl::scalar_value(d) > tol * l2d)) {
    info = 0.0;  // two coincident sphere centres: a circle of solutions or none
    return KinematicStatus::kParallelSingular;
  }
  const Vector3 ex = e21 / d;
  const Scalar xi = ex.dot(e31);
  const Vector3 t = e31 - xi * ex;
  const Scalar eta = t.norm();
  if (!(daectl::scalar_value(eta) > tol * l2d)) {
    info = 0.0;  // collinear sphere centres (§7.2: eta = 0, degenerate)
    return KinematicStatus::kParallelSingular;
  }
  const Vector3 ey = t / eta;
  const Vector3 ez = cross3(ex, ey);
  const Scalar xx = 0.5 * d;
  const Scalar yy = (xi * xi + eta * eta - 2.0 * xi * xx) / (2.0 * eta);
  const Scalar z2 = l2 * l2 - xx * xx - yy * yy;
  if (!daectl::is_finite(z2)) return KinematicStatus::kNotFinite;
  if (daectl::scalar_value(z2) < 0.0) {
    info = daectl::scalar_value(z2);
    return KinematicStatus::kUnreachable;
  }
  const Scalar zz = sqrt(z2);
  // The root with the smaller z (platform below the sphere-centre plane).
  const Scalar sign = daectl::scalar_value(ez(2)) > 0.0 ? Scalar(-1.0) : Scalar(1.0);
  p = c1 + xx * ex + yy * ey + sign * zz * ez;
  Eigen::Matrix<Scalar, 6, 1> s;
  s << theta, p;
  info = delta_parallel_measure(robot, s, robot.platform_constraint_jacobian(s));
  if (!(info >= tol)) return KinematicStatus::kParallelSingular;
  return KinematicStatus::kOk;
}

template <class Scalar>
[[noreturn]] void throw_delta_ik_error(const DeltaRobot<Scalar>& robot, const char* where,
                                       const Eigen::Matrix<Scalar, 3, 1>& p, int leg, KinematicStatus st,
                                       double info) {
  std::string why;
  if (st == KinematicStatus::kUnreachable) {
    why = "unreachable: no elbow position puts the forearm end at distance L2 (|C/sqrt(A^2+B^2)| = " +
          daectl::format_number(info) + " > 1)";
  } else if (st == KinematicStatus::kSerialSingular) {
    why = std::string(to_string(st)) + ": forearm perpendicular to the elbow motion (serial measure " +
          daectl::format_number(info) + " < tolerance " +
          daectl::format_number(robot.params().singularity_tolerance) + ")";
  } else {
    why = std::string(to_string(st));
  }
  throw std::domain_error(std::string(where) + ": pose P = " + daectl::format_vector(p) + " m, leg " +
                          std::to_string(leg + 1) + ": " + why);
}

template <class Scalar>
[[noreturn]] void throw_delta_fk_error(const DeltaRobot<Scalar>& robot, const char* where,
                                       const Eigen::Matrix<Scalar, 3, 1>& theta, KinematicStatus st, double info) {
  std::string why;
  if (st == KinematicStatus::kUnreachable) {
    why = "unreachable: the three forearm spheres do not intersect (Z^2 = " + daectl::format_number(info) +
          " m^2 < 0)";
  } else if (st == KinematicStatus::kParallelSingular) {
    why = std::string(to_string(st)) + ": forearms coplanar or sphere centres degenerate (parallel measure " +
          daectl::format_number(info) + " < tolerance " +
          daectl::format_number(robot.params().singularity_tolerance) + ")";
  } else {
    why = std::string(to_string(st));
  }
  throw std::domain_error(std::string(where) + ": theta = " + daectl::format_vector(theta) + " rad: " + why);
}

}  // namespace detail
}  // namespace daectl::models
