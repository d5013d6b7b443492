#pragma once
/// \file
/// Reduced model and inverse dynamics of the 3-RUS Delta robot, as free functions over a
/// `const DeltaRobot<Scalar>&` (the model, daectl/models/delta_robot.hpp).
/// docs/theory/delta-robot.md §8 (reduced model, (22)–(25)) and §9 (multipliers and inverse
/// dynamics, (26)–(30)); implementation notes in docs/delta-robot-model.md.
///
/// \f[
///   J = -\Phi_p^{-1}\Phi_a,\quad \bar M = J_a I + m_E J^T J,\quad \bar C = m_E J^T \dot J,\quad
///   \bar g = -k_g[\cos\theta_i] + m_E g J^T e_z,\quad \bar M\ddot\theta + \bar C\dot\theta + \bar g = u ,
/// \f]
/// \f[
///   \lambda = -\Phi_p^{-T}(m_E \ddot P + m_E g e_z), \qquad u = J_a\ddot\theta - k_g[\cos\theta_i] + \Phi_a\lambda .
/// \f]
/// `reduced_dynamics` and `try_inverse_dynamics` are noexcept, use fixed-size Eigen types only and
/// never allocate; `inverse_dynamics` throws `std::domain_error` naming the pose and the reason.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "daectl/core/scalar.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/models/detail/delta_kinematics_impl.hpp"

namespace daectl::models {

/// The reduced model of the Delta robot at (theta, dtheta), from `reduced_dynamics` (§8).
template <class Scalar = double>
struct DeltaReducedDynamics {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  KinematicStatus status = KinematicStatus::kOk;  ///< kOk, kUnreachable, kParallelSingular or kNotFinite
  Vector3 platform_position;                      ///< P = FK(theta) [m]
  Vector3 platform_velocity;                      ///< dP = J dtheta [m/s]
  Matrix3 jacobian;                               ///< J = -Phi_p^-1 Phi_a [m/rad]
  Matrix3 mass_matrix;                            ///< Mbar = J_a I + m_E J^T J [kg m^2]
  Matrix3 coriolis_matrix;                        ///< Cbar = m_E J^T Jdot [kg m^2/s]
  Vector3 gravity;                                ///< gbar = -k_g cos theta + m_E g J^T e_z [N m]
};

/// The joint motion and the torques along a Cartesian reference (P, dP, ddP), from
/// `try_inverse_dynamics` / `inverse_dynamics` (§9).
template <class Scalar = double>
struct DeltaInverseDynamics {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  Vector3 theta;        ///< IK(P) [rad]
  Vector3 dtheta;       ///< -Phi_a^-1 Phi_p dP [rad/s]
  Vector3 ddtheta;      ///< -Phi_a^-1 (Phi_p ddP + dPhi_a dtheta + dPhi_p dP) [rad/s^2]
  Vector3 multipliers;  ///< lambda as in the DAE (scaled: rod forces in N when scale_constraints)
  Vector3 torque;       ///< u [N m]
};

namespace detail {

/// leg: index of the failing IK leg (0..2), or -1 when IK succeeded.
// [[gnu::flatten]]: inline the kinematics and Jacobian blocks called here, so that the compiler
// merges the sin and cos of each θ_i into one sincos (split into free functions they were
// computed twice: +0.6 % instructions of the whole Delta loop; flattened −1.8 % against the
// member version, results bit for bit the same).
template <class Scalar>
[[gnu::flatten]] KinematicStatus delta_inverse_dynamics(const DeltaRobot<Scalar>& robot, const Eigen::Matrix<Scalar, 3, 1>& p,
                                       const Eigen::Matrix<Scalar, 3, 1>& dp, const Eigen::Matrix<Scalar, 3, 1>& ddp,
                                       DeltaInverseDynamics<Scalar>& out, double& info, int& leg) noexcept {
  using std::cos;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Coordinates = Eigen::Matrix<Scalar, 6, 1>;
  const auto& prm = robot.params();
  leg = -1;
  for (int i = 0; i < 3; ++i) {
    const KinematicStatus st = delta_ik_leg(robot, i, p, out.theta(i), info);
    if (st != KinematicStatus::kOk) {
      leg = i;
      return st;
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (!daectl::is_finite(dp(k)) || !daectl::is_finite(ddp(k))) return KinematicStatus::kNotFinite;
  }
  Coordinates s;
  s << out.theta, p;
  const Matrix3 phi_a = robot.actuated_constraint_jacobian(s);
  const Matrix3 phi_p = robot.platform_constraint_jacobian(s);
  info = delta_parallel_measure(robot, s, phi_p);
  if (!(info >= prm.singularity_tolerance)) return KinematicStatus::kParallelSingular;
  Scalar det;
  const Matrix3 inv = inverse3(phi_p, det);
  const Vector3 rhs_v = phi_p * dp;
  for (int i = 0; i < 3; ++i) out.dtheta(i) = -rhs_v(i) / phi_a(i, i);
  Coordinates v;
  v << out.dtheta, dp;
  const Vector3 rhs_a = phi_p * ddp + robot.actuated_constraint_jacobian_derivative(s, v) * out.dtheta +
                        robot.platform_constraint_jacobian_derivative(s, v) * dp;
  for (int i = 0; i < 3; ++i) out.ddtheta(i) = -rhs_a(i) / phi_a(i, i);
  const Scalar me = prm.moving_platform_mass();
  Vector3 platform_force = me * ddp;
  platform_force(2) += me * prm.gravity;
  const Vector3 lambda = -(inv.transpose() * platform_force);  // unscaled (f in m^2)
  const Scalar kg = prm.gravity_torque_constant();
  const Scalar ja = prm.actuated_inertia();
  for (int i = 0; i < 3; ++i) out.torque(i) = ja * out.ddtheta(i) - kg * cos(out.theta(i)) + phi_a(i, i) * lambda(i);
  out.multipliers = lambda / robot.constraint_scale();
  if (!(all_finite(out.torque) && all_finite(out.multipliers) && all_finite(out.ddtheta))) {
    return KinematicStatus::kNotFinite;
  }
  return KinematicStatus::kOk;
}

}  // namespace detail

/// Reduced model Mbar(theta) ddtheta + Cbar dtheta + gbar = u at (theta, dtheta), with FK
/// inside. A serial singularity does not affect it and is not reported; at a parallel
/// singularity the values are computed (possibly huge) and status says so; when FK has no
/// assembly all matrices are NaN.
// [[gnu::flatten]]: as delta_inverse_dynamics above, one sincos per θ_i.
template <class Scalar>
[[gnu::flatten]] DeltaReducedDynamics<Scalar> reduced_dynamics(const DeltaRobot<Scalar>& robot,
                                              const typename DeltaRobot<Scalar>::Vector3& theta,
                                              const typename DeltaRobot<Scalar>::Vector3& dtheta) noexcept {
  using Vector3 = typename DeltaRobot<Scalar>::Vector3;
  using Matrix3 = typename DeltaRobot<Scalar>::Matrix3;
  using Coordinates = typename DeltaRobot<Scalar>::Coordinates;
  const auto& prm = robot.params();
  DeltaReducedDynamics<Scalar> out;
  Vector3 p;
  double info = 0.0;
  out.status = detail::delta_fk(robot, theta, p, info);
  if (out.status == KinematicStatus::kOk) {
    for (int i = 0; i < 3; ++i) {
      if (!daectl::is_finite(dtheta(i))) out.status = KinematicStatus::kNotFinite;
    }
  }
  if (out.status == KinematicStatus::kUnreachable || out.status == KinematicStatus::kNotFinite) {
    const Scalar nan(std::numeric_limits<double>::quiet_NaN());
    out.platform_position = p;
    out.platform_velocity.setConstant(nan);
    out.jacobian.setConstant(nan);
    out.mass_matrix.setConstant(nan);
    out.coriolis_matrix.setConstant(nan);
    out.gravity.setConstant(nan);
    return out;
  }
  Coordinates s;
  s << theta, p;
  const Matrix3 phi_a = robot.actuated_constraint_jacobian(s);
  const Matrix3 phi_p = robot.platform_constraint_jacobian(s);
  Scalar det;
  const Matrix3 inv = detail::inverse3(phi_p, det);
  const Matrix3 j = -inv * phi_a;
  const Vector3 dp = j * dtheta;
  Coordinates v;
  v << dtheta, dp;
  const Matrix3 dphi_a = robot.actuated_constraint_jacobian_derivative(s, v);
  const Matrix3 dphi_p = robot.platform_constraint_jacobian_derivative(s, v);
  const Matrix3 jdot = -inv * (dphi_p * j + dphi_a);
  const Scalar ja = prm.actuated_inertia();
  const Scalar me = prm.moving_platform_mass();
  const Scalar kg = prm.gravity_torque_constant();
  out.platform_position = p;
  out.platform_velocity = dp;
  out.jacobian = j;
  out.mass_matrix = me * (j.transpose() * j);
  out.mass_matrix.diagonal().array() += ja;
  out.coriolis_matrix = me * (j.transpose() * jdot);
  {
    using std::cos;
    for (int i = 0; i < 3; ++i) out.gravity(i) = -kg * cos(theta(i)) + me * prm.gravity * j(2, i);
  }
  if (out.status == KinematicStatus::kOk &&
      !(detail::all_finite(out.mass_matrix) && detail::all_finite(out.coriolis_matrix) &&
        detail::all_finite(out.gravity))) {
    out.status = KinematicStatus::kNotFinite;
  }
  return out;
}

/// Inverse dynamics along a Cartesian reference (§9, d = 0). Returns kUnreachable,
/// kSerialSingular (Phi_a not invertible), kParallelSingular (Phi_p not invertible), kNotFinite
/// or kOk; `out` is fully written only on kOk.
template <class Scalar>
KinematicStatus try_inverse_dynamics(const DeltaRobot<Scalar>& robot, const typename DeltaRobot<Scalar>::Vector3& p,
                                     const typename DeltaRobot<Scalar>::Vector3& dp,
                                     const typename DeltaRobot<Scalar>::Vector3& ddp,
                                     DeltaInverseDynamics<Scalar>& out) noexcept {
  double info = 0.0;
  int leg = 0;
  return detail::delta_inverse_dynamics(robot, p, dp, ddp, out, info, leg);
}

/// Throwing inverse dynamics: std::domain_error naming the pose and the reason
/// ("models::inverse_dynamics: pose P = (…) m, …").
template <class Scalar>
DeltaInverseDynamics<Scalar> inverse_dynamics(const DeltaRobot<Scalar>& robot,
                                              const typename DeltaRobot<Scalar>::Vector3& p,
                                              const typename DeltaRobot<Scalar>::Vector3& dp,
                                              const typename DeltaRobot<Scalar>::Vector3& ddp) {
  DeltaInverseDynamics<Scalar> out;
  double info = 0.0;
  int leg = 0;
  const KinematicStatus st = detail::delta_inverse_dynamics(robot, p, dp, ddp, out, info, leg);
  if (st == KinematicStatus::kOk) return out;
  if (leg >= 0) detail::throw_delta_ik_error(robot, "models::inverse_dynamics", p, leg, st, info);
  auto why = std::string(to_string(st));
  if (st == KinematicStatus::kParallelSingular) {
    why += " (parallel measure " + daectl::format_number(info) + " < tolerance " +
           daectl::format_number(robot.params().singularity_tolerance) + ")";
  }
  throw std::domain_error("models::inverse_dynamics: pose P = " + daectl::format_vector(p) + " m, velocity " +
                          daectl::format_vector(dp) + " m/s, acceleration " + daectl::format_vector(ddp) +
                          " m/s^2: " + why);
}

}  // namespace daectl::models
