#pragma once
/// \file
/// A sampled force controller fed with a *measured* contact force instead of the force solved
/// consistently with its own output (docs/theory/arm-on-wall.md §9.1, (34)–(35)): the reading at the sample before the
/// new input acts, or the previous sample's reading (one sample of force delay). Wraps any
/// sampled controller that reads one multiplier (e.g. `TsmForcePosition`); measurements in
/// docs/arm-force-position.md.
///
/// An inner controller that follows a reference (`Inner::Reference`, core/reference.hpp) makes
/// the wrapper follow the same one: it declares `using Reference = typename Inner::Reference;`
/// and hands the sample r it is given to the inner law unchanged. An inner controller without a
/// reference gives a wrapper without one.

#include <cmath>
#include <concepts>
#include <string>
#include <utility>

#include "daectl/core/controller.hpp"
#include "daectl/core/reference.hpp"
#include "daectl/core/types.hpp"

namespace daectl::controllers {

namespace detail {
/// `Reference` of a wrapper: the inner controller's, and none if the inner one follows none.
template <class Inner>
struct ForwardedReference {};
template <FollowsReference Inner>
struct ForwardedReference<Inner> {
  using Reference = typename Inner::Reference;
};

/// The trailing reference arguments of a wrapper's member: one `Inner::Reference`, or none.
template <class Inner, class... R>
concept InnerReferenceArguments =
    (FollowsReference<Inner> && sizeof...(R) == 1 && (std::same_as<R, reference_of_t<Inner>> && ...)) ||
    (!FollowsReference<Inner> && sizeof...(R) == 0);
}  // namespace detail

/// Which contact force a sampled force controller sees at sample t_k (docs/theory/arm-on-wall.md §9.1).
enum class ForceMeasurement {
  /// λ(t_k⁻) = Λ(q_k, q̇_k, U_{k−1}): the force at the sample, measured before the new torque
  /// acts (a force sensor read at t_k; the algebraic loop is broken by the held torque).
  kAtSampleBeforeUpdate,
  /// λ(t_{k−1}⁻): the reading of the previous sample (one sample of force delay on top).
  kPreviousSample,
};

/// A sampled force controller fed with a measured, not a consistent, contact force: wraps
/// `Inner` (e.g. TsmForcePosition) and declares no multiplier feed-through, so the loop no
/// longer solves λ_k = Λ(q_k, q̇_k, U(λ_k)). With `kPreviousSample` the reading of the last
/// sample is kept as an extra state entry (the last one) and used at the next sample.
/// The inner controller's state (ΔF too) advances with the same force it was given, and with
/// the same reference sample r (`Reference`, if `Inner` follows one; the members then take r as
/// their last argument). Sampled mode only (the delay is a discrete-time element).
template <class Inner>
class SampledForceSensor : public detail::ForwardedReference<Inner> {
 public:
  static constexpr int kInnerStates = Inner::kNumStates;
  static constexpr int kNumStates = kInnerStates + 1;
  static constexpr bool kFeedsThroughMultipliers = false;
  using State = Vector<double, kNumStates>;
  using Measurement = typename Inner::Measurement;
  using Output = typename Inner::Output;

  SampledForceSensor(Inner inner, ForceMeasurement measurement) : inner_(std::move(inner)), measurement_(measurement) {}

  /// The inner initial state and, as the first stored reading, the force at t0.
  template <class... R>
    requires detail::InnerReferenceArguments<Inner, R...>
  [[nodiscard]] State initial_state(double t0, const Measurement& y, const R&... r) const {
    State x;
    x.template head<kInnerStates>() = inner_.initial_state(t0, y, r...);
    x(kInnerStates) = y.lambda(0);
    return x;
  }

  template <class... R>
    requires detail::InnerReferenceArguments<Inner, R...>
  [[nodiscard]] Output compute(double t, const Measurement& y, const State& x, const R&... r) const noexcept {
    return inner_.compute(t, seen(y, x), x.template head<kInnerStates>(), r...);
  }

  /// Advances the inner state with the force it saw, then stores this sample's reading; the
  /// inner status, or kNotFinite for a non-finite reading (x unchanged in both cases).
  template <class... R>
    requires detail::InnerReferenceArguments<Inner, R...>
  ControlStatus advance_state(double t, double ts, const Measurement& y, State& x, const R&... r) const noexcept {
    if (!std::isfinite(y.lambda(0))) return ControlStatus::kNotFinite;
    typename Inner::State xi = x.template head<kInnerStates>();
    const ControlStatus inner_status = advance_controller_state(inner_, t, ts, seen(y, x), xi, r...);
    if (inner_status != ControlStatus::kOk) return inner_status;
    x.template head<kInnerStates>() = xi;
    x(kInnerStates) = y.lambda(0);
    return ControlStatus::kOk;
  }

  /// The inner controller's failure description (only if it has one).
  template <class... R>
    requires detail::InnerReferenceArguments<Inner, R...> &&
             requires(const Inner& c, double t, const Measurement& y, const typename Inner::State& xi, const R&... r) {
               { c.describe_failure(t, y, xi, r...) } -> std::convertible_to<std::string>;
             }
  [[nodiscard]] std::string describe_failure(double t, const Measurement& y, const State& x, const R&... r) const {
    return inner_.describe_failure(t, seen(y, x), x.template head<kInnerStates>(), r...);
  }

  [[nodiscard]] const Inner& inner() const noexcept { return inner_; }
  [[nodiscard]] ForceMeasurement measurement() const noexcept { return measurement_; }

 private:
  [[nodiscard]] Measurement seen(const Measurement& y, const State& x) const noexcept {
    Measurement m = y;
    if (measurement_ == ForceMeasurement::kPreviousSample) m.lambda(0) = x(kInnerStates);
    return m;
  }

  Inner inner_;
  ForceMeasurement measurement_;
};

}  // namespace daectl::controllers
