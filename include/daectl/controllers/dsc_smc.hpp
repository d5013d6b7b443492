#pragma once
/// \file
/// Dynamic-surface sliding-mode controller (DSC-SMC) for the Delta robot (docs/theory/delta-robot.md §11, §13:
/// law (36)–(41), stability sketch (42), sampled filter (43)).
///
/// Strict-feedback form (§11): ẋ1 = x2, ẋ2 = −M̄⁻¹(C̄x2 + ḡ) + M̄⁻¹u + b, |b_i| ≤ β_i.
///
/// Step 1 (first dynamic surface and first-order filter):
/// \f[
///   z_1 = x_1 - x_{ref},\qquad \alpha_1 = \dot x_{ref} - c_1 z_1,\qquad
///   T\dot x_{2d} + x_{2d} = \alpha_1,\quad x_{2d}(t_0) = \alpha_1(t_0),
/// \f]
/// \f[ z_2 = x_2 - x_{2d},\qquad y_2 = x_{2d} - \alpha_1,\qquad \dot x_{2d} = (\alpha_1 - x_{2d})/T . \f]
/// Step 2 (sliding surface, Young-inequality robust term):
/// \f[
///   \sigma = \lambda_1 z_1 + z_2,\qquad \rho(\sigma) = \tfrac{1}{2\varepsilon}\,\mathrm{diag}(\beta_i^2)\,\sigma,
/// \f]
/// \f[
///   u = \bar M\left(\dot x_{2d} - \lambda_1(x_2 - \dot x_{ref}) - c_2\sigma - \rho(\sigma)\right)
///       + \bar C x_2 + \bar g,
/// \f]
/// which gives σ̇ = −c2σ − ρ(σ) + b on the controller's model. Optional variant [choice, not
/// in DeltaReport]: `boundary_layer_sign = true` replaces ρ(σ) by β_i sat(σ_i/φ). That variant is
/// not smooth; run it sampled, not inside the DAE residual (docs/theory/ggl-sampled-loop.md §5.3).
/// Optional saturation |u_i| ≤ `torque_limit` (also a kink: with a finite limit run sampled).
/// In continuous mode `compute` and `state_derivative` each evaluate the reference once.
///
/// Stability (§13, sketch): with V = ½|z1|² + ½|σ|² + ½|y2|², ż1 = −(c1+λ1)z1 + σ + y2,
/// ẏ2 = −y2/T − α̇1 and |α̇1| ≤ N,
/// V̇ ≤ −z1ᵀ(c1+λ1−I)z1 − σᵀ(c2−½I)σ − (1/T − ½ − N²/(2δ))|y2|² + 3ε/2 + δ/2:
/// uniformly ultimately bounded errors (not finite-time convergence), bound shrinking with ε
/// and T. On the nominal model (b = 0) σ decays exactly as σ_i(t) = σ_i(0) exp(−k_i t),
/// k_i = c2_i + β_i²/(2ε), and the quasi-static filter lag gives z1 ≈ −T ẍ_ref/(c1+λ1).
///
/// **Sampled (ZOH) rule of thumb (§13)**: Ts · max_i(c2_i + β_i²/(2ε)) ≲ 1 and T ≳ 5 Ts
/// (see `sampled_gain_margin`, `sampled_rule_satisfied`). Defaults at Ts = 1 ms: 0.30 and
/// T/Ts = 5. Counter-example from §13: B = (10,10,10), ε = 0.01 gives 5000 s⁻¹ and diverges
/// at Ts = 1 ms.
///
/// State layout (kNumStates = 3):
///
/// | index | symbol | unit |
/// |---|---|---|
/// | 0..2 | x_2d (filtered virtual control α1, joints 1..3) | rad/s |
///
/// Sampled mode: `advance_state(t, Ts, y, x, r)` advances the filter exactly over one sample with
/// α1 = α1(t, y) held: x_2d ← α1 + (x_2d − α1) exp(−Ts/T). Continuous mode:
/// `state_derivative` = (α1 − x_2d)/T.
///
/// | gain | default | unit | source |
/// |---|---|---|---|
/// | c1 | diag(18.9, 9.65, 8.65) | 1/s | [choice] same as backstepping (§14) |
/// | c2 | diag(50.8, 26.5, 24.5) | 1/s | [choice] same as backstepping (§14) |
/// | lambda1 | diag(10, 10, 10) | 1/s | [choice] §14 |
/// | filter_time_constant T | 0.005 | s | [choice] §14 |
/// | disturbance_bound B | (5, 5, 5) | rad/s² | [choice] §14 |
/// | epsilon ε | 0.05 | rad²/s⁴ (Young's constant) | [choice] §14 |
/// | torque_limit | +∞ (off) | N·m | [choice] §14 |
/// | boundary_layer_width φ | 0.05 (used only if boundary_layer_sign) | rad/s | [choice] |
///
/// Reference: a `trajectories::JointReference` sample r input at each call (core/reference.hpp).
/// Measurement used: θ = y.q.head<3>(), θ̇ = y.v.head<3>() only. Failures are reported as in
/// `Backstepping` (zero u and kNotFinite / kReferenceUnavailable / kSingularConfiguration).

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "daectl/controllers/detail/delta_law_support.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/models/delta_dynamics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"

namespace daectl::controllers {

/// DSC-SMC gains (docs/theory/delta-robot.md §14; all [choice]).
struct DscSmcGains {
  Vector3d c1{18.9, 9.65, 8.65};            ///< first-surface gain [1/s]
  Vector3d c2{50.8, 26.5, 24.5};            ///< sliding-surface gain [1/s]
  Vector3d lambda1{10.0, 10.0, 10.0};       ///< sliding-surface slope [1/s]
  double filter_time_constant = 0.005;      ///< T [s]
  Vector3d disturbance_bound{5.0, 5.0, 5.0};  ///< B = (β1, β2, β3) [rad/s²]
  double epsilon = 0.05;                    ///< ε of Young's inequality
  double torque_limit = std::numeric_limits<double>::infinity();  ///< |u_i| ≤ limit [N·m]
  bool boundary_layer_sign = false;         ///< use β_i sat(σ_i/φ) instead of β_i²σ_i/(2ε)
  double boundary_layer_width = 0.05;       ///< φ [rad/s]

  /// Throws std::invalid_argument, e.g. "DscSmcGains.lambda1[2] = -1: must be positive and finite".
  /// boundary_layer_width is checked even when the variant is off.
  void validate() const {
    require("DscSmcGains.c1", c1, positive_finite);
    require("DscSmcGains.c2", c2, positive_finite);
    require("DscSmcGains.lambda1", lambda1, positive_finite);
    require("DscSmcGains.filter_time_constant", filter_time_constant, positive_finite);
    require("DscSmcGains.disturbance_bound", disturbance_bound, positive_finite);
    require("DscSmcGains.epsilon", epsilon, positive_finite);
    require("DscSmcGains.torque_limit", torque_limit, detail::is_torque_limit, "positive (+inf disables saturation)");
    require("DscSmcGains.boundary_layer_width", boundary_layer_width, positive_finite);
  }

  /// Per-joint robust gain near σ = 0: β_i²/(2ε), or β_i/φ for the boundary-layer variant [1/s].
  [[nodiscard]] Vector3d robust_gain() const noexcept {
    if (boundary_layer_sign) return disturbance_bound / boundary_layer_width;
    return disturbance_bound.cwiseProduct(disturbance_bound) / (2.0 * epsilon);
  }
};

/// Intermediate quantities of the DSC-SMC law at one instant (for tests and logging).
struct DscSmcTerms {
  ControlStatus status = ControlStatus::kOk;
  Vector3d z1 = Vector3d::Zero();        ///< θ − θ_d [rad]
  Vector3d alpha1 = Vector3d::Zero();    ///< ẋ_ref − c1 z1 [rad/s]
  Vector3d z2 = Vector3d::Zero();        ///< θ̇ − x_2d [rad/s]
  Vector3d filter_error = Vector3d::Zero();  ///< y2 = x_2d − α1 [rad/s]
  Vector3d dx2d = Vector3d::Zero();      ///< ẋ_2d = (α1 − x_2d)/T [rad/s²]
  Vector3d sigma = Vector3d::Zero();     ///< λ1 z1 + z2 [rad/s]
  Vector3d robust = Vector3d::Zero();    ///< ρ(σ) [rad/s²]
  Vector3d u_unsaturated = Vector3d::Zero();  ///< [N·m]
  Vector3d u = Vector3d::Zero();              ///< after saturation [N·m]
};

class DscSmc {
 public:
  static constexpr int kNumStates = 3;
  using State = Vector<double, 3>;
  using Reference = trajectories::JointReference;
  using Measurement = PlantMeasurement<models::DeltaRobotd::kNumCoordinates, models::DeltaRobotd::kNumConstraints>;
  using Output = ControlOutput<models::DeltaRobotd::kNumInputs>;

  /// Throws std::invalid_argument if the gains are invalid.
  explicit DscSmc(const models::DeltaRobotd& controller_model, const DscSmcGains& gains = {})
      : model_(controller_model), gains_(gains) {
    gains_.validate();
  }

  /// x_2d(t0) = α1(t0) (no initial filter error). Throws std::domain_error if the measurement
  /// or the reference sample is not finite.
  [[nodiscard]] State initial_state(double t0, const Measurement& y, const Reference& r) const {
    Vector3d alpha1;
    const ControlStatus s = virtual_control(t0, y, r, alpha1);
    if (s != ControlStatus::kOk) {
      std::ostringstream os;
      os << "DscSmc::initial_state at t = " << t0 << " s: " << to_string(s);
      throw std::domain_error(os.str());
    }
    return alpha1;
  }

  /// All terms of the law at (t, y, x) for the reference sample r.
  [[nodiscard]] DscSmcTerms terms(double t, const Measurement& y, const State& x2d, const Reference& r) const noexcept {
    DscSmcTerms out;
    const Vector3d theta = y.q.template head<3>();
    const Vector3d dtheta = y.v.template head<3>();
    if (!std::isfinite(t) || !theta.allFinite() || !dtheta.allFinite() || !x2d.allFinite()) {
      out.status = ControlStatus::kNotFinite;
      return out;
    }
    if (!detail::is_finite_reference(r)) {
      out.status = ControlStatus::kReferenceUnavailable;
      return out;
    }
    out.z1 = theta - r.position;
    out.alpha1 = r.velocity - gains_.c1.cwiseProduct(out.z1);
    out.z2 = dtheta - x2d;
    out.filter_error = x2d - out.alpha1;
    out.dx2d = -out.filter_error / gains_.filter_time_constant;
    out.sigma = gains_.lambda1.cwiseProduct(out.z1) + out.z2;
    if (gains_.boundary_layer_sign) {
      for (int i = 0; i < 3; ++i) {
        out.robust[i] =
            gains_.disturbance_bound[i] * std::clamp(out.sigma[i] / gains_.boundary_layer_width, -1.0, 1.0);
      }
    } else {
      out.robust = gains_.disturbance_bound.cwiseProduct(gains_.disturbance_bound).cwiseProduct(out.sigma) /
                   (2.0 * gains_.epsilon);
    }

    const models::DeltaReducedDynamics<double> rd = models::reduced_dynamics(model_, theta, dtheta);
    if (rd.status != KinematicStatus::kOk) {
      out.status = detail::to_reduced_status(rd.status);
      return out;
    }
    const Vector3d v = out.dx2d - gains_.lambda1.cwiseProduct(dtheta - r.velocity) -
                       gains_.c2.cwiseProduct(out.sigma) - out.robust;
    out.status = detail::computed_torque(rd, v, dtheta, gains_.torque_limit, out.u_unsaturated, out.u);
    return out;
  }

  /// u per §13; zero u and a non-kOk status on failure. noexcept, allocation-free.
  [[nodiscard]] Output compute(double t, const Measurement& y, const State& x, const Reference& r) const noexcept {
    const DscSmcTerms e = terms(t, y, x, r);
    return Output::from(e.status, e.u);
  }

  /// Exact filter advance over [t, t+Ts] with α1 = α1(t, y) held:
  /// x ← α1 + (x − α1) exp(−Ts/T). On failure x is left unchanged and the status returned.
  ControlStatus advance_state(double t, double Ts, const Measurement& y, State& x, const Reference& r) const noexcept {
    Vector3d alpha1;
    const ControlStatus s = virtual_control(t, y, r, alpha1);
    if (s != ControlStatus::kOk) return s;
    if (!std::isfinite(Ts) || Ts < 0.0 || !x.allFinite()) return ControlStatus::kNotFinite;
    const double decay = std::exp(-Ts / gains_.filter_time_constant);
    x = alpha1 + (x - alpha1) * decay;
    return ControlStatus::kOk;
  }

  /// Continuous mode: ẋ_2d = (α1 − x_2d)/T; zero if α1 is unavailable (status via `compute`).
  [[nodiscard]] State state_derivative(double t, const Measurement& y, const State& x,
                                       const Reference& r) const noexcept {
    Vector3d alpha1;
    if (virtual_control(t, y, r, alpha1) != ControlStatus::kOk || !x.allFinite()) return State::Zero();
    return (alpha1 - x) / gains_.filter_time_constant;
  }

  /// Ts · max_i(c2_i + k_i) with k_i the robust gain (β_i²/(2ε), or β_i/φ); keep ≲ 1 (§13).
  [[nodiscard]] double sampled_gain_margin(double Ts) const noexcept {
    return Ts * (gains_.c2 + gains_.robust_gain()).maxCoeff();
  }

  /// The §13 rule of thumb: sampled_gain_margin(Ts) ≤ 1 and T ≥ 5 Ts.
  [[nodiscard]] bool sampled_rule_satisfied(double Ts) const noexcept {
    return sampled_gain_margin(Ts) <= 1.0 && gains_.filter_time_constant >= 5.0 * Ts * (1.0 - 1e-12);
  }

  [[nodiscard]] const DscSmcGains& gains() const noexcept { return gains_; }
  [[nodiscard]] const models::DeltaRobotd& model() const noexcept { return model_; }
  /// Why `compute` failed at (t, y, r), for the simulator's error message (not noexcept, may allocate).
  [[nodiscard]] std::string describe_failure(double t, const Measurement& y, const State& /*x*/,
                                             const Reference& r) const {
    return detail::describe_delta_failure(model_, t, y.q.template head<3>(), y.v.template head<3>(), r);
  }

 private:
  /// α1 = ẋ_ref − c1 (θ − θ_d) at (t, y).
  ControlStatus virtual_control(double t, const Measurement& y, const Reference& r, Vector3d& alpha1) const noexcept {
    const Vector3d theta = y.q.template head<3>();
    if (!std::isfinite(t) || !theta.allFinite()) return ControlStatus::kNotFinite;
    if (!detail::is_finite_reference(r)) return ControlStatus::kReferenceUnavailable;
    alpha1 = r.velocity - gains_.c1.cwiseProduct(theta - r.position);
    return ControlStatus::kOk;
  }

  models::DeltaRobotd model_;
  DscSmcGains gains_;
};

}  // namespace daectl::controllers
