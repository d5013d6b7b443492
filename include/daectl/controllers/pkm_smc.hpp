#pragma once
/// \file
/// Conventional sliding-mode controller of the slider PKM, the paper's "SMC with compensator"
/// baseline (docs/theory/slider-pkm.md §8, (25) [reconstructed]: the law is not printed in Niu2015).
///
/// Per axis, with e = q_d − q (§5):
/// \f[
///   s_i = \dot e_i + \lambda_i e_i,\qquad
///   \tau_i = M_{ii}\big[\ddot q_{di} + \lambda_i\dot e_i + k_i s_i + k_{wi}\,\mathrm{sw}(s_i)\big]
///            + C_{ii}\dot q_i + \hat\tau_{c,i},\qquad F = J(J^TJ)^{-1}\tau,
/// \f]
/// so that ṡ_i = −k_i s_i − k_wi sw(s_i) − d_i on the decoupled model. sw = sgn (default, §8: a
/// constant switching gain) or, as an option [choice], sat(s/φ) with a boundary layer φ > 0.
/// No intermediate variables, no terminal power, no adaptation; the same λ, k, k_w and
/// compensator as the DNTSMC by default (§8 [choice]).
///
/// Sampled controller only. State (kNumStates = 4): q̇ and the time of the previous sample (for
/// the delayed-measured-acceleration input of the compensator). compute() is noexcept and
/// allocation-free. Like the DNTSMC it follows a `trajectories::TaskSample` handed to it as the
/// last argument at each sample (core/reference.hpp); it owns no reference.

#include <cmath>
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

/// Gains of the baseline SMC (§8; defaults equal to the DNTSMC working set).
struct PkmSmcGains {
  Vector3d lambda{30.0, 30.0, 30.0};          ///< λ_i [1/s]
  Vector3d k{200.0, 200.0, 200.0};            ///< k_i [1/s]
  Vector3d switching_gain{20.0, 20.0, 20.0};  ///< k_wi [m/s², m/s², rad/s²]
  double boundary_layer = 0.0;                ///< φ: 0 = sgn(s) [default], > 0 = sat(s/φ)
  CompensatorAcceleration compensator_acceleration = CompensatorAcceleration::kDesired;

  /// Throws std::invalid_argument naming the field, the index and the value.
  void validate() const {
    require("PkmSmcGains.lambda", lambda, positive_finite);
    require("PkmSmcGains.k", k, positive_finite);
    require("PkmSmcGains.switching_gain", switching_gain, non_negative_finite);
    require("PkmSmcGains.boundary_layer", boundary_layer, non_negative_finite);
  }
};

/// Intermediate quantities of the SMC at one instant (tests, logging); s = ė + λe.
using PkmSmcTerms = PkmLawTerms;

template <TaskCompensator Compensator>
class PkmSmc {
 public:
  /// The reference sample the law follows (q_d, q̇_d, q̈_d), its last argument.
  using Reference = trajectories::TaskSample;
  static constexpr int kNumStates = 4;
  using State = Vector<double, kNumStates>;
  using Measurement = PkmMeasurement;
  using Output = PkmOutput;
  static constexpr int kPreviousVelocity = 0, kPreviousTime = 3;

  /// Throws std::invalid_argument if the gains are invalid.
  PkmSmc(const models::SliderPm3<double>& controller_model, Compensator compensator, const PkmSmcGains& gains = {})
      : model_(controller_model), compensator_(std::move(compensator)), gains_(gains) {
    gains_.validate();
  }

  /// The velocity and time of t0. Throws std::domain_error on a non-finite measurement.
  [[nodiscard]] State initial_state(double t0, const Measurement& y, const Reference& r) const {
    if (!std::isfinite(t0) || !y.v.allFinite() || !y.q.allFinite()) {
      throw std::domain_error("PkmSmc::initial_state: " + describe_failure(t0, y, State::Zero(), r));
    }
    State x;
    x << y.v, t0;
    return x;
  }

  /// All terms of the law at (t, y, x) for the reference sample r.
  [[nodiscard]] PkmSmcTerms terms(double t, const Measurement& y, const State& x, const Reference& r) const noexcept {
    PkmSmcTerms out;
    if (!detail::reference_and_errors(r, t, y, x.allFinite(), out)) return out;
    out.sliding = out.error_rate + gains_.lambda.cwiseProduct(out.error);
    for (int i = 0; i < 3; ++i) {
      const double s = out.sliding[i];
      const double sw = gains_.boundary_layer > 0.0 ? detail::sat(s / gains_.boundary_layer) : detail::sgn(s);
      out.acceleration_command[i] = out.desired_acceleration[i] + gains_.lambda[i] * out.error_rate[i] +
                                    gains_.k[i] * s + gains_.switching_gain[i] * sw;
    }
    detail::generalized_and_slider_forces(
        model_, [&](const Vector3d& a) { return Vector3d(compensator_.evaluate(y.q, y.v, a)); },
        gains_.compensator_acceleration, t, y, x[kPreviousTime], x.template segment<3>(kPreviousVelocity), out);
    return out;
  }

  /// F = J(JᵀJ)⁻¹τ; zero F and a non-kOk status on failure. noexcept, allocation-free.
  [[nodiscard]] Output compute(double t, const Measurement& y, const State& x, const Reference& r) const noexcept {
    const PkmSmcTerms e = terms(t, y, x, r);
    return Output::from(e.status, e.forces);
  }

  /// Stores q̇ and t of this sample (the memory of the delayed acceleration); kNotFinite and x
  /// unchanged for a non-finite velocity or time.
  ControlStatus advance_state(double t, double /*Ts*/, const Measurement& y, State& x,
                              const Reference& /*r*/) const noexcept {
    if (!y.v.allFinite() || !std::isfinite(t)) return ControlStatus::kNotFinite;
    x.template segment<3>(kPreviousVelocity) = y.v;
    x[kPreviousTime] = t;
    return ControlStatus::kOk;
  }

  [[nodiscard]] const PkmSmcGains& gains() const noexcept { return gains_; }
  [[nodiscard]] const models::SliderPm3<double>& model() const noexcept { return model_; }
  [[nodiscard]] const Compensator& compensator() const noexcept { return compensator_; }

  /// Why `compute` failed at (t, y, r), for the simulator's error message (may allocate).
  [[nodiscard]] std::string describe_failure(double t, const Measurement& y, const State& /*x*/,
                                             const Reference& r) const {
    return detail::describe_pkm_failure(model_, t, y, r);
  }

 private:
  models::SliderPm3<double> model_;
  Compensator compensator_;
  PkmSmcGains gains_;
};

}  // namespace daectl::controllers
