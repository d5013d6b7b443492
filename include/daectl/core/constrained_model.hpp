#pragma once
/// \file
/// The model interface: what the simulator needs from a constrained mechanical model.
///
/// A model describes (dae-with-ida.md §2)
/// \f[
///   M(q)\,\dot v + h(q, v) + W(q)^T \lambda = B(q)\,u + d, \qquad \dot q = v, \qquad g(q) = 0,
/// \f]
/// with n coordinates q, n velocities v, m holonomic scleronomic constraints g(q) with
/// Jacobian G(q) = dg/dq, m multipliers lambda, nu inputs u and a generalized disturbance
/// force d (supplied by the simulator).
///
/// Required members of a model type `M` (all `const`, pure, fixed-size):
///
/// | member | meaning | size |
/// |---|---|---|
/// | `using Scalar` | scalar type (double, or an AutoDiff type after `cast`) | |
/// | `kNumCoordinates`, `kNumConstraints`, `kNumInputs` | n, m, nu (`static constexpr int`) | |
/// | `mass_matrix(q)` | M(q), symmetric positive definite | n x n |
/// | `bias_forces(q, v)` | h = C(q,v) v + gravity + damping (everything on the left but M v̇) | n |
/// | `input_matrix(q)` | B(q): generalized force of the inputs is B u | n x nu |
/// | `constraints(q)` | g(q) | m |
/// | `constraint_jacobian(q)` | G(q) = dg/dq | m x n |
/// | `constraint_bias(q, v)` | Ġ(q, v) v, so that the acceleration constraint is G v̇ + Ġ v = 0 | m |
///
/// Optional members, detected at compile time:
///
/// | member | default when absent |
/// |---|---|
/// | `constraint_force_matrix(q)` (W, m x n, same row space as G) | W = G |
/// | `project_positions(q)` onto g = 0 | Gauss–Newton with dq = -Gᵀ(GGᵀ)⁻¹g |
/// | `project_velocities(q, v)` onto G v = 0 | v - Gᵀ(GGᵀ)⁻¹ G v |
/// | `template <class T> cast() const` returning the model on scalar T | the simulator's Jacobian falls back to finite differences |
///
/// Sign convention: the constraint force on the left-hand side is +Wᵀλ. A model in which the
/// multiplier pushes (e.g. a contact force λ > 0 on a wall, arm-on-wall.md §1) returns the
/// corresponding W (there W = -J_φ^{T+ T}).

#include <concepts>
#include <type_traits>

#include "daectl/core/types.hpp"

namespace daectl {

// clang-format off
template <class M>
concept ConstrainedModel =
    requires { typename M::Scalar; } &&
    std::is_same_v<std::remove_cv_t<decltype(M::kNumCoordinates)>, int> &&
    std::is_same_v<std::remove_cv_t<decltype(M::kNumConstraints)>, int> &&
    std::is_same_v<std::remove_cv_t<decltype(M::kNumInputs)>, int> &&
    (M::kNumCoordinates > 0) && (M::kNumConstraints >= 0) && (M::kNumInputs >= 0) &&
    (M::kNumConstraints <= M::kNumCoordinates) &&
    requires(const M& model,
             const Vector<typename M::Scalar, M::kNumCoordinates>& q,
             const Vector<typename M::Scalar, M::kNumCoordinates>& v) {
      { model.mass_matrix(q) }
          -> std::convertible_to<Matrix<typename M::Scalar, M::kNumCoordinates, M::kNumCoordinates>>;
      { model.bias_forces(q, v) }
          -> std::convertible_to<Vector<typename M::Scalar, M::kNumCoordinates>>;
      { model.input_matrix(q) }
          -> std::convertible_to<Matrix<typename M::Scalar, M::kNumCoordinates, M::kNumInputs>>;
      { model.constraints(q) }
          -> std::convertible_to<Vector<typename M::Scalar, M::kNumConstraints>>;
      { model.constraint_jacobian(q) }
          -> std::convertible_to<Matrix<typename M::Scalar, M::kNumConstraints, M::kNumCoordinates>>;
      { model.constraint_bias(q, v) }
          -> std::convertible_to<Vector<typename M::Scalar, M::kNumConstraints>>;
    };
// clang-format on

/// The model supplies W(q) different from G(q) for the constraint-force term.
template <class M>
concept HasConstraintForceMatrix =
    ConstrainedModel<M> && requires(const M& model, const Vector<typename M::Scalar, M::kNumCoordinates>& q) {
      { model.constraint_force_matrix(q) }
          -> std::convertible_to<Matrix<typename M::Scalar, M::kNumConstraints, M::kNumCoordinates>>;
    };

/// The model has its own (e.g. closed-form) projection of positions onto g(q) = 0.
template <class M>
concept HasPositionProjection =
    ConstrainedModel<M> && requires(const M& model, const Vector<typename M::Scalar, M::kNumCoordinates>& q) {
      { model.project_positions(q) } -> std::convertible_to<Vector<typename M::Scalar, M::kNumCoordinates>>;
    };

/// The model has its own projection of velocities onto G(q) v = 0.
template <class M>
concept HasVelocityProjection =
    ConstrainedModel<M> && requires(const M& model, const Vector<typename M::Scalar, M::kNumCoordinates>& q) {
      { model.project_velocities(q, q) } -> std::convertible_to<Vector<typename M::Scalar, M::kNumCoordinates>>;
    };

/// The model can be re-instantiated on another scalar type (used for AutoDiff Jacobians).
template <class M, class T>
concept CastableModel = ConstrainedModel<M> && requires(const M& model) {
  { model.template cast<T>() };
};

/// W(q): the model's constraint-force matrix, or G(q) when it has none.
template <ConstrainedModel M>
Matrix<typename M::Scalar, M::kNumConstraints, M::kNumCoordinates> constraint_force_matrix(
    const M& model, const Vector<typename M::Scalar, M::kNumCoordinates>& q) {
  if constexpr (HasConstraintForceMatrix<M>) {
    return model.constraint_force_matrix(q);
  } else {
    return model.constraint_jacobian(q);
  }
}

}  // namespace daectl
