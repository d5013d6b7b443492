#pragma once
/// \file
/// References as inputs of the closed loop (docs/design.md P3; docs/architecture.md).
///
/// A control law does not own what it tracks. A controller that follows a reference declares
/// the type of one reference sample, `using Reference = ...;` (e.g.
/// `trajectories::JointReference`: θ_d, θ̇_d, θ̈_d), and takes it as the last argument of
/// `initial_state`, `compute`, `advance_state` and `state_derivative`. A *reference generator*
/// produces that sample at a time t; the simulator evaluates it once per sample and hands the
/// same value to the controller and to the observer (`LoopSample::reference`), in the manner
/// of the `desired_state` input port of Drake's controllers. One law can so follow any
/// generator of its reference type.
///
/// A generator has one of two forms:
///
/// | form | for | failure |
/// |---|---|---|
/// | `KinematicStatus evaluate(double t, R& out) const noexcept` | references that can fail (inverse kinematics of a path) | a status other than kOk; optional `std::string describe_failure(double t) const` says why |
/// | `R evaluate(double t) const noexcept` | closed-form paths that cannot fail | none (the law checks finiteness) |
///
/// `bind_reference(controller, generator)` fuses the two into a controller with no reference
/// input, for code that wants the one-object form (and for the continuous mode, where the law
/// runs inside the DAE residual).

#include <concepts>
#include <string>
#include <type_traits>
#include <utility>

#include "daectl/core/status.hpp"

namespace daectl {

/// The reference of a controller that tracks nothing.
struct NoReference {};

/// A controller that takes a reference sample as input (`typename C::Reference`).
template <class C>
concept FollowsReference = requires { typename C::Reference; };

/// The reference sample type of a controller: `C::Reference`, or `NoReference`.
template <class C>
struct reference_of {
  using type = NoReference;
};
template <FollowsReference C>
struct reference_of<C> {
  using type = typename C::Reference;
};
template <class C>
using reference_of_t = typename reference_of<C>::type;

// clang-format off
/// A generator of reference samples of type R, in either form (file comment).
template <class G, class R>
concept ReferenceGenerator =
    std::copy_constructible<G> &&
    (requires(const G& g, double t, R& out) { { g.evaluate(t, out) } noexcept -> std::same_as<KinematicStatus>; } ||
     requires(const G& g, double t) { { g.evaluate(t) } noexcept -> std::convertible_to<R>; });
// clang-format on

/// The generator of a loop whose controller tracks nothing.
struct NoReferenceGenerator {
  [[nodiscard]] KinematicStatus evaluate(double /*t*/, NoReference& /*out*/) const noexcept {
    return KinematicStatus::kOk;
  }
};

/// Evaluates either form of generator into `out`; kOk for the form that cannot fail.
template <class R, ReferenceGenerator<R> G>
KinematicStatus evaluate_reference(const G& generator, double t, R& out) noexcept {
  if constexpr (requires { { generator.evaluate(t, out) } noexcept -> std::same_as<KinematicStatus>; }) {
    return generator.evaluate(t, out);
  } else {
    out = generator.evaluate(t);
    return KinematicStatus::kOk;
  }
}

/// Why the generator failed at t: its own `describe_failure(t)` if it has one, else the status.
template <class G>
std::string describe_reference_failure(const G& generator, double t, KinematicStatus status) {
  if constexpr (requires { { generator.describe_failure(t) } -> std::convertible_to<std::string>; }) {
    return generator.describe_failure(t);
  } else {
    return std::string(to_string(status));
  }
}

}  // namespace daectl
