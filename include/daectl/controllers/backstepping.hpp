#pragma once
/// \file
/// Backstepping joint-space tracking controller for the Delta robot (docs/theory/delta-robot.md §11–§12:
/// law (32)–(34), Lyapunov argument (35)).
///
/// Strict-feedback form (§11), x1 = θ, x2 = θ̇:
/// \f[
///   \dot x_1 = x_2,\qquad \dot x_2 = -\bar M^{-1}(\bar C x_2 + \bar g) + \bar M^{-1} u + b .
/// \f]
/// Law (§12), with the joint reference x_ref = θ_d(t), ẋ_ref, ẍ_ref: a
/// `trajectories::JointReference` input at each sample (core/reference.hpp), e.g. from
/// `DeltaJointReference` — the law does not own its reference:
/// \f[
///   z_1 = x_1 - x_{ref},\quad \alpha_1 = \dot x_{ref} - c_1 z_1,\quad z_2 = x_2 - \alpha_1,\quad
///   \dot\alpha_1 = \ddot x_{ref} - c_1(x_2 - \dot x_{ref}),
/// \f]
/// \f[
///   u = \bar M(\theta)\,(\dot\alpha_1 - z_1 - c_2 z_2) + \bar C(\theta,\dot\theta)\,x_2 + \bar g(\theta),
/// \f]
/// optionally saturated componentwise to |u_i| ≤ `torque_limit`. M̄, C̄, ḡ are the reduced
/// model (§8) of the *controller's* model, which may differ from the plant (§17).
///
/// Lyapunov function V = ½ z1ᵀz1 + ½ z2ᵀz2. On the nominal model (b = 0, no saturation)
/// \f[ \dot V = -z_1^T c_1 z_1 - z_2^T c_2 z_2 \le -2\min_i(c_{1,i}, c_{2,i})\,V, \f]
/// so the error decays exponentially: |z(t)| ≤ |z(0)| exp(−min(c1, c2) t). The per-joint
/// closed loop is linear, ż1 = −c1 z1 + z2, ż2 = −z1 − c2 z2. With b ≠ 0 there is no robust
/// term (§14: ≈4e-2 rad under +20 % mismatch plus the sinusoidal disturbance).
///
/// Measurement used: θ = y.q.head<3>(), θ̇ = y.v.head<3>() only (encoders); the platform
/// pose is recomputed by forward kinematics inside `reduced_dynamics`. λ is ignored.
///
/// State layout: none (kNumStates = 0). Output u [N·m], the three motor torques.
///
/// | gain | default | unit | source |
/// |---|---|---|---|
/// | c1 | diag(18.9, 9.65, 8.65) | 1/s | DeltaReport §3 (docs/theory/delta-robot.md §14) |
/// | c2 | diag(50.8, 26.5, 24.5) | 1/s | DeltaReport §3 (docs/theory/delta-robot.md §14) |
/// | torque_limit | +∞ (off) | N·m | [choice] §14 |
///
/// Stability: c1, c2 > 0 (diagonal, so symmetric positive definite). Sampled at Ts, keep
/// Ts·max(c1, c2) ≪ 1 (defaults: 0.05 at Ts = 1 ms). The law is smooth and may run in
/// continuous mode, except with a finite `torque_limit` (a kink): then run it sampled.
///
/// Reference behaviour (docs/theory/delta-robot.md §14, figure-eight, 1 ms ZOH, reduced model): error
/// < 1e-2 rad after ≈0.3–0.5 s, residual ≈1e-4 rad; ≈4e-2 rad under +20 % mismatch plus the
/// sinusoidal disturbance.
///
/// Failures are reported, never thrown, from `compute`: kNotFinite (non-finite measurement or
/// control), kReferenceUnavailable (a non-finite reference sample), kSingularConfiguration
/// (FK of the measured θ fails or J is singular). The returned u is then zero; the caller
/// decides what to hold. An unreachable reference never gets here: its generator fails and the
/// simulator stops with the generator's reason.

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


/// Backstepping gains (docs/theory/delta-robot.md §14, DeltaReport §3).
struct BacksteppingGains {
  Vector3d c1{18.9, 9.65, 8.65};  ///< first-surface gain [1/s]
  Vector3d c2{50.8, 26.5, 24.5};  ///< second-surface gain [1/s]
  double torque_limit = std::numeric_limits<double>::infinity();  ///< |u_i| ≤ limit [N·m]

  /// Throws std::invalid_argument naming the field, the index and the value.
  void validate() const {
    require("BacksteppingGains.c1", c1, positive_finite);
    require("BacksteppingGains.c2", c2, positive_finite);
    require("BacksteppingGains.torque_limit", torque_limit, detail::is_torque_limit,
            "positive (+inf disables saturation)");
  }
};

/// Intermediate quantities of the backstepping law at one instant (for tests and logging).
struct BacksteppingTerms {
  ControlStatus status = ControlStatus::kOk;
  Vector3d z1 = Vector3d::Zero();      ///< θ − θ_d [rad]
  Vector3d alpha1 = Vector3d::Zero();  ///< virtual control [rad/s]
  Vector3d z2 = Vector3d::Zero();      ///< θ̇ − α1 [rad/s]
  Vector3d dalpha1 = Vector3d::Zero(); ///< α̇1 [rad/s²]
  double lyapunov = 0.0;               ///< V = ½|z1|² + ½|z2|²
  double lyapunov_rate = 0.0;          ///< nominal V̇ = −z1ᵀc1z1 − z2ᵀc2z2
  Vector3d u_unsaturated = Vector3d::Zero();  ///< [N·m]
  Vector3d u = Vector3d::Zero();              ///< after saturation [N·m]
};

class Backstepping {
 public:
  static constexpr int kNumStates = 0;
  using State = Vector<double, 0>;
  using Reference = trajectories::JointReference;
  using Measurement = PlantMeasurement<models::DeltaRobotd::kNumCoordinates, models::DeltaRobotd::kNumConstraints>;
  using Output = ControlOutput<models::DeltaRobotd::kNumInputs>;

  /// Throws std::invalid_argument if the gains are invalid.
  explicit Backstepping(const models::DeltaRobotd& controller_model, const BacksteppingGains& gains = {})
      : model_(controller_model), gains_(gains) {
    gains_.validate();
  }

  [[nodiscard]] State initial_state(double /*t0*/, const Measurement& /*y*/, const Reference& /*r*/) const {
    return State{};
  }

  /// All terms of the law at (t, y) for the reference sample r.
  [[nodiscard]] BacksteppingTerms terms(double t, const Measurement& y, const Reference& r) const noexcept {
    BacksteppingTerms out;
    const Vector3d theta = y.q.template head<3>();
    const Vector3d dtheta = y.v.template head<3>();
    if (!std::isfinite(t) || !theta.allFinite() || !dtheta.allFinite()) {
      out.status = ControlStatus::kNotFinite;
      return out;
    }
    if (!detail::is_finite_reference(r)) {
      out.status = ControlStatus::kReferenceUnavailable;
      return out;
    }
    out.z1 = theta - r.position;
    out.alpha1 = r.velocity - gains_.c1.cwiseProduct(out.z1);
    out.z2 = dtheta - out.alpha1;
    out.dalpha1 = r.acceleration - gains_.c1.cwiseProduct(dtheta - r.velocity);
    out.lyapunov = 0.5 * (out.z1.squaredNorm() + out.z2.squaredNorm());
    out.lyapunov_rate = -out.z1.dot(gains_.c1.cwiseProduct(out.z1)) - out.z2.dot(gains_.c2.cwiseProduct(out.z2));

    const models::DeltaReducedDynamics<double> rd = models::reduced_dynamics(model_, theta, dtheta);
    if (rd.status != KinematicStatus::kOk) {
      out.status = detail::to_reduced_status(rd.status);
      return out;
    }
    const Vector3d v = out.dalpha1 - out.z1 - gains_.c2.cwiseProduct(out.z2);
    out.status = detail::computed_torque(rd, v, dtheta, gains_.torque_limit, out.u_unsaturated, out.u);
    return out;
  }

  /// u per §12; zero u and a non-kOk status on failure. noexcept, allocation-free.
  [[nodiscard]] Output compute(double t, const Measurement& y, const State& /*x*/, const Reference& r) const noexcept {
    const BacksteppingTerms e = terms(t, y, r);
    return Output::from(e.status, e.u);
  }

  /// No state to advance: always kOk.
  ControlStatus advance_state(double /*t*/, double /*Ts*/, const Measurement& /*y*/, State& /*x*/,
                              const Reference& /*r*/) const noexcept {
    return ControlStatus::kOk;
  }

  /// No internal state: the empty derivative.
  [[nodiscard]] State state_derivative(double /*t*/, const Measurement& /*y*/, const State& /*x*/,
                                       const Reference& /*r*/) const noexcept {
    return State{};
  }

  [[nodiscard]] const BacksteppingGains& gains() const noexcept { return gains_; }
  [[nodiscard]] const models::DeltaRobotd& model() const noexcept { return model_; }
  /// Why `compute` failed at (t, y, r), for the simulator's error message (not noexcept, may allocate).
  [[nodiscard]] std::string describe_failure(double t, const Measurement& y, const State& /*x*/,
                                             const Reference& r) const {
    return detail::describe_delta_failure(model_, t, y.q.template head<3>(), y.v.template head<3>(), r);
  }

 private:
  models::DeltaRobotd model_;
  BacksteppingGains gains_;
};

}  // namespace daectl::controllers
