#pragma once
/// \file
/// Decoupled nonsingular terminal sliding-mode controller (DNTSMC) of the redundantly actuated
/// slider PKM, with a compensator of τ_cc + G (docs/theory/slider-pkm.md §5, §6, §9:
/// surfaces (13), reaching law (15), control (16)–(18), (21); Niu2015
/// eqs. 24–37).
///
/// Errors are desired minus actual, e_i = q_di − q_i (§5). Surfaces with two intermediate
/// variables (§6.1, eqs. 24–25), i = 1 (y), 2 (z), 3 (β):
/// \f[
///   s_3 = \dot e_3 + \lambda_3\,\mathrm{sig}^{\gamma_3}(e_3),\quad
///   z_2 = z_{u2}\,\mathrm{sat}(s_3/\Phi_{z2}),\quad
///   s_2 = \dot e_2 + \lambda_2\,\mathrm{sig}^{\gamma_2}(e_2 - z_2),
/// \f]
/// \f[
///   z_1 = z_{u1}\,\mathrm{sat}(s_2/\Phi_{z1}),\quad
///   s_1 = \dot e_1 + \lambda_1\,\mathrm{sig}^{\gamma_1}(e_1 - z_1),\qquad z_3 \equiv 0 .
/// \f]
/// Reaching law with the leaky ("weighted") integral (§6.2, eq. 30):
/// ṡ_i = −k_i s_i − k_wi |ρ_i| sgn(s_i), ρ̇_i = k_fi ρ_i + s_i, ρ_i(0) = 0, k_fi ≤ 0.
/// Control (§6.3, eqs. 31–34 in compact form; §6.5, eq. 37):
/// \f[
///   \tau_i = M_{ii}\big[\ddot q_{di} + \lambda_i\gamma_i|e_i - z_i|^{\gamma_i-1}(\dot e_i - \dot z_i)
///            - \hat d_i + k_i s_i + k_{wi}|\rho_i|\,\mathrm{sgn}(s_i)\big] + C_{ii}\dot q_i + \hat\tau_{c,i},
///   \qquad F = J(J^TJ)^{-1}\tau,
/// \f]
/// which on the decoupled model M_ii q̈_i + C_ii q̇_i = τ_i − τ̂_c,i + M_ii d_i gives
/// ṡ_i = −k_i s_i − k_wi|ρ_i| sgn(s_i) + (d̂_i − d_i) (with ż_i as used by the law).
/// Disturbance adaptation (§6.4): d̂̇_i = −σ_i s_i.
///
/// Options [choice]:
/// - ż (needs accelerations, §6.3): neglected (default), a first-order filtered derivative
///   ż ≈ (z − z_f)/T_f, or the back difference of the last sample (unstable with the printed gains);
/// - the singular term for γ < 1: |e_i − z_i| floored at `singular_floor` before the power γ − 1
///   and the factor λγ|e − z|^{γ−1} clamped at `singular_gain_limit` (default: not clamped);
/// - the compensator's acceleration input: q̈_d (default) or the delayed measured acceleration;
/// - the compensator: fixed (`TaskCompensator`: none, RBF, exact model) or adaptive
///   (`AdaptiveRbfCompensation`, the online weight law implied by the paper's eq. 38, whose
///   weights are part of this controller's state and advance in `advance_state`).
///
/// The printed gains (§9) are inconsistent: γ = 9/7 contradicts 0 < γ < 1 (finite time needs
/// γ < 1), zu = 0.9 in SI metres swamps the errors. `DntsmcGains::printed()`, `working_set()`
/// (γ = 9/7, zu = 9e-3 m, Φz = 0.5, k = 200 at Ts = 1 ms) and `corrected()` (γ = 7/9 with the
/// working set's other gains) give the readings; docs/pkm-controllers.md has the measurements.
///
/// Sampled controller only (sgn is not smooth). State layout (kNumStates = 12 + the compensator's):
///
/// | index | symbol | unit |
/// |---|---|---|
/// | 0..2 | ρ (leaky integral of s) | as s times s |
/// | 3..5 | d̂ (disturbance estimate) | m/s², m/s², rad/s² |
/// | 6..8 | q̇ at the previous sample | m/s, m/s, rad/s |
/// | 9 | time of the previous sample | s |
/// | 10..11 | z memory: z_f (filtered) or z at the previous sample (back difference) | m |
/// | 12.. | the compensator's adapted parameters (`AdaptiveRbfCompensation`: the weights) | – |
///
/// `advance_state` integrates ρ exactly with s held (ρ ← e^{k_f Ts}ρ + (e^{k_f Ts} − 1)/k_f · s) and
/// d̂ by Euler. compute() is noexcept and allocation-free.
///
/// The law does not own its reference: it follows a `trajectories::TaskSample` (q_d, q̇_d, q̈_d)
/// handed to it as the last argument at each sample (core/reference.hpp), e.g. from
/// `PkmCircle` or `PkmSquare` given to `sim::ClosedLoop` / `sim::simulate`.

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "daectl/controllers/detail/pkm_law_support.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_law_terms.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/models/slider_pm3.hpp"
#include "daectl/trajectories/pkm_paths.hpp"

namespace daectl::controllers {

/// How the DNTSMC obtains ż of the intermediate variables (§6.3).
enum class IntermediateRate {
  kNeglect,         ///< ż = 0 [default]
  kFiltered,        ///< ż ≈ (z − z_f)/T_f with T_f ż_f = z − z_f
  kBackDifference,  ///< ż ≈ (z_k − z_{k−1})/Ts
};

/// DNTSMC gains (§6, §9). The default is the working set of docs/theory/slider-pkm.md §9 at Ts = 1 ms.
struct DntsmcGains {
  Vector3d lambda{30.0, 30.0, 30.0};                      ///< λ_i [1/s^(2−γ)·…] [source]
  Vector3d gamma{9.0 / 7.0, 9.0 / 7.0, 9.0 / 7.0};        ///< γ_i [source: printed 9/7]
  Vector<double, 2> intermediate_bound{9e-3, 9e-3};       ///< zu1, zu2 [m] [choice, §9 item 2]
  Vector<double, 2> boundary_layer{0.5, 0.5};             ///< Φz1, Φz2 (units of s2, s3) [choice, §9 item 3]
  Vector3d k{200.0, 200.0, 200.0};                        ///< k_i [1/s] [choice at Ts = 1 ms, §9]
  Vector3d switching_gain{20.0, 20.0, 20.0};              ///< k_wi [1/s²]: k_wi |ρ_i| has the units of ṡ_i (ρ_i is the integral of s_i) [source]
  Vector3d integral_leak{-1.0, -1.0, -1.0};               ///< k_fi ≤ 0 [1/s] [choice, §9 item 4]
  Vector3d adaptation_rate{10.0, 10.0, 10.0};             ///< σ_i [choice, §9 item 4]
  double singular_floor = 1e-9;                           ///< floor of |e − z| for γ < 1 [m or rad]
  double singular_gain_limit = std::numeric_limits<double>::infinity();  ///< clamp of λγ|e−z|^{γ−1} [1/s]
  IntermediateRate intermediate_rate = IntermediateRate::kNeglect;
  double rate_filter_time_constant = 0.01;                ///< T_f of kFiltered [s]
  CompensatorAcceleration compensator_acceleration = CompensatorAcceleration::kDesired;

  /// The values as printed in Niu2015 §5 (γ = 9/7, zu = 0.9, Φz = 0.005, k = 500).
  static DntsmcGains printed() {
    DntsmcGains g;
    g.intermediate_bound.setConstant(0.9);
    g.boundary_layer.setConstant(0.005);
    g.k.setConstant(500.0);
    return g;
  }
  /// The working set of docs/theory/slider-pkm.md §9: γ = 9/7, zu = 9e-3 m, Φz = 0.5, k = 200 (Ts = 1 ms).
  static DntsmcGains working_set() { return DntsmcGains{}; }
  /// The theory-consistent exponent γ = 7/9 (finite time, eq. 28) with the working set's other gains.
  static DntsmcGains corrected() {
    DntsmcGains g;
    g.gamma.setConstant(7.0 / 9.0);
    return g;
  }

  /// Throws std::invalid_argument naming the field, the index and the value.
  void validate() const {
    require("DntsmcGains.lambda", lambda, positive_finite);
    require("DntsmcGains.gamma", gamma, positive_finite);
    require("DntsmcGains.intermediate_bound", intermediate_bound, non_negative_finite);
    require("DntsmcGains.boundary_layer", boundary_layer, positive_finite);
    require("DntsmcGains.k", k, positive_finite);
    require("DntsmcGains.switching_gain", switching_gain, non_negative_finite);
    require("DntsmcGains.integral_leak", integral_leak, detail::non_positive_finite);
    require("DntsmcGains.adaptation_rate", adaptation_rate, non_negative_finite);
    require("DntsmcGains.singular_floor", singular_floor, positive_finite);
    require("DntsmcGains.singular_gain_limit", singular_gain_limit, [](double v) { return v > 0.0; },
            "positive (or +inf)");
    require("DntsmcGains.rate_filter_time_constant", rate_filter_time_constant, positive_finite);
  }

  /// The finite reaching-to-origin time of eq. 28 on s_i = 0, t_s = |e_z(0)|^{1−γ}/(λ(1−γ)),
  /// for γ_i < 1; +inf for γ_i ≥ 1 (asymptotic convergence only).
  [[nodiscard]] double terminal_time(int axis, double initial_error) const noexcept {
    const double g = gamma[axis];
    if (g >= 1.0) return std::numeric_limits<double>::infinity();
    return std::pow(std::abs(initial_error), 1.0 - g) / (lambda[axis] * (1.0 - g));
  }
};

/// Intermediate quantities of the DNTSMC at one instant (tests, logging).
struct DntsmcTerms : PkmLawTerms {
  Vector3d intermediate = Vector3d::Zero();       ///< (z1, z2, 0)
  Vector3d intermediate_rate = Vector3d::Zero();  ///< (ż1, ż2, 0) as used by the law
  Vector3d terminal_factor = Vector3d::Zero();    ///< λγ|e − z|^{γ−1} (guarded)
};

template <class Compensator>
  requires TaskCompensator<Compensator> || AdaptiveTaskCompensator<Compensator>
class DecoupledNtsmc {
 public:
  /// The reference sample the law follows (q_d, q̇_d, q̈_d), its last argument.
  using Reference = trajectories::TaskSample;
  /// Adapted compensator parameters (e.g. RBF weights) after the 12 law states.
  static constexpr int kNumCompensatorStates = compensator_states<Compensator>();
  static constexpr int kNumStates = 12 + kNumCompensatorStates;
  using State = Vector<double, kNumStates>;
  using Measurement = PkmMeasurement;
  using Output = PkmOutput;
  static constexpr int kRho = 0, kDisturbance = 3, kPreviousVelocity = 6, kPreviousTime = 9, kZMemory = 10,
                       kCompensator = 12;

  /// Throws std::invalid_argument if the gains are invalid.
  DecoupledNtsmc(const models::SliderPm3<double>& controller_model, Compensator compensator, const DntsmcGains& gains = {})
      : model_(controller_model), compensator_(std::move(compensator)), gains_(gains) {
    gains_.validate();
  }

  /// ρ = 0, d̂ = 0, the velocity and time of t0, z memory = z(t0) (so ż(t0) = 0). Throws
  /// std::domain_error if the measurement or the reference is not finite.
  [[nodiscard]] State initial_state(double t0, const Measurement& y, const Reference& r) const {
    State x = State::Zero();
    x.template segment<3>(kPreviousVelocity) = y.v;
    x[kPreviousTime] = t0;
    DntsmcTerms s;
    if (!surfaces(t0, y, x, r, s)) {
      std::ostringstream os;
      os << "DecoupledNtsmc::initial_state at t = " << t0 << " s: " << describe_failure(t0, y, x, r);
      throw std::domain_error(os.str());
    }
    x.template segment<2>(kZMemory) = s.intermediate.template head<2>();
    if constexpr (kNumCompensatorStates > 0) x.template tail<kNumCompensatorStates>() = compensator_.initial_parameters();
    return x;
  }

  /// All terms of the law at (t, y, x) for the reference sample r.
  [[nodiscard]] DntsmcTerms terms(double t, const Measurement& y, const State& x, const Reference& r) const noexcept {
    DntsmcTerms out;
    if (!surfaces(t, y, x, r, out)) return out;
    const Vector3d rho = x.template segment<3>(kRho);
    const Vector3d d_hat = x.template segment<3>(kDisturbance);
    for (int i = 0; i < 3; ++i) {
      const double ez = out.error[i] - out.intermediate[i];
      const double g = gains_.gamma[i];
      double factor;
      if (g >= 1.0) {
        factor = gains_.lambda[i] * g * std::pow(std::abs(ez), g - 1.0);
      } else {
        factor = gains_.lambda[i] * g * std::pow(std::max(std::abs(ez), gains_.singular_floor), g - 1.0);
        factor = std::min(factor, gains_.singular_gain_limit);
      }
      out.terminal_factor[i] = factor;
      out.acceleration_command[i] = out.desired_acceleration[i] +
                                    factor * (out.error_rate[i] - out.intermediate_rate[i]) - d_hat[i] +
                                    gains_.k[i] * out.sliding[i] +
                                    gains_.switching_gain[i] * std::abs(rho[i]) * detail::sgn(out.sliding[i]);
    }
    detail::generalized_and_slider_forces(
        model_, [&](const Vector3d& a) { return compensate(y, a, x); }, gains_.compensator_acceleration, t, y,
        x[kPreviousTime], x.template segment<3>(kPreviousVelocity), out);
    return out;
  }

  /// F = J(JᵀJ)⁻¹τ; zero F and a non-kOk status on failure. noexcept, allocation-free.
  [[nodiscard]] Output compute(double t, const Measurement& y, const State& x, const Reference& r) const noexcept {
    const DntsmcTerms e = terms(t, y, x, r);
    return Output::from(e.status, e.forces);
  }

  /// Advances ρ (exactly, s held), d̂ (Euler), the velocity memory and the z memory over [t, t+Ts].
  /// On failure x is left unchanged and the status returned.
  ControlStatus advance_state(double t, double Ts, const Measurement& y, State& x, const Reference& r) const noexcept {
    DntsmcTerms s;
    if (!surfaces(t, y, x, r, s)) return s.status;
    if (!(std::isfinite(Ts) && Ts >= 0.0)) return ControlStatus::kNotFinite;
    for (int i = 0; i < 3; ++i) {
      const double kf = gains_.integral_leak[i];
      const double decay = std::exp(kf * Ts);
      const double gain = kf != 0.0 ? (decay - 1.0) / kf : Ts;
      x[kRho + i] = decay * x[kRho + i] + gain * s.sliding[i];
      x[kDisturbance + i] -= gains_.adaptation_rate[i] * Ts * s.sliding[i];
    }
    if constexpr (kNumCompensatorStates > 0) {
      // The weight law with the acceleration input the law used at this sample (before the
      // velocity memory moves on).
      const Vector3d a = detail::compensator_acceleration(gains_.compensator_acceleration, s.desired_acceleration,
                                                              t, y.v, x[kPreviousTime],
                                                              x.template segment<3>(kPreviousVelocity));
      typename Compensator::Parameters w = x.template tail<kNumCompensatorStates>();
      compensator_.adapt(y.q, y.v, a, s.sliding, Ts, w);
      x.template tail<kNumCompensatorStates>() = w;
    }
    x.template segment<3>(kPreviousVelocity) = y.v;
    x[kPreviousTime] = t;
    if (gains_.intermediate_rate == IntermediateRate::kFiltered) {
      const double decay = std::exp(-Ts / gains_.rate_filter_time_constant);
      for (int i = 0; i < 2; ++i) {
        x[kZMemory + i] = s.intermediate[i] + (x[kZMemory + i] - s.intermediate[i]) * decay;
      }
    } else {
      x.template segment<2>(kZMemory) = s.intermediate.template head<2>();
    }
    return ControlStatus::kOk;
  }

  [[nodiscard]] const DntsmcGains& gains() const noexcept { return gains_; }
  [[nodiscard]] const models::SliderPm3<double>& model() const noexcept { return model_; }
  [[nodiscard]] const Compensator& compensator() const noexcept { return compensator_; }

  /// Why `compute` failed at (t, y, r), for the simulator's error message (may allocate).
  [[nodiscard]] std::string describe_failure(double t, const Measurement& y, const State& /*x*/,
                                             const Reference& r) const {
    return detail::describe_pkm_failure(model_, t, y, r);
  }

 private:
  /// Errors of the reference sample r, intermediate variables, their rates and the surfaces
  /// (§6.1); false (with out.status set) if an input or the reference is not finite.
  bool surfaces(double t, const Measurement& y, const State& x, const Reference& r, DntsmcTerms& out) const noexcept {
    if (!detail::reference_and_errors(r, t, y, x.allFinite(), out)) return false;
    using detail::sat;
    using detail::sig;
    const DntsmcGains& g = gains_;
    const Vector3d& e = out.error;
    const Vector3d& de = out.error_rate;
    Vector3d& s = out.sliding;
    Vector3d& z = out.intermediate;
    z[2] = 0.0;
    s[2] = de[2] + g.lambda[2] * sig(e[2], g.gamma[2]);
    z[1] = g.intermediate_bound[1] * sat(s[2] / g.boundary_layer[1]);
    s[1] = de[1] + g.lambda[1] * sig(e[1] - z[1], g.gamma[1]);
    z[0] = g.intermediate_bound[0] * sat(s[1] / g.boundary_layer[0]);
    s[0] = de[0] + g.lambda[0] * sig(e[0] - z[0], g.gamma[0]);
    out.intermediate_rate.setZero();
    if (g.intermediate_rate == IntermediateRate::kFiltered) {
      for (int i = 0; i < 2; ++i) out.intermediate_rate[i] = (z[i] - x[kZMemory + i]) / g.rate_filter_time_constant;
    } else if (g.intermediate_rate == IntermediateRate::kBackDifference) {
      const double dt = t - x[kPreviousTime];
      if (dt > 0.0) {
        for (int i = 0; i < 2; ++i) out.intermediate_rate[i] = (z[i] - x[kZMemory + i]) / dt;
      }
    }
    return true;
  }

  /// τ̂_c with the adapted parameters of the state, if the compensator has any.
  Vector3d compensate(const Measurement& y, const Vector3d& a, const State& x) const noexcept {
    if constexpr (kNumCompensatorStates > 0) {
      return compensator_.evaluate(y.q, y.v, a, x.template tail<kNumCompensatorStates>());
    } else {
      return compensator_.evaluate(y.q, y.v, a);
    }
  }

  models::SliderPm3<double> model_;
  Compensator compensator_;
  DntsmcGains gains_;
};

}  // namespace daectl::controllers
