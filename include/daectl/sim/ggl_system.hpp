#pragma once
/// \file
/// Stabilized index-2 (Gear–Gupta–Leimkuhler) form of a constrained model, as a DAE system
/// for `IdaStepper` (dae-with-ida.md §2).
///
/// Unknowns y = [q (n); v (n); λ (m); μ (m); x_c (n_c)], N = 2n + 2m + n_c, residual
///
/// | block | residual | rows |
/// |---|---|---|
/// | r_q  | q̇ − v + G(q)ᵀ μ | n |
/// | r_v  | M(q) v̇ + h(q, v) − B(q) u − d(t) + W(q)ᵀ λ | n |
/// | r_g  | g(q) | m |
/// | r_gv | G(q) v | m |
/// | r_c  | ẋ_c − f_c(t, q, v, λ, x_c) (continuous controller only) | n_c |
///
/// q, v and x_c are differential, λ and μ algebraic (`differential_mask`).
///
/// The input u is either held (sampled controller: `set_held_input` between samples) or the
/// output of a smooth `ContinuousController` evaluated inside the residual. d(t) is the sum
/// of a held generalized force (`set_held_force`, e.g. white noise per sample) and a smooth
/// `SinusoidalDisturbance`.
///
/// Iteration matrix J = ∂F/∂y + c_j ∂F/∂ẏ (dae-with-ida.md §2.2, §6):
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
///   model cast to that scalar (no heap). A model without `cast<T>()` gets central
///   differences of the whole residual instead.
/// - continuous-controller part: the controller is double-only (style.md P2), so ∂u/∂y and
///   ∂f_c/∂y come from forward differences of the controller (one evaluation per column);
///   this is exact enough for the Newton iteration, which only needs an approximate matrix.

#include <Eigen/Core>
#include <Eigen/LU>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <cmath>
#include <optional>
#include <type_traits>
#include <utility>

#include "daectl/core/constrained_model.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/sim/disturbance.hpp"

namespace daectl::sim {

/// Placeholder controller type of a GGL system driven by a held (sampled) input.
struct NoContinuousController {
  static constexpr int kNumStates = 0;
};

/// Why the last residual evaluation failed (reported by the simulation loop with the time).
enum class ResidualFailure { kNone = 0, kControllerStatus, kNotFinite };

/// Absolute tolerances per block (dae-with-ida.md §3.2): multipliers are not in the error
/// test, but they are in IDA's Newton test, so their atol follows the force scale.
struct GglTolerances {
  double position = 1e-9;   ///< atol of q [m or rad]
  double velocity = 1e-7;   ///< atol of v [m/s or rad/s]
  double multiplier = 1e-4; ///< atol of λ ≈ rtol × typical force (model units)
  double correction = 1e-4; ///< atol of μ (a numerical correction, → 0)
  double controller_state = 1e-9;
};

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

  [[nodiscard]] StateVector absolute_tolerances(const GglTolerances& tol) const {
    StateVector atol;
    atol.template segment<n>(kQ).setConstant(tol.position);
    atol.template segment<n>(kV).setConstant(tol.velocity);
    if constexpr (m > 0) {
      atol.template segment<m>(kLambda).setConstant(tol.multiplier);
      atol.template segment<m>(kMu).setConstant(tol.correction);
    }
    if constexpr (nc > 0) atol.template segment<nc>(kXc).setConstant(tol.controller_state);
    return atol;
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
      plant_residual<double>(model_, y, yp, control.u, d, out);
      if constexpr (kContinuousControl) {
        out.template segment<nc>(kXc) = yp.template segment<nc>(kXc) - cr.state_rate;
      }
      if (!out.allFinite()) return fail(t, ResidualFailure::kNotFinite, ControlStatus::kOk);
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
        structured_plant_jacobian(cj, y, yp, control.u, jac);
      } else {
        finite_difference_plant_jacobian(cj, y, yp, control.u, d, jac);
      }
      if constexpr (kContinuousControl) add_controller_jacobian(t, cj, y, jac);
      if (!jac.allFinite()) return fail(t, ResidualFailure::kNotFinite, ControlStatus::kOk);
      return 0;
    } catch (...) {
      return -1;
    }
  }

  // ---- diagnostics ------------------------------------------------------------------------
  [[nodiscard]] ResidualFailure last_failure() const noexcept { return last_failure_; }
  [[nodiscard]] ControlStatus last_control_status() const noexcept { return last_control_status_; }
  [[nodiscard]] double last_failure_time() const noexcept { return last_failure_time_; }
  void clear_failure() noexcept { last_failure_ = ResidualFailure::kNone; }

  /// ‖g(q)‖∞: the position-level constraint residual (model units, metres for the Delta).
  [[nodiscard]] double constraint_residual(const Eigen::Ref<const StateVector>& y) const {
    if constexpr (m == 0) {
      (void)y;
      return 0.0;
    } else {
      const Coordinates q = y.template segment<n>(kQ);
      return model_.constraints(q).cwiseAbs().maxCoeff();
    }
  }
  /// ‖G(q) v‖∞: the velocity-level constraint residual.
  [[nodiscard]] double velocity_constraint_residual(const Eigen::Ref<const StateVector>& y) const {
    if constexpr (m == 0) {
      (void)y;
      return 0.0;
    } else {
      const Coordinates q = y.template segment<n>(kQ);
      const Coordinates v = y.template segment<n>(kV);
      return (model_.constraint_jacobian(q) * v).cwiseAbs().maxCoeff();
    }
  }

 private:
  static constexpr bool kUseAutoDiff = CastableModel<Model, AutoDiff>;
  using AdModel = std::conditional_t<kUseAutoDiff, decltype(std::declval<const Model&>().template cast<AutoDiff>()), Model>;

  template <class T, class M>
  static void plant_residual(const M& model, const Vector<T, kSize>& y_full, const Vector<T, kSize>& yp_full,
                             const Input& u, const Coordinates& d, Vector<T, kSize>& r) {
    const Vector<T, n> q = y_full.template segment<n>(kQ);
    const Vector<T, n> v = y_full.template segment<n>(kV);
    const Vector<T, n> qdot = yp_full.template segment<n>(kQ);
    const Vector<T, n> vdot = yp_full.template segment<n>(kV);
    const Matrix<T, n, n> mass = model.mass_matrix(q);
    const Vector<T, n> bias = model.bias_forces(q, v);
    const Matrix<T, n, nu> input_map = model.input_matrix(q);
    const Vector<T, n> generalized_input = input_map * u.template cast<T>();
    Vector<T, n> rv = mass * vdot + bias - generalized_input - d.template cast<T>();
    Vector<T, n> rq = qdot - v;
    if constexpr (m > 0) {
      const Vector<T, m> lambda = y_full.template segment<m>(kLambda);
      const Vector<T, m> mu = y_full.template segment<m>(kMu);
      const Matrix<T, m, n> g_jac = model.constraint_jacobian(q);
      const Matrix<T, m, n> w = constraint_force_matrix(model, q);
      rq += g_jac.transpose() * mu;
      rv += w.transpose() * lambda;
      r.template segment<m>(kLambda) = model.constraints(q);
      r.template segment<m>(kMu) = g_jac * v;
    }
    r.template segment<n>(kQ) = rq;
    r.template segment<n>(kV) = rv;
    if constexpr (nc > 0) r.template segment<nc>(kXc).setZero();
  }

  void structured_plant_jacobian(double cj, const Eigen::Ref<const StateVector>& y, const Eigen::Ref<const StateVector>& yp,
                                 const Input& u, Eigen::Ref<JacobianMatrix> jac) const {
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
    Vector<AD, n> rv_ad = mass_ad * vdot.template cast<AD>() + adm.bias_forces(q_ad, v_ad);
    if constexpr (nu > 0) rv_ad -= adm.input_matrix(q_ad) * u.template cast<AD>();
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
    const Vector<AD, n> h_v = adm.bias_forces(q_const, v_seed);
    for (int i = 0; i < n; ++i) jac.template block<1, n>(kV + i, kV) += h_v(i).derivatives().transpose();
    if constexpr (m > 0) {
      const Vector<double, m> lambda = y.template segment<m>(kLambda);
      const Vector<double, m> mu = y.template segment<m>(kMu);
      const Matrix<AD, m, n> g_ad = adm.constraint_jacobian(q_ad);
      const Matrix<AD, m, n> w_ad = constraint_force_matrix(adm, q_ad);
      const Vector<AD, n> gt_mu = g_ad.transpose() * mu.template cast<AD>();
      const Vector<AD, n> wt_lambda = w_ad.transpose() * lambda.template cast<AD>();
      const Vector<AD, m> g_v = g_ad * v.template cast<AD>();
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

  void finite_difference_plant_jacobian(double cj, const Eigen::Ref<const StateVector>& y,
                                        const Eigen::Ref<const StateVector>& yp, const Input& u, const Coordinates& d,
                                        Eigen::Ref<JacobianMatrix> jac) const {
    // ∂F/∂y + cj ∂F/∂ẏ along e_j equals the directional derivative of F(y + h e_j, ẏ + cj h e_j).
    StateVector yh = y, yph = yp, rp, rm;
    for (int j = 0; j < kSize; ++j) {
      const double h = kFdStep * std::max(1.0, std::abs(y(j)));
      yh(j) = y(j) + h;
      yph(j) = yp(j) + cj * h;
      plant_residual<double>(model_, yh, yph, u, d, rp);
      yh(j) = y(j) - h;
      yph(j) = yp(j) - cj * h;
      plant_residual<double>(model_, yh, yph, u, d, rm);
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
      jac.col(j).template segment<n>(kV) -= input_map * du;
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

  int fail(double t, ResidualFailure why, ControlStatus status) noexcept {
    last_failure_ = why;
    last_control_status_ = status;
    last_failure_time_ = t;
    return 1;  // recoverable: IDA retries with a smaller step, then reports the failure
  }

  static constexpr double kFdStep = 6.0554544523933429e-06;   // cbrt(machine epsilon), central differences
  static constexpr double kSqrtEps = 1.4901161193847656e-08;  // sqrt(machine epsilon), forward differences

  Model model_;
  Controller controller_;
  std::optional<AdModel> ad_model_;
  Input held_input_ = Input::Zero();
  Coordinates held_force_ = Coordinates::Zero();
  SinusoidalDisturbance<n> smooth_{};
  ResidualFailure last_failure_ = ResidualFailure::kNone;
  ControlStatus last_control_status_ = ControlStatus::kOk;
  double last_failure_time_ = 0.0;
};

}  // namespace daectl::sim
