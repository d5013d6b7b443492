#pragma once
/// \file
/// The controller interface used by the closed-loop simulator (docs/design.md P3, P5).
///
/// A controller is a value type with explicit internal state `State`
/// (`Eigen::Matrix<double, kNumStates, 1>`, possibly of size 0) and a measurement
/// `PlantMeasurement` of the plant: coordinates q, velocities v and multipliers λ
/// (the arm's contact force is measured, docs/theory/arm-on-wall.md §1, (33); the other controllers ignore λ).
///
/// A controller that follows a reference declares `using Reference = <sample type>;` and takes
/// the sample r as the last argument of the four members below (core/reference.hpp); the loop
/// evaluates the reference generator once per sample and passes the same r to each.
///
/// | member | when it runs | contract |
/// |---|---|---|
/// | `initial_state(t0, y[, r])` | once, before the first sample | may latch values at t0 |
/// | `compute(t, y, x[, r])` | every sample (sampled) or every residual evaluation (continuous) | `noexcept`, no heap; returns `ControlOutput<nu>` or a type derived from it (e.g. `ControlOutputWithTerms<nu, nr>`, which adds the reference and error it used); the loop logs the whole value in `LoopSample::control` |
/// | `advance_state(t, Ts, y, x[, r])` | sampled mode, after the input of [t, t+Ts) is computed | `noexcept`, no heap; advances x to t+Ts with u held; returns `ControlStatus` (a status other than kOk stops the loop, x unchanged) or `void` for an update that cannot fail |
/// | `state_derivative(t, y, x[, r])` | continuous mode only (optional member) | `noexcept`, smooth in (y, x) |
/// | `compute_and_state_derivative(t, y, x[, r])` | optional, continuous mode | both results from one evaluation (`ControlAndRate`) |
/// | `describe_failure(t, y, x[, r])` | optional; after a failed `compute` | returns a std::string for the error message |
/// | `kFeedsThroughMultipliers` | optional `static constexpr bool` | the control reads λ; the sampled loop then solves λ_k = Λ(q_k, v_k, u(λ_k)) with the plant's KKT system before holding u_k |
///
/// When `compute` fails it returns a non-kOk status (and u = 0); the simulator does not hold
/// the previous input but stops with a `SimulationError` naming the time and the reason.
///
/// A controller that has `state_derivative` and is smooth may run inside the DAE residual
/// (continuous mode); its state is then integrated by IDA as extra differential unknowns.
/// Non-smooth laws (sgn, terminal powers) must run sampled (docs/theory/ggl-sampled-loop.md §5.3).

#include <concepts>
#include <string>
#include <type_traits>
#include <utility>

#include "daectl/core/reference.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"

namespace daectl {

/// What a controller measures of the plant at one instant.
template <int N, int M>
struct PlantMeasurement {
  Vector<double, N> q = Vector<double, N>::Zero();       ///< coordinates [m or rad]
  Vector<double, N> v = Vector<double, N>::Zero();       ///< velocities [m/s or rad/s]
  Vector<double, M> lambda = Vector<double, M>::Zero();  ///< multipliers (model units)
};

/// Result of one controller evaluation: the input to hold and whether it is usable.
///
/// A law that computes its terms first builds its output with `from`: `return Output::from(e.status, e.u);`.
template <int NU>
struct ControlOutput {
  Vector<double, NU> u = Vector<double, NU>::Zero();
  ControlStatus status = ControlStatus::kOk;

  /// The output of a law whose terms ended with `status` and input `u`: u as given if the
  /// status is kOk, else zero u with that status (`compute`'s contract). `u` is not read on failure.
  template <class Derived>
  [[nodiscard]] static ControlOutput from(ControlStatus status, const Eigen::MatrixBase<Derived>& u) noexcept {
    ControlOutput out;
    out.status = status;
    if (status == ControlStatus::kOk) out.u = u;
    return out;
  }
};

/// A control output that also carries what the law saw as vectors: its reference and its error
/// (sizes and meaning are the controller's, e.g. θ_d and θ_d − θ of a joint-space law). They are
/// logged in `LoopSample::control` and as columns of the recorded trajectory.
template <int NU, int NR>
struct ControlOutputWithTerms : ControlOutput<NU> {
  Vector<double, NR> reference = Vector<double, NR>::Zero();
  Vector<double, NR> error = Vector<double, NR>::Zero();

  /// As `ControlOutput::from` (u only on kOk, else zero u), with the reference and the error
  /// the law used; those two are kept as given whatever the status (what the law saw).
  template <class DerivedU, class DerivedR, class DerivedE>
  [[nodiscard]] static ControlOutputWithTerms from(ControlStatus status, const Eigen::MatrixBase<DerivedU>& u,
                                                   const Eigen::MatrixBase<DerivedR>& reference,
                                                   const Eigen::MatrixBase<DerivedE>& error) noexcept {
    ControlOutputWithTerms out;
    static_cast<ControlOutput<NU>&>(out) = ControlOutput<NU>::from(status, u);
    out.reference = reference;
    out.error = error;
    return out;
  }
};

namespace detail {
// Overload resolution finds the ControlOutputWithTerms base of an output type (the type itself
// or any struct derived from it, e.g. one that adds more logged values); anything else has none.
template <int NU, int NR>
std::integral_constant<int, NR> terms_size_of_base(const ControlOutputWithTerms<NU, NR>*);
std::integral_constant<int, 0> terms_size_of_base(const void*);
template <class T>
struct control_terms_size : decltype(terms_size_of_base(static_cast<const T*>(nullptr))) {};
}  // namespace detail

/// NR of a controller whose `compute` returns `ControlOutputWithTerms<NU, NR>`, else 0.
template <class C, int N, int M>
constexpr int control_terms_size();

/// The output and the state derivative of a continuous controller from one evaluation.
template <int NU, int NC>
struct ControlAndRate {
  ControlOutput<NU> control;
  Vector<double, NC> state_rate = Vector<double, NC>::Zero();
};

/// True for a controller whose output depends on the measured multipliers within the same
/// instant (a force controller on a rigid contact).
template <class C>
constexpr bool feeds_through_multipliers() {
  if constexpr (requires { C::kFeedsThroughMultipliers; }) {
    return C::kFeedsThroughMultipliers;
  } else {
    return false;
  }
}

// ---- calls that hand the reference to a controller that follows one ---------------------------

/// `initial_state(t0, y[, r])`.
template <class C, class Measurement>
typename C::State controller_initial_state(const C& controller, double t0, const Measurement& y,
                                           const reference_of_t<C>& r) {
  if constexpr (FollowsReference<C>) {
    return controller.initial_state(t0, y, r);
  } else {
    (void)r;
    return controller.initial_state(t0, y);
  }
}

/// `compute(t, y, x[, r])`.
template <class C, class Measurement>
auto compute_control(const C& controller, double t, const Measurement& y, const typename C::State& x,
                     const reference_of_t<C>& r) noexcept {
  if constexpr (FollowsReference<C>) {
    return controller.compute(t, y, x, r);
  } else {
    (void)r;
    return controller.compute(t, y, x);
  }
}

/// `advance_state(t, ts, y, x[, r])`'s status, or kOk for one that returns nothing.
template <class C, class Measurement>
ControlStatus advance_controller_state(const C& controller, double t, double ts, const Measurement& y,
                                       typename C::State& x, const reference_of_t<C>& r) noexcept {
  auto advance = [&] {
    if constexpr (FollowsReference<C>) {
      return controller.advance_state(t, ts, y, x, r);
    } else {
      (void)r;
      return controller.advance_state(t, ts, y, x);
    }
  };
  if constexpr (std::is_same_v<decltype(advance()), ControlStatus>) {
    return advance();
  } else {
    advance();
    return ControlStatus::kOk;
  }
}

/// `advance_state(t, ts, y, x)`'s status for a controller that follows no reference.
template <class C, class Measurement>
  requires(!FollowsReference<C>)
ControlStatus advance_controller_state(const C& controller, double t, double ts, const Measurement& y,
                                       typename C::State& x) noexcept {
  return advance_controller_state(controller, t, ts, y, x, NoReference{});
}

/// `describe_failure(t, y, x[, r])` if the controller has it, else an empty string.
template <class C, class Measurement>
std::string describe_control_failure(const C& controller, double t, const Measurement& y, const typename C::State& x,
                                     const reference_of_t<C>& r) {
  if constexpr (FollowsReference<C>) {
    if constexpr (requires { { controller.describe_failure(t, y, x, r) } -> std::convertible_to<std::string>; }) {
      return controller.describe_failure(t, y, x, r);
    }
  } else if constexpr (requires { { controller.describe_failure(t, y, x) } -> std::convertible_to<std::string>; }) {
    (void)r;
    return controller.describe_failure(t, y, x);
  }
  return {};
}

template <class C, int N, int M>
constexpr int control_terms_size() {
  using Result = decltype(compute_control(std::declval<const C&>(), 0.0, std::declval<const PlantMeasurement<N, M>&>(),
                                          std::declval<const typename C::State&>(),
                                          std::declval<const reference_of_t<C>&>()));
  return detail::control_terms_size<std::remove_cvref_t<Result>>::value;
}

// clang-format off
namespace detail {
template <class C, int N, int M, int NU>
concept SampledLawWithoutReference =
    !FollowsReference<C> &&
    requires(const C& c, double t, const PlantMeasurement<N, M>& y,
             const typename C::State& x, typename C::State& x_mut) {
      { c.initial_state(t, y) } -> std::same_as<typename C::State>;
      { c.compute(t, y, x) } noexcept -> std::derived_from<ControlOutput<NU>>;
      { c.advance_state(t, t, y, x_mut) } noexcept;
      requires std::same_as<decltype(c.advance_state(t, t, y, x_mut)), ControlStatus> ||
               std::same_as<decltype(c.advance_state(t, t, y, x_mut)), void>;
    };

template <class C, int N, int M, int NU>
concept SampledLawWithReference =
    FollowsReference<C> &&
    requires(const C& c, double t, const PlantMeasurement<N, M>& y,
             const typename C::State& x, typename C::State& x_mut, const typename C::Reference& r) {
      { c.initial_state(t, y, r) } -> std::same_as<typename C::State>;
      { c.compute(t, y, x, r) } noexcept -> std::derived_from<ControlOutput<NU>>;
      { c.advance_state(t, t, y, x_mut, r) } noexcept;
      requires std::same_as<decltype(c.advance_state(t, t, y, x_mut, r)), ControlStatus> ||
               std::same_as<decltype(c.advance_state(t, t, y, x_mut, r)), void>;
    };
}  // namespace detail

/// A law the sampled loop can run: with or without a reference input (table above).
template <class C, int N, int M, int NU>
concept SampledController =
    std::is_same_v<std::remove_cv_t<decltype(C::kNumStates)>, int> &&
    std::same_as<typename C::State, Vector<double, C::kNumStates>> &&
    (detail::SampledLawWithoutReference<C, N, M, NU> || detail::SampledLawWithReference<C, N, M, NU>);

/// A sampled law that can also run inside the DAE residual: it has `state_derivative`.
template <class C, int N, int M, int NU>
concept ContinuousController =
    SampledController<C, N, M, NU> &&
    (requires(const C& c, double t, const PlantMeasurement<N, M>& y, const typename C::State& x) {
       { c.state_derivative(t, y, x) } noexcept -> std::same_as<typename C::State>;
     } ||
     requires(const C& c, double t, const PlantMeasurement<N, M>& y, const typename C::State& x,
              const reference_of_t<C>& r) {
       { c.state_derivative(t, y, x, r) } noexcept -> std::same_as<typename C::State>;
     });
// clang-format on

}  // namespace daectl
