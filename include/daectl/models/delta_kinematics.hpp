#pragma once
/// \file
/// Closed-form kinematics and singularity measures of the 3-RUS Delta robot, as free functions
/// over a `const DeltaRobot<Scalar>&` (the model, daectl/models/delta_robot.hpp): the model is the
/// DAE; these are algorithms on its geometry. docs/theory/delta-robot.md §1 (geometry),
/// §6 (singularities), §7 (closed-form kinematics); implementation notes in docs/delta-robot-model.md.
///
/// The `try_*` functions and `check_singularity` are noexcept and report a `KinematicStatus`; the
/// throwing forms throw `std::domain_error` naming the pose (or the angles), the leg and the
/// reason. They use fixed-size Eigen types only and never allocate (the throwing forms only
/// when they throw).
///
/// Singularity measures (§6, (17)), dimensionless in [0, 1] (1 = best conditioned):
/// - serial, per leg: \f$\sigma_{s,i} = |\Phi_{a,ii}| / (2 L_1 |P - C_i|)\f$;
/// - parallel: \f$\sigma_p = |\det\Phi_p| / (8 \prod_i |P - C_i|)\f$.
/// A configuration is singular when a measure is below `DeltaRobotParams::singularity_tolerance`.

#include <Eigen/Core>
#include <cmath>
#include <type_traits>

#include "daectl/core/scalar.hpp"
#include "daectl/core/status.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/models/detail/delta_kinematics_impl.hpp"

namespace daectl::models {

// ------------------------------------------------------------------------------------------
// Geometry (§1)
// ------------------------------------------------------------------------------------------

/// Sphere centre C_i(theta_i) = (a_i c_i, a_i s_i, -L1 sin theta_i), a_i = rho + L1 cos theta_i
/// (§1): the elbow shifted by the platform offset, leg i in 0..2.
template <class Scalar>
typename DeltaRobot<Scalar>::Vector3 sphere_centre(const DeltaRobot<Scalar>& robot, int i,
                                                   const std::type_identity_t<Scalar>& theta_i) {
  return detail::delta_sphere_centre(robot, i, theta_i);
}

/// Elbow B_i(theta_i) = ((R + L1 cos theta_i) c_i, (R + L1 cos theta_i) s_i, -L1 sin theta_i) (§1),
/// leg i in 0..2.
template <class Scalar>
typename DeltaRobot<Scalar>::Vector3 elbow_position(const DeltaRobot<Scalar>& robot, int i,
                                                    const std::type_identity_t<Scalar>& theta_i) {
  using std::cos;
  using std::sin;
  using Vector3 = typename DeltaRobot<Scalar>::Vector3;
  const auto& prm = robot.params();
  const Scalar a = prm.base_radius + prm.upper_arm_length * cos(theta_i);
  return Vector3(a * robot.leg_azimuth_cosines()(i), a * robot.leg_azimuth_sines()(i),
                 -prm.upper_arm_length * sin(theta_i));
}

// ------------------------------------------------------------------------------------------
// Singularity measures (§6), dimensionless in [0, 1]; see the file comment.
// ------------------------------------------------------------------------------------------

/// sigma_s,i = |Phi_a,ii| / (2 L1 |P - C_i|) per leg at s = [theta; P] (0 = serial singular).
template <class Scalar>
Eigen::Matrix<double, 3, 1> serial_singularity_measures(const DeltaRobot<Scalar>& robot,
                                                        const typename DeltaRobot<Scalar>::Coordinates& s) {
  using Matrix3 = typename DeltaRobot<Scalar>::Matrix3;
  using Vector3 = typename DeltaRobot<Scalar>::Vector3;
  const Matrix3 phi_a = robot.actuated_constraint_jacobian(s);
  const Vector3 p = s.template tail<3>();
  Eigen::Matrix<double, 3, 1> m;
  for (int i = 0; i < 3; ++i) {
    const double len = daectl::scalar_value((p - detail::delta_sphere_centre(robot, i, s(i))).norm());
    const double denom = 2.0 * daectl::scalar_value(robot.params().upper_arm_length) * len;
    m(i) = denom > 0.0 ? std::abs(daectl::scalar_value(phi_a(i, i))) / denom : 0.0;
  }
  return m;
}

/// sigma_p = |det Phi_p| / (8 prod_i |P - C_i|) at s = [theta; P] (0 = parallel singular).
template <class Scalar>
double parallel_singularity_measure(const DeltaRobot<Scalar>& robot,
                                    const typename DeltaRobot<Scalar>::Coordinates& s) {
  return detail::delta_parallel_measure(robot, s, robot.platform_constraint_jacobian(s));
}

/// kOk, kSerialSingular or kParallelSingular (serial checked first), kNotFinite for NaN input.
template <class Scalar>
KinematicStatus check_singularity(const DeltaRobot<Scalar>& robot,
                                  const typename DeltaRobot<Scalar>::Coordinates& s) noexcept {
  for (int k = 0; k < 6; ++k) {
    if (!daectl::is_finite(s(k))) return KinematicStatus::kNotFinite;
  }
  if (serial_singularity_measures(robot, s).minCoeff() < robot.params().singularity_tolerance) {
    return KinematicStatus::kSerialSingular;
  }
  if (!(parallel_singularity_measure(robot, s) >= robot.params().singularity_tolerance)) {
    return KinematicStatus::kParallelSingular;
  }
  return KinematicStatus::kOk;
}

// ------------------------------------------------------------------------------------------
// Closed-form kinematics (§7)
// ------------------------------------------------------------------------------------------

/// IK leg by leg, theta_i = atan2(B_i, A_i) + acos(-C_i / sqrt(A_i^2 + B_i^2)) wrapped to (-pi, pi].
/// Returns kUnreachable (A^2 + B^2 < C^2), kSerialSingular (serial measure < tolerance; theta is
/// still written), kNotFinite, or kOk (the first failing leg decides). Checks no parallel
/// singularity (see try_inverse_dynamics in delta_dynamics.hpp).
template <class Scalar>
KinematicStatus try_inverse_kinematics(const DeltaRobot<Scalar>& robot, const typename DeltaRobot<Scalar>::Vector3& p,
                                       typename DeltaRobot<Scalar>::Vector3& theta) noexcept {
  KinematicStatus worst = KinematicStatus::kOk;
  for (int i = 0; i < 3; ++i) {
    double info = 0.0;
    const KinematicStatus st = detail::delta_ik_leg(robot, i, p, theta(i), info);
    if (st != KinematicStatus::kOk && worst == KinematicStatus::kOk) worst = st;
  }
  return worst;
}

/// Throwing IK: std::domain_error naming the pose, the leg and the reason
/// ("models::inverse_kinematics: pose P = (…) m, leg i: …").
template <class Scalar>
typename DeltaRobot<Scalar>::Vector3 inverse_kinematics(const DeltaRobot<Scalar>& robot,
                                                        const typename DeltaRobot<Scalar>::Vector3& p) {
  typename DeltaRobot<Scalar>::Vector3 theta;
  for (int i = 0; i < 3; ++i) {
    double info = 0.0;
    const KinematicStatus st = detail::delta_ik_leg(robot, i, p, theta(i), info);
    if (st != KinematicStatus::kOk) {
      detail::throw_delta_ik_error(robot, "models::inverse_kinematics", p, i, st, info);
    }
  }
  return theta;
}

/// FK by sphere intersection (§7.2), the root with the smaller z. Returns kUnreachable
/// (no assembly), kParallelSingular (parallel measure < tolerance or collinear sphere centres;
/// p is still written with the best estimate), kNotFinite, or kOk.
template <class Scalar>
KinematicStatus try_forward_kinematics(const DeltaRobot<Scalar>& robot,
                                       const typename DeltaRobot<Scalar>::Vector3& theta,
                                       typename DeltaRobot<Scalar>::Vector3& p) noexcept {
  double info = 0.0;
  return detail::delta_fk(robot, theta, p, info);
}

/// Throwing FK: std::domain_error naming theta and the reason
/// ("models::forward_kinematics: theta = (…) rad: …").
template <class Scalar>
typename DeltaRobot<Scalar>::Vector3 forward_kinematics(const DeltaRobot<Scalar>& robot,
                                                        const typename DeltaRobot<Scalar>::Vector3& theta) {
  typename DeltaRobot<Scalar>::Vector3 p;
  double info = 0.0;
  const KinematicStatus st = detail::delta_fk(robot, theta, p, info);
  if (st != KinematicStatus::kOk) {
    detail::throw_delta_fk_error(robot, "models::forward_kinematics", theta, st, info);
  }
  return p;
}

}  // namespace daectl::models
