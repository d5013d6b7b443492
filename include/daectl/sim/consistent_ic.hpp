#pragma once
/// \file
/// Consistent initial values (y, ẏ) of a GGL system, computed by the library
/// (docs/theory/ggl-sampled-loop.md §4, (7)–(9)). IDACalcIC is not used: in GGL form its Newton matrix is singular.
///
/// 1. positions: the model's own projection, or Gauss–Newton Δq = −Gᵀ(GGᵀ)⁻¹ g(q, t);
/// 2. velocities: the model's own projection, or v ← v − Gᵀ(GGᵀ)⁻¹ (G v + ∂g/∂t);
/// 3. accelerations and multipliers from the KKT system
///    [M Wᵀ; G 0] [a; λ] = [B u + d − h; −b] (b = Ġ v for scleronomic constraints);
/// 4. y = [q; v; λ; μ = 0; x_c], ẏ = [v; a; 0; 0; f_c].
///
/// When a continuous controller's output depends on λ (the arm on the wall), step 3 is a
/// fixed point λ = Λ(u(λ)); it is solved by Newton's method with a difference Jacobian.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "daectl/core/constrained_model.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/core/dense_lu.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"

namespace daectl::sim {

/// Thrown when no consistent state exists (singular KKT matrix, projection diverged).
class ConsistencyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
/// "; rows i, j of G are linearly dependent (rank r of m)": which constraint rows lose rank.
/// Modified Gram–Schmidt with pivoting on the rows of G (the column-pivoted QR of Gᵀ,
/// [GolubVanLoan2013] §5.4.2 in docs/references.md): each step takes the remaining row of
/// largest norm and removes its direction from the others (twice, for orthogonality to
/// rounding); the rows left when the largest remaining norm falls below the threshold are the
/// dependent ones.
/// Rank threshold relative to the largest row norm: rows closer than this to dependent count
/// as dependent (the KKT matrix would have a condition number above ~1e10).
inline constexpr double kRankThreshold = 1e-10;

template <int M, int N>
std::string rank_deficiency_detail(const Matrix<double, M, N>& g) {
  Matrix<double, M, N> rows = g;
  std::array<int, static_cast<std::size_t>(M)> original{};
  for (int i = 0; i < M; ++i) original[static_cast<std::size_t>(i)] = i;
  double first_norm = 0.0;
  int rank = 0;
  for (; rank < M; ++rank) {
    int pivot = rank;
    double largest = rows.row(rank).norm();
    for (int i = rank + 1; i < M; ++i) {
      const double norm = rows.row(i).norm();
      if (norm > largest) {
        largest = norm;
        pivot = i;
      }
    }
    if (rank == 0) first_norm = largest;
    if (!(largest > kRankThreshold * first_norm) || !(largest > 0.0)) break;
    rows.row(rank).swap(rows.row(pivot));
    std::swap(original[static_cast<std::size_t>(rank)], original[static_cast<std::size_t>(pivot)]);
    rows.row(rank) /= largest;
    for (int pass = 0; pass < 2; ++pass) {
      for (int i = rank + 1; i < M; ++i) rows.row(i) -= rows.row(i).dot(rows.row(rank)) * rows.row(rank);
    }
  }
  if (rank >= M) return "";
  std::string dependent;
  for (int k = rank; k < M; ++k) {
    dependent += (k > rank ? ", " : "") + std::to_string(original[static_cast<std::size_t>(k)]);
  }
  return "; the constraint Jacobian has rank " + std::to_string(rank) + " of " + std::to_string(M) +
         ": constraint row(s) " + dependent + " (0-based) depend on the others";
}

/// The names of a model's members as its user wrote them (the time-dependent forms with t).
template <class Model>
struct MemberNames {
  static constexpr bool kT = kHasTimeDependentConstraints<Model>;
  static constexpr const char* constraints = kT ? "constraints(q, t)" : "constraints(q)";
  static constexpr const char* constraint_jacobian = kT ? "constraint_jacobian(q, t)" : "constraint_jacobian(q)";
  static constexpr const char* constraint_bias = kT ? "constraint_bias(q, v, t)" : "constraint_bias(q, v)";
  static constexpr const char* bias_forces = HasTimeDependentForces<Model> ? "bias_forces(q, v, t)" : "bias_forces(q, v)";
};

/// "<member> returned (…) at t = … s" when `value` holds a NaN or an infinity, else "".
template <class Value>
std::string non_finite_return(const char* member, const Value& value, double t) {
  if (value.allFinite()) return "";
  return std::string(member) + " returned " + format_vector(value.reshaped()) + " at t = " + format_number(t) + " s";
}

/// The first member of the KKT system [M Wᵀ; G 0] [a; λ] = [f − h; −b] that is not finite at
/// (q, v, t), with the state: "constraint_bias(q, v) returned (nan) at t = 0.2 s, q = (…), v = (…)";
/// "" when all are finite. Only on failure paths (it evaluates the members again).
template <class Model>
std::string non_finite_kkt_member(const Model& model, const Vector<double, Model::kNumCoordinates>& q,
                                  const Vector<double, Model::kNumCoordinates>& v, double t) {
  using Names = MemberNames<Model>;
  std::string msg = non_finite_return("mass_matrix(q)", model.mass_matrix(q), t);
  if (msg.empty()) msg = non_finite_return(Names::bias_forces, bias_forces(model, q, v, t), t);
  if (msg.empty()) msg = non_finite_return("input_matrix(q)", model.input_matrix(q), t);
  if constexpr (Model::kNumConstraints > 0) {
    if (msg.empty()) msg = non_finite_return(Names::constraint_jacobian, constraint_jacobian(model, q, t), t);
    if (msg.empty() && HasConstraintForceMatrix<Model>) {
      msg = non_finite_return("constraint_force_matrix(q)", constraint_force_matrix(model, q, t), t);
    }
    if (msg.empty()) msg = non_finite_return(Names::constraint_bias, constraint_bias(model, q, v, t), t);
  }
  if (msg.empty()) return "";
  return msg + ", q = " + format_vector(q) + ", v = " + format_vector(v);
}

/// Throws ConsistencyError "<what> at t = … s: <member> returned (…) …, <state()>" if `value` is
/// not finite. `state` is called only then: the projections run at every sample of a
/// re-initialising loop, which must not allocate (tests/alloc).
template <class Value, class StateText>
void require_finite_return(const char* what, const char* member, const Value& value, double t, const StateText& state) {
  if (value.allFinite()) return;
  throw ConsistencyError(std::string(what) + " at t = " + format_number(t) + " s: " + non_finite_return(member, value, t) +
                         ", " + state());
}
}  // namespace detail

/// q projected onto g(q, t) = 0.
template <ConstrainedModel Model>
Vector<double, Model::kNumCoordinates> project_positions(const Model& model, const Vector<double, Model::kNumCoordinates>& q0,
                                                         double t = 0.0) {
  constexpr int n = Model::kNumCoordinates;
  constexpr int m = Model::kNumConstraints;
  if constexpr (m == 0) {
    (void)model;
    (void)t;
    return q0;
  } else if constexpr (HasPositionProjection<Model>) {
    Vector<double, n> q = model.project_positions(q0);
    detail::require_finite_return("position projection", "project_positions(q)", q, t,
                                  [&] { return "q = " + format_vector(q0); });
    return q;
  } else {
    using Names = detail::MemberNames<Model>;
    Vector<double, n> q = q0;
    for (int iter = 0; iter < 50; ++iter) {
      const Vector<double, m> g = constraint_values(model, q, t);
      detail::require_finite_return("position projection", Names::constraints, g, t,
                                    [&] { return "q = " + format_vector(q); });
      if (g.cwiseAbs().maxCoeff() <= 1e-14 * (1.0 + q.cwiseAbs().maxCoeff())) return q;
      const Matrix<double, m, n> gq = constraint_jacobian(model, q, t);
      detail::require_finite_return("position projection", Names::constraint_jacobian, gq, t,
                                    [&] { return "q = " + format_vector(q); });
      const DenseLu<m> lu(gq * gq.transpose());
      if (!(lu.min_abs_pivot() > 0.0)) {
        throw ConsistencyError("position projection at t = " + format_number(t) + " s: G Gᵀ is singular at q = " +
                               format_vector(q) + detail::rank_deficiency_detail(gq));
      }
      q -= gq.transpose() * lu.solve(g);
    }
    const Vector<double, m> g = constraint_values(model, q, t);
    if (g.cwiseAbs().maxCoeff() <= 1e-10) return q;
    throw ConsistencyError("position projection at t = " + format_number(t) + " s did not converge from q = " +
                           format_vector(q0) + " (residual " + format_number(g.cwiseAbs().maxCoeff()) + ")");
  }
}

/// v projected onto G(q, t) v + ∂g/∂t = 0.
template <ConstrainedModel Model>
Vector<double, Model::kNumCoordinates> project_velocities(const Model& model, const Vector<double, Model::kNumCoordinates>& q,
                                                          const Vector<double, Model::kNumCoordinates>& v, double t = 0.0) {
  constexpr int n = Model::kNumCoordinates;
  constexpr int m = Model::kNumConstraints;
  if constexpr (m == 0) {
    (void)model;
    (void)q;
    (void)t;
    return v;
  } else if constexpr (HasVelocityProjection<Model>) {
    Vector<double, n> v_projected = model.project_velocities(q, v);
    detail::require_finite_return("velocity projection", "project_velocities(q, v)", v_projected, t,
                                  [&] { return "q = " + format_vector(q) + ", v = " + format_vector(v); });
    return v_projected;
  } else {
    const Matrix<double, m, n> gq = constraint_jacobian(model, q, t);
    detail::require_finite_return("velocity projection", detail::MemberNames<Model>::constraint_jacobian, gq, t,
                                  [&] { return "q = " + format_vector(q); });
    const DenseLu<m> lu(gq * gq.transpose());
    if (!(lu.min_abs_pivot() > 0.0)) {
      throw ConsistencyError("velocity projection at t = " + format_number(t) + " s: G Gᵀ is singular at q = " +
                             format_vector(q) + detail::rank_deficiency_detail(gq));
    }
    const Vector<double, m> dg_dt = constraint_time_derivative(model, q, t);
    detail::require_finite_return("velocity projection", "constraint_time_derivative(q, t)", dg_dt, t,
                                  [&] { return "q = " + format_vector(q); });
    const Vector<double, m> violation = gq * v + dg_dt;
    return v - gq.transpose() * lu.solve(violation);
  }
}

/// Accelerations and multipliers of the plant for a given generalized applied force
/// f = B u + d (the KKT system docs/theory/ggl-sampled-loop.md (9)).
template <ConstrainedModel Model>
struct AccelerationSolution {
  Vector<double, Model::kNumCoordinates> acceleration;
  Vector<double, Model::kNumConstraints> multipliers;
  bool ok = false;  ///< false: the KKT matrix is singular (singular pose)
};

template <ConstrainedModel Model>
AccelerationSolution<Model> solve_accelerations(const Model& model, const Vector<double, Model::kNumCoordinates>& q,
                                                const Vector<double, Model::kNumCoordinates>& v,
                                                const Vector<double, Model::kNumCoordinates>& applied_force,
                                                double t = 0.0) noexcept {
  constexpr int n = Model::kNumCoordinates;
  constexpr int m = Model::kNumConstraints;
  constexpr int k = n + m;
  Matrix<double, k, k> kkt = Matrix<double, k, k>::Zero();
  Vector<double, k> rhs;
  kkt.template topLeftCorner<n, n>() = model.mass_matrix(q);
  rhs.template head<n>() = applied_force - bias_forces(model, q, v, t);
  if constexpr (m > 0) {
    kkt.template topRightCorner<n, m>() = constraint_force_matrix(model, q, t).transpose();
    kkt.template bottomLeftCorner<m, n>() = constraint_jacobian(model, q, t);
    rhs.template tail<m>() = -constraint_bias(model, q, v, t);
  } else {
    (void)t;
  }
  const DenseLu<k> lu(kkt);
  AccelerationSolution<Model> out;
  out.ok = lu.min_abs_pivot() > 1e-13 * kkt.cwiseAbs().maxCoeff();
  const Vector<double, k> x = lu.solve(rhs);
  out.acceleration = x.template head<n>();
  if constexpr (m > 0) out.multipliers = x.template tail<m>();
  out.ok = out.ok && x.allFinite();
  return out;
}

/// Jump of the accelerations, multipliers and their first time derivatives when the applied
/// generalized force changes at (q, v) from f_old(q, v, t) to f_new(q, v, t). Used to shift the
/// integrator's history across a sampled input jump (IdaStepper::shift_history).
///
/// Values: [M Wᵀ; G 0] [a; λ] = [f − h(q, v); −Ġ v] for both forces with one LU. Rates: the
/// same at (q + ε v, v + ε a) and t + ε, each with its own a, by a forward difference in
/// time (ε = 1e-6 s); the KKT matrix depends on q only, so it is shared again.
template <ConstrainedModel Model>
struct InputJump {
  Vector<double, Model::kNumCoordinates> acceleration;       ///< Δa = Δv̇
  Vector<double, Model::kNumCoordinates> acceleration_rate;  ///< Δȧ
  Vector<double, Model::kNumConstraints> multipliers;        ///< Δλ
  Vector<double, Model::kNumConstraints> multiplier_rate;    ///< Δλ̇
  bool ok = false;
};

namespace detail {
template <ConstrainedModel Model>
struct KktFactor {
  static constexpr int n = Model::kNumCoordinates, m = Model::kNumConstraints, k = n + m;
  DenseLu<k> lu;
  bool ok = false;
  double t = 0.0;
  KktFactor(const Model& model, const Vector<double, n>& q, double time = 0.0) : t(time) {
    Matrix<double, k, k> kkt = Matrix<double, k, k>::Zero();
    kkt.template topLeftCorner<n, n>() = model.mass_matrix(q);
    if constexpr (m > 0) {
      kkt.template topRightCorner<n, m>() = constraint_force_matrix(model, q, t).transpose();
      kkt.template bottomLeftCorner<m, n>() = constraint_jacobian(model, q, t);
    }
    lu.compute(kkt);
    ok = lu.min_abs_pivot() > 1e-13 * kkt.cwiseAbs().maxCoeff();
  }
  /// [a; λ] for applied force f at (q, v) with this factor's q and t.
  Vector<double, k> solve(const Model& model, const Vector<double, n>& q, const Vector<double, n>& v,
                          const Vector<double, n>& f) const {
    Vector<double, k> rhs;
    rhs.template head<n>() = f - bias_forces(model, q, v, t);
    if constexpr (m > 0) rhs.template tail<m>() = -constraint_bias(model, q, v, t);
    return lu.solve(rhs);
  }
};
}  // namespace detail

/// Solves the algebraic loop λ = Λ(λ) between a controller that reads the contact force and
/// the plant's KKT multipliers (docs/theory/arm-on-wall.md (33)–(34)) by Newton's method with a
/// central-difference Jacobian, from `lambda` (updated in place). `multipliers_for(λ)`
/// returns Λ(λ). Returns false if it did not converge in 30 iterations.
template <int M, class MultipliersFor>
bool solve_multiplier_loop(Vector<double, M>& lambda, MultipliersFor&& multipliers_for) {
  for (int iter = 0; iter < 30; ++iter) {
    const Vector<double, M> res = multipliers_for(lambda) - lambda;
    if (!res.allFinite()) return false;
    if (res.cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + lambda.cwiseAbs().maxCoeff())) return true;
    Matrix<double, M, M> jac;
    for (int j = 0; j < M; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(lambda(j)));
      Vector<double, M> lp = lambda, lm = lambda;
      lp(j) += h;
      lm(j) -= h;
      jac.col(j) = ((multipliers_for(lp) - lp) - (multipliers_for(lm) - lm)) / (2.0 * h);
    }
    lambda -= DenseLu<M>(jac).solve(res);
  }
  return false;
}

template <ConstrainedModel Model, class ForceOld, class ForceNew>
InputJump<Model> input_jump(const Model& model, double t, const Vector<double, Model::kNumCoordinates>& q,
                            const Vector<double, Model::kNumCoordinates>& v, ForceOld&& force_old, ForceNew&& force_new) {
  constexpr int n = Model::kNumCoordinates;
  constexpr int m = Model::kNumConstraints;
  constexpr double eps = 1e-6;
  InputJump<Model> out;
  const detail::KktFactor<Model> k0(model, q, t);
  const Vector<double, n + m> x_old = k0.solve(model, q, v, force_old(q, v, t));
  const Vector<double, n + m> x_new = k0.solve(model, q, v, force_new(q, v, t));
  const Vector<double, n> q_eps = q + eps * v;
  const detail::KktFactor<Model> k1(model, q_eps, t + eps);
  const Vector<double, n> a_old = x_old.template head<n>(), a_new = x_new.template head<n>();
  const Vector<double, n> v_old_eps = v + eps * a_old, v_new_eps = v + eps * a_new;
  const Vector<double, n + m> x_old_eps = k1.solve(model, q_eps, v_old_eps, force_old(q_eps, v_old_eps, t + eps));
  const Vector<double, n + m> x_new_eps = k1.solve(model, q_eps, v_new_eps, force_new(q_eps, v_new_eps, t + eps));
  const Vector<double, n + m> jump = x_new - x_old;
  const Vector<double, n + m> jump_rate = ((x_new_eps - x_new) - (x_old_eps - x_old)) / eps;
  out.acceleration = jump.template head<n>();
  out.acceleration_rate = jump_rate.template head<n>();
  if constexpr (m > 0) {
    out.multipliers = jump.template tail<m>();
    out.multiplier_rate = jump_rate.template tail<m>();
  }
  out.ok = k0.ok && k1.ok && jump.allFinite() && jump_rate.allFinite();
  return out;
}

/// Consistent (y, ẏ) of `system` at time t from the given (possibly inconsistent) q, v and
/// controller state x_c. Positions and velocities are projected first; the held input and
/// the disturbance stored in the system are used (or the continuous controller).
template <class System>
void consistent_state(const System& system, double t, const Vector<double, System::n>& q_in,
                      const Vector<double, System::n>& v_in, const Vector<double, System::nc>& xc,
                      typename System::StateVector& y, typename System::StateVector& yp) {
  constexpr int n = System::n;
  constexpr int m = System::m;
  constexpr int nc = System::nc;
  const auto& model = system.model();
  if constexpr (m > 0) {
    const Matrix<double, m, n> g_in = constraint_jacobian(model, q_in, t);
    detail::require_finite_return("consistent initial state", detail::MemberNames<typename System::Model>::constraint_jacobian,
                                  g_in, t, [&] { return "q = " + format_vector(q_in); });
    const std::string rank = detail::rank_deficiency_detail<m, n>(g_in);
    if (!rank.empty()) {
      throw ConsistencyError("consistent initial state at t = " + format_number(t) + " s, q = " + format_vector(q_in) +
                             rank);
    }
  }
  const Vector<double, n> q = project_positions(model, q_in, t);
  const Vector<double, n> v = project_velocities(model, q, v_in, t);
  y.setZero();
  yp.setZero();
  y.template segment<n>(System::kQ) = q;
  y.template segment<n>(System::kV) = v;
  if constexpr (nc > 0) y.template segment<nc>(System::kXc) = xc;

  const Matrix<double, n, System::nu> input_map = model.input_matrix(q);
  const Vector<double, n> d = system.disturbance(t);
  auto accelerations_for = [&](const typename System::StateVector& y_try) {
    const ControlOutput<System::nu> control = system.input(t, y_try);
    if (control.status != ControlStatus::kOk) {
      throw ConsistencyError("consistent initial state at t = " + format_number(t) +
                             " s: controller reports " + std::string(to_string(control.status)));
    }
    Vector<double, n> f = d;
    // B u only with inputs: Eigen's n×0 by 0-vector product offsets a null pointer (UB).
    if constexpr (System::nu > 0) f += input_map * control.u;
    AccelerationSolution<typename System::Model> sol = solve_accelerations(model, q, v, f, t);
    if (!sol.ok) {
      std::string culprit = detail::non_finite_kkt_member(model, q, v, t);
      if (culprit.empty()) culprit = detail::non_finite_return("the input u (the controller's output)", control.u, t);
      if (culprit.empty()) culprit = detail::non_finite_return("the disturbance d(t)", d, t);
      if (!culprit.empty()) {
        throw ConsistencyError("consistent initial state at t = " + format_number(t) + " s: " + culprit);
      }
      std::string why;
      if constexpr (m > 0) why = detail::rank_deficiency_detail<m, n>(constraint_jacobian(model, q, t));
      throw ConsistencyError("consistent initial state at t = " + format_number(t) +
                             " s: the KKT matrix [M Wᵀ; G 0] is singular at q = " + format_vector(q) + why);
    }
    return sol;
  };

  AccelerationSolution<typename System::Model> sol = accelerations_for(y);
  if constexpr (System::kContinuousControl && m > 0) {
    // The controller reads λ: solve λ = Λ(u(λ)) (docs/theory/arm-on-wall.md (34)).
    Vector<double, m> lambda = sol.multipliers;
    const bool converged = solve_multiplier_loop(lambda, [&](const Vector<double, m>& trial) {
      typename System::StateVector yt = y;
      yt.template segment<m>(System::kLambda) = trial;
      return Vector<double, m>(accelerations_for(yt).multipliers);
    });
    if (!converged) {
      throw ConsistencyError("consistent initial state at t = " + format_number(t) +
                             " s: the multiplier/control loop did not converge");
    }
    y.template segment<m>(System::kLambda) = lambda;
    sol = accelerations_for(y);
  }
  if constexpr (m > 0) y.template segment<m>(System::kLambda) = sol.multipliers;
  yp.template segment<n>(System::kQ) = v;
  yp.template segment<n>(System::kV) = sol.acceleration;
  if constexpr (nc > 0) {
    yp.template segment<nc>(System::kXc) = system.controller().state_derivative(t, System::measurement(y), xc);
  }
}

}  // namespace daectl::sim
