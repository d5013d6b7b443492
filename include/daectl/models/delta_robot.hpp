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

namespace daectl::models {

/// 3-RUS Delta robot, lumped-mass model (docs/theory/delta-robot.md). A constant value; all members are
/// const and pure; the model interface, `reduced_dynamics` and the `try_*` functions use
/// fixed-size Eigen types only and never allocate.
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
      const Vector3 d = p - sphere_centre(i, s(i));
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
    const KinematicStatus st = fk_impl(theta, p, info);
    if (st != KinematicStatus::kOk) throw_fk_error("DeltaRobot::project_positions", theta, st, info);
    Coordinates out;
    out << theta, p;
    return out;
  }

  /// Keeps dtheta and sets dP = J dtheta (J at the positions of s as given, not re-projected).
  /// Throws std::domain_error at a parallel singularity.
  Coordinates project_velocities(const Coordinates& s, const Coordinates& v) const {
    const Matrix3 phi_p = platform_constraint_jacobian(s);
    const double measure = parallel_measure_from(s, phi_p);
    if (!(measure >= params_.singularity_tolerance)) {
      throw std::domain_error("DeltaRobot::project_velocities: s = " + daectl::format_vector(s) + ": " +
                              std::string(to_string(KinematicStatus::kParallelSingular)) +
                              " (parallel measure " + daectl::format_number(measure) + " < tolerance " +
                              daectl::format_number(params_.singularity_tolerance) + ")");
    }
    Scalar det;
    const Matrix3 inv = inverse3(phi_p, det);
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
    for (int i = 0; i < 3; ++i) m.row(i) = (-2.0 * (p - sphere_centre(i, s(i)))).transpose();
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

  /// Sphere centre C_i(theta_i) = (a_i c_i, a_i s_i, -L1 sin theta_i), a_i = rho + L1 cos theta_i (§1).
  Vector3 sphere_centre(int i, const Scalar& theta_i) const {
    using std::cos;
    using std::sin;
    const Scalar a = params_.radius_offset() + params_.upper_arm_length * cos(theta_i);
    return Vector3(a * c_(i), a * s_(i), -params_.upper_arm_length * sin(theta_i));
  }

  /// Elbow B_i(theta_i) = ((R + L1 cos theta_i) c_i, (R + L1 cos theta_i) s_i, -L1 sin theta_i) (§1).
  Vector3 elbow_position(int i, const Scalar& theta_i) const {
    using std::cos;
    using std::sin;
    const Scalar a = params_.base_radius + params_.upper_arm_length * cos(theta_i);
    return Vector3(a * c_(i), a * s_(i), -params_.upper_arm_length * sin(theta_i));
  }

  // ------------------------------------------------------------------------------------------
  // Singularity measures (§6), dimensionless in [0, 1]; see the file comment.
  // ------------------------------------------------------------------------------------------

  /// sigma_s,i = |Phi_a,ii| / (2 L1 |P - C_i|) per leg (0 = serial singular).
  Eigen::Matrix<double, 3, 1> serial_singularity_measures(const Coordinates& s) const {
    const Matrix3 phi_a = actuated_constraint_jacobian(s);
    const Vector3 p = s.template tail<3>();
    Eigen::Matrix<double, 3, 1> m;
    for (int i = 0; i < 3; ++i) {
      const double len = daectl::scalar_value((p - sphere_centre(i, s(i))).norm());
      const double denom = 2.0 * daectl::scalar_value(params_.upper_arm_length) * len;
      m(i) = denom > 0.0 ? std::abs(daectl::scalar_value(phi_a(i, i))) / denom : 0.0;
    }
    return m;
  }

  /// sigma_p = |det Phi_p| / (8 prod_i |P - C_i|) (0 = parallel singular).
  double parallel_singularity_measure(const Coordinates& s) const {
    return parallel_measure_from(s, platform_constraint_jacobian(s));
  }

  /// kOk, kSerialSingular or kParallelSingular (serial checked first), kNotFinite for NaN input.
  KinematicStatus check_singularity(const Coordinates& s) const noexcept {
    for (int k = 0; k < 6; ++k) {
      if (!daectl::is_finite(s(k))) return KinematicStatus::kNotFinite;
    }
    if (serial_singularity_measures(s).minCoeff() < params_.singularity_tolerance) {
      return KinematicStatus::kSerialSingular;
    }
    if (!(parallel_singularity_measure(s) >= params_.singularity_tolerance)) return KinematicStatus::kParallelSingular;
    return KinematicStatus::kOk;
  }

  // ------------------------------------------------------------------------------------------
  // Closed-form kinematics (§7)
  // ------------------------------------------------------------------------------------------

  /// IK leg by leg, theta_i = atan2(B_i, A_i) + acos(-C_i / sqrt(A_i^2 + B_i^2)) wrapped to (-pi, pi].
  /// Returns kUnreachable (A^2 + B^2 < C^2), kSerialSingular (serial measure < tolerance; theta is
  /// still written), kNotFinite, or kOk. Checks no parallel singularity (see try_inverse_dynamics).
  KinematicStatus try_inverse_kinematics(const Vector3& p, Vector3& theta) const noexcept {
    KinematicStatus worst = KinematicStatus::kOk;
    for (int i = 0; i < 3; ++i) {
      double info = 0.0;
      const KinematicStatus st = ik_leg(i, p, theta(i), info);
      if (st != KinematicStatus::kOk && worst == KinematicStatus::kOk) worst = st;
    }
    return worst;
  }

  /// Throwing IK: std::domain_error naming the pose, the leg and the reason.
  Vector3 inverse_kinematics(const Vector3& p) const {
    Vector3 theta;
    for (int i = 0; i < 3; ++i) {
      double info = 0.0;
      const KinematicStatus st = ik_leg(i, p, theta(i), info);
      if (st != KinematicStatus::kOk) throw_ik_error("DeltaRobot::inverse_kinematics", p, i, st, info);
    }
    return theta;
  }

  /// FK by sphere intersection (§7.2), the root with the smaller z. Returns kUnreachable
  /// (no assembly), kParallelSingular (parallel measure < tolerance or collinear sphere centres;
  /// p is still written with the best estimate), kNotFinite, or kOk.
  KinematicStatus try_forward_kinematics(const Vector3& theta, Vector3& p) const noexcept {
    double info = 0.0;
    return fk_impl(theta, p, info);
  }

  /// Throwing FK: std::domain_error naming theta and the reason.
  Vector3 forward_kinematics(const Vector3& theta) const {
    Vector3 p;
    double info = 0.0;
    const KinematicStatus st = fk_impl(theta, p, info);
    if (st != KinematicStatus::kOk) throw_fk_error("DeltaRobot::forward_kinematics", theta, st, info);
    return p;
  }

  // ------------------------------------------------------------------------------------------
  // Reduced model (§8) and inverse dynamics (§9)
  // ------------------------------------------------------------------------------------------

  struct ReducedDynamics {
    KinematicStatus status = KinematicStatus::kOk;  ///< kOk, kUnreachable, kParallelSingular or kNotFinite
    Vector3 platform_position;                      ///< P = FK(theta) [m]
    Vector3 platform_velocity;                      ///< dP = J dtheta [m/s]
    Matrix3 jacobian;                               ///< J = -Phi_p^-1 Phi_a [m/rad]
    Matrix3 mass_matrix;                            ///< Mbar = J_a I + m_E J^T J [kg m^2]
    Matrix3 coriolis_matrix;                        ///< Cbar = m_E J^T Jdot [kg m^2/s]
    Vector3 gravity;                                ///< gbar = -k_g cos theta + m_E g J^T e_z [N m]
  };

  /// Reduced model Mbar(theta) ddtheta + Cbar dtheta + gbar = u at (theta, dtheta), with FK
  /// inside. A serial singularity does not affect it and is not reported; at a parallel
  /// singularity the values are computed (possibly huge) and status says so; when FK has no
  /// assembly all matrices are NaN.
  ReducedDynamics reduced_dynamics(const Vector3& theta, const Vector3& dtheta) const noexcept {
    ReducedDynamics out;
    Vector3 p;
    double info = 0.0;
    out.status = fk_impl(theta, p, info);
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
    const Matrix3 phi_a = actuated_constraint_jacobian(s);
    const Matrix3 phi_p = platform_constraint_jacobian(s);
    Scalar det;
    const Matrix3 inv = inverse3(phi_p, det);
    const Matrix3 j = -inv * phi_a;
    const Vector3 dp = j * dtheta;
    Coordinates v;
    v << dtheta, dp;
    const Matrix3 dphi_a = actuated_constraint_jacobian_derivative(s, v);
    const Matrix3 dphi_p = platform_constraint_jacobian_derivative(s, v);
    const Matrix3 jdot = -inv * (dphi_p * j + dphi_a);
    const Scalar ja = params_.actuated_inertia();
    const Scalar me = params_.moving_platform_mass();
    const Scalar kg = params_.gravity_torque_constant();
    out.platform_position = p;
    out.platform_velocity = dp;
    out.jacobian = j;
    out.mass_matrix = me * (j.transpose() * j);
    out.mass_matrix.diagonal().array() += ja;
    out.coriolis_matrix = me * (j.transpose() * jdot);
    {
      using std::cos;
      for (int i = 0; i < 3; ++i) out.gravity(i) = -kg * cos(theta(i)) + me * params_.gravity * j(2, i);
    }
    if (out.status == KinematicStatus::kOk && !(all_finite(out.mass_matrix) && all_finite(out.coriolis_matrix) &&
                                                all_finite(out.gravity))) {
      out.status = KinematicStatus::kNotFinite;
    }
    return out;
  }

  struct InverseDynamics {
    Vector3 theta;        ///< IK(P) [rad]
    Vector3 dtheta;       ///< -Phi_a^-1 Phi_p dP [rad/s]
    Vector3 ddtheta;      ///< -Phi_a^-1 (Phi_p ddP + dPhi_a dtheta + dPhi_p dP) [rad/s^2]
    Vector3 multipliers;  ///< lambda as in the DAE (scaled: rod forces in N when scale_constraints)
    Vector3 torque;       ///< u [N m]
  };

  /// Inverse dynamics along a Cartesian reference (§9, d = 0). Returns kUnreachable,
  /// kSerialSingular (Phi_a not invertible), kParallelSingular (Phi_p not invertible), kNotFinite
  /// or kOk; `out` is fully written only on kOk.
  KinematicStatus try_inverse_dynamics(const Vector3& p, const Vector3& dp, const Vector3& ddp,
                                       InverseDynamics& out) const noexcept {
    double info = 0.0;
    int leg = 0;
    return inverse_dynamics_impl(p, dp, ddp, out, info, leg);
  }

  /// Throwing inverse dynamics: std::domain_error naming the pose and the reason.
  InverseDynamics inverse_dynamics(const Vector3& p, const Vector3& dp, const Vector3& ddp) const {
    InverseDynamics out;
    double info = 0.0;
    int leg = 0;
    const KinematicStatus st = inverse_dynamics_impl(p, dp, ddp, out, info, leg);
    if (st == KinematicStatus::kOk) return out;
    if (leg >= 0) throw_ik_error("DeltaRobot::inverse_dynamics", p, leg, st, info);
    std::string why = std::string(to_string(st));
    if (st == KinematicStatus::kParallelSingular) {
      why += " (parallel measure " + daectl::format_number(info) + " < tolerance " +
             daectl::format_number(params_.singularity_tolerance) + ")";
    }
    throw std::domain_error("DeltaRobot::inverse_dynamics: pose P = " + daectl::format_vector(p) +
                            " m, velocity " + daectl::format_vector(dp) + " m/s, acceleration " +
                            daectl::format_vector(ddp) + " m/s^2: " + why);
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
  template <class Derived>
  static bool all_finite(const Eigen::MatrixBase<Derived>& m) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      for (Eigen::Index i = 0; i < m.rows(); ++i) {
        if (!daectl::is_finite(m(i, j))) return false;
      }
    }
    return true;
  }

  /// Inverse of a 3x3 matrix by the adjugate; det receives the determinant.
  static Matrix3 inverse3(const Matrix3& m, Scalar& det) {
    Matrix3 adj;
    adj(0, 0) = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
    adj(0, 1) = m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2);
    adj(0, 2) = m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1);
    adj(1, 0) = m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2);
    adj(1, 1) = m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0);
    adj(1, 2) = m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2);
    adj(2, 0) = m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0);
    adj(2, 1) = m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1);
    adj(2, 2) = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
    det = m(0, 0) * adj(0, 0) + m(0, 1) * adj(1, 0) + m(0, 2) * adj(2, 0);
    return adj / det;
  }

  static Scalar det3(const Matrix3& m) {
    return m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) - m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
           m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
  }

  static Vector3 cross3(const Vector3& a, const Vector3& b) {
    return Vector3(a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0));
  }

  double parallel_measure_from(const Coordinates& s, const Matrix3& phi_p) const {
    const Vector3 p = s.template tail<3>();
    double denom = 8.0;
    for (int i = 0; i < 3; ++i) denom *= daectl::scalar_value((p - sphere_centre(i, s(i))).norm());
    if (!(denom > 0.0)) return 0.0;
    return std::abs(daectl::scalar_value(det3(phi_p))) / denom;
  }

  /// One leg of the IK. info: |C|/sqrt(A^2+B^2) when unreachable, the serial measure otherwise.
  KinematicStatus ik_leg(int i, const Vector3& p, Scalar& theta, double& info) const noexcept {
    using std::acos;
    using std::atan2;
    using std::sqrt;
    const Scalar nan(std::numeric_limits<double>::quiet_NaN());
    theta = nan;
    for (int k = 0; k < 3; ++k) {
      if (!daectl::is_finite(p(k))) return KinematicStatus::kNotFinite;
    }
    const Scalar l1 = params_.upper_arm_length;
    const Scalar l2 = params_.forearm_length;
    const Scalar rho = params_.radius_offset();
    const Scalar w = p(0) * c_(i) + p(1) * s_(i);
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
      const double len = daectl::scalar_value((p - sphere_centre(i, theta)).norm());
      info = std::abs(phi) / (2.0 * daectl::scalar_value(l1) * len);
    }
    if (!std::isfinite(daectl::scalar_value(theta))) return KinematicStatus::kNotFinite;
    if (!(info >= params_.singularity_tolerance)) return KinematicStatus::kSerialSingular;
    return KinematicStatus::kOk;
  }

  /// FK. info: Z^2 [m^2] when unreachable, the parallel measure otherwise.
  KinematicStatus fk_impl(const Vector3& theta, Vector3& p, double& info) const noexcept {
    using std::sqrt;
    const Scalar nan(std::numeric_limits<double>::quiet_NaN());
    p.setConstant(nan);
    for (int k = 0; k < 3; ++k) {
      if (!daectl::is_finite(theta(k))) return KinematicStatus::kNotFinite;
    }
    const Scalar l2 = params_.forearm_length;
    const double tol = params_.singularity_tolerance;
    const double l2d = daectl::scalar_value(l2);
    const Vector3 c1 = sphere_centre(0, theta(0));
    const Vector3 c2 = sphere_centre(1, theta(1));
    const Vector3 c3 = sphere_centre(2, theta(2));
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
    Coordinates s;
    s << theta, p;
    info = parallel_measure_from(s, platform_constraint_jacobian(s));
    if (!(info >= tol)) return KinematicStatus::kParallelSingular;
    return KinematicStatus::kOk;
  }

  [[noreturn]] void throw_ik_error(const char* where, const Vector3& p, int leg, KinematicStatus st,
                                   double info) const {
    std::string why;
    if (st == KinematicStatus::kUnreachable) {
      why = "unreachable: no elbow position puts the forearm end at distance L2 (|C/sqrt(A^2+B^2)| = " +
            daectl::format_number(info) + " > 1)";
    } else if (st == KinematicStatus::kSerialSingular) {
      why = std::string(to_string(st)) + ": forearm perpendicular to the elbow motion (serial measure " +
            daectl::format_number(info) + " < tolerance " + daectl::format_number(params_.singularity_tolerance) + ")";
    } else {
      why = std::string(to_string(st));
    }
    throw std::domain_error(std::string(where) + ": pose P = " + daectl::format_vector(p) + " m, leg " +
                            std::to_string(leg + 1) + ": " + why);
  }

  [[noreturn]] void throw_fk_error(const char* where, const Vector3& theta, KinematicStatus st, double info) const {
    std::string why;
    if (st == KinematicStatus::kUnreachable) {
      why = "unreachable: the three forearm spheres do not intersect (Z^2 = " + daectl::format_number(info) +
            " m^2 < 0)";
    } else if (st == KinematicStatus::kParallelSingular) {
      why = std::string(to_string(st)) + ": forearms coplanar or sphere centres degenerate (parallel measure " +
            daectl::format_number(info) + " < tolerance " + daectl::format_number(params_.singularity_tolerance) +
            ")";
    } else {
      why = std::string(to_string(st));
    }
    throw std::domain_error(std::string(where) + ": theta = " + daectl::format_vector(theta) + " rad: " + why);
  }

  /// leg: index of the failing IK leg (0..2), or -1 when IK succeeded.
  KinematicStatus inverse_dynamics_impl(const Vector3& p, const Vector3& dp, const Vector3& ddp, InverseDynamics& out,
                                        double& info, int& leg) const noexcept {
    using std::cos;
    leg = -1;
    for (int i = 0; i < 3; ++i) {
      const KinematicStatus st = ik_leg(i, p, out.theta(i), info);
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
    const Matrix3 phi_a = actuated_constraint_jacobian(s);
    const Matrix3 phi_p = platform_constraint_jacobian(s);
    info = parallel_measure_from(s, phi_p);
    if (!(info >= params_.singularity_tolerance)) return KinematicStatus::kParallelSingular;
    Scalar det;
    const Matrix3 inv = inverse3(phi_p, det);
    const Vector3 rhs_v = phi_p * dp;
    for (int i = 0; i < 3; ++i) out.dtheta(i) = -rhs_v(i) / phi_a(i, i);
    Coordinates v;
    v << out.dtheta, dp;
    const Vector3 rhs_a = phi_p * ddp + actuated_constraint_jacobian_derivative(s, v) * out.dtheta +
                          platform_constraint_jacobian_derivative(s, v) * dp;
    for (int i = 0; i < 3; ++i) out.ddtheta(i) = -rhs_a(i) / phi_a(i, i);
    const Scalar me = params_.moving_platform_mass();
    Vector3 platform_force = me * ddp;
    platform_force(2) += me * params_.gravity;
    const Vector3 lambda = -(inv.transpose() * platform_force);  // unscaled (f in m^2)
    const Scalar kg = params_.gravity_torque_constant();
    const Scalar ja = params_.actuated_inertia();
    for (int i = 0; i < 3; ++i) out.torque(i) = ja * out.ddtheta(i) - kg * cos(out.theta(i)) + phi_a(i, i) * lambda(i);
    out.multipliers = lambda / constraint_scale();
    if (!(all_finite(out.torque) && all_finite(out.multipliers) && all_finite(out.ddtheta))) {
      return KinematicStatus::kNotFinite;
    }
    return KinematicStatus::kOk;
  }

  Params params_;
  Vector3 c_;  ///< cos alpha_i (derived from params at construction, immutable)
  Vector3 s_;  ///< sin alpha_i
};

using DeltaRobotd = DeltaRobot<double>;

}  // namespace daectl::models
