#pragma once
/// \file
/// A controller fused with its reference generator: `bind_reference(controller, generator)`.
///
/// The result is a controller with no reference input (core/controller.hpp): each member
/// evaluates the generator at its own t and calls the law with that sample. The closed loop
/// uses it to run a reference-following law inside the DAE residual (continuous mode); user
/// code may use it where one object is wanted. The sampled loop does not need it: it evaluates
/// the generator once per sample itself.
///
/// An unavailable reference makes `compute` return kReferenceUnavailable (u = 0) and
/// `advance_state` return that status with x unchanged; `initial_state` throws
/// std::domain_error with the generator's description.

#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "daectl/core/controller.hpp"
#include "daectl/core/reference.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/status.hpp"

namespace daectl {

template <FollowsReference Controller, ReferenceGenerator<typename Controller::Reference> Generator>
class BoundReference {
 public:
  /// Not `Reference`: the bound controller takes no reference input.
  using FollowedReference = typename Controller::Reference;
  static constexpr int kNumStates = Controller::kNumStates;
  using State = typename Controller::State;
  static constexpr bool kFeedsThroughMultipliers = feeds_through_multipliers<Controller>();

  BoundReference(Controller controller, Generator generator)
      : controller_(std::move(controller)), generator_(std::move(generator)) {}

  template <class Measurement>
  [[nodiscard]] State initial_state(double t0, const Measurement& y) const {
    FollowedReference r{};
    const KinematicStatus status = evaluate_reference(generator_, t0, r);
    if (status != KinematicStatus::kOk) {
      throw std::domain_error("reference unavailable at t = " + format_number(t0) +
                              " s: " + describe_reference_failure(generator_, t0, status));
    }
    return controller_.initial_state(t0, y, r);
  }

  template <class Measurement>
  [[nodiscard]] auto compute(double t, const Measurement& y, const State& x) const noexcept {
    FollowedReference r{};
    if (evaluate_reference(generator_, t, r) != KinematicStatus::kOk) {
      std::remove_cvref_t<decltype(controller_.compute(t, y, x, r))> out{};
      out.status = ControlStatus::kReferenceUnavailable;
      return out;
    }
    return controller_.compute(t, y, x, r);
  }

  template <class Measurement>
  ControlStatus advance_state(double t, double ts, const Measurement& y, State& x) const noexcept {
    FollowedReference r{};
    if (evaluate_reference(generator_, t, r) != KinematicStatus::kOk) return ControlStatus::kReferenceUnavailable;
    return advance_controller_state(controller_, t, ts, y, x, r);
  }

  /// Only for a law that has `state_derivative(t, y, x, r)`; zero where the reference is
  /// unavailable (the status comes from `compute`).
  template <class Measurement>
    requires requires(const Controller& c, double t, const Measurement& y, const State& x, const FollowedReference& r) {
      { c.state_derivative(t, y, x, r) } noexcept -> std::same_as<State>;
    }
  [[nodiscard]] State state_derivative(double t, const Measurement& y, const State& x) const noexcept {
    FollowedReference r{};
    if (evaluate_reference(generator_, t, r) != KinematicStatus::kOk) return State::Zero();
    return controller_.state_derivative(t, y, x, r);
  }

  /// Only for a law that has `compute_and_state_derivative(t, y, x, r)`: both from one
  /// evaluation of the reference and the law (the continuous loop's residual calls this).
  template <class Measurement>
    requires requires(const Controller& c, double t, const Measurement& y, const State& x, const FollowedReference& r) {
      { c.compute_and_state_derivative(t, y, x, r) } noexcept;
    }
  [[nodiscard]] auto compute_and_state_derivative(double t, const Measurement& y, const State& x) const noexcept {
    FollowedReference r{};
    if (evaluate_reference(generator_, t, r) != KinematicStatus::kOk) {
      std::remove_cvref_t<decltype(controller_.compute_and_state_derivative(t, y, x, r))> out{};
      out.control.status = ControlStatus::kReferenceUnavailable;
      return out;
    }
    return controller_.compute_and_state_derivative(t, y, x, r);
  }

  template <class Measurement>
  [[nodiscard]] std::string describe_failure(double t, const Measurement& y, const State& x) const {
    FollowedReference r{};
    const KinematicStatus status = evaluate_reference(generator_, t, r);
    if (status != KinematicStatus::kOk) {
      return "reference unavailable at t = " + format_number(t) + " s: " + describe_reference_failure(generator_, t, status);
    }
    return describe_control_failure(controller_, t, y, x, r);
  }

  [[nodiscard]] const Controller& controller() const noexcept { return controller_; }
  [[nodiscard]] const Generator& generator() const noexcept { return generator_; }

 private:
  Controller controller_;
  Generator generator_;
};

/// `controller` following `generator`, as one controller without a reference input.
template <FollowsReference Controller, ReferenceGenerator<typename Controller::Reference> Generator>
BoundReference<Controller, Generator> bind_reference(Controller controller, Generator generator) {
  return {std::move(controller), std::move(generator)};
}

}  // namespace daectl
