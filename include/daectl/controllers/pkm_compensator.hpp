#pragma once
/// \file
/// Compensators of the cross-coupling forces plus gravity of the slider PKM,
/// τ_c = τ_cc + G (docs/theory/slider-pkm.md §5, §6.5, §7).
///
/// Per-axis decoupling (§5, Niu2015 eqs. 19–21):
/// \f[
///   \tau_i = M_{ii}\ddot q_i + C_{ii}\dot q_i + \tau_{d,i} + \tau_{cc,i} + G_i,\qquad
///   \tau_{cc} = (M - \mathrm{diag}\,M)\,\ddot q + (C - \mathrm{diag}\,C)\,\dot q .
/// \f]
/// The sliding-mode laws (decoupled_ntsmc.hpp, pkm_smc.hpp) handle the diagonal part and add a
/// compensator's estimate of τ_c. Three compensators satisfy `TaskCompensator`:
///
/// | type | τ̂_c | use |
/// |---|---|---|
/// | `NoCompensation` | 0 | the paper's "DNTSMC without compensator" |
/// | `RbfCompensation` | Gaussian RBF network of (q, q̇, q̈) (§7) | the paper's compensator |
/// | `ModelCompensation` | τ_cc + G of a model, exactly | an oracle, for tests and as a bound |
///
/// The offline training of the network is in pkm_compensator_training.hpp. Evaluation of all
/// compensators is noexcept and allocation-free.

#include <cmath>
#include <concepts>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "daectl/approximation/rbf_network.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/models/slider_pm3.hpp"

namespace daectl::controllers {

/// A compensator: τ̂_c(q, q̇, q̈) [N, N, N·m], noexcept (NaN on failure).
template <class C>
concept TaskCompensator = requires(const C& c, const Vector3d& q, const Vector3d& v, const Vector3d& a) {
  { c.evaluate(q, v, a) } noexcept -> std::convertible_to<Vector3d>;
};

/// τ_cc + G of `model` at (q, q̇, q̈) (§5, eqs. 20–21): the part of the generalized force that the
/// per-axis decoupled model M_ii q̈_i + C_ii q̇_i leaves out.
inline Vector3d coupling_and_gravity(const models::SliderPm3<double>& model, const Vector3d& q, const Vector3d& v,
                                     const Vector3d& a) {
  Matrix3d m = model.mass_matrix(q);
  Matrix3d c = model.coriolis_matrix(q, v);
  m.diagonal().setZero();
  c.diagonal().setZero();
  return m * a + c * v + model.gravity_forces(q);
}

/// The paper's "DNTSMC without compensator": τ̂_c = 0.
struct NoCompensation {
  [[nodiscard]] Vector3d evaluate(const Vector3d& /*q*/, const Vector3d& /*v*/, const Vector3d& /*a*/) const noexcept {
    return Vector3d::Zero();
  }
};

/// The exact τ_cc + G of a model (an oracle compensator; with the plant's own model it shows
/// the best a compensator can do).
class ModelCompensation {
 public:
  explicit ModelCompensation(const models::SliderPm3<double>& model) : model_(model) {}
  [[nodiscard]] Vector3d evaluate(const Vector3d& q, const Vector3d& v, const Vector3d& a) const noexcept {
    return coupling_and_gravity(model_, q, v, a);
  }
  [[nodiscard]] const models::SliderPm3<double>& model() const noexcept { return model_; }

 private:
  models::SliderPm3<double> model_;
};

/// The RBF network of §7 with 9 inputs x = [q; q̇; q̈] and 3 outputs τ̂_c.
using CompensatorNetwork = approximation::GaussianRbf<9, 3, Eigen::Dynamic>;

/// τ̂_c from a trained (or loaded) `CompensatorNetwork`.
class RbfCompensation {
 public:
  explicit RbfCompensation(CompensatorNetwork network) : network_(std::move(network)) {}
  [[nodiscard]] Vector3d evaluate(const Vector3d& q, const Vector3d& v, const Vector3d& a) const noexcept {
    Vector<double, 9> x;
    x << q, v, a;
    return network_.evaluate(x);
  }
  [[nodiscard]] const CompensatorNetwork& network() const noexcept { return network_; }

 private:
  CompensatorNetwork network_;
};

/// A compensator with its own adapted parameters (they live in the controller's state, so the
/// controller stays a value with explicit state): `kNumStates`, `initial_parameters()`,
/// `evaluate(q, q̇, q̈, p)` and `adapt(q, q̇, q̈, s, Ts, p)`, all noexcept and allocation-free.
template <class C>
concept AdaptiveTaskCompensator =
    requires(const C& c, const Vector3d& q, const Vector3d& v, const Vector3d& a, double ts,
             const Vector<double, C::kNumStates>& p, Vector<double, C::kNumStates>& p_mut) {
      { c.initial_parameters() } -> std::convertible_to<Vector<double, C::kNumStates>>;
      { c.evaluate(q, v, a, p) } noexcept -> std::convertible_to<Vector3d>;
      { c.adapt(q, v, a, q, ts, p_mut) } noexcept;
    };

/// Number of adapted parameters of a compensator (0 for a fixed one).
template <class C>
constexpr int compensator_states() {
  if constexpr (AdaptiveTaskCompensator<C>) {
    return C::kNumStates;
  } else {
    return 0;
  }
}

/// The RBF compensator of §7 with the online weight law implied by the paper's Lyapunov
/// function (eq. 38, §6.4; off by default there, an option here [choice]). The output weights
/// Ŵ (normalised output units, (m + 1) × 3, the bias row last) start from the trained ones and
/// follow the gradient law that cancels the weight-error cross term of
/// V = ½ sᵀM′s + ½ tr(W̃ᵀΓ⁻¹W̃) for errors e = q_d − q (so s > 0 asks for more force):
/// \f[ \dot{\hat W} = \Gamma\,H(\tilde x)\,(r \odot s)^T - \nu\,(\hat W - W_0), \f]
/// with r the output ranges of the normalisation (τ̂ = min + r ⊙ ŴᵀH), Γ the adaptation rate and
/// ν ≥ 0 an optional leakage towards the trained weights W_0 (σ-modification, keeps Ŵ bounded).
/// Integrated by Euler over a sample in `adapt`. The paper's sign (Ŵ̇ = −ΓHsᵀ, docs/theory/slider-pkm.md (20)) belongs to its
/// own error convention; this one is checked against the closed loop (docs/pkm-controllers.md).
/// `NumCentres` is fixed at compile time (the weights are part of a fixed-size state).
template <int NumCentres>
class AdaptiveRbfCompensation {
 public:
  using Network = approximation::GaussianRbf<9, 3, NumCentres>;
  static constexpr int kNumHidden = NumCentres + 1;
  static constexpr int kNumStates = 3 * kNumHidden;
  using Parameters = Vector<double, kNumStates>;

  /// From a trained network with exactly `NumCentres` centres (std::invalid_argument otherwise);
  /// rate Γ ≥ 0 and leakage ν ≥ 0 [1/s].
  AdaptiveRbfCompensation(const CompensatorNetwork& trained, double rate, double leakage = 0.0)
      : network_(fixed(trained)), rate_(rate), leakage_(leakage) {
    require("AdaptiveRbfCompensation.rate", rate, non_negative_finite);
    require("AdaptiveRbfCompensation.leakage", leakage, non_negative_finite);
    initial_ = Eigen::Map<const Parameters>(network_.weights().data());
  }

  /// The trained weights, column-major ((m + 1) × 3).
  [[nodiscard]] const Parameters& initial_parameters() const noexcept { return initial_; }

  [[nodiscard]] Vector3d evaluate(const Vector3d& q, const Vector3d& v, const Vector3d& a,
                                  const Parameters& w) const noexcept {
    typename Network::HiddenVector h;
    if (!hidden(q, v, a, h)) return Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    const Eigen::Map<const Matrix<double, kNumHidden, 3>> weights(w.data());
    return network_.output_scaling().denormalise(weights.transpose() * h);
  }

  /// One Euler step of the weight law over Ts with the sliding variables s held.
  void adapt(const Vector3d& q, const Vector3d& v, const Vector3d& a, const Vector3d& s, double ts,
             Parameters& w) const noexcept {
    typename Network::HiddenVector h;
    if (!hidden(q, v, a, h) || !s.allFinite()) return;
    const Vector3d scaled = network_.output_scaling().range().cwiseProduct(s);
    Eigen::Map<Matrix<double, kNumHidden, 3>> weights(w.data());
    const Eigen::Map<const Matrix<double, kNumHidden, 3>> trained(initial_.data());
    weights += ts * (rate_ * h * scaled.transpose() - leakage_ * (weights - trained));
  }

  [[nodiscard]] double rate() const noexcept { return rate_; }
  [[nodiscard]] double leakage() const noexcept { return leakage_; }
  [[nodiscard]] const Network& network() const noexcept { return network_; }

 private:
  static Network fixed(const CompensatorNetwork& n) {
    if (n.num_centres() != NumCentres) {
      throw std::invalid_argument("AdaptiveRbfCompensation<" + std::to_string(NumCentres) + ">: the network has " +
                                  std::to_string(n.num_centres()) + " centres");
    }
    return Network(n.input_scaling(), n.output_scaling(), n.centres(), n.widths(), n.weights());
  }
  bool hidden(const Vector3d& q, const Vector3d& v, const Vector3d& a, typename Network::HiddenVector& h) const noexcept {
    Vector<double, 9> x;
    x << q, v, a;
    if (!x.allFinite()) return false;
    network_.hidden_layer(network_.input_scaling().normalise(x), h);
    return true;
  }

  Network network_;
  double rate_;
  double leakage_;
  Parameters initial_;
};

}  // namespace daectl::controllers
