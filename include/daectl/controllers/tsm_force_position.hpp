#pragma once
/// \file
/// Dynamical terminal sliding-mode position/force controller of Parra-Vega, Rodríguez-Ángeles
/// and Hirzinger for the two-link arm on a rigid surface (docs/theory/arm-on-wall.md §5–§6, equations (14)–(29); ParraVega2001
/// eqs. 8–31).
///
/// Orthogonal partition q = [q_D; q_I] (one dependent joint D, chosen by the gains):
/// \f[ \Omega = -J_{\varphi I}/J_{\varphi D},\quad Q: Q_D = \Omega,\ Q_I = 1,\quad J_\varphi Q = 0. \f]
/// Surfaces (Δq_I = q_I − q_dI, ΔF = ∫(λ − λ_d)):
/// \f[ S_p = \Delta\dot q_I + \alpha\,\mathrm{sig}^r(\Delta q_I),\quad S_{qp} = S_p - S_{dp},
///     S_{vp} = S_{qp} + K_1\sigma_p,\quad S_{qF} = \Delta F - S_{dF},\ S_{vF} = S_{qF} + K_2\sigma_F \f]
/// with the desired surfaces of §6.3 (no reaching phase: S_qp(t0) = S_qF(t0) = 0 for both):
/// - O4 (default, `DesiredSurface::kExponential`): S_d = S(t0) e^{−κ (t−t0)}, Ṡ_d = −κ S_d;
/// - O2 (`DesiredSurface::kTerminal`): Ṡ_d = −b sig^a(S_d), 1/2 < a < 1, in closed form
///   S_d(t) = sign(S0) (|S0|^{1−a} − b (1 − a)(t − t0))^{1/(1−a)} for t < t_d and 0 after
///   t_d = t0 + |S0|^{1−a}/(b (1 − a)): S_d reaches 0 in finite time, and a > 1/2 makes
///   d/dt Ṡ_d = a b² sig^{2a−1}(S_d) continuous there (S_d ∈ C², Ṡ_d ∈ C¹ as q̈_cont needs).
/// Nominal reference and control (§6.4–§6.6):
/// \f[ \dot q_r = Q[\dot q_{dI} - \alpha\,\mathrm{sig}^r(\Delta q_I) + S_{dp} - K_1\sigma_p]
///              + \beta J_\varphi^T[\Delta F - S_{dF} + K_2\sigma_F],\qquad S = \dot q - \dot q_r, \f]
/// \f[ U = Y_c\hat\Theta - K_d\,\mathrm{sig}^c(S) - Y_c\Theta^*\mathrm{sat}_\varepsilon(Y_c^T S)
///        + J_\varphi^{T+}[-\lambda_d + \eta\,\mathrm{sig}^d(S_{vF}) - \dot S_{dF} + K_2\tanh(\mu S_{qF})] \f]
/// with Y_c = Y(q, q̇, q̇_r, q̈_cont) and q̈_cont of §6.5, which contains the measured contact
/// force λ (the algebraic loop of §9.1: solved by IDA in continuous mode).
///
/// State layout (kNumStates = 5):
///
/// | index | symbol | unit |
/// |---|---|---|
/// | 0 | σ_p, σ̇_p = tanh(k_σ S_qp) (or sgn) | rad |
/// | 1 | σ_F, σ̇_F = tanh(k_σ S_qF) (or sgn) | N·m²·s |
/// | 2 | ΔF, its derivative λ − λ_d | N·m²·s |
/// | 3 | S_p(t0), latched (zero derivative) | rad/s |
/// | 4 | S_F(t0), latched (zero derivative) | N·m²·s |
///
/// Gains: Set C of docs/theory/arm-on-wall.md §8 by default (continuous closed loop); Set S (sampled at
/// 1 ms) is Set C with K_d = 100. Θ̂ = 1.1 Θ, Θ* = 0.1 |Θ| (the nominal reading, default) or
/// Θ̂ = 0, Θ* = 1.1 |Θ| (the literal reading). With the smooth σ̇ (tanh) the law is C¹ away
/// from S = 0 and may run inside the residual; sig^c has an unbounded slope at 0, which caps
/// the usable sampling period (§9.4).
///
/// **Regularized terminal powers** [choice, not in the paper]: inside |x| < δ the powers
/// sig^r(Δq_I), sig^c(S_i) and sig^d(S_vF) are replaced by the odd cubic that matches value and
/// slope at |x| = δ (docs/theory/arm-on-wall.md (36); §9.3 discusses the singular slope):
/// \f[ \mathrm{sig}^p_\delta(x) = \delta^p\big(\tfrac{3-p}{2}\,u - \tfrac{1-p}{2}\,u^3\big),\ u = x/\delta, \f]
/// C¹, monotone, with the finite slope (3 − p)/2 δ^{p−1} at 0. Terminal (finite-time) behaviour
/// is kept above δ; below it the loop is linear. Inside the DAE residual the exact powers make
/// IDA's Newton iteration fail for small changes of rtol once Δq_I has converged (the
/// continuous Set C run completed only at rtol = 1e-9 exactly, failing at 0.999e-9, 1.00001e-9,
/// 1e-8 and 1e-10); with δ = 1e-6 (rad, rad/s, N·m²·s) it runs at every rtol in 1e-7 … 1e-10
/// with the same errors (docs/arm-force-position.md). Set C uses δ = 1e-6; Set S (sampled,
/// where the exact law is fine and δ costs accuracy) uses δ = 0, the exact powers.
///
/// **Reference input.** The law does not own its reference: it follows a
/// `trajectories::ArmWallReference` (q_d, q̇_d, q̈_d, λ_d, …) handed to it as the last argument
/// at each sample (core/reference.hpp), e.g. from `trajectories::WallTrajectory` given to
/// `sim::ClosedLoop` / `sim::simulate`. Whether the partition of §5 stays regular along a
/// reference is a property of the pair: `check_partition(reference)` checks it over one period
/// (set-up code), `initial_state` at the start.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "daectl/core/controller.hpp"
#include "daectl/core/reference.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/models/planar_surface.hpp"
#include "daectl/trajectories/wall_trajectory.hpp"

namespace daectl::controllers {

/// The desired dynamic surfaces S_dp, S_dF of docs/theory/arm-on-wall.md §6.3.
enum class DesiredSurface {
  kExponential,  ///< O4: S_d = S(t0) e^{−κ (t − t0)} (default; the paper's simulation)
  kTerminal,     ///< O2: Ṡ_d = −b sig^a(S_d), zero from t_d = t0 + |S(t0)|^{1−a}/(b(1 − a)) on
};

enum class ParameterEstimate {
  kNominal,  ///< Θ̂ = 1.1 Θ, Θ* = 0.1 |Θ| (default)
  kLiteral,  ///< Θ̂ = 0, Θ* = 1.1 |Θ| (the robust term alone)
};

struct TsmForcePositionGains {
  Vector<double, 2> kd{350.0, 350.0};  ///< K_d [N·m/(rad/s)^c] [source: ParraVega2001 Table II]
  double k1 = 15.0;                    ///< [source, likely]
  double k2 = 5.0;                     ///< [choice]
  double alpha = 5.0;                  ///< [choice]
  double beta = 0.05;                  ///< [choice]
  double eta = 5.0;                    ///< [choice]
  double r = 11.0 / 13.0;              ///< position terminal exponent, (1/2, 1) [choice]
  double c = 13.0 / 15.0;              ///< exponent of sig^c(S), (1/2, 1) [choice]
  double d = 13.0 / 15.0;              ///< exponent of sig^d(S_vF), (1/2, 1) [choice]
  double kappa_p = 20.0;               ///< O4 decay of S_dp [1/s] [choice]
  double kappa_f = 20.0;               ///< O4 decay of S_dF [1/s] [choice]
  DesiredSurface desired_surface = DesiredSurface::kExponential;
  /// O2 exponent a ∈ (1/2, 1) [choice: 11/13, the odd/odd ratio of r].
  double terminal_exponent = 11.0 / 13.0;
  /// O2 rate b of S_dp [(rad/s)^{1−a}/s] [choice: 20, so t_d = 0.27 s on the task, where
  /// S_p(t0) = 0.30 rad/s; O4 with κ_p = 20 is at e^{−5.4} then. As a → 1, O2 → O4 with κ = b].
  double terminal_rate_p = 20.0;
  double terminal_rate_f = 20.0;  ///< O2 rate b of S_dF [(N·m²·s)^{1−a}/s] [choice]
  double epsilon = 0.1;                ///< sat widths ε_i (all seven) [choice]
  double mu = 20.0;                    ///< tanh_μ slope [choice]
  double sigma_slope = 1e3;            ///< k_σ of σ̇ = tanh(k_σ S_q); +inf: sgn [choice]
  int dependent_joint = 1;             ///< 0 shoulder, 1 elbow [choice]
  ParameterEstimate estimate = ParameterEstimate::kNominal;
  /// Widths δ of the regularized terminal powers (file comment); 0 = the exact power [choice].
  double smoothing_position = 1e-6;  ///< δ of sig^r(Δq_I) [rad]
  double smoothing_velocity = 1e-6;  ///< δ of sig^c(S_i) [rad/s]
  double smoothing_force = 1e-6;     ///< δ of sig^d(S_vF) [N·m²·s]

  /// Set S of §8: Set C with K_d = 100 for the sampled loop at Ts = 1 ms, exact powers (δ = 0).
  static TsmForcePositionGains sampled_set() {
    TsmForcePositionGains g;
    g.kd = Vector<double, 2>(100.0, 100.0);
    g.smoothing_position = 0.0;
    g.smoothing_velocity = 0.0;
    g.smoothing_force = 0.0;
    return g;
  }

  /// Throws std::invalid_argument("TsmForcePositionGains.<field> = <value>: must be …").
  void validate() const {
    require("TsmForcePositionGains.kd", kd, positive_finite);
    require("TsmForcePositionGains.k1", k1, positive_finite);
    require("TsmForcePositionGains.k2", k2, positive_finite);
    require("TsmForcePositionGains.alpha", alpha, positive_finite);
    require("TsmForcePositionGains.beta", beta, positive_finite);
    require("TsmForcePositionGains.eta", eta, positive_finite);
    require("TsmForcePositionGains.kappa_p", kappa_p, positive_finite);
    require("TsmForcePositionGains.kappa_f", kappa_f, positive_finite);
    require("TsmForcePositionGains.terminal_rate_p", terminal_rate_p, positive_finite);
    require("TsmForcePositionGains.terminal_rate_f", terminal_rate_f, positive_finite);
    require("TsmForcePositionGains.epsilon", epsilon, positive_finite);
    require("TsmForcePositionGains.mu", mu, positive_finite);
    require("TsmForcePositionGains.smoothing_position", smoothing_position, non_negative_finite);
    require("TsmForcePositionGains.smoothing_velocity", smoothing_velocity, non_negative_finite);
    require("TsmForcePositionGains.smoothing_force", smoothing_force, non_negative_finite);
    require("TsmForcePositionGains.sigma_slope", sigma_slope, [](double v) { return v > 0.0; },
            "positive (+inf selects sgn)");
    const Requirement exponent{[](double v) { return v > 0.5 && v < 1.0; }, "in (1/2, 1)"};
    require("TsmForcePositionGains.r", r, exponent);
    require("TsmForcePositionGains.c", c, exponent);
    require("TsmForcePositionGains.d", d, exponent);
    require("TsmForcePositionGains.terminal_exponent", terminal_exponent, exponent);
    require("TsmForcePositionGains.dependent_joint", dependent_joint, [](double j) { return j == 0.0 || j == 1.0; },
            "0 or 1");
  }
};

/// Intermediate quantities of one evaluation (for tests and logging).
struct TsmForcePositionTerms {
  ControlStatus status = ControlStatus::kOk;
  Vector<double, 2> q_basis = Vector<double, 2>::Zero();  ///< Q
  double s_p = 0, s_dp = 0, s_qp = 0, s_vp = 0;
  double s_f = 0, s_df = 0, s_qf = 0, s_vf = 0;
  double s_dp_dot = 0, s_df_dot = 0;  ///< Ṡ_dp, Ṡ_dF
  Vector<double, 2> qdot_r = Vector<double, 2>::Zero();
  Vector<double, 2> qddot_cont = Vector<double, 2>::Zero();
  Vector<double, 2> s = Vector<double, 2>::Zero();  ///< S = q̇ − q̇_r
  Vector<double, 2> u = Vector<double, 2>::Zero();
};

class TsmForcePosition {
 public:
  using Arm = models::PlanarArm<2, models::InclinedWall<double>, double>;
  static constexpr int kNumStates = 5;
  /// The law reads the contact force of the same instant (§9.1): the sampled loop solves
  /// λ_k = Λ(q_k, q̇_k, U(λ_k)) on the plant before holding U_k.
  static constexpr bool kFeedsThroughMultipliers = true;
  using State = Vector<double, 5>;
  using Measurement = PlantMeasurement<2, 1>;
  using Output = ControlOutput<2>;
  /// The reference sample the law follows (q_d, q̇_d, q̈_d, X_d, λ_d, …), its last argument.
  using Reference = trajectories::ArmWallReference;

  /// Largest accepted |Ω| = |J_φI/J_φD| on the reference [choice]: beyond it the dependent
  /// joint moves more than 100× the independent one and the partition is nearly singular
  /// (J_φD → 0). On the task |Ω| ≤ 0.61 with the elbow dependent and ≤ 6 with the shoulder.
  static constexpr double kMaxPartitionRatio = 100.0;

  /// `controller_model` supplies the geometry and the nominal Θ; `start_time` is t0 of the
  /// desired surfaces (§6.3). Throws std::invalid_argument on invalid gains.
  explicit TsmForcePosition(const Arm& controller_model, const TsmForcePositionGains& gains = {}, double start_time = 0.0)
      : model_(controller_model), gains_(gains), t0_(start_time) {
    gains_.validate();
    const Vector<double, 7> theta = model_.parameter_vector();
    if (gains_.estimate == ParameterEstimate::kNominal) {
      theta_hat_ = 1.1 * theta;
      theta_star_ = 0.1 * theta.cwiseAbs();
    } else {
      theta_hat_.setZero();
      theta_star_ = 1.1 * theta.cwiseAbs();
    }
  }

  /// Throws std::invalid_argument, naming the dependent joint and the time, if the partition of
  /// §5 is (nearly) singular somewhere on `reference` within [t0, t0 + span]: |Ω| =
  /// |J_φI/J_φD| at q_d above `kMaxPartitionRatio` (1001 points, both ends included), and
  /// std::domain_error with the generator's reason where the reference is unavailable.
  template <ReferenceGenerator<Reference> Generator>
  void check_partition(const Generator& reference, double span) const {
    constexpr int kPoints = 1000;
    for (int k = 0; k <= kPoints; ++k) {
      const double t = t0_ + span * k / kPoints;
      Reference ref;
      const KinematicStatus status = evaluate_reference(reference, t, ref);
      if (status != KinematicStatus::kOk) {
        throw std::domain_error("reference unavailable at t = " + format_number(t) +
                                " s: " + describe_reference_failure(reference, t, status));
      }
      require_regular_partition(t, ref);
    }
  }

  /// The same over one period of a `WallTrajectory` (only t0 for a path at rest).
  void check_partition(const trajectories::WallTrajectory& reference) const {
    check_partition(reference, std::isfinite(reference.period()) ? reference.period() : 0.0);
  }

  /// σ = 0, ΔF = 0 and the latched S_p(t0) of the reference sample ref, S_F(t0) = 0. Throws
  /// std::domain_error for a non-finite sample and std::invalid_argument if the partition is
  /// (nearly) singular at q_d(t0) (`check_partition`).
  [[nodiscard]] State initial_state(double t0, const Measurement& y, const Reference& ref) const {
    if (!is_finite_reference(ref)) {
      throw std::domain_error("TsmForcePosition::initial_state at t = " + format_number(t0) +
                              " s: non-finite reference q_d = " + format_vector(ref.position) + " rad");
    }
    require_regular_partition(t0, ref);
    State x = State::Zero();
    const int i = independent();
    const double dq = y.q(i) - ref.position(i);
    const double ddq = y.v(i) - ref.velocity(i);
    x(3) = ddq + gains_.alpha * smooth_sig(dq, gains_.r, gains_.smoothing_position);  // = S_p(t0)
    return x;
  }

  /// All terms of the law at (t, y, x) for the reference sample ref.
  [[nodiscard]] TsmForcePositionTerms terms(double t, const Measurement& y, const State& x,
                                            const Reference& ref) const noexcept {
    TsmForcePositionTerms e;
    if (!std::isfinite(t) || !y.q.allFinite() || !y.v.allFinite() || !y.lambda.allFinite() || !x.allFinite()) {
      e.status = ControlStatus::kNotFinite;
      return e;
    }
    if (!is_finite_reference(ref)) {
      e.status = ControlStatus::kReferenceUnavailable;
      return e;
    }
    const TsmForcePositionGains& g = gains_;
    const int D = g.dependent_joint, I = independent();
    const Vector<double, 2>& q = y.q;
    const Vector<double, 2>& dq = y.v;
    const double lambda = y.lambda(0);

    // Partition (§5): J_φ, J̇_φ = (J_x q̇)ᵀ φ_XX J_x + φ_X J̇_x, Ω, Q, Q̇, J_φ^{T+}.
    const Matrix<double, 2, 2> jx = model_.end_effector_jacobian(q);
    const Matrix<double, 2, 2> jxd = model_.end_effector_jacobian_derivative(q, dq);
    const Vector<double, 2> x_ee = model_.forward_kinematics(q);
    const Matrix<double, 1, 2> grad = model_.surface().gradient(x_ee);
    const Matrix<double, 2, 2> hess = model_.surface().hessian(x_ee);
    const Matrix<double, 1, 2> jphi = grad * jx;
    const Matrix<double, 1, 2> jphi_dot = (jx * dq).transpose() * hess * jx + grad * jxd;
    if (!(std::abs(jphi(D)) > 1e-9)) {
      e.status = ControlStatus::kSingularConfiguration;
      return e;
    }
    const double omega = -jphi(I) / jphi(D);
    const double omega_dot = -(jphi_dot(I) * jphi(D) - jphi(I) * jphi_dot(D)) / (jphi(D) * jphi(D));
    Vector<double, 2> qb, qb_dot;
    qb(D) = omega;
    qb(I) = 1.0;
    qb_dot(D) = omega_dot;
    qb_dot(I) = 0.0;
    e.q_basis = qb;
    const Vector<double, 2> jphi_t = jphi.transpose();
    const Vector<double, 2> jphi_pinv_t = jphi_t / jphi.squaredNorm();

    // Errors and surfaces (§6.2–§6.3).
    const double err = q(I) - ref.position(I);
    const double derr = dq(I) - ref.velocity(I);
    const double sig_r = smooth_sig(err, g.r, g.smoothing_position);
    const double sigma_p = x(0), sigma_f = x(1), delta_f = x(2);
    e.s_p = derr + g.alpha * sig_r;
    desired_surface(t, x(3), g.kappa_p, g.terminal_rate_p, e.s_dp, e.s_dp_dot);
    const double s_dp_dot = e.s_dp_dot;
    e.s_qp = e.s_p - e.s_dp;
    e.s_vp = e.s_qp + g.k1 * sigma_p;
    e.s_f = delta_f;
    desired_surface(t, x(4), g.kappa_f, g.terminal_rate_f, e.s_df, e.s_df_dot);
    const double s_df_dot = e.s_df_dot;
    e.s_qf = e.s_f - e.s_df;
    e.s_vf = e.s_qf + g.k2 * sigma_f;

    // Nominal reference (§6.4) and the continuous part of its derivative (§6.5).
    const double inner_p = ref.velocity(I) - g.alpha * sig_r + e.s_dp - g.k1 * sigma_p;
    const double inner_f = delta_f - e.s_df + g.k2 * sigma_f;
    e.qdot_r = qb * inner_p + g.beta * jphi_t * inner_f;
    e.s = dq - e.qdot_r;
    // d/dt sig^r(Δq) = r |Δq|^(r−1) Δq̇ (|Δq| floored at 1e-12 for the exact power, §9.3).
    const double dsig_r = smooth_sig_slope(err, g.r, g.smoothing_position) * derr;
    const double tanh_qp = std::tanh(g.mu * e.s_qp);
    const double tanh_qf = std::tanh(g.mu * e.s_qf);
    e.qddot_cont = qb_dot * inner_p + qb * (ref.acceleration(I) - g.alpha * dsig_r + s_dp_dot - g.k1 * tanh_qp) +
                   g.beta * jphi_dot.transpose() * inner_f +
                   g.beta * jphi_t * ((lambda - ref.force) - s_df_dot + g.k2 * tanh_qf);

    // Control (§6.6).
    const Matrix<double, 2, 7> yc = model_.regressor(q, dq, e.qdot_r, e.qddot_cont);
    const Vector<double, 7> ys = yc.transpose() * e.s;
    Vector<double, 7> sat;
    for (int k = 0; k < 7; ++k) sat(k) = ys(k) / (std::abs(ys(k)) + g.epsilon);
    Vector<double, 2> sig_c;
    for (int k = 0; k < 2; ++k) sig_c(k) = g.kd(k) * smooth_sig(e.s(k), g.c, g.smoothing_velocity);
    e.u = yc * theta_hat_ - sig_c - yc * theta_star_.cwiseProduct(sat) +
          jphi_pinv_t * (-ref.force + g.eta * smooth_sig(e.s_vf, g.d, g.smoothing_force) - s_df_dot + g.k2 * tanh_qf);
    if (!e.u.allFinite()) {
      e.u.setZero();
      e.status = ControlStatus::kNotFinite;
    }
    return e;
  }

  [[nodiscard]] Output compute(double t, const Measurement& y, const State& x, const Reference& ref) const noexcept {
    const TsmForcePositionTerms e = terms(t, y, x, ref);
    return Output::from(e.status, e.u);
  }

  /// σ̇_p, σ̇_F, ΔF' = λ − λ_d, and zero for the latched values.
  [[nodiscard]] State state_derivative(double t, const Measurement& y, const State& x,
                                       const Reference& ref) const noexcept {
    return rates(terms(t, y, x, ref), y, ref);
  }

  /// compute() and state_derivative() from one evaluation of the law.
  [[nodiscard]] ControlAndRate<2, kNumStates> compute_and_state_derivative(double t, const Measurement& y,
                                                                           const State& x,
                                                                           const Reference& ref) const noexcept {
    const TsmForcePositionTerms e = terms(t, y, x, ref);
    return {Output::from(e.status, e.u), rates(e, y, ref)};
  }

  /// Sampled update over [t, t + Ts] with forward Euler (the integrands held at t); the terms'
  /// status (x unchanged) if they fail, kNotFinite for a non-finite rate or Ts.
  ControlStatus advance_state(double t, double ts, const Measurement& y, State& x,
                              const Reference& ref) const noexcept {
    const TsmForcePositionTerms e = terms(t, y, x, ref);
    if (e.status != ControlStatus::kOk) return e.status;
    const State dx = rates(e, y, ref);
    if (!dx.allFinite() || !(std::isfinite(ts) && ts >= 0.0)) return ControlStatus::kNotFinite;
    x += ts * dx;
    return ControlStatus::kOk;
  }

  /// Why `compute` failed at (t, y, ref), for the simulator's error message (may allocate).
  [[nodiscard]] std::string describe_failure(double /*t*/, const Measurement& y, const State& /*x*/,
                                             const Reference& ref) const {
    std::string text = "at q = " + format_vector(y.q) + " rad, lambda = " + format_number(y.lambda(0));
    if (!is_finite_reference(ref)) text += ", non-finite reference q_d = " + format_vector(ref.position) + " rad";
    return text;
  }

  [[nodiscard]] const TsmForcePositionGains& gains() const noexcept { return gains_; }
  [[nodiscard]] const Arm& model() const noexcept { return model_; }

 private:
  [[nodiscard]] int independent() const noexcept { return 1 - gains_.dependent_joint; }

  static bool is_finite_reference(const Reference& r) noexcept {
    return r.position.allFinite() && r.velocity.allFinite() && r.acceleration.allFinite() && std::isfinite(r.force) &&
           std::isfinite(r.force_rate);
  }

  /// |Ω| = |J_φI/J_φD| at q_d(t) at most kMaxPartitionRatio, else std::invalid_argument.
  void require_regular_partition(double t, const Reference& ref) const {
    const int D = gains_.dependent_joint, I = independent();
    const Matrix<double, 1, 2> jphi = model_.constraint_jacobian(ref.position);
    if (std::abs(jphi(I)) <= kMaxPartitionRatio * std::abs(jphi(D))) return;
    std::ostringstream os;
    os.precision(10);
    os << "TsmForcePositionGains.dependent_joint = " << D << ": the partition is singular on the reference at t = " << t
       << " s: J_phi(q_d) = " << format_vector(jphi) << " m/rad, |Omega| = |J_phi" << I << "/J_phi" << D << "| = "
       << std::abs(jphi(I) / jphi(D)) << " above " << kMaxPartitionRatio
       << " (choose the joint with the larger |dphi/dq_j| as dependent, docs/theory/arm-on-wall.md §5)";
    throw std::invalid_argument(os.str());
  }

  [[nodiscard]] State rates(const TsmForcePositionTerms& e, const Measurement& y, const Reference& ref) const noexcept {
    State dx = State::Zero();
    if (e.status != ControlStatus::kOk && e.status != ControlStatus::kNotFinite) return dx;
    dx(0) = sigma_rate(e.s_qp);
    dx(1) = sigma_rate(e.s_qf);
    dx(2) = y.lambda(0) - ref.force;
    return dx;
  }
  static double sig(double x, double p) noexcept { return std::copysign(std::pow(std::abs(x), p), x); }

 public:
  /// sig^p_δ(x): sig^p(x) for |x| ≥ δ, the matching odd cubic inside (file comment); δ = 0: sig^p.
  [[nodiscard]] static double smooth_sig(double x, double p, double delta) noexcept {
    if (!(std::abs(x) < delta)) return sig(x, p);
    const double u = x / delta;
    return std::pow(delta, p) * (0.5 * (3.0 - p) * u - 0.5 * (1.0 - p) * u * u * u);
  }
  /// d sig^p_δ/dx; for δ = 0, p |x|^{p−1} with |x| floored at 1e-12.
  [[nodiscard]] static double smooth_sig_slope(double x, double p, double delta) noexcept {
    if (!(std::abs(x) < delta)) return p * std::pow(std::max(std::abs(x), 1e-12), p - 1.0);
    const double u = x / delta;
    return std::pow(delta, p - 1.0) * (0.5 * (3.0 - p) - 1.5 * (1.0 - p) * u * u);
  }

 private:

  /// S_d(t) and Ṡ_d(t) from the latched S(t0) = s0 (§6.3): O4 with decay κ, or O2 with rate b.
  void desired_surface(double t, double s0, double kappa, double b, double& s_d, double& s_d_dot) const noexcept {
    const double tau = t - t0_;
    if (gains_.desired_surface == DesiredSurface::kExponential) {
      s_d = s0 * std::exp(-kappa * tau);
      s_d_dot = -kappa * s_d;
      return;
    }
    const double a = gains_.terminal_exponent;
    const double base = std::pow(std::abs(s0), 1.0 - a) - b * (1.0 - a) * tau;  // |S_d|^{1−a}
    if (base > 0.0) {
      s_d = std::copysign(std::pow(base, 1.0 / (1.0 - a)), s0);
      s_d_dot = -b * sig(s_d, a);
    } else {
      s_d = 0.0;  // t ≥ t_d (and S0 = 0)
      s_d_dot = 0.0;
    }
  }
  [[nodiscard]] double sigma_rate(double s) const noexcept {
    if (std::isinf(gains_.sigma_slope)) return s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0);
    return std::tanh(gains_.sigma_slope * s);
  }

  Arm model_;
  TsmForcePositionGains gains_;
  double t0_;
  Vector<double, 7> theta_hat_ = Vector<double, 7>::Zero();
  Vector<double, 7> theta_star_ = Vector<double, 7>::Zero();
};

}  // namespace daectl::controllers
