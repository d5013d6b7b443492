#pragma once
/// \file
/// 3-DOF Delta robot (3-RUS), lumped-mass model, constrained Lagrangian with multipliers.
///
/// After the unpublished student report "Research and design a non-linear control for 3-DOF
/// Delta parallel robot" (advisor Le Xuan Hai, Intelligent Control Lab, International School,
/// Vietnam National University, Hanoi; [DeltaReport] in docs/references.md) and the model of
/// [Nguyen2018]; docs/delta-robot-model.md. Theory, whose sections the §N in this file cite:
/// docs/theory/delta-robot.md §1 (geometry), §2 (parameters), §3 (energies), §4 (equations of motion),
/// §5 (constraints and derivatives), §6 (singularities), §7 (closed-form kinematics),
/// §8 (reduced model), §9 (multipliers and inverse dynamics). Implementation notes and the
/// singularity thresholds: docs/delta-robot-model.md.
///
/// This header is the model: the class with the DAE interface (daectl::ConstrainedModel) and the
/// unscaled constraint blocks it is built from. The rest of the Delta robot lives beside it:
/// - daectl/models/delta_robot_params.hpp: `DeltaRobotParams` (validation, derived constants);
/// - daectl/models/delta_kinematics.hpp: `inverse_kinematics`, `forward_kinematics` (and their
///   `try_` forms), `sphere_centre`, `elbow_position`, the singularity measures and
///   `check_singularity`, as free functions over `const DeltaRobot&`;
/// - daectl/models/delta_dynamics.hpp: `reduced_dynamics`, `try_inverse_dynamics`,
///   `inverse_dynamics` and their result types.
///
/// ## Geometry (§1, (1)–(2))
/// z points up, gravity is -g e_z. Leg i (i = 1, 2, 3) has azimuth alpha_i, c_i = cos alpha_i,
/// s_i = sin alpha_i, rho = R - r. theta_i > 0 means the upper arm points down. Sphere centre
/// (elbow shifted by the platform offset)
/// \f[
///   C_i = (a_i c_i,\; a_i s_i,\; -L_1 \sin\theta_i), \qquad a_i = \rho + L_1 \cos\theta_i .
/// \f]
///
/// ## Equations of motion (§4, (8)–(9))
/// \f[
///   M\,\ddot s + C(s,\dot s)\,\dot s + g(s) + \Phi_s(s)^T \lambda = [u; 0_3] + d, \qquad f(s) = 0,
/// \f]
/// \f[
///   M = \mathrm{diag}(J_a, J_a, J_a, m_E, m_E, m_E),\quad C \equiv 0,\quad
///   g = [-k_g\cos\theta_1, -k_g\cos\theta_2, -k_g\cos\theta_3, 0, 0, m_E g]^T,
/// \f]
/// with \f$J_a = I_{1y} + m_b L_1^2\f$, \f$m_E = m_P + 3 m_b\f$, \f$k_g = g L_1 (m_1/2 + m_b)\f$.
///
/// ## Constraints (§5, (10)–(16))
/// \f[
///   f_i(s) = L_2^2 - |P - C_i|^2, \qquad
///   \Phi_{a,ii} = 2 L_1 [(\rho - x c_i - y s_i)\sin\theta_i - z\cos\theta_i], \qquad
///   (\Phi_p)_{i,:} = -2 (P - C_i)^T .
/// \f]
/// With `scale_constraints` (default) the model interface uses \f$\tilde f = f/(2L_2)\f$,
/// \f$\tilde\Phi_s = \Phi_s/(2L_2)\f$ and \f$\widetilde{\dot\Phi_s\dot s} = \dot\Phi_s\dot s/(2L_2)\f$:
/// the residual is approximately the rod-length error in m and the multiplier
/// \f$\tilde\lambda_i = 2L_2\lambda_i\f$ is the axial rod force in N (force on the platform
/// \f$\tilde\lambda_i \hat u_i\f$, \f$\hat u_i = (P - C_i)/L_2\f$; \f$\tilde\lambda_i < 0\f$ is tension).
/// The block functions `actuated_constraint_jacobian` etc. are always UNSCALED (f in m^2).
///
/// ## Reduced model (§8, (22)–(25)) and inverse dynamics (§9, (26)–(30))
/// \f[
///   J = -\Phi_p^{-1}\Phi_a,\quad \bar M = J_a I + m_E J^T J,\quad \bar C = m_E J^T \dot J,\quad
///   \bar g = -k_g[\cos\theta_i] + m_E g J^T e_z,\quad \bar M\ddot\theta + \bar C\dot\theta + \bar g = u .
/// \f]
/// \f[
///   \lambda = -\Phi_p^{-T}(m_E \ddot P + m_E g e_z), \qquad u = J_a\ddot\theta - k_g[\cos\theta_i] + \Phi_a\lambda .
/// \f]
///
/// ## State layout (coordinates s, velocities v = ds/dt, multipliers)
/// | index | symbol | unit | meaning |
/// |---|---|---|---|
/// | 0..2 | theta_1..3 | rad | upper-arm angles below the base plane (motor angles) |
/// | 3 | x | m | platform centre P, base frame |
/// | 4 | y | m | |
/// | 5 | z | m | (negative below the base) |
/// | v 0..2 | dtheta_1..3 | rad/s | |
/// | v 3..5 | dx, dy, dz | m/s | |
/// | lambda 0..2 | lambda_1..3 | N (scaled) or N/m (unscaled) | one per leg |
/// | u 0..2 | u_1..3 | N m | motor torques |
///
/// ## Parameter defaults (§2), source: Nguyen2018 Table 1.2
/// L1 = 0.3 m, L2 = 0.8 m, R = 0.266 m, r = 0.04 m, m1 = 0.42 kg, m_b = 0.2 kg (each end),
/// m_P = 0.75 kg, I1y = m1 L1^2/3 = 0.0126 kg m^2 (Nguyen2018, appendix code), g = 9.81 m/s^2,
/// alpha = (0, 2pi/3, 4pi/3).
///
/// ## Singularities (§6, (17))
/// Dimensionless measures, both in [0, 1] (1 = best conditioned):
/// - serial, per leg: \f$\sigma_{s,i} = |\Phi_{a,ii}| / (2 L_1 |P - C_i|)\f$, the |cosine| of the
///   angle between the forearm and the elbow's direction of motion;
/// - parallel: \f$\sigma_p = |\det\Phi_p| / (8 \prod_i |P - C_i|) = |\det[\hat u_1\,\hat u_2\,\hat u_3]|\f$.
/// A configuration is reported singular when a measure is below
/// `DeltaRobotParams::singularity_tolerance` (default 1e-6). Nothing is hidden: the noexcept
/// functions return a `KinematicStatus`, the throwing ones throw `std::domain_error`.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "daectl/core/status.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/models/delta_robot_params.hpp"
#include "daectl/models/detail/delta_kinematics_impl.hpp"

namespace daectl::models {

/// 3-RUS Delta robot, lumped-mass model (docs/theory/delta-robot.md). A constant value; all members are
/// const and pure; the model interface uses fixed-size Eigen types only and never allocates (so do
/// `reduced_dynamics` and the `try_*` functions of delta_kinematics.hpp and delta_dynamics.hpp).
///
/// The template parameter is named ScalarT (not Scalar) because the model must export the
/// member type `Scalar` (daectl::ConstrainedModel).
template <class ScalarT = double>
class DeltaRobot {
 public:
  using Scalar = ScalarT;
  using Params = DeltaRobotParams<Scalar>;
  static constexpr int kNumCoordinates = 6;
  static constexpr int kNumConstraints = 3;
  static constexpr int kNumInputs = 3;
  using Coordinates = Eigen::Matrix<Scalar, 6, 1>;  ///< s = [theta1..3, x, y, z] (also v = ds/dt)
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Matrix6 = Eigen::Matrix<Scalar, 6, 6>;
  using Matrix36 = Eigen::Matrix<Scalar, 3, 6>;
  using Matrix63 = Eigen::Matrix<Scalar, 6, 3>;

  /// Validates the parameters (throws std::invalid_argument).
  explicit DeltaRobot(const Params& p = Params{}) : params_(p) {
    params_.validate();
    using std::cos;
    using std::sin;
    for (int i = 0; i < 3; ++i) {
      c_(i) = cos(params_.leg_azimuths[static_cast<std::size_t>(i)]);
      s_(i) = sin(params_.leg_azimuths[static_cast<std::size_t>(i)]);
    }
  }

  const Params& params() const noexcept { return params_; }

  /// c_i = cos alpha_i, the leg azimuth cosines (computed once from params().leg_azimuths at
  /// construction). The Delta kinematics and dynamics (delta_kinematics.hpp, delta_dynamics.hpp)
  /// read them here so that they use the very values of the model's constraints.
  const Vector3& leg_azimuth_cosines() const noexcept { return c_; }
  /// s_i = sin alpha_i, the leg azimuth sines (see leg_azimuth_cosines).
  const Vector3& leg_azimuth_sines() const noexcept { return s_; }

  /// Row factor of the model-interface constraints: 1/(2 L2) with scale_constraints, else 1.
  Scalar constraint_scale() const { return params_.scale_constraints ? Scalar(0.5 / params_.forearm_length) : Scalar(1.0); }

  // ------------------------------------------------------------------------------------------
  // Model interface (daectl::ConstrainedModel, §4, §5)
  // ------------------------------------------------------------------------------------------

  /// M = diag(J_a, J_a, J_a, m_E, m_E, m_E) [kg m^2, kg] (constant).
  Matrix6 mass_matrix(const Coordinates& /*s*/) const {
    Matrix6 m = Matrix6::Zero();
    const Scalar ja = params_.actuated_inertia();
    const Scalar me = params_.moving_platform_mass();
    for (int i = 0; i < 3; ++i) {
      m(i, i) = ja;
      m(3 + i, 3 + i) = me;
    }
    return m;
  }

  /// h = C(s, v) v + g(s) with C = 0: [-k_g cos theta_i; 0; 0; m_E g] [N m, N].
  Coordinates bias_forces(const Coordinates& s, const Coordinates& /*v*/) const {
    using std::cos;
    Coordinates h = Coordinates::Zero();
    const Scalar kg = params_.gravity_torque_constant();
    for (int i = 0; i < 3; ++i) h(i) = -kg * cos(s(i));
    h(5) = params_.moving_platform_mass() * params_.gravity;
    return h;
  }

  /// B = [I3; 0]: the motors act on theta.
  Matrix63 input_matrix(const Coordinates& /*s*/) const {
    Matrix63 b = Matrix63::Zero();
    b.template topRows<3>().setIdentity();
    return b;
  }

  /// f(s) (times 1/(2 L2) when scale_constraints): [m^2] unscaled, [m] scaled.
  Vector3 constraints(const Coordinates& s) const {
    const Vector3 p = s.template tail<3>();
    Vector3 f;
    for (int i = 0; i < 3; ++i) {
      const Vector3 d = p - detail::delta_sphere_centre(*this, i, s(i));
      f(i) = params_.forearm_length * params_.forearm_length - d.squaredNorm();
    }
    return constraint_scale() * f;
  }

  /// Phi_s = df/ds = [Phi_a | Phi_p] (scaled like `constraints`).
  Matrix36 constraint_jacobian(const Coordinates& s) const {
    Matrix36 g;
    g.template leftCols<3>() = actuated_constraint_jacobian(s);
    g.template rightCols<3>() = platform_constraint_jacobian(s);
    return constraint_scale() * g;
  }

  /// (d/dt Phi_s)(s, v) v (scaled like `constraints`): the acceleration constraint is
  /// Phi_s a + constraint_bias(s, v) = 0.
  Vector3 constraint_bias(const Coordinates& s, const Coordinates& v) const {
    const Vector3 b = actuated_constraint_jacobian_derivative(s, v) * v.template head<3>() +
                      platform_constraint_jacobian_derivative(s, v) * v.template tail<3>();
    return constraint_scale() * b;
  }

  /// d(Phi_s^T lambda)/ds = sum_i lambda_i Hess f_i (6x6, symmetric), with the model-interface
  /// Phi_s and lambda (scaled when scale_constraints). For an analytic DAE Jacobian (§5).
  Matrix6 constraint_force_jacobian(const Coordinates& s, const Vector3& lambda) const {
    Matrix6 out = Matrix6::Zero();
    for (int i = 0; i < 3; ++i) out += lambda(i) * constraint_hessian(i, s);
    return constraint_scale() * out;
  }

  /// d(Phi_s v)/ds (3x6): row i is v^T Hess f_i (scaled like `constraints`). Note
  /// constraint_velocity_jacobian(s, v) * v == constraint_bias(s, v).
  Matrix36 constraint_velocity_jacobian(const Coordinates& s, const Coordinates& v) const {
    Matrix36 out;
    for (int i = 0; i < 3; ++i) out.row(i) = (constraint_hessian(i, s) * v).transpose();
    return constraint_scale() * out;
  }

  /// Keeps theta and sets P = FK(theta) (the closed-form position projection onto f = 0).
  /// Throws std::domain_error naming theta and the reason when FK fails or is singular.
  Coordinates project_positions(const Coordinates& s) const {
    const Vector3 theta = s.template head<3>();
    Vector3 p;
    double info = 0.0;
    const KinematicStatus st = detail::delta_fk(*this, theta, p, info);
    if (st != KinematicStatus::kOk) {
      detail::throw_delta_fk_error(*this, "DeltaRobot::project_positions", theta, st, info);
    }
    Coordinates out;
    out << theta, p;
    return out;
  }

  /// Keeps dtheta and sets dP = J dtheta (J at the positions of s as given, not re-projected).
  /// Throws std::domain_error at a parallel singularity.
  Coordinates project_velocities(const Coordinates& s, const Coordinates& v) const {
    const Matrix3 phi_p = platform_constraint_jacobian(s);
    const double measure = detail::delta_parallel_measure(*this, s, phi_p);
    if (!(measure >= params_.singularity_tolerance)) {
      throw std::domain_error("DeltaRobot::project_velocities: s = " + daectl::format_vector(s) + ": " +
                              std::string(to_string(KinematicStatus::kParallelSingular)) +
                              " (parallel measure " + daectl::format_number(measure) + " < tolerance " +
                              daectl::format_number(params_.singularity_tolerance) + ")");
    }
    Scalar det;
    const Matrix3 inv = detail::inverse3(phi_p, det);
    const Matrix3 j = -inv * actuated_constraint_jacobian(s);
    Coordinates out;
    out << v.template head<3>(), j * v.template head<3>();
    return out;
  }

  /// The same model on scalar T (e.g. Eigen::AutoDiffScalar).
  template <class T>
  DeltaRobot<T> cast() const {
    return DeltaRobot<T>(params_.template cast<T>());
  }

  // ------------------------------------------------------------------------------------------
  // Constraint blocks (§5), always UNSCALED: f in m^2, Phi_a in m^2/rad, Phi_p in m.
  // ------------------------------------------------------------------------------------------

  /// Phi_a = df/dtheta (diagonal), Phi_a,ii = 2 L1 [(rho - x c_i - y s_i) sin theta_i - z cos theta_i].
  Matrix3 actuated_constraint_jacobian(const Coordinates& s) const {
    using std::cos;
    using std::sin;
    const Scalar rho = params_.radius_offset();
    const Scalar l1 = params_.upper_arm_length;
    Matrix3 a = Matrix3::Zero();
    for (int i = 0; i < 3; ++i) {
      const Scalar w = s(3) * c_(i) + s(4) * s_(i);
      a(i, i) = 2.0 * l1 * ((rho - w) * sin(s(i)) - s(5) * cos(s(i)));
    }
    return a;
  }

  /// Phi_p = df/dP, row i = -2 (P - C_i)^T.
  Matrix3 platform_constraint_jacobian(const Coordinates& s) const {
    const Vector3 p = s.template tail<3>();
    Matrix3 m;
    for (int i = 0; i < 3; ++i) m.row(i) = (-2.0 * (p - detail::delta_sphere_centre(*this, i, s(i)))).transpose();
    return m;
  }

  /// d/dt Phi_a along velocity v (diagonal).
  Matrix3 actuated_constraint_jacobian_derivative(const Coordinates& s, const Coordinates& v) const {
    using std::cos;
    using std::sin;
    const Scalar rho = params_.radius_offset();
    const Scalar l1 = params_.upper_arm_length;
    Matrix3 a = Matrix3::Zero();
    for (int i = 0; i < 3; ++i) {
      const Scalar w = s(3) * c_(i) + s(4) * s_(i);
      const Scalar dw = v(3) * c_(i) + v(4) * s_(i);
      const Scalar st = sin(s(i));
      const Scalar ct = cos(s(i));
      a(i, i) = 2.0 * l1 * ((rho - w) * ct * v(i) - dw * st + s(5) * st * v(i) - v(5) * ct);
    }
    return a;
  }

  /// d/dt Phi_p along velocity v: row i = -2 (dP - dC_i)^T.
  Matrix3 platform_constraint_jacobian_derivative(const Coordinates& s, const Coordinates& v) const {
    using std::cos;
    using std::sin;
    const Scalar l1 = params_.upper_arm_length;
    Matrix3 m;
    for (int i = 0; i < 3; ++i) {
      const Scalar st = sin(s(i));
      const Scalar ct = cos(s(i));
      m(i, 0) = -2.0 * (l1 * st * v(i) * c_(i) + v(3));
      m(i, 1) = -2.0 * (l1 * st * v(i) * s_(i) + v(4));
      m(i, 2) = -2.0 * (l1 * ct * v(i) + v(5));
    }
    return m;
  }

  /// Hessian of the unscaled f_i with respect to s (6x6, symmetric, §5).
  Matrix6 constraint_hessian(int i, const Coordinates& s) const {
    using std::cos;
    using std::sin;
    const Scalar rho = params_.radius_offset();
    const Scalar l1 = params_.upper_arm_length;
    const Scalar st = sin(s(i));
    const Scalar ct = cos(s(i));
    const Scalar w = s(3) * c_(i) + s(4) * s_(i);
    Matrix6 h = Matrix6::Zero();
    h(i, i) = 2.0 * l1 * ((rho - w) * ct + s(5) * st);
    const Vector3 cross_term(-2.0 * l1 * c_(i) * st, -2.0 * l1 * s_(i) * st, -2.0 * l1 * ct);
    for (int k = 0; k < 3; ++k) {
      h(i, 3 + k) = cross_term(k);
      h(3 + k, i) = cross_term(k);
      h(3 + k, 3 + k) = Scalar(-2.0);
    }
    return h;
  }

  /// T = 1/2 J_a |dtheta|^2 + 1/2 m_E |dP|^2 [J] (§3).
  Scalar kinetic_energy(const Coordinates& /*s*/, const Coordinates& v) const {
    return 0.5 * params_.actuated_inertia() * v.template head<3>().squaredNorm() +
           0.5 * params_.moving_platform_mass() * v.template tail<3>().squaredNorm();
  }

  /// Pi = -k_g sum sin theta_i + m_E g z [J] (§3); its gradient is g(s).
  Scalar potential_energy(const Coordinates& s) const {
    using std::sin;
    return -params_.gravity_torque_constant() * (sin(s(0)) + sin(s(1)) + sin(s(2))) +
           params_.moving_platform_mass() * params_.gravity * s(5);
  }

 private:
  Params params_;
  Vector3 c_;  ///< cos alpha_i (derived from params at construction, immutable)
  Vector3 s_;  ///< sin alpha_i
};

using DeltaRobotd = DeltaRobot<double>;

}  // namespace daectl::models
