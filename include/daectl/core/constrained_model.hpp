#pragma once
/// \file
/// The model interface: what the simulator needs from a constrained mechanical model.
///
/// A model describes (docs/model-interface.md)
/// \f[
///   M(q)\,\dot v + h(q, v) + W(q, t)^T \lambda = B(q)\,u + d, \qquad \dot q = v, \qquad g(q, t) = 0,
/// \f]
/// with n coordinates q, n velocities v, m holonomic constraints g with Jacobian
/// G = ∂g/∂q, m multipliers λ, nu inputs u and a generalized disturbance force d (supplied by
/// the simulator). The constraints are scleronomic (g(q)) or, optionally, rheonomic (g(q, t):
/// prescribed motion, a moving wall).
///
/// Required members of a model type `M` (all `const`, pure, returning fixed-size Eigen values of
/// exactly the sizes below; arguments are `const Vector<Scalar, n>&`):
///
/// | member | meaning | size |
/// |---|---|---|
/// | `using Scalar` | scalar type (double, or an AutoDiff type after `cast`) | |
/// | `kNumCoordinates`, `kNumConstraints`, `kNumInputs` | n, m, nu (`static constexpr int`) | |
/// | `mass_matrix(q)` | M(q), symmetric positive definite | n x n |
/// | `bias_forces(q, v)` or `bias_forces(q, v, t)` | h = C(q,v) v + gravity + damping (everything on the left but M v̇); the second form for forces that depend on time explicitly | n |
/// | `input_matrix(q)` | B(q): generalized force of the inputs is B u | n x nu |
///
/// and one of two sets of constraint members:
///
/// | scleronomic | rheonomic (t in s, a `double`) | meaning | size |
/// |---|---|---|---|
/// | `constraints(q)` | `constraints(q, t)` | g | m |
/// | `constraint_jacobian(q)` | `constraint_jacobian(q, t)` | G = ∂g/∂q | m x n |
/// | — | `constraint_time_derivative(q, t)` | ∂g/∂t: the velocity constraint is G v + ∂g/∂t = 0 | m |
/// | `constraint_bias(q, v)` | `constraint_bias(q, v, t)` | b with G v̇ + b = 0 the acceleration constraint: Ġ v, plus 2 (∂G/∂t) v + ∂²g/∂t² when rheonomic | m |
///
/// Optional members, detected at compile time:
///
/// | member | default when absent |
/// |---|---|
/// | `constraint_force_matrix(q)` or, rheonomic, `(q, t)` (W, m x n, same row space as G) | W = G |
/// | `project_positions(q)` onto g = 0 (scleronomic models) | Gauss–Newton with dq = -Gᵀ(GGᵀ)⁻¹g |
/// | `project_velocities(q, v)` onto G v = 0 (scleronomic models) | v - Gᵀ(GGᵀ)⁻¹ G v |
/// | `template <class T> cast() const` returning the model on scalar T | the simulator's Jacobian falls back to central differences |
///
/// Sign convention: the constraint force on the left-hand side is +Wᵀλ. A model in which the
/// multiplier pushes (e.g. a contact force λ > 0 on a wall) returns the corresponding W.
///
/// `check_constrained_model<M>()` explains, one member at a time, why a type is not a model
/// (the simulator calls it first, so a wrong size is reported by name, not by Eigen).

#include <concepts>
#include <type_traits>

#include "daectl/core/types.hpp"

namespace daectl {

/// E is an Eigen expression or matrix of exactly Rows x Cols at compile time, convertible to
/// `Matrix<Scalar, Rows, Cols>` (fixed size: a dynamic-size result does not qualify).
template <class E, class Scalar, int Rows, int Cols>
concept EigenOfSize = requires {
  std::remove_cvref_t<E>::RowsAtCompileTime;
  std::remove_cvref_t<E>::ColsAtCompileTime;
} && (std::remove_cvref_t<E>::RowsAtCompileTime == Rows) && (std::remove_cvref_t<E>::ColsAtCompileTime == Cols) &&
                      std::convertible_to<E, Matrix<Scalar, Rows, Cols>>;

// clang-format off
/// The dimensions: `Scalar`, and n > 0, m ∈ [0, n], nu ≥ 0 as `static constexpr int`.
template <class M>
concept ModelDimensions =
    requires { typename M::Scalar; } &&
    std::is_same_v<std::remove_cv_t<decltype(M::kNumCoordinates)>, int> &&
    std::is_same_v<std::remove_cv_t<decltype(M::kNumConstraints)>, int> &&
    std::is_same_v<std::remove_cv_t<decltype(M::kNumInputs)>, int> &&
    (M::kNumCoordinates > 0) && (M::kNumConstraints >= 0) && (M::kNumInputs >= 0) &&
    (M::kNumConstraints <= M::kNumCoordinates);

template <class M>
using ModelCoordinates = Vector<typename M::Scalar, M::kNumCoordinates>;

/// h(q, v, t): forces that depend on time explicitly (a spring anchored to a moving point).
template <class M>
concept HasTimeDependentForces =
    ModelDimensions<M> && requires(const M& model, const ModelCoordinates<M>& q, const ModelCoordinates<M>& v, double t) {
      { model.bias_forces(q, v, t) } -> EigenOfSize<typename M::Scalar, M::kNumCoordinates, 1>;
    };

/// M(q), h(q, v) (or h(q, v, t)) and B(q) of the right sizes.
template <class M>
concept HasModelDynamics =
    ModelDimensions<M> &&
    requires(const M& model, const ModelCoordinates<M>& q) {
      { model.mass_matrix(q) } -> EigenOfSize<typename M::Scalar, M::kNumCoordinates, M::kNumCoordinates>;
      { model.input_matrix(q) } -> EigenOfSize<typename M::Scalar, M::kNumCoordinates, M::kNumInputs>;
    } &&
    (HasTimeDependentForces<M> ||
     requires(const M& model, const ModelCoordinates<M>& q, const ModelCoordinates<M>& v) {
       { model.bias_forces(q, v) } -> EigenOfSize<typename M::Scalar, M::kNumCoordinates, 1>;
     });

/// g(q), G(q) and Ġ v of the right sizes (time-independent constraints).
template <class M>
concept HasScleronomicConstraints =
    ModelDimensions<M> &&
    requires(const M& model, const ModelCoordinates<M>& q, const ModelCoordinates<M>& v) {
      { model.constraints(q) } -> EigenOfSize<typename M::Scalar, M::kNumConstraints, 1>;
      { model.constraint_jacobian(q) } -> EigenOfSize<typename M::Scalar, M::kNumConstraints, M::kNumCoordinates>;
      { model.constraint_bias(q, v) } -> EigenOfSize<typename M::Scalar, M::kNumConstraints, 1>;
    };

/// g(q, t), G(q, t), ∂g/∂t and the acceleration bias b(q, v, t) (time-dependent constraints).
template <class M>
concept HasRheonomicConstraints =
    ModelDimensions<M> &&
    requires(const M& model, const ModelCoordinates<M>& q, const ModelCoordinates<M>& v, double t) {
      { model.constraints(q, t) } -> EigenOfSize<typename M::Scalar, M::kNumConstraints, 1>;
      { model.constraint_jacobian(q, t) } -> EigenOfSize<typename M::Scalar, M::kNumConstraints, M::kNumCoordinates>;
      { model.constraint_time_derivative(q, t) } -> EigenOfSize<typename M::Scalar, M::kNumConstraints, 1>;
      { model.constraint_bias(q, v, t) } -> EigenOfSize<typename M::Scalar, M::kNumConstraints, 1>;
    };

template <class M>
concept ConstrainedModel =
    HasModelDynamics<M> && (HasScleronomicConstraints<M> || HasRheonomicConstraints<M>);
// clang-format on

/// The model's constraints depend on time (the rheonomic members are used when both exist).
template <class M>
inline constexpr bool kHasTimeDependentConstraints = HasRheonomicConstraints<M>;

/// The model supplies W different from G for the constraint-force term.
template <class M>
concept HasConstraintForceMatrix =
    ConstrainedModel<M> &&
    (requires(const M& model, const ModelCoordinates<M>& q) {
      { model.constraint_force_matrix(q) } -> EigenOfSize<typename M::Scalar, M::kNumConstraints, M::kNumCoordinates>;
    } || requires(const M& model, const ModelCoordinates<M>& q, double t) {
      { model.constraint_force_matrix(q, t) } -> EigenOfSize<typename M::Scalar, M::kNumConstraints, M::kNumCoordinates>;
    });

/// The model has its own (e.g. closed-form) projection of positions onto g(q) = 0.
template <class M>
concept HasPositionProjection =
    ConstrainedModel<M> && !kHasTimeDependentConstraints<M> && requires(const M& model, const ModelCoordinates<M>& q) {
      { model.project_positions(q) } -> EigenOfSize<typename M::Scalar, M::kNumCoordinates, 1>;
    };

/// The model has its own projection of velocities onto G(q) v = 0.
template <class M>
concept HasVelocityProjection =
    ConstrainedModel<M> && !kHasTimeDependentConstraints<M> && requires(const M& model, const ModelCoordinates<M>& q) {
      { model.project_velocities(q, q) } -> EigenOfSize<typename M::Scalar, M::kNumCoordinates, 1>;
    };

/// The model can be re-instantiated on another scalar type (used for AutoDiff Jacobians).
template <class M, class T>
concept CastableModel = ConstrainedModel<M> && requires(const M& model) {
  { model.template cast<T>() } -> ConstrainedModel;
};

// ---- one call for both kinds of constraints and forces ---------------------------------------
// The simulator evaluates every constraint and force term through these, at time t; a
// scleronomic model ignores t and has ∂g/∂t = 0.

/// h(q, v, t): the model's time-dependent bias forces, or h(q, v).
template <ConstrainedModel M>
Vector<typename M::Scalar, M::kNumCoordinates> bias_forces(const M& model, const ModelCoordinates<M>& q,
                                                           const ModelCoordinates<M>& v, double t) {
  if constexpr (HasTimeDependentForces<M>) {
    return model.bias_forces(q, v, t);
  } else {
    (void)t;
    return model.bias_forces(q, v);
  }
}

/// g(q, t).
template <ConstrainedModel M>
Vector<typename M::Scalar, M::kNumConstraints> constraint_values(const M& model, const ModelCoordinates<M>& q, double t) {
  if constexpr (kHasTimeDependentConstraints<M>) {
    return model.constraints(q, t);
  } else {
    (void)t;
    return model.constraints(q);
  }
}

/// G(q, t) = ∂g/∂q.
template <ConstrainedModel M>
Matrix<typename M::Scalar, M::kNumConstraints, M::kNumCoordinates> constraint_jacobian(const M& model,
                                                                                       const ModelCoordinates<M>& q,
                                                                                       double t) {
  if constexpr (kHasTimeDependentConstraints<M>) {
    return model.constraint_jacobian(q, t);
  } else {
    (void)t;
    return model.constraint_jacobian(q);
  }
}

/// ∂g/∂t (zero for scleronomic constraints).
template <ConstrainedModel M>
Vector<typename M::Scalar, M::kNumConstraints> constraint_time_derivative(const M& model, const ModelCoordinates<M>& q,
                                                                          double t) {
  if constexpr (kHasTimeDependentConstraints<M>) {
    return model.constraint_time_derivative(q, t);
  } else {
    (void)q;
    (void)t;
    return Vector<typename M::Scalar, M::kNumConstraints>::Zero();
  }
}

/// b(q, v, t): the acceleration constraint is G v̇ + b = 0.
template <ConstrainedModel M>
Vector<typename M::Scalar, M::kNumConstraints> constraint_bias(const M& model, const ModelCoordinates<M>& q,
                                                               const ModelCoordinates<M>& v, double t) {
  if constexpr (kHasTimeDependentConstraints<M>) {
    return model.constraint_bias(q, v, t);
  } else {
    (void)t;
    return model.constraint_bias(q, v);
  }
}

/// W(q, t): the model's constraint-force matrix, or G when it has none.
template <ConstrainedModel M>
Matrix<typename M::Scalar, M::kNumConstraints, M::kNumCoordinates> constraint_force_matrix(
    const M& model, const ModelCoordinates<M>& q, double t) {
  if constexpr (requires { { model.constraint_force_matrix(q, t) }; }) {
    return model.constraint_force_matrix(q, t);
  } else if constexpr (requires { { model.constraint_force_matrix(q) }; }) {
    (void)t;
    return model.constraint_force_matrix(q);
  } else {
    return constraint_jacobian(model, q, t);
  }
}

/// B(q) u, the inputs' generalized force, in the model's scalar (`u` is cast to it). Zero for a
/// passive model (nu = 0): there Eigen's product of an n×0 matrix by a 0-vector offsets a null
/// pointer, undefined behaviour that UBSan reports, so every B(q) u of the simulator is formed here.
template <ConstrainedModel M, class Input>
Vector<typename M::Scalar, M::kNumCoordinates> input_force(const M& model, const ModelCoordinates<M>& q, const Input& u) {
  using T = typename M::Scalar;
  if constexpr (M::kNumInputs > 0) {
    return Matrix<T, M::kNumCoordinates, M::kNumInputs>(model.input_matrix(q)) * u.template cast<T>();
  } else {
    (void)model;
    (void)q;
    (void)u;
    return Vector<T, M::kNumCoordinates>::Zero();
  }
}

// ---- readable diagnostics ----------------------------------------------------------------------
namespace detail {
template <class>
inline constexpr bool kDependentFalse = false;

/// Compile-time rows and columns of the result type R.
template <class R>
inline constexpr int kRowsOf = std::remove_cvref_t<R>::RowsAtCompileTime;
template <class R>
inline constexpr int kColsOf = std::remove_cvref_t<R>::ColsAtCompileTime;

/// Instantiated only for a member whose result has the wrong size, so that the compiler's
/// "required from" line shows expected and actual sizes: wrong_size<expected rows, expected
/// cols, actual rows, actual cols>.
template <int ExpectedRows, int ExpectedCols, int ActualRows, int ActualCols>
struct wrong_size {
  static_assert(ExpectedRows == ActualRows && ExpectedCols == ActualCols,
                "daectl model: a member returns the wrong size (template arguments: expected rows, expected "
                "cols, actual rows, actual cols; -1 means a dynamic size, which is not allowed)");
  static constexpr bool value = true;
};

template <class R, int Rows, int Cols>
constexpr bool check_size() {
  if constexpr (!requires { std::remove_cvref_t<R>::RowsAtCompileTime; }) {
    return false;
  } else if constexpr (kRowsOf<R> != Rows || kColsOf<R> != Cols) {
    return !wrong_size<Rows, Cols, kRowsOf<R>, kColsOf<R>>::value;  // fails its static_assert first
  } else {
    return true;
  }
}
}  // namespace detail

namespace detail {
/// The constraint members of check_constrained_model (dimensions and dynamics already checked).
template <class M>
constexpr bool check_constraint_members() {
  constexpr int n = M::kNumCoordinates, m = M::kNumConstraints;
  using Q = ModelCoordinates<M>;
  if constexpr (requires(const M& model, const Q& q, double t) { model.constraints(q, t); }) {
    // Rheonomic constraint members.
    if constexpr (!check_size<decltype(std::declval<const M&>().constraints(std::declval<const Q&>(), 0.0)), m, 1>()) {
      static_assert(kDependentFalse<M>, "daectl model: constraints(q, t) must return kNumConstraints x 1");
      return false;
    } else if constexpr (!requires(const M& model, const Q& q, double t) { model.constraint_jacobian(q, t); }) {
      static_assert(kDependentFalse<M>, "daectl model: has constraints(q, t) but no `constraint_jacobian(q, t) const`");
      return false;
    } else if constexpr (!check_size<decltype(std::declval<const M&>().constraint_jacobian(std::declval<const Q&>(), 0.0)),
                                     m, n>()) {
      static_assert(kDependentFalse<M>,
                    "daectl model: constraint_jacobian(q, t) must return kNumConstraints x kNumCoordinates");
      return false;
    } else if constexpr (!requires(const M& model, const Q& q, double t) { model.constraint_time_derivative(q, t); }) {
      static_assert(kDependentFalse<M>,
                    "daectl model: has constraints(q, t) but no `constraint_time_derivative(q, t) const` (∂g/∂t, m)");
      return false;
    } else if constexpr (!check_size<decltype(std::declval<const M&>().constraint_time_derivative(
                                         std::declval<const Q&>(), 0.0)),
                                     m, 1>()) {
      static_assert(kDependentFalse<M>, "daectl model: constraint_time_derivative(q, t) must return kNumConstraints x 1");
      return false;
    } else if constexpr (!requires(const M& model, const Q& q, double t) { model.constraint_bias(q, q, t); }) {
      static_assert(kDependentFalse<M>, "daectl model: has constraints(q, t) but no `constraint_bias(q, v, t) const` (m)");
      return false;
    } else if constexpr (!check_size<decltype(std::declval<const M&>().constraint_bias(std::declval<const Q&>(),
                                                                                      std::declval<const Q&>(), 0.0)),
                                     m, 1>()) {
      static_assert(kDependentFalse<M>, "daectl model: constraint_bias(q, v, t) must return kNumConstraints x 1");
      return false;
    } else {
      static_assert(ConstrainedModel<M>, "daectl model: a member's scalar type does not convert to Scalar");
      return ConstrainedModel<M>;
    }
  } else if constexpr (!requires(const M& model, const Q& q) { model.constraints(q); }) {
    static_assert(kDependentFalse<M>,
                  "daectl model: missing `constraints(q) const` (or the time-dependent `constraints(q, t) const`)");
    return false;
  } else if constexpr (!check_size<decltype(std::declval<const M&>().constraints(std::declval<const Q&>())), m, 1>()) {
    static_assert(kDependentFalse<M>, "daectl model: constraints(q) must return kNumConstraints x 1");
    return false;
  } else if constexpr (!requires(const M& model, const Q& q) { model.constraint_jacobian(q); }) {
    static_assert(kDependentFalse<M>, "daectl model: missing `constraint_jacobian(q) const` (m x n)");
    return false;
  } else if constexpr (!check_size<decltype(std::declval<const M&>().constraint_jacobian(std::declval<const Q&>())), m,
                                   n>()) {
    static_assert(kDependentFalse<M>,
                  "daectl model: constraint_jacobian(q) must return kNumConstraints x kNumCoordinates");
    return false;
  } else if constexpr (!requires(const M& model, const Q& q) { model.constraint_bias(q, q); }) {
    static_assert(kDependentFalse<M>, "daectl model: missing `constraint_bias(q, v) const` (Ġ v, m)");
    return false;
  } else if constexpr (!check_size<decltype(std::declval<const M&>().constraint_bias(std::declval<const Q&>(),
                                                                                    std::declval<const Q&>())),
                                   m, 1>()) {
    static_assert(kDependentFalse<M>, "daectl model: constraint_bias(q, v) must return kNumConstraints x 1");
    return false;
  } else {
    static_assert(ConstrainedModel<M>, "daectl model: a member's scalar type does not convert to Scalar");
    return ConstrainedModel<M>;
  }
}

/// The force member: h(q, v, t) or h(q, v), of size n.
template <class M>
constexpr bool check_force_member() {
  constexpr int n = M::kNumCoordinates;
  using Q = ModelCoordinates<M>;
  if constexpr (requires(const M& model, const Q& q) { model.bias_forces(q, q, 0.0); }) {
    if constexpr (!check_size<decltype(std::declval<const M&>().bias_forces(std::declval<const Q&>(), std::declval<const Q&>(),
                                                                           0.0)),
                              n, 1>()) {
      static_assert(kDependentFalse<M>, "daectl model: bias_forces(q, v, t) must return kNumCoordinates x 1");
      return false;
    } else {
      return check_constraint_members<M>();
    }
  } else if constexpr (!requires(const M& model, const Q& q) { model.bias_forces(q, q); }) {
    static_assert(kDependentFalse<M>, "daectl model: missing `bias_forces(q, v) const` (or `bias_forces(q, v, t) const`), size n");
    return false;
  } else if constexpr (!check_size<decltype(std::declval<const M&>().bias_forces(std::declval<const Q&>(),
                                                                                std::declval<const Q&>())),
                                   n, 1>()) {
    static_assert(kDependentFalse<M>, "daectl model: bias_forces(q, v) must return kNumCoordinates x 1");
    return false;
  } else {
    return check_constraint_members<M>();
  }
}
}  // namespace detail

/// True for a `ConstrainedModel`; otherwise a `static_assert` that names the first member that
/// is missing or has the wrong size (and the sizes it should have). Call it as
/// `static_assert(daectl::check_constrained_model<MyModel>());` next to your model.
template <class M>
constexpr bool check_constrained_model() {
  using detail::check_size;
  using detail::kDependentFalse;
  if constexpr (!requires { typename M::Scalar; }) {
    static_assert(kDependentFalse<M>, "daectl model: missing `using Scalar = ...;`");
    return false;
  } else if constexpr (!requires { M::kNumCoordinates; M::kNumConstraints; M::kNumInputs; }) {
    static_assert(kDependentFalse<M>,
                  "daectl model: missing `static constexpr int kNumCoordinates, kNumConstraints, kNumInputs`");
    return false;
  } else if constexpr (!ModelDimensions<M>) {
    static_assert(kDependentFalse<M>,
                  "daectl model: kNumCoordinates, kNumConstraints, kNumInputs must be `static constexpr int` with "
                  "kNumCoordinates > 0, 0 <= kNumConstraints <= kNumCoordinates, kNumInputs >= 0");
    return false;
  } else {
    constexpr int n = M::kNumCoordinates, nu = M::kNumInputs;
    using Q = ModelCoordinates<M>;
    if constexpr (!requires(const M& model, const Q& q) { model.mass_matrix(q); }) {
      static_assert(kDependentFalse<M>, "daectl model: missing `mass_matrix(q) const` (n x n)");
      return false;
    } else if constexpr (!check_size<decltype(std::declval<const M&>().mass_matrix(std::declval<const Q&>())), n, n>()) {
      static_assert(kDependentFalse<M>, "daectl model: mass_matrix(q) must return kNumCoordinates x kNumCoordinates");
      return false;
    } else if constexpr (!requires(const M& model, const Q& q) { model.input_matrix(q); }) {
      static_assert(kDependentFalse<M>, "daectl model: missing `input_matrix(q) const` (n x nu)");
      return false;
    } else if constexpr (!check_size<decltype(std::declval<const M&>().input_matrix(std::declval<const Q&>())), n, nu>()) {
      static_assert(kDependentFalse<M>, "daectl model: input_matrix(q) must return kNumCoordinates x kNumInputs");
      return false;
    } else {
      return detail::check_force_member<M>();
    }
  }
}

}  // namespace daectl
