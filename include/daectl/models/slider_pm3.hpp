#pragma once
/// \file
/// Redundantly actuated 3-DOF slider parallel manipulator (three chains, four sliders), task-space
/// Lagrangian model: an ODE (no algebraic constraints, m = 0).
///
/// After X. Niu, G. Gao, X. Liu, Z. Fang, "Decoupled sliding mode control for a novel 3-DOF
/// parallel manipulator with actuation redundancy", Int. J. Advanced Robotic Systems, 2015;
/// docs/slider-pm3-model.md. Theory, whose sections the §N in this file cite:
/// docs/theory/slider-pkm.md §1 (mechanism), §2 (kinematics), §3 (force
/// distribution), §4 (dynamics, parameters), §12 (test properties); docs/theory/ggl-sampled-loop.md §2.1 (the PKM
/// row). Implementation notes, deviations from the published source and measured numbers:
/// docs/slider-pm3-model.md. Source paper: [Niu2015] in docs/references.md.
///
/// ## Geometry (§1, §2)
/// Fixed frame {B}: Z up, gravity -g e_Z, Y along B1B2. q = [y, z, beta]: platform centre
/// O' = (0, y, z), beta the tilt about the P1P2 axis (parallel to Y). Sliders 1-3 move
/// vertically; slider 4 moves along Y, carries slider 3 and follows the platform, its motor's
/// positive direction is -Y (z4 = -y). Leg lengths L_i, platform offsets r_i, base offsets R_i:
/// \f[
///   a_1 = y - r_1 + R_1,\quad a_2 = y + r_2 - R_2,\quad a_3 = R_3 - r_3\cos\beta,\quad
///   w_i = \sqrt{L_i^2 - a_i^2},
/// \f]
/// \f[
///   z_1 = z + w_1,\quad z_2 = z + w_2,\quad z_3 = z + r_3\sin\beta + w_3,\quad z_4 = -y
/// \f]
/// ('+' branch: sliders above the platform joints). The IK exists iff |a_i| < L_i.
///
/// ## Jacobian (§2) and force distribution (§3)
/// \f[
///   \zeta_1 = -\frac{a_1}{w_1},\ \zeta_2 = -\frac{a_2}{w_2},\ \zeta_3 = -\frac{a_3 r_3\sin\beta}{w_3},\;
///   j_3 = r_3\cos\beta + \zeta_3,\qquad
///   J = \frac{\partial q_a}{\partial q} = \begin{bmatrix}\zeta_1&1&0\\ \zeta_2&1&0\\ 0&1&j_3\\ -1&0&0\end{bmatrix},
/// \f]
/// \f[
///   \tau = J^T F,\qquad F = J (J^T J)^{-1}\tau \ \text{(minimum 2-norm)},\qquad
///   \det(J^TJ) = j_3^2\,[(\zeta_1-\zeta_2)^2 + 2].
/// \f]
/// Null space of \f$J^T\f$ (internal forces): \f$n = (1, -1, 0, \zeta_1-\zeta_2)\f$.
///
/// Singularities (dimensionless measures in [0, 1], 1 = best):
/// - serial (inverse-kinematic), per leg: \f$\sigma_{s,i} = w_i/L_i\f$; at 0 the leg is horizontal,
///   J is unbounded;
/// - parallel (forward-kinematic): \f$\sigma_p = |j_3|\,w_3/(r_3 L_3)\f$, the |cosine| between
///   leg 3 and the direction of motion of P3. At \f$j_3 = 0\f$ the third column of J vanishes:
///   no slider force produces a moment about beta. Contrary to reference §2 ("J loses rank only
///   when some w_i -> 0") this happens inside the printed tilt range, at beta = 0.9475 rad (54.3 deg)
///   for the default parameters (j3 depends on beta only) (docs/slider-pm3-model.md).
/// A configuration is reported singular when a measure is below
/// `SliderPm3Params::singularity_tolerance`.
///
/// ## Dynamics (§4)
/// \f[
///   M(q)\,\dot v + C(q, v)\,v + G(q) = J(q)^T F + d,\qquad \dot q = v,
/// \f]
/// with the body centre-of-mass velocities of §4.1 (platform at O', homogeneous legs with their
/// angular velocity neglected, sliders as point masses; slider 4 only in M11):
/// \f[
///   M_{11} = m_p + \tfrac{m_{l1}}{4}(1+\zeta_1^2) + \tfrac{m_{l2}}{4}(1+\zeta_2^2) + m_{l3}
///            + m_{b1}\zeta_1^2 + m_{b2}\zeta_2^2 + m_{b3} + m_{b4},
/// \f]
/// \f[
///   M_{12} = (\tfrac{m_{l1}}{2} + m_{b1})\zeta_1 + (\tfrac{m_{l2}}{2} + m_{b2})\zeta_2,\quad M_{13} = 0,\quad
///   M_{22} = m_p + \textstyle\sum_i m_{li} + m_{b1} + m_{b2} + m_{b3},
/// \f]
/// \f[
///   M_{23} = m_{l3}\,p_3 + m_{b3}\,j_3,\quad
///   M_{33} = I_p + m_{l3}\,[(\tfrac{r_3\sin\beta}{2})^2 + p_3^2] + m_{b3}\,j_3^2,\quad
///   p_3 = r_3\cos\beta + \tfrac{\zeta_3}{2}.
/// \f]
/// C from the Christoffel symbols of M,
/// \f$C_{ij} = \tfrac12\sum_k(\partial_k M_{ij} + \partial_j M_{ik} - \partial_i M_{jk})\,v_k\f$
/// (so \f$\dot M - 2C\f$ is skew), with the closed-form derivatives
/// \f$\zeta_1' = -L_1^2/w_1^3\f$, \f$\zeta_2' = -L_2^2/w_2^3\f$ (w.r.t. y) and
/// \f$\zeta_3' = -(r_3^2\sin^2\beta + a_3 r_3\cos\beta + \zeta_3^2)/w_3\f$ (w.r.t. beta).
/// Potential \f$U = g\,[m_p z + \sum_i m_{li} z_{Gi} + m_{b1} z_1 + m_{b2} z_2 + m_{b3} z_3]\f$
/// (slider 4's weight is carried by the frame), \f$G = \partial U/\partial q\f$. Every body but
/// slider 4 has Z velocity \f$\dot z + \dots\f$, so \f$G = g\,M_{:,2}\f$ (the z column of M):
/// \f$G_1 = g M_{12}\f$, \f$G_2 = g M_{22}\f$, \f$G_3 = g M_{23}\f$.
///
/// Outside the workspace (|a_i| >= L_i) the square roots are NaN and so are M, C and G; the
/// simulator reports a non-finite residual.
///
/// ## State layout (docs/theory/ggl-sampled-loop.md §2.1: N = 6, no multipliers)
/// | index | symbol | unit | meaning |
/// |---|---|---|---|
/// | q 0 | y | m | platform centre O', Y |
/// | q 1 | z | m | platform centre O', Z (up) |
/// | q 2 | beta | rad | platform tilt about P1P2 |
/// | v 0..2 | dy, dz, dbeta | m/s, m/s, rad/s | |
/// | u 0..3 | f_1..f_4 | N | slider forces along the slider coordinates z_1..z_4 (u = F, B = J^T) |
/// | q_a 0..3 | z_1..z_4 | m | slider positions (actuated coordinates) |
///
/// ## Parameter defaults (§4.5), source: Niu2015 §5, OCR digits restored ('-' read as '2')
/// m_p = 8.103 kg, m_b1 = m_b2 = 11.815 kg, m_b3 = 16.401 kg, m_b4 = 70.318 kg,
/// m_l1 = m_l2 = 10.875 kg, m_l3 = 8.525 kg, L1 = L2 = 0.269 m, L3 = 0.216 m,
/// r1 = r2 = 0.09817 m, r3 = 0.140 m, R1 = R2 = 0.21391 m, R3 = 0.2078 m;
/// I_p = 0.034 kg m^2 [choice: not in the paper, a plate of about 0.2 x 0.1 m], g = 9.81 m/s^2 [choice].

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "daectl/core/adjugate3.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::models {


/// Parameters of the slider PKM (docs/theory/slider-pkm.md §4.5). Arrays are indexed by chain
/// (legs, offsets: 0..2 = chains 1..3) or by slider (0..3 = sliders 1..4).
template <class ScalarT = double>
struct SliderPm3Params {
  using Scalar = ScalarT;

  Scalar platform_mass = Scalar(8.103);    ///< m_p [kg], centre of mass at O' [choice]
  Scalar platform_inertia = Scalar(0.034); ///< I_p [kg m^2] about P1P2 [choice: not in Niu2015]
  std::array<Scalar, 3> leg_masses = {Scalar(10.875), Scalar(10.875), Scalar(8.525)};  ///< m_l1..3 [kg]
  std::array<Scalar, 4> slider_masses = {Scalar(11.815), Scalar(11.815), Scalar(16.401),
                                         Scalar(70.318)};                              ///< m_b1..4 [kg]
  std::array<Scalar, 3> leg_lengths = {Scalar(0.269), Scalar(0.269), Scalar(0.216)};   ///< L1..3 [m]
  std::array<Scalar, 3> platform_offsets = {Scalar(0.09817), Scalar(0.09817), Scalar(0.140)};  ///< r1..3 [m]
  std::array<Scalar, 3> base_offsets = {Scalar(0.21391), Scalar(0.21391), Scalar(0.2078)};     ///< R1..3 [m]
  Scalar gravity = Scalar(9.81);  ///< g [m/s^2] [choice]
  /// Threshold on the dimensionless singularity measures (file comment), in (0, 1).
  double singularity_tolerance = 1e-6;

  /// Throws std::invalid_argument naming the field and its value. m_p > 0 and I_p > 0 make M
  /// positive definite everywhere (M = diag(m_p, m_p, I_p) + positive semidefinite terms).
  void validate() const {
    require("SliderPm3Params.platform_mass", platform_mass, positive_finite);
    require("SliderPm3Params.platform_inertia", platform_inertia, positive_finite);
    require("SliderPm3Params.leg_masses", leg_masses, non_negative_finite);
    require("SliderPm3Params.slider_masses", slider_masses, non_negative_finite);
    require("SliderPm3Params.leg_lengths", leg_lengths, positive_finite);
    require("SliderPm3Params.platform_offsets[0]", platform_offsets[0], non_negative_finite);
    require("SliderPm3Params.platform_offsets[1]", platform_offsets[1], non_negative_finite);
    // r3 = 0 would make beta unactuated everywhere (j3 = 0, rank J = 2).
    require("SliderPm3Params.platform_offsets[2]", platform_offsets[2], positive_finite.holds,
            "positive and finite (r3 = 0 leaves beta unactuated)");
    require("SliderPm3Params.base_offsets", base_offsets, non_negative_finite);
    require("SliderPm3Params.gravity", gravity, non_negative_finite);
    require("SliderPm3Params.singularity_tolerance", singularity_tolerance, open_unit_interval);
  }

  /// The same manipulator with every mass and I_p multiplied by `factor` (model mismatch): M, C
  /// and G scale by `factor`, the kinematics is unchanged. Throws std::invalid_argument unless
  /// factor is positive and finite.
  SliderPm3Params with_inertia_scale(double factor) const {
    require("SliderPm3Params::with_inertia_scale: factor", factor, positive_finite);
    SliderPm3Params p = *this;
    p.platform_mass = platform_mass * factor;
    p.platform_inertia = platform_inertia * factor;
    for (std::size_t i = 0; i < 3; ++i) p.leg_masses[i] = leg_masses[i] * factor;
    for (std::size_t i = 0; i < 4; ++i) p.slider_masses[i] = slider_masses[i] * factor;
    return p;
  }

  /// The same parameters on scalar type T.
  template <class T>
  SliderPm3Params<T> cast() const {
    using daectl::scalar_cast;
    SliderPm3Params<T> p;
    p.platform_mass = scalar_cast<T>(platform_mass);
    p.platform_inertia = scalar_cast<T>(platform_inertia);
    for (std::size_t i = 0; i < 3; ++i) {
      p.leg_masses[i] = scalar_cast<T>(leg_masses[i]);
      p.leg_lengths[i] = scalar_cast<T>(leg_lengths[i]);
      p.platform_offsets[i] = scalar_cast<T>(platform_offsets[i]);
      p.base_offsets[i] = scalar_cast<T>(base_offsets[i]);
    }
    for (std::size_t i = 0; i < 4; ++i) p.slider_masses[i] = scalar_cast<T>(slider_masses[i]);
    p.gravity = scalar_cast<T>(gravity);
    p.singularity_tolerance = singularity_tolerance;
    return p;
  }
};

/// Redundantly actuated 3-DOF slider PKM (docs/theory/slider-pkm.md §1-§4). A constant value; all
/// members are const and pure, use fixed-size Eigen types only and never allocate (except the
/// throwing wrappers when they build their message).
///
/// The template parameter is named ScalarT because the model exports the member type `Scalar`
/// (daectl::ConstrainedModel).
template <class ScalarT = double>
class SliderPm3 {
 public:
  using Scalar = ScalarT;
  using Params = SliderPm3Params<Scalar>;
  static constexpr int kNumCoordinates = 3;
  static constexpr int kNumConstraints = 0;
  static constexpr int kNumInputs = 4;
  using Coordinates = Eigen::Matrix<Scalar, 3, 1>;      ///< q = [y, z, beta] (also v, tau)
  using ActuatorVector = Eigen::Matrix<Scalar, 4, 1>;   ///< q_a = [z1..z4] or F = [f1..f4]
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Matrix43 = Eigen::Matrix<Scalar, 4, 3>;         ///< J = dq_a/dq
  using Matrix34 = Eigen::Matrix<Scalar, 3, 4>;         ///< B = J^T
  using MassPartials = std::array<Matrix3, 3>;          ///< dM/dy, dM/dz (= 0), dM/dbeta

  /// Validates the parameters (throws std::invalid_argument).
  explicit SliderPm3(const Params& p = Params{}) : params_(p) { params_.validate(); }

  const Params& params() const noexcept { return params_; }

  /// The initial pose of Niu2015 §5, q0 = (0.015 m, 0.035 m, 0.518 rad) (§10, unit reconstructed).
  static Coordinates reference_initial_pose() { return Coordinates(Scalar(0.015), Scalar(0.035), Scalar(0.518)); }

  // ------------------------------------------------------------------------------------------
  // Model interface (daectl::ConstrainedModel): an ODE, m = 0, u = F, B = J^T
  // ------------------------------------------------------------------------------------------

  /// M(q) (§4.2) [kg, kg m, kg m^2]; depends on y and beta only.
  Matrix3 mass_matrix(const Coordinates& q) const { return mass_matrix_from(terms(q)); }

  /// C(q, v) from the Christoffel symbols of M (§4.3) [kg/s, kg m/s, kg m^2/s].
  Matrix3 coriolis_matrix(const Coordinates& q, const Coordinates& v) const {
    return coriolis_from(partials_from(terms(q)), v);
  }

  /// G(q) = dU/dq (§4.3) [N, N, N m].
  Coordinates gravity_forces(const Coordinates& q) const { return gravity_from(mass_matrix(q)); }

  /// h = C(q, v) v + G(q).
  Coordinates bias_forces(const Coordinates& q, const Coordinates& v) const {
    const Terms t = terms(q);
    return coriolis_from(partials_from(t), v) * v + gravity_from(mass_matrix_from(t));
  }

  /// B(q) = J(q)^T (3x4): the plant is driven by the four slider forces F, tau = J^T F.
  Matrix34 input_matrix(const Coordinates& q) const { return actuator_jacobian(q).transpose(); }

  Eigen::Matrix<Scalar, 0, 1> constraints(const Coordinates& /*q*/) const { return {}; }
  Eigen::Matrix<Scalar, 0, 3> constraint_jacobian(const Coordinates& /*q*/) const { return {}; }
  Eigen::Matrix<Scalar, 0, 1> constraint_bias(const Coordinates& /*q*/, const Coordinates& /*v*/) const { return {}; }

  /// The same model on scalar T (e.g. Eigen::AutoDiffScalar).
  template <class T>
  SliderPm3<T> cast() const {
    return SliderPm3<T>(params_.template cast<T>());
  }

  // ------------------------------------------------------------------------------------------
  // Kinematics (§2)
  // ------------------------------------------------------------------------------------------

  /// Slider positions q_a = [z1, z2, z3, z4] on the '+' branch. Returns kNotFinite (NaN input),
  /// kUnreachable (|a_i| >= L_i for some leg; that z_i is NaN), kSerialSingular (w_i/L_i below the
  /// tolerance; q_a is still written), or kOk. The first failing leg decides.
  KinematicStatus try_inverse_kinematics(const Coordinates& q, ActuatorVector& qa) const noexcept {
    int leg = -1;
    double info = 0.0;
    return ik_impl(q, qa, leg, info);
  }

  /// Throwing IK: std::domain_error naming q, the leg and the reason.
  ActuatorVector inverse_kinematics(const Coordinates& q) const {
    ActuatorVector qa;
    int leg = -1;
    double info = 0.0;
    const KinematicStatus st = ik_impl(q, qa, leg, info);
    if (st != KinematicStatus::kOk) throw_kinematic_error("SliderPm3::inverse_kinematics", q, st, leg, info);
    return qa;
  }

  /// J(q) = dq_a/dq (4x3, §2). Unbounded at a serial singularity, NaN outside the workspace.
  Matrix43 actuator_jacobian(const Coordinates& q) const {
    const Terms t = terms(q);
    Matrix43 j = Matrix43::Zero();
    j(0, 0) = t.zeta[0];
    j(0, 1) = Scalar(1.0);
    j(1, 0) = t.zeta[1];
    j(1, 1) = Scalar(1.0);
    j(2, 1) = Scalar(1.0);
    j(2, 2) = t.j3;
    j(3, 0) = Scalar(-1.0);
    return j;
  }

  /// sigma_s,i = w_i / L_i per leg (0 = leg horizontal, serial singular; NaN outside the workspace).
  Eigen::Matrix<double, 3, 1> serial_singularity_measures(const Coordinates& q) const {
    const Terms t = terms(q);
    Eigen::Matrix<double, 3, 1> m;
    for (std::size_t i = 0; i < 3; ++i) {
      m(static_cast<Eigen::Index>(i)) = daectl::scalar_value(t.w[i]) / daectl::scalar_value(params_.leg_lengths[i]);
    }
    return m;
  }

  /// sigma_p = |j3| w3 / (r3 L3) (0 = leg 3 perpendicular to the motion of P3: parallel singular).
  double parallel_singularity_measure(const Coordinates& q) const {
    const Terms t = terms(q);
    return std::abs(daectl::scalar_value(t.j3)) * daectl::scalar_value(t.w[2]) /
           (daectl::scalar_value(params_.platform_offsets[2]) * daectl::scalar_value(params_.leg_lengths[2]));
  }

  /// kNotFinite, kUnreachable, kSerialSingular, kParallelSingular (in this order of checks) or kOk.
  KinematicStatus check_singularity(const Coordinates& q) const noexcept {
    int leg = -1;
    double info = 0.0;
    return singularity_impl(q, leg, info);
  }

  // ------------------------------------------------------------------------------------------
  // Redundancy resolution (§3)
  // ------------------------------------------------------------------------------------------

  /// F = J (J^T J)^{-1} tau, the minimum-2-norm slider forces with J^T F = tau. Returns kNotFinite,
  /// kUnreachable, kSerialSingular, kParallelSingular (F is then NaN) or kOk.
  KinematicStatus try_force_distribution(const Coordinates& q, const Coordinates& tau,
                                         ActuatorVector& forces) const noexcept {
    int leg = -1;
    double info = 0.0;
    return force_impl(q, tau, forces, leg, info);
  }

  /// Throwing force distribution: std::domain_error naming q and the reason.
  ActuatorVector force_distribution(const Coordinates& q, const Coordinates& tau) const {
    ActuatorVector forces;
    int leg = -1;
    double info = 0.0;
    const KinematicStatus st = force_impl(q, tau, forces, leg, info);
    if (st != KinematicStatus::kOk) throw_kinematic_error("SliderPm3::force_distribution", q, st, leg, info);
    return forces;
  }

  /// The slider forces that hold the platform at rest at q: force_distribution(q, G(q)) [N].
  ActuatorVector static_forces(const Coordinates& q) const { return force_distribution(q, gravity_forces(q)); }

  /// Unit vector spanning the null space of J^T (internal forces that produce no tau):
  /// n = (1, -1, 0, zeta1 - zeta2) / |.|. F + s n gives the same tau for every s.
  ActuatorVector internal_force_direction(const Coordinates& q) const {
    const Terms t = terms(q);
    ActuatorVector n(Scalar(1.0), Scalar(-1.0), Scalar(0.0), t.zeta[0] - t.zeta[1]);
    return n / n.norm();
  }

  // ------------------------------------------------------------------------------------------
  // Energies (§4.1) and the derivatives of M
  // ------------------------------------------------------------------------------------------

  /// T = 1/2 v^T M(q) v [J].
  Scalar kinetic_energy(const Coordinates& q, const Coordinates& v) const {
    return Scalar(0.5) * v.dot(mass_matrix(q) * v);
  }

  /// U = g [m_p z + sum m_li z_Gi + m_b1 z1 + m_b2 z2 + m_b3 z3] [J] (slider 4 carried by the frame).
  Scalar potential_energy(const Coordinates& q) const {
    const Terms t = terms(q);
    const std::array<Scalar, 3>& ml = params_.leg_masses;
    const std::array<Scalar, 4>& mb = params_.slider_masses;
    const Scalar z = q(1);
    const Scalar z1 = z + t.w[0];
    const Scalar z2 = z + t.w[1];
    const Scalar z3 = z + t.rs + t.w[2];
    // leg centres: (P_i + B_i)/2, P_1z = P_2z = z, P_3z = z + r3 sin beta
    const Scalar zg1 = Scalar(0.5) * (z + z1);
    const Scalar zg2 = Scalar(0.5) * (z + z2);
    const Scalar zg3 = Scalar(0.5) * (z + t.rs + z3);
    return params_.gravity * (params_.platform_mass * z + ml[0] * zg1 + ml[1] * zg2 + ml[2] * zg3 + mb[0] * z1 +
                              mb[1] * z2 + mb[2] * z3);
  }

  /// dM/dq_k for k = y, z, beta (closed form; dM/dz = 0).
  MassPartials mass_matrix_partials(const Coordinates& q) const { return partials_from(terms(q)); }

 private:
  /// Kinematic intermediates of §2 at q (NaN w_i outside the workspace).
  struct Terms {
    std::array<Scalar, 3> a;
    std::array<Scalar, 3> w;
    std::array<Scalar, 3> zeta;
    Scalar j3;
    Scalar rc;  ///< r3 cos beta
    Scalar rs;  ///< r3 sin beta
  };

  MassPartials partials_from(const Terms& t) const {
    const std::array<Scalar, 3>& ml = params_.leg_masses;
    const std::array<Scalar, 4>& mb = params_.slider_masses;
    const std::array<Scalar, 3>& len = params_.leg_lengths;
    // d zeta_{1,2} / dy = -L^2 / w^3
    const Scalar dz1 = -len[0] * len[0] / (t.w[0] * t.w[0] * t.w[0]);
    const Scalar dz2 = -len[1] * len[1] / (t.w[1] * t.w[1] * t.w[1]);
    // d zeta_3 / dbeta = -(r3^2 sin^2 beta + a3 r3 cos beta + zeta3^2) / w3
    const Scalar dz3 = -(t.rs * t.rs + t.a[2] * t.rc + t.zeta[2] * t.zeta[2]) / t.w[2];
    const Scalar dj3 = -t.rs + dz3;
    const Scalar p3 = t.rc + Scalar(0.5) * t.zeta[2];
    const Scalar dp3 = -t.rs + Scalar(0.5) * dz3;
    const Scalar h3 = Scalar(0.5) * t.rs;
    const Scalar dh3 = Scalar(0.5) * t.rc;
    MassPartials d;
    for (Matrix3& m : d) m.setZero();
    Matrix3& dy = d[0];
    dy(0, 0) = (Scalar(0.5) * ml[0] + Scalar(2.0) * mb[0]) * t.zeta[0] * dz1 +
               (Scalar(0.5) * ml[1] + Scalar(2.0) * mb[1]) * t.zeta[1] * dz2;
    dy(0, 1) = (Scalar(0.5) * ml[0] + mb[0]) * dz1 + (Scalar(0.5) * ml[1] + mb[1]) * dz2;
    dy(1, 0) = dy(0, 1);
    Matrix3& db = d[2];
    db(1, 2) = ml[2] * dp3 + mb[2] * dj3;
    db(2, 1) = db(1, 2);
    db(2, 2) = Scalar(2.0) * ml[2] * (h3 * dh3 + p3 * dp3) + Scalar(2.0) * mb[2] * t.j3 * dj3;
    return d;
  }

  /// C_ij = 1/2 sum_k (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) v_k.
  static Matrix3 coriolis_from(const MassPartials& d, const Coordinates& v) {
    Matrix3 c;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        Scalar cij(0.0);
        for (int k = 0; k < 3; ++k) {
          cij += (d[static_cast<std::size_t>(k)](i, j) + d[static_cast<std::size_t>(j)](i, k) -
                  d[static_cast<std::size_t>(i)](j, k)) *
                 v(k);
        }
        c(i, j) = Scalar(0.5) * cij;
      }
    }
    return c;
  }

  /// G = g M(:, z): every body except slider 4 moves with Z velocity dz + ..., slider 4 has none.
  Coordinates gravity_from(const Matrix3& m) const { return params_.gravity * Coordinates(m(0, 1), m(1, 1), m(2, 1)); }

  Terms terms(const Coordinates& q) const {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const std::array<Scalar, 3>& r = params_.platform_offsets;
    const std::array<Scalar, 3>& big_r = params_.base_offsets;
    const std::array<Scalar, 3>& len = params_.leg_lengths;
    Terms t;
    t.rc = r[2] * cos(q(2));
    t.rs = r[2] * sin(q(2));
    t.a[0] = q(0) - r[0] + big_r[0];
    t.a[1] = q(0) + r[1] - big_r[1];
    t.a[2] = big_r[2] - t.rc;
    for (std::size_t i = 0; i < 3; ++i) t.w[i] = sqrt(len[i] * len[i] - t.a[i] * t.a[i]);
    t.zeta[0] = -t.a[0] / t.w[0];
    t.zeta[1] = -t.a[1] / t.w[1];
    t.zeta[2] = -t.a[2] * t.rs / t.w[2];
    t.j3 = t.rc + t.zeta[2];
    return t;
  }

  Matrix3 mass_matrix_from(const Terms& t) const {
    const std::array<Scalar, 3>& ml = params_.leg_masses;
    const std::array<Scalar, 4>& mb = params_.slider_masses;
    const Scalar mp = params_.platform_mass;
    const Scalar z1 = t.zeta[0];
    const Scalar z2 = t.zeta[1];
    const Scalar p3 = t.rc + Scalar(0.5) * t.zeta[2];  // dz_G3/dbeta
    const Scalar h3 = Scalar(0.5) * t.rs;              // dx_G3/dbeta
    Matrix3 m;
    m(0, 0) = mp + Scalar(0.25) * ml[0] * (Scalar(1.0) + z1 * z1) + Scalar(0.25) * ml[1] * (Scalar(1.0) + z2 * z2) +
              ml[2] + mb[0] * z1 * z1 + mb[1] * z2 * z2 + mb[2] + mb[3];
    m(0, 1) = (Scalar(0.5) * ml[0] + mb[0]) * z1 + (Scalar(0.5) * ml[1] + mb[1]) * z2;
    m(0, 2) = Scalar(0.0);
    m(1, 1) = mp + ml[0] + ml[1] + ml[2] + mb[0] + mb[1] + mb[2];
    m(1, 2) = ml[2] * p3 + mb[2] * t.j3;
    m(2, 2) = params_.platform_inertia + ml[2] * (h3 * h3 + p3 * p3) + mb[2] * t.j3 * t.j3;
    m(1, 0) = m(0, 1);
    m(2, 0) = m(0, 2);
    m(2, 1) = m(1, 2);
    return m;
  }

  /// |a_i| for unreachable legs, w_i/L_i for serial-singular ones, sigma_p for parallel.
  KinematicStatus ik_impl(const Coordinates& q, ActuatorVector& qa, int& leg, double& info) const noexcept {
    const Scalar nan(std::numeric_limits<double>::quiet_NaN());
    qa.setConstant(nan);
    leg = -1;
    for (int k = 0; k < 3; ++k) {
      if (!daectl::is_finite(q(k))) return KinematicStatus::kNotFinite;
    }
    const Terms t = terms(q);
    const KinematicStatus worst = legs_status(t, leg, info);
    if (worst == KinematicStatus::kUnreachable) return worst;
    qa(0) = q(1) + t.w[0];
    qa(1) = q(1) + t.w[1];
    qa(2) = q(1) + t.rs + t.w[2];
    qa(3) = -q(0);
    return worst;
  }

  KinematicStatus leg_status(const Terms& t, std::size_t i, double& info) const noexcept {
    const double a = std::abs(daectl::scalar_value(t.a[i]));
    const double len = daectl::scalar_value(params_.leg_lengths[i]);
    if (!(a < len)) {
      info = a;
      return KinematicStatus::kUnreachable;
    }
    const double measure = daectl::scalar_value(t.w[i]) / len;
    if (!(measure >= params_.singularity_tolerance)) {
      info = measure;
      return KinematicStatus::kSerialSingular;
    }
    return KinematicStatus::kOk;
  }

  /// The first unreachable leg, else the first serial-singular leg, else kOk.
  KinematicStatus legs_status(const Terms& t, int& leg, double& info) const noexcept {
    KinematicStatus worst = KinematicStatus::kOk;
    for (std::size_t i = 0; i < 3; ++i) {
      double leg_info = 0.0;
      const KinematicStatus st = leg_status(t, i, leg_info);
      if (st == KinematicStatus::kOk) continue;
      if (worst == KinematicStatus::kOk || (st == KinematicStatus::kUnreachable && worst != st)) {
        worst = st;
        leg = static_cast<int>(i);
        info = leg_info;
      }
    }
    return worst;
  }

  KinematicStatus singularity_impl(const Coordinates& q, int& leg, double& info) const noexcept {
    leg = -1;
    for (int k = 0; k < 3; ++k) {
      if (!daectl::is_finite(q(k))) return KinematicStatus::kNotFinite;
    }
    const Terms t = terms(q);
    const KinematicStatus legs = legs_status(t, leg, info);
    if (legs != KinematicStatus::kOk) return legs;
    info = std::abs(daectl::scalar_value(t.j3)) * daectl::scalar_value(t.w[2]) /
           (daectl::scalar_value(params_.platform_offsets[2]) * daectl::scalar_value(params_.leg_lengths[2]));
    if (!(info >= params_.singularity_tolerance)) return KinematicStatus::kParallelSingular;
    return KinematicStatus::kOk;
  }

  KinematicStatus force_impl(const Coordinates& q, const Coordinates& tau, ActuatorVector& forces, int& leg,
                             double& info) const noexcept {
    forces.setConstant(Scalar(std::numeric_limits<double>::quiet_NaN()));
    const KinematicStatus st = singularity_impl(q, leg, info);
    if (st != KinematicStatus::kOk) return st;
    for (int k = 0; k < 3; ++k) {
      if (!daectl::is_finite(tau(k))) return KinematicStatus::kNotFinite;
    }
    const Matrix43 j = actuator_jacobian(q);
    const Matrix3 jtj = j.transpose() * j;
    const Coordinates x = solve3(jtj, tau);
    forces = j * x;
    for (int k = 0; k < 4; ++k) {
      if (!daectl::is_finite(forces(k))) return KinematicStatus::kNotFinite;
    }
    return KinematicStatus::kOk;
  }

  /// x = A^{-1} b for a 3x3 matrix, by the adjugate (Scalar-generic, no pivoting needed for the
  /// well-conditioned SPD J^T J away from the singularities).
  static Coordinates solve3(const Matrix3& m, const Coordinates& b) {
    const Matrix3 adj = adjugate3(m);
    return (adj * b) / determinant_from_adjugate3(m, adj);
  }

  [[noreturn]] void throw_kinematic_error(const char* where, const Coordinates& q, KinematicStatus st, int leg,
                                          double info) const {
    using daectl::format_number;
    std::string why;
    const std::string n = std::to_string(leg + 1);
    if (st == KinematicStatus::kUnreachable) {
      const char* a_def = leg == 0 ? "y - r1 + R1" : (leg == 1 ? "y + r2 - R2" : "R3 - r3 cos(beta)");
      why = "leg " + n + ": unreachable: |a" + n + "| = |" + a_def + "| = " + format_number(info) + " m >= L" + n +
            " = " + format_number(daectl::scalar_value(params_.leg_lengths[static_cast<std::size_t>(leg)])) +
            " m (the horizontal distance from the platform joint to the slider line exceeds the leg length)";
    } else if (st == KinematicStatus::kSerialSingular) {
      why = "leg " + n + ": " + std::string(to_string(st)) + ": the leg is horizontal (w" + n + "/L" + n + " = " +
            format_number(info) + " < tolerance " + format_number(params_.singularity_tolerance) +
            "), the slider velocity is unbounded";
    } else if (st == KinematicStatus::kParallelSingular) {
      why = std::string(to_string(st)) + ": leg 3 is perpendicular to the motion of P3 (j3 = dz3/dbeta ~ 0, "
            "measure " + format_number(info) + " < tolerance " + format_number(params_.singularity_tolerance) +
            "), no slider force produces a moment about beta";
    } else {
      why = std::string(to_string(st));
    }
    throw std::domain_error(std::string(where) + ": q = (y, z, beta) = " + daectl::format_vector(q) +
                            ": " + why);
  }

  Params params_;
};

using SliderPm3d = SliderPm3<double>;

}  // namespace daectl::models
