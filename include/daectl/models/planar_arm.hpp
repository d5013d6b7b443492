#pragma once
/// \file
/// Planar n-link revolute arm in a vertical plane whose end effector slides on a rigid
/// surface φ(X) = 0 (the wall of ParraVega2001, docs/theory/arm-on-wall.md §1–§5, §7, equations (1)–(16); docs/planar-arm-model.md).
///
/// ## Kinematics (§2)
/// Joint i (i = 1..N) is revolute about the plane normal; gravity points along −y. q1 is
/// absolute (from +x), q_i (i ≥ 2) is relative to link i − 1, so the absolute link angles are
/// θ_i = q1 + … + q_i (θ = T q, T lower triangular of ones). With e(θ) = (cos θ, sin θ),
/// e⊥(θ) = (−sin θ, cos θ):
/// \f[
///   X = \sum_j l_j e(\theta_j), \qquad
///   J_x[:, a] = \sum_{j \ge a} l_j e_\perp(\theta_j), \qquad
///   \dot J_x[:, a] = -\sum_{j \ge a} l_j \dot\theta_j e(\theta_j).
/// \f]
///
/// ## Dynamics (§1, §3)
/// \f[
///   H(q)\ddot q + C(q,\dot q)\dot q + B_0\dot q + G(q) = U + J_\varphi^{T+}(q)\,\lambda,
///   \qquad \varphi(X(q)) = 0 .
/// \f]
/// In absolute angles the kinetic energy is ½ θ̇ᵀ M^θ θ̇ with M^θ_jk = μ_jk cos(θ_j − θ_k),
/// \f[
///   \mu_{jj} = I_j + m_j l_{c,j}^2 + l_j^2 \textstyle\sum_{i>j} m_i, \qquad
///   \mu_{jk} = \mu_{kj} = l_j \beta_k \ (j < k), \qquad
///   \beta_k = m_k l_{c,k} + l_k \textstyle\sum_{i>k} m_i ,
/// \f]
/// and Π = g Σ_j β_j sin θ_j (zero at the shoulder height). Then H = Tᵀ M^θ T,
/// C = Tᵀ C^θ T with the Christoffel matrix C^θ_jk = μ_jk sin(θ_j − θ_k) θ̇_k (so Ḣ − 2C is
/// skew), G = Tᵀ (g β_j cos θ_j)_j, B0 = diag(B0_i). Every term costs O(N²) (O(N) for the
/// kinematics, the gravity and the constraint bias) using the suffix sums of Tᵀ(·) and
/// Tᵀ(·)T; everything is fixed-size and allocation-free. For N = 2 this is §3 literally
/// (μ_12 = p3 = m2 l1 lc2, gβ = (p4, p5)).
///
/// ## Constraint and contact force (§4)
/// \f[
///   J_\varphi = \varphi_X J_x, \quad
///   \dot J_\varphi \dot q = (J_x\dot q)^T \varphi_{XX} (J_x\dot q) + \varphi_X \dot J_x \dot q, \quad
///   W = -(J_\varphi J_\varphi^T)^{-1} J_\varphi,
/// \f]
/// so that the simulator's form M v̇ + h + Wᵀλ = B u (daectl::ConstrainedModel) is exactly
/// the equation above with B = I, h = C q̇ + B0 q̇ + G, Wᵀλ = −J_φ^{T+}λ. With a unit-normal
/// surface (|φ_X| = 1, φ > 0 on the free side) **λ > 0 means the arm presses on the
/// surface**; the Cartesian force of the surface on the end effector is
/// n̂ λ/(J_φ J_φᵀ) (`contact_force`). Contact is bilateral (no lift-off) [choice, §9.4].
///
/// ## State layout (model interface, GGL unknowns in daectl::sim)
/// | index | symbol | unit |
/// |---|---|---|
/// | q 0..N−1 | q1 (absolute from +x), q2..qN (relative) | rad |
/// | v 0..N−1 | q̇1..q̇N | rad/s |
/// | λ | contact-force magnitude (ParraVega2001's λ), > 0 pressing: normal force × J_φJ_φᵀ | N·m² (ParraVega2001 prints "Nm") |
/// | u 0..N−1 | joint torques U | N·m |
///
/// ## Parameters
/// `PlanarArmParams<2>{}` = ParraVega2001 Table I, docs/theory/arm-on-wall.md §2 (`two_link_paper()`, reconstructed and partly
/// [choice]); for N ≠ 2 the default is `uniform()` [choice]: total reach 1.85 m and total
/// mass 15 kg (those of the two-link arm) split equally over N slender rods, lc = l/2,
/// I = m l²/12, B0 = 0.01 N·m·s/rad per joint, g = 9.81 m/s².
///
/// For N = 2 also: `inverse_kinematics` (elbow branch q2 < 0, §7), `parameter_vector` Θ and
/// `regressor` Y with Y Θ = H a + C(q, q̇) v + B0 v + G (§3, ParraVega2001 eq. 3).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "daectl/core/status.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/models/planar_surface.hpp"

namespace daectl::models {

/// Link parameters of the planar arm, link i = 0..N−1 (joint i + 1 of docs/theory/arm-on-wall.md §2).
template <int N, class ScalarT = double>
struct PlanarArmParams {
  static_assert(N >= 1, "PlanarArmParams needs at least one link");
  using Scalar = ScalarT;
  using LinkVector = Vector<Scalar, N>;

  LinkVector link_mass = default_values(10.0, 5.0, kUniformMass / N);                          ///< m_i [kg]
  LinkVector link_length = default_values(1.10, 0.75, kUniformLength / N);                     ///< l_i [m]
  LinkVector com_distance = default_values(0.57, 0.37, 0.5 * kUniformLength / N);              ///< lc_i [m], joint i → COM of link i
  LinkVector com_inertia = default_values(1.0, 0.2, kUniformMass * kUniformLength * kUniformLength / (12.0 * N * N * N));  ///< I_i [kg m²] about the COM
  LinkVector joint_damping = default_values(0.02, 0.01, kUniformDamping);                      ///< B0_i [N m s/rad]
  Scalar gravity = Scalar(9.81);                                                               ///< g [m/s²], along −y

  /// ParraVega2001 Table I as read in docs/theory/arm-on-wall.md §2 (N = 2 only): m = (10, 5) kg, l = (1.10, 0.75) m,
  /// lc = (0.57, 0.37) m, I = (1.0, 0.2) kg m² [I and m2 are choices], B0 = (0.02, 0.01)
  /// N m s/rad, g = 9.81 m/s². Θ = (10.299, 0.8845, 2.035, 109.872, 18.1485, 0.02, 0.01).
  static PlanarArmParams two_link_paper()
    requires(N == 2)
  {
    PlanarArmParams p;
    p.link_mass << Scalar(10.0), Scalar(5.0);
    p.link_length << Scalar(1.10), Scalar(0.75);
    p.com_distance << Scalar(0.57), Scalar(0.37);
    p.com_inertia << Scalar(1.0), Scalar(0.2);
    p.joint_damping << Scalar(0.02), Scalar(0.01);
    p.gravity = Scalar(9.81);
    return p;
  }

  /// N equal slender rods [choice]: l = total_length/N, m = total_mass/N, lc = l/2,
  /// I = m l²/12, B0 = joint_damping for every joint.
  static PlanarArmParams uniform(double total_length = kUniformLength, double total_mass = kUniformMass,
                                 double joint_damping = kUniformDamping, double gravity = 9.81) {
    PlanarArmParams p;
    const double l = total_length / N;
    const double m = total_mass / N;
    p.link_mass.setConstant(Scalar(m));
    p.link_length.setConstant(Scalar(l));
    p.com_distance.setConstant(Scalar(0.5 * l));
    p.com_inertia.setConstant(Scalar(m * l * l / 12.0));
    p.joint_damping.setConstant(Scalar(joint_damping));
    p.gravity = Scalar(gravity);
    return p;
  }

  /// Throws std::invalid_argument naming the field, the index and the value, e.g.
  /// "PlanarArmParams.link_length[1] = -0.75: must be positive and finite".
  void validate() const {
    require("PlanarArmParams.link_mass", link_mass, non_negative_finite);
    require("PlanarArmParams.link_length", link_length, positive_finite);
    require("PlanarArmParams.com_distance", com_distance, finite_number);
    require("PlanarArmParams.com_inertia", com_inertia, positive_finite.holds,
            "positive and finite (H would be singular otherwise)");
    require("PlanarArmParams.joint_damping", joint_damping, non_negative_finite);
    require("PlanarArmParams.gravity", gravity, non_negative_finite);
  }

  template <class T>
  PlanarArmParams<N, T> cast() const {
    PlanarArmParams<N, T> p;
    for (int i = 0; i < N; ++i) {
      p.link_mass(i) = daectl::scalar_cast<T>(link_mass(i));
      p.link_length(i) = daectl::scalar_cast<T>(link_length(i));
      p.com_distance(i) = daectl::scalar_cast<T>(com_distance(i));
      p.com_inertia(i) = daectl::scalar_cast<T>(com_inertia(i));
      p.joint_damping(i) = daectl::scalar_cast<T>(joint_damping(i));
    }
    p.gravity = daectl::scalar_cast<T>(gravity);
    return p;
  }

  static constexpr double kUniformLength = 1.85;   ///< total reach of uniform() [m] [choice]
  static constexpr double kUniformMass = 15.0;     ///< total mass of uniform() [kg] [choice]
  static constexpr double kUniformDamping = 0.01;  ///< B0 per joint of uniform() [N m s/rad] [choice]

 private:
  static LinkVector default_values(double first, double second, double uniform_value) {
    if constexpr (N == 2) {
      return LinkVector(Scalar(first), Scalar(second));
    } else {
      return LinkVector::Constant(Scalar(uniform_value));
    }
  }
};

/// Planar N-link arm with its end effector on the surface `Surface` (see the file comment).
/// A constant value; every member is const and pure and allocation-free.
template <int N, class Surface = InclinedWall<double>, class ScalarT = typename Surface::Scalar>
class PlanarArm {
  static_assert(N >= 2, "PlanarArm needs N >= 2 links (one constraint, at least one free coordinate)");
  static_assert(PlanarSurface<Surface>, "Surface must satisfy daectl::models::PlanarSurface");
  static_assert(std::is_same_v<typename Surface::Scalar, ScalarT>, "the surface and the arm must use the same scalar");

 public:
  using Scalar = ScalarT;
  using SurfaceType = Surface;
  using Params = PlanarArmParams<N, Scalar>;
  static constexpr int kNumCoordinates = N;
  static constexpr int kNumConstraints = 1;
  static constexpr int kNumInputs = N;
  static constexpr int kNumParameters = 7;  ///< size of Θ (N = 2 only)

  using Coordinates = Vector<Scalar, N>;
  using MatrixN = Matrix<Scalar, N, N>;
  using Point = Vector<Scalar, 2>;
  using Jacobian = Matrix<Scalar, 2, N>;
  using ConstraintJacobian = Matrix<Scalar, 1, N>;

  /// Validates the parameters (throws std::invalid_argument naming field, index and value)
  /// and, for the built-in surfaces, that the surface cuts the reachable annulus
  /// (`check_surface_in_reach`).
  explicit PlanarArm(const Params& p = Params{}, const Surface& surface = Surface{}) : params_(p), surface_(surface) {
    params_.validate();
    check_surface_in_reach();
    // Inertial constants of the absolute-angle form (file comment).
    Scalar mass_beyond(0.0);  // Σ_{i>j} m_i
    for (int j = N - 1; j >= 0; --j) {
      beta_(j) = params_.link_mass(j) * params_.com_distance(j) + params_.link_length(j) * mass_beyond;
      mu_(j, j) = params_.com_inertia(j) + params_.link_mass(j) * params_.com_distance(j) * params_.com_distance(j) +
                  params_.link_length(j) * params_.link_length(j) * mass_beyond;
      mass_beyond += params_.link_mass(j);
    }
    for (int j = 0; j < N; ++j) {
      for (int k = j + 1; k < N; ++k) {
        mu_(j, k) = params_.link_length(j) * beta_(k);
        mu_(k, j) = mu_(j, k);
      }
    }
  }

  const Params& params() const noexcept { return params_; }
  const Surface& surface() const noexcept { return surface_; }

  /// Outer radius of the reachable annulus, Σ l_i [m] (the stretched arm).
  double reach() const {
    double sum = 0.0;
    for (int i = 0; i < N; ++i) sum += scalar_value(params_.link_length(i));
    return sum;
  }
  /// Inner radius of the reachable annulus, max(0, 2 max_i l_i − Σ l_i) [m] (the folded arm).
  double inner_reach() const {
    double longest = 0.0;
    for (int i = 0; i < N; ++i) longest = std::max(longest, scalar_value(params_.link_length(i)));
    return std::max(0.0, 2.0 * longest - reach());
  }

  /// Throws std::invalid_argument when the end effector cannot be put on the surface at a
  /// regular pose. The end effector reaches exactly the annulus inner_reach() ≤ |X| ≤ reach();
  /// on its boundary the arm is stretched or folded and J_φ = 0 there (the contact cannot be
  /// controlled), so the surface must cross the open annulus:
  /// - `InclinedWall` (a line at signed distance d = x_w sin θ_w from the base): |d| < reach();
  /// - `CircularSurface` (centre c, radius ρ; |X| on it spans [||c| − ρ|, |c| + ρ]):
  ///   ||c| − ρ| < reach() and |c| + ρ > inner_reach().
  /// A user surface is not checked (a start pose that cannot be projected onto it fails in
  /// daectl::sim::project_positions).
  void check_surface_in_reach() const {
    const double outer = reach(), inner = inner_reach();
    const std::string annulus =
        "the arm reaches the annulus [" + daectl::format_number(inner) + ", " + daectl::format_number(outer) +
        "] m around the base (sum of link_length " + daectl::format_number(outer) + " m)";
    if constexpr (std::is_same_v<Surface, InclinedWall<Scalar>>) {
      const double d = scalar_value(surface_.distance_from_origin());
      if (!(std::abs(d) < outer)) {
        throw std::invalid_argument(
            "InclinedWall.x_intercept = " + daectl::format_number(scalar_value(surface_.x_intercept())) +
            " m (slope_angle = " + daectl::format_number(scalar_value(surface_.slope_angle())) +
            " rad): the wall is out of reach: it passes " + daectl::format_number(std::abs(d)) +
            " m from the base (|x_intercept sin(slope_angle)|) but " + annulus +
            "; the wall must pass closer than the reach");
      }
    } else if constexpr (std::is_same_v<Surface, CircularSurface<Scalar>>) {
      const double c = std::hypot(scalar_value(surface_.centre()(0)), scalar_value(surface_.centre()(1)));
      const double rho = scalar_value(surface_.radius());
      if (!(std::abs(c - rho) < outer && c + rho > inner)) {
        throw std::invalid_argument("CircularSurface.radius = " + daectl::format_number(rho) + " m (|centre| = " +
                                    daectl::format_number(c) + " m): the circle is out of reach: its points are " +
                                    daectl::format_number(std::abs(c - rho)) + " to " + daectl::format_number(c + rho) +
                                    " m from the base but " + annulus);
      }
    }
  }

  /// θ = T q: absolute link angles [rad] (also θ̇ = T q̇).
  static Coordinates absolute_angles(const Coordinates& q) {
    Coordinates theta;
    Scalar acc(0.0);
    for (int i = 0; i < N; ++i) {
      acc += q(i);
      theta(i) = acc;
    }
    return theta;
  }

  // ------------------------------------------------------------------------------------------
  // Dynamics
  // ------------------------------------------------------------------------------------------

  /// H(q) [kg m²], symmetric positive definite.
  MatrixN mass_matrix(const Coordinates& q) const {
    Coordinates c, s;
    trig(q, c, s);
    MatrixN m_theta;
    for (int j = 0; j < N; ++j) {
      m_theta(j, j) = mu_(j, j);
      for (int k = j + 1; k < N; ++k) {
        m_theta(j, k) = mu_(j, k) * (c(j) * c(k) + s(j) * s(k));
        m_theta(k, j) = m_theta(j, k);
      }
    }
    MatrixN h = congruence(m_theta);
    for (int a = 0; a < N; ++a) {
      for (int b = a + 1; b < N; ++b) h(b, a) = h(a, b);  // exactly symmetric (summation order)
    }
    return h;
  }

  /// C(q, q̇) in Christoffel form [kg m²/s]: Ḣ − 2C is skew-symmetric.
  MatrixN coriolis_matrix(const Coordinates& q, const Coordinates& v) const {
    Coordinates c, s;
    trig(q, c, s);
    const Coordinates w = absolute_angles(v);
    MatrixN c_theta;
    for (int j = 0; j < N; ++j) {
      c_theta(j, j) = Scalar(0.0);
      for (int k = j + 1; k < N; ++k) {
        const Scalar a = mu_(j, k) * (s(j) * c(k) - c(j) * s(k));  // μ_jk sin(θ_j − θ_k)
        c_theta(j, k) = a * w(k);
        c_theta(k, j) = -a * w(j);
      }
    }
    return congruence(c_theta);
  }

  /// C(q, q̇) q̇ [N m] without forming C: Tᵀ(Σ_k μ_jk sin(θ_j − θ_k) θ̇_k²)_j.
  Coordinates coriolis_forces(const Coordinates& q, const Coordinates& v) const {
    Coordinates c, s;
    trig(q, c, s);
    const Coordinates w = absolute_angles(v);
    Coordinates f = Coordinates::Zero();
    for (int j = 0; j < N; ++j) {
      for (int k = j + 1; k < N; ++k) {
        const Scalar a = mu_(j, k) * (s(j) * c(k) - c(j) * s(k));
        f(j) += a * w(k) * w(k);
        f(k) -= a * w(j) * w(j);
      }
    }
    return suffix_sum(f);
  }

  /// G(q) = ∂Π/∂q [N m].
  Coordinates gravity_forces(const Coordinates& q) const {
    Coordinates c, s;
    trig(q, c, s);
    Coordinates g_theta;
    for (int j = 0; j < N; ++j) g_theta(j) = params_.gravity * beta_(j) * c(j);
    return suffix_sum(g_theta);
  }

  /// B0 q̇ [N m].
  Coordinates damping_forces(const Coordinates& v) const { return params_.joint_damping.cwiseProduct(v); }

  /// h = C(q, q̇) q̇ + B0 q̇ + G(q) [N m].
  Coordinates bias_forces(const Coordinates& q, const Coordinates& v) const {
    return coriolis_forces(q, v) + damping_forces(v) + gravity_forces(q);
  }

  /// B = I: the inputs are the joint torques U [N m].
  MatrixN input_matrix(const Coordinates&) const { return MatrixN::Identity(); }

  /// T = ½ q̇ᵀ H q̇ [J].
  Scalar kinetic_energy(const Coordinates& q, const Coordinates& v) const {
    return Scalar(0.5) * v.dot(mass_matrix(q) * v);
  }
  /// Π = g Σ_j β_j sin θ_j [J], zero when every link is horizontal (shoulder height).
  Scalar potential_energy(const Coordinates& q) const {
    Coordinates c, s;
    trig(q, c, s);
    return params_.gravity * beta_.dot(s);
  }
  Scalar total_energy(const Coordinates& q, const Coordinates& v) const { return kinetic_energy(q, v) + potential_energy(q); }

  // ------------------------------------------------------------------------------------------
  // Kinematics
  // ------------------------------------------------------------------------------------------

  /// End-effector position X [m].
  Point forward_kinematics(const Coordinates& q) const {
    Coordinates c, s;
    trig(q, c, s);
    return Point(params_.link_length.dot(c), params_.link_length.dot(s));
  }

  /// J_x = ∂X/∂q [m/rad], 2×N.
  Jacobian end_effector_jacobian(const Coordinates& q) const {
    Coordinates c, s;
    trig(q, c, s);
    Jacobian j;
    Scalar ax(0.0), ay(0.0);
    for (int a = N - 1; a >= 0; --a) {
      ax -= params_.link_length(a) * s(a);
      ay += params_.link_length(a) * c(a);
      j(0, a) = ax;
      j(1, a) = ay;
    }
    return j;
  }

  /// J̇_x(q, q̇) [m/(rad s)], 2×N.
  Jacobian end_effector_jacobian_derivative(const Coordinates& q, const Coordinates& v) const {
    Coordinates c, s;
    trig(q, c, s);
    const Coordinates w = absolute_angles(v);
    Jacobian j;
    Scalar ax(0.0), ay(0.0);
    for (int a = N - 1; a >= 0; --a) {
      ax -= params_.link_length(a) * w(a) * c(a);
      ay -= params_.link_length(a) * w(a) * s(a);
      j(0, a) = ax;
      j(1, a) = ay;
    }
    return j;
  }

  /// J̇_x q̇ = −Σ_j l_j θ̇_j² e(θ_j) [m/s²], in O(N).
  Point end_effector_acceleration_bias(const Coordinates& q, const Coordinates& v) const {
    Coordinates c, s;
    trig(q, c, s);
    const Coordinates w = absolute_angles(v);
    Point out = Point::Zero();
    for (int j = 0; j < N; ++j) {
      const Scalar k = params_.link_length(j) * w(j) * w(j);
      out(0) -= k * c(j);
      out(1) -= k * s(j);
    }
    return out;
  }

  // ------------------------------------------------------------------------------------------
  // Constraint (model interface)
  // ------------------------------------------------------------------------------------------

  /// φ(X(q)) [m] (> 0 on the free side).
  Vector<Scalar, 1> constraints(const Coordinates& q) const {
    return Vector<Scalar, 1>(surface_.value(forward_kinematics(q)));
  }

  /// J_φ = φ_X J_x [m/rad], 1×N.
  ConstraintJacobian constraint_jacobian(const Coordinates& q) const {
    const Matrix<Scalar, 1, 2> grad = surface_.gradient(forward_kinematics(q));
    return grad * end_effector_jacobian(q);
  }

  /// J̇_φ q̇ = (J_x q̇)ᵀ φ_XX (J_x q̇) + φ_X J̇_x q̇ [m/s²].
  Vector<Scalar, 1> constraint_bias(const Coordinates& q, const Coordinates& v) const {
    const Point x = forward_kinematics(q);
    const Point xdot = end_effector_jacobian(q) * v;
    const Point bias = end_effector_acceleration_bias(q, v);
    const Matrix<Scalar, 2, 2> hess = surface_.hessian(x);
    const Matrix<Scalar, 1, 2> grad = surface_.gradient(x);
    return Vector<Scalar, 1>(xdot.dot(hess * xdot) + grad.dot(bias.transpose()));
  }

  /// W = −(J_φ J_φᵀ)⁻¹ J_φ, so that Wᵀλ = −J_φ^{T+}λ: λ > 0 presses on the surface.
  ConstraintJacobian constraint_force_matrix(const Coordinates& q) const {
    const ConstraintJacobian jphi = constraint_jacobian(q);
    return jphi * (Scalar(-1.0) / jphi.squaredNorm());
  }

  /// J_φ^{T+} = J_φᵀ (J_φ J_φᵀ)⁻¹ [rad/m], N×1.
  Vector<Scalar, N> constraint_jacobian_pseudo_inverse_transpose(const Coordinates& q) const {
    const ConstraintJacobian jphi = constraint_jacobian(q);
    return jphi.transpose() / jphi.squaredNorm();
  }

  /// Cartesian force of the surface on the end effector [N]: φ_Xᵀ λ/(J_φ J_φᵀ). It is the
  /// force whose generalized force J_xᵀF equals J_φ^{T+}λ; along the free-side normal for λ > 0.
  Point contact_force(const Coordinates& q, const Scalar& lambda) const {
    const Matrix<Scalar, 1, 2> grad = surface_.gradient(forward_kinematics(q));
    const ConstraintJacobian jphi = grad * end_effector_jacobian(q);
    return grad.transpose() * (lambda / jphi.squaredNorm());
  }

  // ------------------------------------------------------------------------------------------
  // Two-link extras (§3, §7)
  // ------------------------------------------------------------------------------------------

  /// IK on the elbow branch q2 ∈ [−π, 0] (§7). Returns kUnreachable when |X| is outside
  /// [|l1 − l2|, l1 + l2], kNotFinite for a non-finite X; q is unchanged then.
  KinematicStatus try_inverse_kinematics(const Point& x, Coordinates& q) const noexcept
    requires(N == 2)
  {
    using std::acos;
    using std::atan2;
    using std::cos;
    using std::sin;
    const double xv = scalar_value(x(0)), yv = scalar_value(x(1));
    if (!(std::isfinite(xv) && std::isfinite(yv))) return KinematicStatus::kNotFinite;
    const Scalar& l1 = params_.link_length(0);
    const Scalar& l2 = params_.link_length(1);
    const Scalar cos_q2 = (x.squaredNorm() - l1 * l1 - l2 * l2) / (Scalar(2.0) * l1 * l2);
    const double cv = scalar_value(cos_q2);
    if (!(cv >= -1.0 && cv <= 1.0)) return KinematicStatus::kUnreachable;
    const Scalar q2 = -acos(cos_q2);
    q(1) = q2;
    q(0) = atan2(x(1), x(0)) - atan2(l2 * sin(q2), l1 + l2 * cos(q2));
    return KinematicStatus::kOk;
  }

  /// IK on the elbow branch q2 < 0 (§7); throws std::domain_error naming X if unreachable.
  Coordinates inverse_kinematics(const Point& x) const
    requires(N == 2)
  {
    Coordinates q = Coordinates::Zero();
    const KinematicStatus st = try_inverse_kinematics(x, q);
    if (st != KinematicStatus::kOk) {
      const double l1 = scalar_value(params_.link_length(0)), l2 = scalar_value(params_.link_length(1));
      throw std::domain_error("PlanarArm::inverse_kinematics: X = " + daectl::format_vector(x) + " m (|X| = " +
                              daectl::format_number(std::hypot(scalar_value(x(0)), scalar_value(x(1)))) +
                              " m): " + std::string(to_string(st)) + "; the reachable annulus is [" +
                              daectl::format_number(std::abs(l1 - l2)) + ", " + daectl::format_number(l1 + l2) +
                              "] m");
    }
    return q;
  }

  /// Θ = [p1, p2, p3, p4, p5, B01, B02] (§3): p1 = m1 lc1² + m2 l1² + I1, p2 = m2 lc2² + I2,
  /// p3 = m2 l1 lc2, p4 = (m1 lc1 + m2 l1) g, p5 = m2 lc2 g.
  Vector<Scalar, kNumParameters> parameter_vector() const
    requires(N == 2)
  {
    const Params& p = params_;
    Vector<Scalar, kNumParameters> theta;
    theta << p.link_mass(0) * p.com_distance(0) * p.com_distance(0) + p.link_mass(1) * p.link_length(0) * p.link_length(0) +
                 p.com_inertia(0),
        p.link_mass(1) * p.com_distance(1) * p.com_distance(1) + p.com_inertia(1),
        p.link_mass(1) * p.link_length(0) * p.com_distance(1),
        (p.link_mass(0) * p.com_distance(0) + p.link_mass(1) * p.link_length(0)) * p.gravity,
        p.link_mass(1) * p.com_distance(1) * p.gravity, p.joint_damping(0), p.joint_damping(1);
    return theta;
  }

  /// Y(q, q̇, v, a) (2×7) with Y Θ = H(q) a + C(q, q̇) v + B0 v + G(q) (§3, ParraVega2001 eq. 3).
  Matrix<Scalar, 2, kNumParameters> regressor(const Coordinates& q, const Coordinates& dq, const Coordinates& v,
                                              const Coordinates& a) const
    requires(N == 2)
  {
    using std::cos;
    using std::sin;
    const Scalar c1 = cos(q(0)), c2 = cos(q(1)), s2 = sin(q(1)), c12 = cos(q(0) + q(1));
    Matrix<Scalar, 2, kNumParameters> y;
    y << a(0), a(0) + a(1), c2 * (Scalar(2.0) * a(0) + a(1)) - s2 * (dq(1) * v(0) + (dq(0) + dq(1)) * v(1)), c1, c12, v(0),
        Scalar(0.0),  //
        Scalar(0.0), a(0) + a(1), c2 * a(0) + s2 * dq(0) * v(0), Scalar(0.0), c12, Scalar(0.0), v(1);
    return y;
  }

  /// The same arm (and surface) on scalar T, e.g. an Eigen::AutoDiffScalar.
  template <class T>
  auto cast() const {
    using SurfaceT = decltype(surface_.template cast<T>());
    return PlanarArm<N, SurfaceT, T>(params_.template cast<T>(), surface_.template cast<T>());
  }

 private:
  static void trig(const Coordinates& q, Coordinates& c, Coordinates& s) {
    using std::cos;
    using std::sin;
    Scalar theta(0.0);
    for (int i = 0; i < N; ++i) {
      theta += q(i);
      c(i) = cos(theta);
      s(i) = sin(theta);
    }
  }
  /// Tᵀ x: (Tᵀx)_a = Σ_{j≥a} x_j.
  static Coordinates suffix_sum(const Coordinates& x) {
    Coordinates out;
    Scalar acc(0.0);
    for (int a = N - 1; a >= 0; --a) {
      acc += x(a);
      out(a) = acc;
    }
    return out;
  }
  /// Tᵀ X T: (TᵀXT)_ab = Σ_{j≥a} Σ_{k≥b} X_jk, in O(N²).
  static MatrixN congruence(const MatrixN& x) {
    MatrixN rows;
    for (int j = 0; j < N; ++j) {
      Scalar acc(0.0);
      for (int b = N - 1; b >= 0; --b) {
        acc += x(j, b);
        rows(j, b) = acc;
      }
    }
    MatrixN out;
    for (int b = 0; b < N; ++b) {
      Scalar acc(0.0);
      for (int a = N - 1; a >= 0; --a) {
        acc += rows(a, b);
        out(a, b) = acc;
      }
    }
    return out;
  }

  Params params_;
  Surface surface_;
  MatrixN mu_;            ///< μ_jk [kg m²]
  Coordinates beta_;      ///< β_j [kg m]
};

template <int N>
using PlanarArmd = PlanarArm<N, InclinedWall<double>, double>;

}  // namespace daectl::models
