#pragma once
/// \file
/// Stabilized index-2 (Gear–Gupta–Leimkuhler) form of a constrained model, as a DAE system
/// for `IdaStepper` (docs/theory/ggl-sampled-loop.md §2, residual (2)).
///
/// Unknowns y = [q (n); v (n); λ (m); μ (m); x_c (n_c)], N = 2n + 2m + n_c, residual
///
/// | block | residual | rows |
/// |---|---|---|
/// | r_q  | q̇ − v + G(q)ᵀ μ | n |
/// | r_v  | M(q) v̇ + h(q, v) − B(q) u − d(t) + W(q)ᵀ λ | n |
/// | r_g  | g(q, t) | m |
/// | r_gv | G(q, t) v + ∂g/∂t(q, t) | m |
/// | r_c  | ẋ_c − f_c(t, q, v, λ, x_c) (continuous controller only) | n_c |
///
/// q, v and x_c are differential, λ and μ algebraic (`differential_mask`).
///
/// The input u is either held (sampled controller: `set_held_input` between samples) or the
/// output of a smooth `ContinuousController` evaluated inside the residual. d(t) is the sum
/// of a held generalized force (`set_held_force`, e.g. white noise per sample) and a smooth
/// `SinusoidalDisturbance`.
///
/// Iteration matrix J = ∂F/∂y + c_j ∂F/∂ẏ (docs/theory/ggl-sampled-loop.md §2.2, §6):
/// - plant part, in blocks (columns q, v, λ, μ):
///
///   | row | q | v | λ | μ |
///   |---|---|---|---|---|
///   | r_q | c_j I + ∂(Gᵀμ)/∂q | −I | 0 | Gᵀ |
///   | r_v | ∂(M v̇ + h − B u + Wᵀλ)/∂q | c_j M + ∂h/∂v | Wᵀ | 0 |
///   | r_g | G | 0 | 0 | 0 |
///   | r_gv | ∂(G v)/∂q | G | 0 | 0 |
///
///   The linear blocks are filled in closed form; the ∂/∂q column and ∂h/∂v come from two
///   forward passes of Eigen AutoDiff with a fixed-size derivative vector of length n over the
///   model cast to that scalar (no heap). A model without `cast<T>()` (a double-only model)
///   gets central differences of the whole residual instead.
///
/// Index-aware Newton weights (docs/theory/ggl-sampled-loop.md (4)–(5); docs/ida-sampled-loops.md, "Default settings"): λ and μ are
/// index-2 unknowns whose Newton corrections grow like 1/h, so their error weights are not
/// 1/atol but the effect of a unit change on q and v over one step of size h:
/// w_μj = h maxᵢ w_qi |Gᵢⱼ|, w_λj = min(IDA's w_λj, F h maxᵢ w_vi |(M⁻¹Wᵀ)ᵢⱼ|), F = rtol/(100 ε)
/// (M, W, G at the first state seen; docs/theory/ggl-sampled-loop.md (4)–(5)).
/// The stepper also scales those rows and columns of the iteration matrix by c_j.
/// - continuous-controller part: the controller is double-only (docs/design.md P2), so ∂u/∂y and
///   ∂f_c/∂y come from forward differences of the controller (one evaluation per column);
///   this is exact enough for the Newton iteration, which only needs an approximate matrix.

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "daectl/core/constrained_model.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/core/dense_lu.hpp"
#include "daectl/core/disturbance.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/sim/consistent_ic.hpp"

namespace daectl::sim {

/// Placeholder controller type of a GGL system driven by a held (sampled) input.
struct NoContinuousController {
  static constexpr int kNumStates = 0;
};

/// Why the last residual evaluation failed (reported by the simulation loop with the time).
enum class ResidualFailure { kNone = 0, kControllerStatus, kNotFinite };

/// Absolute tolerances of the differential unknowns. An unset field is derived from the
/// relative tolerance and the initial state (`GglSystem::absolute_tolerances`), a tenth of the
/// relative tolerance of each entry's scale: atol_qi = 0.1 rtol · scale_qi with
/// scale_qi = max(|q0_i|, 0.1 ‖q0‖∞), atol_vi = rtol · max(|v0_i|, scale_qi / 1 s),
/// atol_xi = 0.1 rtol · max(|x0_i|, 0.1 ‖x0‖∞) (a zero vector has scale 1). So the error test
/// stays relative wherever an entry is within a decade of its scale. The multipliers λ and
/// the GGL correction μ have no tolerance: they are algebraic, not in the error test, and their
/// Newton weights are derived (index-aware weights).
struct GglTolerances {
  std::optional<double> position;          ///< atol of every q [m or rad]
  std::optional<double> velocity;          ///< atol of every v [m/s or rad/s]
  std::optional<double> controller_state;  ///< atol of every continuous controller state

  /// Throws std::invalid_argument("GglTolerances.<field> = <value>: must be positive and finite").
  void validate() const {
    require("GglTolerances.position", position, positive_finite);
    require("GglTolerances.velocity", velocity, positive_finite);
    require("GglTolerances.controller_state", controller_state, positive_finite);
  }
};

namespace detail {
/// Scale of each entry of x: max(|x_i|, 0.1 ‖x‖∞), or 1 for a zero vector (docs: "Default settings").
template <int N>
Vector<double, N> entry_scales(const Vector<double, N>& x) {
  Vector<double, N> s;
  if constexpr (N > 0) {
    const double largest = x.cwiseAbs().maxCoeff();
    const double floor = largest > 0.0 && std::isfinite(largest) ? 0.1 * largest : 1.0;
    s = x.cwiseAbs().cwiseMax(floor);
  }
  return s;
}

/// Scale of each velocity: max(|v0_i|, scale_qi per second), the speed that moves q_i by its
/// scale in one second (GglTolerances; the initial-projection bound uses it too).
template <int N>
Vector<double, N> velocity_scales(const Vector<double, N>& q0, const Vector<double, N>& v0) {
  return v0.cwiseAbs().cwiseMax(entry_scales<N>(q0));
}
}  // namespace detail

template <ConstrainedModel ModelType, class Controller = NoContinuousController>
class GglSystem {
 public:
  using Model = ModelType;
  static constexpr int n = Model::kNumCoordinates;
  static constexpr int m = Model::kNumConstraints;
  static constexpr int nu = Model::kNumInputs;
  static constexpr int nc = Controller::kNumStates;
  static constexpr bool kContinuousControl = !std::is_same_v<Controller, NoContinuousController>;
  static constexpr int kSize = 2 * n + 2 * m + nc;
  static constexpr int kQ = 0, kV = n, kLambda = 2 * n, kMu = 2 * n + m, kXc = 2 * n + 2 * m;

  using StateVector = Vector<double, kSize>;
  using JacobianMatrix = Matrix<double, kSize, kSize>;
  using Coordinates = Vector<double, n>;
  using Input = Vector<double, nu>;
  using Measurement = PlantMeasurement<n, m>;
  /// AutoDiff scalar over the n coordinates: the only nonlinear dependence of the residual.
  using AutoDiff = Eigen::AutoDiffScalar<Vector<double, n>>;

  static_assert(std::is_same_v<typename Model::Scalar, double>, "the simulated plant is a double model");
  static_assert(!kContinuousControl || ContinuousController<Controller, n, m, nu>,
                "a controller run inside the residual must satisfy daectl::ContinuousController");

  explicit GglSystem(ModelType model, Controller controller = Controller{})
      : model_(std::move(model)), controller_(std::move(controller)) {
    if constexpr (kUseAutoDiff) ad_model_.emplace(model_.template cast<AutoDiff>());
  }

  // ---- inputs set between samples -------------------------------------------------------
  void set_held_input(const Input& u) noexcept { held_input_ = u; }
  void set_held_force(const Coordinates& d) noexcept { held_force_ = d; }
  void set_smooth_disturbance(const SinusoidalDisturbance<n>& d) noexcept { smooth_ = d; }

  [[nodiscard]] const Input& held_input() const noexcept { return held_input_; }
  [[nodiscard]] const Coordinates& held_force() const noexcept { return held_force_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }
  [[nodiscard]] const Controller& controller() const noexcept { return controller_; }

  /// Generalized disturbance force at time t.
  [[nodiscard]] Coordinates disturbance(double t) const noexcept { return held_force_ + smooth_(t); }

  /// The plant measurement contained in y.
  [[nodiscard]] static Measurement measurement(const Eigen::Ref<const StateVector>& y) noexcept {
    Measurement meas;
    meas.q = y.template segment<n>(kQ);
    meas.v = y.template segment<n>(kV);
    meas.lambda = y.template segment<m>(kLambda);
    return meas;
  }

  /// The input acting at (t, y): the held input, or the continuous controller's output.
  [[nodiscard]] ControlOutput<nu> input(double t, const Eigen::Ref<const StateVector>& y) const noexcept {
    if constexpr (kContinuousControl) {
      const Vector<double, nc> xc = y.template segment<nc>(kXc);
      return controller_.compute(t, measurement(y), xc);
    } else {
      (void)t;
      (void)y;
      ControlOutput<nu> out;
      out.u = held_input_;
      return out;
    }
  }

  [[nodiscard]] StateVector differential_mask() const {
    StateVector id = StateVector::Zero();
    id.template segment<2 * n>(0).setOnes();
    if constexpr (nc > 0) id.template segment<nc>(kXc).setOnes();
    return id;
  }

  /// Absolute tolerances for IDA at relative tolerance `rtol`, from the initial state y0 where a
  /// field of `tol` is unset (`GglTolerances`). The entries of λ and μ are placeholders (rtol ·
  /// scale, never used in the error test); with index-aware weights their Newton weights are
  /// derived instead (`index_aware_weights`).
  [[nodiscard]] StateVector absolute_tolerances(const GglTolerances& tol, double rtol, const StateVector& y0) const {
    tol.validate();
    StateVector atol;
    const Coordinates q_scale = detail::entry_scales<n>(y0.template segment<n>(kQ));
    if (tol.position) {
      atol.template segment<n>(kQ).setConstant(*tol.position);
    } else {
      atol.template segment<n>(kQ) = kAbsoluteFraction * rtol * q_scale;
    }
    if (tol.velocity) {
      atol.template segment<n>(kV).setConstant(*tol.velocity);
    } else {
      // A velocity scale of one position scale per second where v0 is smaller.
      // No tenth here: the one-second time scale is already a lower bound for most mechanisms.
      atol.template segment<n>(kV) =
          rtol * detail::velocity_scales<n>(y0.template segment<n>(kQ), y0.template segment<n>(kV));
    }
    if constexpr (m > 0) {
      atol.template segment<m>(kLambda) = rtol * detail::entry_scales<m>(y0.template segment<m>(kLambda));
      atol.template segment<m>(kMu).setConstant(rtol);
    }
    if constexpr (nc > 0) {
      if (tol.controller_state) {
        atol.template segment<nc>(kXc).setConstant(*tol.controller_state);
      } else {
        atol.template segment<nc>(kXc) = kAbsoluteFraction * rtol * detail::entry_scales<nc>(y0.template segment<nc>(kXc));
      }
    }
    return atol;
  }

  /// A first step for IDA at a consistent (y0, ẏ0): the step whose backward-Euler local error
  /// h²/2 ‖q̈‖ is a quarter of the tolerance in the weighted RMS norm (q̈ = v̇0), so that the
  /// first step is neither rejected nor needlessly small; `max_step` bounds it (e.g. Ts/100).
  [[nodiscard]] double initial_step_estimate(const StateVector& y0, const StateVector& yp0, double rtol,
                                             const StateVector& atol, double max_step) const {
    const Coordinates weights_q = (rtol * y0.template segment<n>(kQ).cwiseAbs() + atol.template segment<n>(kQ)).cwiseInverse();
    const double accel_norm = std::sqrt(yp0.template segment<n>(kV).cwiseProduct(weights_q).squaredNorm() / n);
    double h = max_step;
    if (accel_norm > 0.0 && std::isfinite(accel_norm)) h = std::min(h, std::sqrt(0.5 / accel_norm));
    return h;
  }

  /// Rewrites IDA's error weights of λ and μ in `ewt` (which holds 1/(rtol |y| + atol) for all
  /// unknowns) for a step of size h at relative tolerance rtol (docs/ida-sampled-loops.md,
  /// "Default settings"):
  ///
  ///   w_μj = h maxᵢ w_qi |Gᵢⱼ|,
  ///   w_λj = min(IDA's w_λj,  F h maxᵢ w_vi |(M⁻¹Wᵀ)ᵢⱼ|),   F = rtol / (K ε), K = 100.
  ///
  /// μ acts on the solution only through q̇ = v − Gᵀμ, so an error δμ moves q by about h Gᵀδμ
  /// over the step: w_μ weighs exactly that. λ is a result users read (a contact force), so it
  /// keeps IDA's weight (λ to rtol), except where that is below the round-off floor: v̇ is
  /// formed as c_j (v − v_pred), so a rounding error ε|v| moves λ by ε|v| / (h |M⁻¹Wᵀ|), which
  /// exceeds any fixed tolerance as h → 0; the second term keeps the weight K times above it.
  /// M⁻¹Wᵀ and Gᵀ are taken at the first state seen (or the one given to `set_weight_state`).
  /// Allocation-free.
  void index_aware_weights(double t, double h, double rtol, const Eigen::Ref<const StateVector>& y,
                           Eigen::Ref<StateVector> ewt) noexcept {
    if constexpr (m > 0) {
      if (!weight_sensitivity_ready_) set_weight_state(t, y);
      const Coordinates wq = ewt.template segment<n>(kQ);
      const Coordinates wv = ewt.template segment<n>(kV);
      const double floor_factor = rtol / (kRoundOffMargin * std::numeric_limits<double>::epsilon()) * std::abs(h);
      for (int j = 0; j < m; ++j) {
        const double wl_floor = floor_factor * lambda_sensitivity_.col(j).cwiseProduct(wv).cwiseAbs().maxCoeff();
        const double wm = std::abs(h) * mu_sensitivity_.col(j).cwiseProduct(wq).cwiseAbs().maxCoeff();
        // A degenerate column (a zero row of W or G) keeps IDA's weight.
        if (wl_floor > 0.0 && std::isfinite(wl_floor)) ewt(kLambda + j) = std::min(ewt(kLambda + j), wl_floor);
        if (wm > 0.0 && std::isfinite(wm)) ewt(kMu + j) = wm;
      }
    } else {
      (void)t;
      (void)h;
      (void)rtol;
      (void)y;
      (void)ewt;
    }
  }

  /// Fixes the state at which the index-aware weights take M⁻¹Wᵀ and Gᵀ.
  void set_weight_state(double t, const Eigen::Ref<const StateVector>& y) noexcept {
    if constexpr (m > 0) {
      const Coordinates q = y.template segment<n>(kQ);
      const Matrix<double, m, n> w = constraint_force_matrix(model_, q, t);
      lambda_sensitivity_ = w.transpose();
      DenseLu<n>(model_.mass_matrix(q)).solve_in_place(lambda_sensitivity_);
      mu_sensitivity_ = daectl::constraint_jacobian(model_, q, t).transpose();
      weight_sensitivity_ready_ = lambda_sensitivity_.allFinite() && mu_sensitivity_.allFinite();
      if (!weight_sensitivity_ready_) {
        lambda_sensitivity_.setZero();
        mu_sensitivity_.setZero();
      }
    } else {
      (void)t;
      (void)y;
    }
  }

  // ---- DaeSystem interface ---------------------------------------------------------------
  int residual(double t, const Eigen::Ref<const StateVector>& y, const Eigen::Ref<const StateVector>& yp,
               Eigen::Ref<StateVector> r) noexcept {
    try {
      const ControlAndRate<nu, nc> cr = control_and_rate(t, y);
      const ControlOutput<nu>& control = cr.control;
      if (control.status != ControlStatus::kOk) return fail(t, ResidualFailure::kControllerStatus, control.status);
      const Coordinates d = disturbance(t);
      StateVector out;
      plant_residual<double>(model_, t, y, yp, control.u, d, out);
      if constexpr (kContinuousControl) {
        out.template segment<nc>(kXc) = yp.template segment<nc>(kXc) - cr.state_rate;
      }
      if (!out.allFinite()) {
        last_failure_state_ = y;
        last_failure_input_ = control.u;
        last_failure_in_jacobian_ = false;
        return fail(t, ResidualFailure::kNotFinite, ControlStatus::kOk);
      }
      r = out;
      return 0;
    } catch (...) {
      return -1;
    }
  }

  int jacobian(double t, double cj, const Eigen::Ref<const StateVector>& y, const Eigen::Ref<const StateVector>& yp,
               Eigen::Ref<JacobianMatrix> jac) noexcept {
    try {
      const ControlOutput<nu> control = input(t, y);
      if (control.status != ControlStatus::kOk) return fail(t, ResidualFailure::kControllerStatus, control.status);
      const Coordinates d = disturbance(t);
      if constexpr (kUseAutoDiff) {
        structured_plant_jacobian(t, cj, y, yp, control.u, jac);
      } else {
        finite_difference_plant_jacobian(t, cj, y, yp, control.u, d, jac);
      }
      if constexpr (kContinuousControl) add_controller_jacobian(t, cj, y, jac);
      last_jacobian_state_ = y;  // for describe_rank_loss after a failed step
      last_jacobian_time_ = t;
      has_jacobian_state_ = true;
      if (!jac.allFinite()) {
        last_failure_state_ = y;
        last_failure_input_ = control.u;
        last_failure_in_jacobian_ = true;
        return fail(t, ResidualFailure::kNotFinite, ControlStatus::kOk);
      }
      return 0;
    } catch (...) {
      return -1;
    }
  }

  // ---- diagnostics ------------------------------------------------------------------------
  /// Name of unknown i for messages: "q3", "v3", "λ of constraint 1", "μ of constraint 1",
  /// "controller state 0" (0-based indices).
  [[nodiscard]] static std::string component_name(int i) {
    // Appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on "literal" + to_string.
    std::string name;
    int index = i;
    if (i < kV) {
      name = "q";
      index = i - kQ;
    } else if (i < kLambda) {
      name = "v";
      index = i - kV;
    } else if (i < kMu) {
      name = "λ of constraint ";
      index = i - kLambda;
    } else if (i < kXc) {
      name = "μ of constraint ";
      index = i - kMu;
    } else {
      name = "controller state ";
      index = i - kXc;
    }
    name += std::to_string(index);
    return name;
  }

  /// After a non-finite residual or Jacobian: which input or model member produced the first
  /// NaN or infinity at the failing state, e.g. "bias_forces(q, v) returned (nan, 0) at
  /// t = 0.2 s, q = (…), v = (…)". For a finite-difference iteration matrix the points it
  /// sampled around the state are searched too. Empty if every member is finite there.
  [[nodiscard]] std::string describe_non_finite() const {
    if (last_failure_ != ResidualFailure::kNotFinite) return "";
    const double t = last_failure_time_;
    std::string msg = non_finite_member(t, last_failure_state_);
    if (msg.empty() && last_failure_in_jacobian_ && !kUseAutoDiff) {
      StateVector yh = last_failure_state_;
      for (int j = 0; j < kSize && msg.empty(); ++j) {
        const double h = kFdStep * std::max(1.0, std::abs(yh(j)));
        for (const double sign : {1.0, -1.0}) {
          yh(j) = last_failure_state_(j) + sign * h;
          msg = non_finite_member(t, yh);
          if (!msg.empty()) {
            msg += " (a point of the finite-difference iteration matrix: " + component_name(j) + (sign > 0 ? " + " : " − ") +
                   format_number(h) + ")";
            break;
          }
        }
        yh(j) = last_failure_state_(j);
      }
    }
    return msg;
  }

  /// After a failed step: "; at t = 0.2 s, where the iteration matrix was last formed (q = (…)):
  /// the constraint Jacobian has rank 0 of 1: constraint row(s) 0 (0-based) depend on the
  /// others" when G(q, t) loses rank there; empty otherwise (or before any Jacobian).
  [[nodiscard]] std::string describe_rank_loss() const {
    if constexpr (m == 0) {
      return "";
    } else {
      if (!has_jacobian_state_) return "";
      const Coordinates q = last_jacobian_state_.template segment<n>(kQ);
      const Matrix<double, m, n> g = daectl::constraint_jacobian(model_, q, last_jacobian_time_);
      if (!g.allFinite()) return "";
      const std::string rank = detail::rank_deficiency_detail<m, n>(g);
      if (rank.empty()) return "";
      return "; at t = " + format_number(last_jacobian_time_) + " s, where the iteration matrix was last formed (q = " +
             format_vector(q) + ")" + rank;
    }
  }

  [[nodiscard]] ResidualFailure last_failure() const noexcept { return last_failure_; }
  [[nodiscard]] ControlStatus last_control_status() const noexcept { return last_control_status_; }
  [[nodiscard]] double last_failure_time() const noexcept { return last_failure_time_; }
  void clear_failure() noexcept { last_failure_ = ResidualFailure::kNone; }

  /// ‖g(q, t)‖∞: the position-level constraint residual (model units, metres for the Delta).
  [[nodiscard]] double constraint_residual(double t, const Eigen::Ref<const StateVector>& y) const {
    if constexpr (m == 0) {
      (void)t;
      (void)y;
      return 0.0;
    } else {
      const Coordinates q = y.template segment<n>(kQ);
      return constraint_values(model_, q, t).cwiseAbs().maxCoeff();
    }
  }
  /// ‖G(q, t) v + ∂g/∂t‖∞: the velocity-level constraint residual.
  [[nodiscard]] double velocity_constraint_residual(double t, const Eigen::Ref<const StateVector>& y) const {
    if constexpr (m == 0) {
      (void)t;
      (void)y;
      return 0.0;
    } else {
      const Coordinates q = y.template segment<n>(kQ);
      const Coordinates v = y.template segment<n>(kV);
      return (daectl::constraint_jacobian(model_, q, t) * v + constraint_time_derivative(model_, q, t))
          .cwiseAbs()
          .maxCoeff();
    }
  }

 private:
  static constexpr bool kUseAutoDiff = CastableModel<Model, AutoDiff>;
  /// The model on AutoDiff scalars; the `cast` expression is only formed for a castable model.
  template <bool Castable, class = void>
  struct AdModelOf {
    using type = Model;
  };
  template <class Unused>
  struct AdModelOf<true, Unused> {
    using type = std::remove_cvref_t<decltype(std::declval<const Model&>().template cast<AutoDiff>())>;
  };
  using AdModel = typename AdModelOf<kUseAutoDiff>::type;

  template <class T, class M>
  static void plant_residual(const M& model, double t, const Vector<T, kSize>& y_full, const Vector<T, kSize>& yp_full,
                             const Input& u, const Coordinates& d, Vector<T, kSize>& r) {
    const Vector<T, n> q = y_full.template segment<n>(kQ);
    const Vector<T, n> v = y_full.template segment<n>(kV);
    const Vector<T, n> qdot = yp_full.template segment<n>(kQ);
    const Vector<T, n> vdot = yp_full.template segment<n>(kV);
    const Matrix<T, n, n> mass = model.mass_matrix(q);
    const Vector<T, n> bias = daectl::bias_forces(model, q, v, t);
    Vector<T, n> rv = mass * vdot + bias - d.template cast<T>();
    rv -= daectl::input_force(model, q, u);
    Vector<T, n> rq = qdot - v;
    if constexpr (m > 0) {
      const Vector<T, m> lambda = y_full.template segment<m>(kLambda);
      const Vector<T, m> mu = y_full.template segment<m>(kMu);
      const Matrix<T, m, n> g_jac = daectl::constraint_jacobian(model, q, t);
      const Matrix<T, m, n> w = constraint_force_matrix(model, q, t);
      rq += g_jac.transpose() * mu;
      rv += w.transpose() * lambda;
      r.template segment<m>(kLambda) = constraint_values(model, q, t);
      r.template segment<m>(kMu) = g_jac * v + constraint_time_derivative(model, q, t);
    }
    r.template segment<n>(kQ) = rq;
    r.template segment<n>(kV) = rv;
    if constexpr (nc > 0) r.template segment<nc>(kXc).setZero();
  }

  void structured_plant_jacobian(double t, double cj, const Eigen::Ref<const StateVector>& y,
                                 const Eigen::Ref<const StateVector>& yp, const Input& u,
                                 Eigen::Ref<JacobianMatrix> jac) const {
    using AD = AutoDiff;
    const AdModel& adm = *ad_model_;
    const Coordinates q = y.template segment<n>(kQ);
    const Coordinates v = y.template segment<n>(kV);
    const Coordinates vdot = yp.template segment<n>(kV);
    Vector<AD, n> q_ad, v_ad;
    for (int j = 0; j < n; ++j) {
      q_ad(j) = AD(q(j), n, j);
      v_ad(j) = AD(v(j), Vector<double, n>::Zero());
    }
    // ∂/∂q of everything in r_v (and of Gᵀμ, G v) in one pass.
    const Matrix<AD, n, n> mass_ad = adm.mass_matrix(q_ad);
    Vector<AD, n> rv_ad = mass_ad * vdot.template cast<AD>() + daectl::bias_forces(adm, q_ad, v_ad, t);
    rv_ad -= daectl::input_force(adm, q_ad, u);
    jac.setZero();
    for (int i = 0; i < n; ++i) jac.template block<1, n>(kV + i, kQ) = rv_ad(i).derivatives().transpose();
    Matrix<double, n, n> mass;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) mass(i, j) = mass_ad(i, j).value();
    }
    jac.template block<n, n>(kQ, kQ).diagonal().setConstant(cj);
    jac.template block<n, n>(kQ, kV) = -Matrix<double, n, n>::Identity();
    jac.template block<n, n>(kV, kV) = cj * mass;
    // ∂h/∂v in a second pass over v.
    Vector<AD, n> q_const, v_seed;
    for (int j = 0; j < n; ++j) {
      q_const(j) = AD(q(j), Vector<double, n>::Zero());
      v_seed(j) = AD(v(j), n, j);
    }
    const Vector<AD, n> h_v = daectl::bias_forces(adm, q_const, v_seed, t);
    for (int i = 0; i < n; ++i) jac.template block<1, n>(kV + i, kV) += h_v(i).derivatives().transpose();
    if constexpr (m > 0) {
      const Vector<double, m> lambda = y.template segment<m>(kLambda);
      const Vector<double, m> mu = y.template segment<m>(kMu);
      const Matrix<AD, m, n> g_ad = daectl::constraint_jacobian(adm, q_ad, t);
      const Matrix<AD, m, n> w_ad = constraint_force_matrix(adm, q_ad, t);
      const Vector<AD, n> gt_mu = g_ad.transpose() * mu.template cast<AD>();
      const Vector<AD, n> wt_lambda = w_ad.transpose() * lambda.template cast<AD>();
      Vector<AD, m> g_v = g_ad * v.template cast<AD>();
      if constexpr (kHasTimeDependentConstraints<Model>) g_v += constraint_time_derivative(adm, q_ad, t);
      Matrix<double, m, n> g, w;
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j < n; ++j) {
          g(i, j) = g_ad(i, j).value();
          w(i, j) = w_ad(i, j).value();
        }
      }
      for (int i = 0; i < n; ++i) {
        jac.template block<1, n>(kQ + i, kQ) += gt_mu(i).derivatives().transpose();
        jac.template block<1, n>(kV + i, kQ) += wt_lambda(i).derivatives().transpose();
      }
      for (int i = 0; i < m; ++i) jac.template block<1, n>(kMu + i, kQ) = g_v(i).derivatives().transpose();
      jac.template block<n, m>(kQ, kMu) = g.transpose();
      jac.template block<n, m>(kV, kLambda) = w.transpose();
      jac.template block<m, n>(kLambda, kQ) = g;
      jac.template block<m, n>(kMu, kV) = g;
    }
  }

  void finite_difference_plant_jacobian(double t, double cj, const Eigen::Ref<const StateVector>& y,
                                        const Eigen::Ref<const StateVector>& yp, const Input& u, const Coordinates& d,
                                        Eigen::Ref<JacobianMatrix> jac) const {
    // ∂F/∂y + cj ∂F/∂ẏ along e_j equals the directional derivative of F(y + h e_j, ẏ + cj h e_j).
    StateVector yh = y, yph = yp, rp, rm;
    for (int j = 0; j < kSize; ++j) {
      const double h = kFdStep * std::max(1.0, std::abs(y(j)));
      yh(j) = y(j) + h;
      yph(j) = yp(j) + cj * h;
      plant_residual<double>(model_, t, yh, yph, u, d, rp);
      yh(j) = y(j) - h;
      yph(j) = yp(j) - cj * h;
      plant_residual<double>(model_, t, yh, yph, u, d, rm);
      yh(j) = y(j);
      yph(j) = yp(j);
      jac.col(j) = (rp - rm) / (2.0 * h);
    }
  }

  void add_controller_jacobian(double t, double cj, const Eigen::Ref<const StateVector>& y,
                               Eigen::Ref<JacobianMatrix> jac) const {
    // r_v contains −B(q) u(y) and r_c = ẋ_c − f_c(y); the AutoDiff pass held u fixed.
    const Coordinates q = y.template segment<n>(kQ);
    const Matrix<double, n, nu> input_map = model_.input_matrix(q);
    // Forward differences (step √ε·max(1, |y_j|), as IDA's own difference quotients): the
    // Newton iteration only needs an approximate matrix, and this halves the controller calls.
    const ControlAndRate<nu, nc> base = control_and_rate(t, y);
    StateVector yh = y;
    for (int j = 0; j < kSize; ++j) {
      if (j >= kMu && j < kXc) continue;  // μ enters neither u nor f_c
      const double h = kSqrtEps * std::max(1.0, std::abs(y(j)));
      yh(j) = y(j) + h;
      const ControlAndRate<nu, nc> plus = control_and_rate(t, yh);
      yh(j) = y(j);
      const Vector<double, nu> du = (plus.control.u - base.control.u) / h;
      if constexpr (nu > 0) jac.col(j).template segment<n>(kV) -= input_map * du;  // no n×0 product (UB in Eigen)
      if constexpr (nc > 0) jac.col(j).template segment<nc>(kXc) -= (plus.state_rate - base.state_rate) / h;
    }
    if constexpr (nc > 0) jac.template block<nc, nc>(kXc, kXc).diagonal().array() += cj;
  }

  /// The input and the controller-state derivative at (t, y), with one evaluation of the law
  /// when the controller offers `compute_and_state_derivative`.
  [[nodiscard]] ControlAndRate<nu, nc> control_and_rate(double t, const Eigen::Ref<const StateVector>& y) const noexcept {
    ControlAndRate<nu, nc> out;
    if constexpr (kContinuousControl) {
      const Vector<double, nc> xc = y.template segment<nc>(kXc);
      const Measurement meas = measurement(y);
      if constexpr (requires { { controller_.compute_and_state_derivative(t, meas, xc) } -> std::same_as<ControlAndRate<nu, nc>>; }) {
        out = controller_.compute_and_state_derivative(t, meas, xc);
      } else {
        out.control = controller_.compute(t, meas, xc);
        out.state_rate = controller_.state_derivative(t, meas, xc);
      }
    } else {
      out.control = input(t, y);
    }
    return out;
  }

  /// The first input or model member that is not finite at (t, y) (describe_non_finite).
  [[nodiscard]] std::string non_finite_member(double t, const StateVector& y) const {
    const Coordinates q = y.template segment<n>(kQ), v = y.template segment<n>(kV);
    const std::string where = " at t = " + format_number(t) + " s, q = " + format_vector(q) + ", v = " + format_vector(v);
    if (!y.allFinite()) {
      Eigen::Index i = 0;
      while (i < kSize && std::isfinite(y(i))) ++i;
      return "the state is not finite (" + component_name(static_cast<int>(i)) + " = " + format_number(y(i)) + ")" + where;
    }
    auto check = [&](const char* member, const auto& value) -> std::string {
      if (value.allFinite()) return "";
      return std::string(member) + " returned " + format_vector(value.reshaped()) + where;
    };
    std::string msg = check("the input u (the controller's output)", last_failure_input_);
    if constexpr (kContinuousControl) {
      if (msg.empty()) msg = check("the controller's state_derivative(t, y, x)", control_and_rate(t, y).state_rate);
    }
    if (msg.empty()) msg = check("mass_matrix(q)", model_.mass_matrix(q));
    if (msg.empty()) {
      msg = check(HasTimeDependentForces<Model> ? "bias_forces(q, v, t)" : "bias_forces(q, v)", daectl::bias_forces(model_, q, v, t));
    }
    if (msg.empty()) msg = check("input_matrix(q)", model_.input_matrix(q));
    if constexpr (m > 0) {
      constexpr bool kT = kHasTimeDependentConstraints<Model>;
      if (msg.empty()) msg = check(kT ? "constraints(q, t)" : "constraints(q)", constraint_values(model_, q, t));
      if (msg.empty()) {
        msg = check(kT ? "constraint_jacobian(q, t)" : "constraint_jacobian(q)", daectl::constraint_jacobian(model_, q, t));
      }
      if (msg.empty() && kT) msg = check("constraint_time_derivative(q, t)", constraint_time_derivative(model_, q, t));
      if (msg.empty()) msg = check("constraint_force_matrix(q)", constraint_force_matrix(model_, q, t));
    }
    if (msg.empty()) msg = check("the disturbance d(t)", disturbance(t));
    return msg;
  }

  int fail(double t, ResidualFailure why, ControlStatus status) noexcept {
    last_failure_ = why;
    last_control_status_ = status;
    last_failure_time_ = t;
    return 1;  // recoverable: IDA retries with a smaller step, then reports the failure
  }

  static constexpr double kRoundOffMargin = 100.0;   // K of index_aware_weights
  static constexpr double kAbsoluteFraction = 0.1;  // atol = 0.1 rtol scale (GglTolerances)
  static constexpr double kFdStep = 6.0554544523933429e-06;   // cbrt(machine epsilon), central differences
  static constexpr double kSqrtEps = 1.4901161193847656e-08;  // sqrt(machine epsilon), forward differences

  Model model_;
  Controller controller_;
  std::optional<AdModel> ad_model_;
  Matrix<double, n, m> lambda_sensitivity_ = Matrix<double, n, m>::Zero();  // M⁻¹Wᵀ
  Matrix<double, n, m> mu_sensitivity_ = Matrix<double, n, m>::Zero();      // Gᵀ
  bool weight_sensitivity_ready_ = false;
  Input held_input_ = Input::Zero();
  Coordinates held_force_ = Coordinates::Zero();
  SinusoidalDisturbance<n> smooth_{};
  ResidualFailure last_failure_ = ResidualFailure::kNone;
  ControlStatus last_control_status_ = ControlStatus::kOk;
  double last_failure_time_ = 0.0;
  StateVector last_failure_state_ = StateVector::Zero();
  Input last_failure_input_ = Input::Zero();
  bool last_failure_in_jacobian_ = false;
  StateVector last_jacobian_state_ = StateVector::Zero();  ///< where the last iteration matrix was formed
  double last_jacobian_time_ = 0.0;
  bool has_jacobian_state_ = false;
};

}  // namespace daectl::sim
