#pragma once
/// \file
/// RAII adapter around SUNDIALS IDA for a fixed-size DAE system (docs/design.md P6).
///
/// This is the only header of daectl that includes SUNDIALS. It owns the context, the
/// vectors, the matrix, the linear solver and the integrator memory, and it never lets a
/// C++ exception cross a SUNDIALS frame (docs/theory/ggl-sampled-loop.md §8).
///
/// A `DaeSystem` (see the concept below) supplies the residual F(t, y, ẏ) and the iteration
/// matrix ∂F/∂y + c_j ∂F/∂ẏ, the differential/algebraic mask and nothing else. The GGL
/// form of a constrained model is one such system (ggl_system.hpp). A system may also supply
/// `index_aware_weights(t, h, rtol, y, ewt)`: it then rewrites the error weights of its algebraic
/// (index-2) unknowns at every step (IDAWFtolerances), and the linear solver scales their rows
/// and columns.
///
/// Linear solvers:
/// - `LinearSolverKind::kEigenDense` (default): a custom `SUNLinearSolver` that factorizes
///   the N x N iteration matrix with Eigen's fixed-size partial-pivoting LU. It is several
///   times cheaper than SUNDIALS' generic dense LU for N ≲ 30 (benchmarks/). For a system
///   with index-aware weights (below) it factorizes D J D instead of J, with D = c_j on the
///   algebraic rows and columns and 1 elsewhere: in an index-2 system those rows and columns
///   are O(1) while the rest grows like c_j ~ 1/h, so J's condition number grows like h⁻²
///   and D J D's does not (docs/ida-sampled-loops.md, "Default settings").
/// - `LinearSolverKind::kSundialsDense`: SUNDIALS' own `SUNLinSol_Dense`, kept for
///   comparison.
///
/// After `initialize()` and the first `advance_to`, `advance_to` performs no heap allocation
/// (tests/alloc).

#include <ida/ida.h>
#if SUNDIALS_VERSION_MAJOR == 6
#include <ida/ida_impl.h>  // IDAMem: the BDF history, for shift_history (SUNDIALS 6.x layout only)
#define DAECTL_IDA_HISTORY_SHIFT 1
#else
#define DAECTL_IDA_HISTORY_SHIFT 0
#endif
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_types.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "daectl/core/dense_lu.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::sim {

static_assert(std::is_same_v<sunrealtype, double>, "daectl needs SUNDIALS built with double precision");

/// True where `IdaStepper::shift_history` works: it reads the IDAMem layout of SUNDIALS 6.x
/// (`ida_impl.h`). Elsewhere the closed loop re-initializes instead and reports it.
inline constexpr bool kIdaHistoryShiftSupported = DAECTL_IDA_HISTORY_SHIFT != 0;

/// A fixed-size DAE F(t, y, ẏ) = 0 with a user-supplied iteration matrix.
///
/// `residual` and `jacobian` return 0 on success, > 0 for a recoverable failure (IDA retries
/// with a smaller step) and < 0 for an unrecoverable one; they should not throw (the
/// trampolines turn an escaping exception into -1 all the same).
template <class S>
concept DaeSystem = requires(S& s, const S& cs, double t, double cj,
                             const Eigen::Ref<const Vector<double, S::kSize>>& y,
                             Eigen::Ref<Vector<double, S::kSize>> r,
                             Eigen::Ref<Matrix<double, S::kSize, S::kSize>> jac) {
  { S::kSize } -> std::convertible_to<int>;
  { s.residual(t, y, y, r) } -> std::same_as<int>;
  { s.jacobian(t, cj, y, y, jac) } -> std::same_as<int>;
  { cs.differential_mask() } -> std::convertible_to<Vector<double, S::kSize>>;
};

enum class LinearSolverKind { kEigenDense, kSundialsDense };

/// A system that rewrites the error weights of its index-2 unknowns (see the file comment).
template <class S>
concept HasIndexAwareWeights = requires(S& s, double t, double h, double rtol, const Eigen::Ref<const Vector<double, S::kSize>>& y,
                                        Eigen::Ref<Vector<double, S::kSize>> ewt) {
  s.index_aware_weights(t, h, rtol, y, ewt);
};

/// Integrator settings; tolerances per component come with `initialize`.
struct IdaSettings {
  double relative_tolerance = 1e-8;
  /// h0 [s]. Unset: the system's `initial_step_estimate` where it has one (the GGL form: from
  /// the tolerances and the initial accelerations), else IDA's own rule.
  std::optional<double> initial_step;
  long max_steps_per_call = 10000;
  int max_order = 5;
  bool suppress_algebraic_error_test = true;
  /// Index-aware Newton weights and the scaled linear solve, for systems that offer them. Off
  /// only to compare with plain IDA (1/(rtol|y| + atol) weights on every unknown).
  bool index_aware_newton = true;
  LinearSolverKind linear_solver = LinearSolverKind::kEigenDense;

  /// Throws std::invalid_argument("IdaSettings.<field> = <value>: must be …").
  void validate() const {
    require("IdaSettings.relative_tolerance", relative_tolerance, open_unit_interval);
    require("IdaSettings.initial_step", initial_step, positive_finite);
    require("IdaSettings.max_steps_per_call", max_steps_per_call, [](double n) { return n > 0.0; }, "positive");
    require("IdaSettings.max_order", max_order, [](double k) { return k >= 1.0 && k <= 5.0; }, "in 1..5");
  }
};

/// Counters of one integration (cumulative since construction, across re-initializations).
struct IdaStatistics {
  long steps = 0;
  long residual_evaluations = 0;
  long jacobian_evaluations = 0;
  long linear_solver_setups = 0;
  long nonlinear_iterations = 0;
  long error_test_failures = 0;
  long nonlinear_convergence_failures = 0;
  long reinitializations = 0;
  double last_step = 0.0;
  int last_order = 0;
  double initial_step = 0.0;  ///< h0 used at the last (re)initialization [s] (0: IDA's own rule)
};

/// Name of an IDA return flag, e.g. "IDA_CONV_FAIL".
inline std::string ida_flag_name(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string out = name ? name : "IDA_UNKNOWN";
  std::free(name);
  return out;
}

namespace detail {

/// Deleters for the SUNDIALS handles owned by the stepper.
struct ContextDeleter {
  void operator()(SUNContext ctx) const noexcept { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const noexcept { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix a) const noexcept { SUNMatDestroy(a); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver ls) const noexcept { SUNLinSolFree(ls); }
};
struct IdaMemDeleter {
  void operator()(void* mem) const noexcept { IDAFree(&mem); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using IdaMemPtr = std::unique_ptr<void, IdaMemDeleter>;

inline ContextPtr make_context() {
  SUNContext ctx = nullptr;
#if SUNDIALS_VERSION_MAJOR >= 7
  const int flag = SUNContext_Create(SUN_COMM_NULL, &ctx);
#else
  const int flag = SUNContext_Create(nullptr, &ctx);
#endif
  if (flag != 0 || ctx == nullptr) throw std::runtime_error("SUNContext_Create failed");
  return ContextPtr(ctx);
}

/// Custom SUNLinearSolver: fixed-size partial-pivoting LU (`DenseLu`) of the dense iteration
/// matrix that IDA assembles through the user Jacobian. Allocation-free after creation.
///
/// With `scaled_entries` set (1 on the algebraic rows/columns), it factorizes D J D with
/// D = diag(1 + (c_j − 1)·scaled) and solves J x = b as x = D (D J D)⁻¹ D b; c_j is the one
/// the Jacobian was evaluated at (`*cj_source`, written by the Jacobian callback), so the
/// factorization and its solves agree even while IDA reuses an old matrix.
template <int N>
struct EigenDenseLu {
  using MatrixN = Matrix<double, N, N>;
  using VectorN = Vector<double, N>;
  DenseLu<N> lu;
  long last_flag = 0;
  bool scaled = false;
  VectorN scaled_entries = VectorN::Zero();
  VectorN scale = VectorN::Ones();
  const double* cj_source = nullptr;

  static EigenDenseLu* content(SUNLinearSolver s) { return static_cast<EigenDenseLu*>(s->content); }

  static SUNLinearSolver_Type get_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
  static SUNLinearSolver_ID get_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
  static int initialize(SUNLinearSolver) { return 0; }
  static int setup(SUNLinearSolver s, SUNMatrix a) {
    EigenDenseLu* c = content(s);
    const Eigen::Map<const MatrixN> jac(SUNDenseMatrix_Data(a));
    if (c->scaled && c->cj_source != nullptr) {
      c->scale = VectorN::Ones() + (*c->cj_source - 1.0) * c->scaled_entries;
      c->lu.compute(c->scale.asDiagonal() * jac * c->scale.asDiagonal());
    } else {
      c->lu.compute(jac);
    }
    // Partial pivoting leaves an exact zero on U's diagonal only for a singular matrix.
    const double min_pivot = c->lu.min_abs_pivot();
    if (!(min_pivot > 0.0) || !std::isfinite(min_pivot)) {
      c->last_flag = 1;
      return SUNLS_LUFACT_FAIL;  // positive: recoverable, IDA retries
    }
    c->last_flag = 0;
    return 0;
  }
  static int solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, double) {
    EigenDenseLu* c = content(s);
    Eigen::Map<VectorN> xm(N_VGetArrayPointer(x));
    const Eigen::Map<const VectorN> bm(N_VGetArrayPointer(b));
    VectorN work = c->scaled ? VectorN(c->scale.cwiseProduct(bm)) : VectorN(bm);
    c->lu.solve_in_place(work);
    if (c->scaled) {
      xm = c->scale.cwiseProduct(work);
    } else {
      xm = work;
    }
    return 0;
  }
  static sunindextype last_flag_of(SUNLinearSolver s) { return content(s)->last_flag; }
  static int free_solver(SUNLinearSolver s) {
    if (s == nullptr) return 0;
    delete content(s);
    s->content = nullptr;
    SUNLinSolFreeEmpty(s);
    return 0;
  }

  static SUNLinearSolver create(SUNContext ctx) {
    SUNLinearSolver s = SUNLinSolNewEmpty(ctx);
    if (s == nullptr) throw std::runtime_error("SUNLinSolNewEmpty failed");
    s->ops->gettype = &get_type;
    s->ops->getid = &get_id;
    s->ops->initialize = &initialize;
    s->ops->setup = &setup;
    s->ops->solve = &solve;
    s->ops->lastflag = &last_flag_of;
    s->ops->free = &free_solver;
    s->content = new EigenDenseLu();
    return s;
  }
};

}  // namespace detail

/// Owns one IDA integrator for a DAE system `S` held by value.
template <DaeSystem S>
class IdaStepper {
 public:
  static constexpr int kSize = S::kSize;
  using StateVector = Vector<double, kSize>;

  /// Result of one `advance_to`: the IDA flag and the time reached.
  struct AdvanceResult {
    int flag = 0;
    double time = 0.0;
    [[nodiscard]] bool ok() const noexcept { return flag >= 0; }
  };

  explicit IdaStepper(S system, IdaSettings settings = {}) : impl_(std::make_unique<Impl>(std::move(system))) {
    settings.validate();
    impl_->settings = settings;
    impl_->ctx = detail::make_context();
    SUNContext ctx = impl_->ctx.get();
    impl_->y.reset(N_VNew_Serial(kSize, ctx));
    impl_->yp.reset(N_VNew_Serial(kSize, ctx));
    impl_->atol.reset(N_VNew_Serial(kSize, ctx));
    impl_->id.reset(N_VNew_Serial(kSize, ctx));
    if (!impl_->y || !impl_->yp || !impl_->atol || !impl_->id) throw std::runtime_error("N_VNew_Serial failed");
    impl_->jac_matrix.reset(SUNDenseMatrix(kSize, kSize, ctx));
    if (!impl_->jac_matrix) throw std::runtime_error("SUNDenseMatrix failed");
    if (settings.linear_solver == LinearSolverKind::kEigenDense) {
      impl_->linear_solver.reset(detail::EigenDenseLu<kSize>::create(ctx));
      if constexpr (HasIndexAwareWeights<S>) {
        if (settings.index_aware_newton) {
          auto* lu = detail::EigenDenseLu<kSize>::content(impl_->linear_solver.get());
          lu->scaled = true;
          lu->scaled_entries = StateVector::Ones() - impl_->system.differential_mask();
          lu->cj_source = &impl_->last_cj;
        }
      }
    } else {
      impl_->linear_solver.reset(SUNLinSol_Dense(impl_->y.get(), impl_->jac_matrix.get(), ctx));
    }
    if (!impl_->linear_solver) throw std::runtime_error("creating the linear solver failed");
    impl_->mem.reset(IDACreate(ctx));
    if (!impl_->mem) throw std::runtime_error("IDACreate failed");
  }

  IdaStepper(const IdaStepper&) = delete;
  IdaStepper& operator=(const IdaStepper&) = delete;
  IdaStepper(IdaStepper&&) noexcept = default;
  IdaStepper& operator=(IdaStepper&&) noexcept = default;
  ~IdaStepper() = default;

  /// The DAE system; change its inputs only between `advance_to` calls.
  S& system() noexcept { return impl_->system; }
  const S& system() const noexcept { return impl_->system; }

  /// Start integrating at t0 from a consistent (y0, ẏ0) with absolute tolerances `atol`; h0 is
  /// `initial_step` when given, else `IdaSettings::initial_step`, else the system's estimate.
  void initialize(double t0, const StateVector& y0, const StateVector& yp0, const StateVector& atol,
                  std::optional<double> initial_step = std::nullopt) {
    require("IdaStepper::initialize: atol", atol, positive_finite);
    require("IdaStepper::initialize: initial_step", initial_step, positive_finite);
    void* mem = impl_->mem.get();
    map(impl_->y) = y0;
    map(impl_->yp) = yp0;
    map(impl_->atol) = atol;
    map(impl_->id) = impl_->system.differential_mask();
    if (!initialized_) {
      check(IDAInit(mem, &Impl::residual_trampoline, t0, impl_->y.get(), impl_->yp.get()), "IDAInit");
      check(IDASetUserData(mem, impl_.get()), "IDASetUserData");
      check(IDASetErrHandlerFn(mem, &Impl::error_handler, impl_.get()), "IDASetErrHandlerFn");
      set_tolerances();
      check(IDASetLinearSolver(mem, impl_->linear_solver.get(), impl_->jac_matrix.get()), "IDASetLinearSolver");
      check(IDASetJacFn(mem, &Impl::jacobian_trampoline), "IDASetJacFn");
      check(IDASetId(mem, impl_->id.get()), "IDASetId");
      check(IDASetSuppressAlg(mem, impl_->settings.suppress_algebraic_error_test ? SUNTRUE : SUNFALSE), "IDASetSuppressAlg");
      check(IDASetMaxNumSteps(mem, impl_->settings.max_steps_per_call), "IDASetMaxNumSteps");
      check(IDASetMaxOrd(mem, impl_->settings.max_order), "IDASetMaxOrd");
      initialized_ = true;
    } else {
      accumulate_statistics();
      check(IDAReInit(mem, t0, impl_->y.get(), impl_->yp.get()), "IDAReInit");
      set_tolerances();
      ++reinitializations_;
    }
    impl_->initial_step = initial_step ? *initial_step : initial_step_for(y0, yp0, atol);
    check(IDASetInitStep(mem, impl_->initial_step), "IDASetInitStep");
    time_ = t0;
    impl_->current_time = t0;
  }

  /// h0 of the last `initialize` [s] (0: IDA's own rule).
  [[nodiscard]] double initial_step() const noexcept { return impl_->initial_step; }

  /// Restart the BDF history at t from a consistent (y, ẏ) (keeps the tolerances).
  /// Allocation-free.
  int reinitialize(double t, const StateVector& y, const StateVector& yp) noexcept {
    void* mem = impl_->mem.get();
    map(impl_->y) = y;
    map(impl_->yp) = yp;
    accumulate_statistics();
    int flag = IDAReInit(mem, t, impl_->y.get(), impl_->yp.get());
    if (flag == 0) flag = IDASetInitStep(mem, impl_->initial_step);
    if (flag == 0) {
      time_ = t;
      impl_->current_time = t;
      ++reinitializations_;
    }
    return flag;
  }

  /// Shifts IDA's BDF history so that it describes a solution that differs from the current
  /// one by the polynomial δ(τ) = c0 + c1 τ + c2 τ² + c3 τ³ (per component), τ = t − t_n,
  /// at the current time t_n (call it right after `advance_to` returned there).
  ///
  /// Use: a held input changes at t_n, so v̇ jumps while q and v are continuous. The
  /// post-jump solution, extended backward, is the old history plus the Taylor polynomial of
  /// the jump: Δa τ²/2 + Δȧ τ³/6 in q, Δa τ + Δȧ τ²/2 in v, Δλ + Δλ̇ τ in λ. Adding δ to
  /// IDA's modified divided differences lets BDF continue at its current order and step,
  /// instead of restarting at order 1 (`reinitialize`) or rejecting steps on a discontinuity
  /// it cannot see (plain continuation); see docs/theory/ggl-sampled-loop.md (12)–(13) and docs/ida-sampled-loops.md.
  ///
  /// IDA stores φ_j = ψ_1⋯ψ_j · y[t_n, …, t_{n−j}] with ψ_i = t_n − t_{n−i} (j ≤ order);
  /// the divided differences of δ over the nodes τ_i = −ψ_i are added to them. The current
  /// point seen through `y()` and `yp()` moves with the history (y += c0, ẏ += c1), so that after
  /// the shift it is the right limit at the jump (e.g. λ consistent with the new input), as after
  /// `reinitialize`.
  /// Returns 0; −1 if there is no history yet (before the first step); −2 if this SUNDIALS
  /// version is not supported (the shift reads the IDAMem layout of SUNDIALS 6.x from
  /// `ida_impl.h`), in which case the caller re-initializes instead. Allocation-free.
  static constexpr bool kHistoryShiftSupported = kIdaHistoryShiftSupported;
  int shift_history(const StateVector& c0, const StateVector& c1, const StateVector& c2, const StateVector& c3) noexcept {
#if DAECTL_IDA_HISTORY_SHIFT
    auto* ida = static_cast<IDAMem>(impl_->mem.get());
    if (ida == nullptr || ida->ida_nst == 0) return -1;
    const int order = std::min(ida->ida_kk, 3);  // a cubic has no divided differences beyond the third
    // Nodes τ_0 = 0, τ_i = −ψ_i; divided-difference table of δ, built column by column.
    double tau[4] = {0.0, 0.0, 0.0, 0.0};
    for (int i = 1; i <= order; ++i) tau[i] = -ida->ida_psi[i - 1];
    StateVector table[4];
    for (int i = 0; i <= order; ++i) {
      const double t = tau[i];
      table[i] = c0 + t * (c1 + t * (c2 + t * c3));
    }
    double psi_product = 1.0;
    for (int j = 0; j <= order; ++j) {
      if (j > 0) {
        // table[i] ← δ[τ_{i−j}, …, τ_i] for i ≥ j (in place, from the bottom up).
        for (int i = order; i >= j; --i) table[i] = (table[i] - table[i - 1]) / (tau[i] - tau[i - j]);
        psi_product *= ida->ida_psi[j - 1];
      }
      // φ_j needs the divided difference starting at τ_0: δ[τ_0, …, τ_j] = table[j].
      Eigen::Map<StateVector>(N_VGetArrayPointer(ida->ida_phi[j])) += psi_product * table[j];
    }
    Eigen::Map<StateVector>(N_VGetArrayPointer(impl_->y.get())) += c0;
    Eigen::Map<StateVector>(N_VGetArrayPointer(impl_->yp.get())) += c1;
    return 0;
#else
    (void)c0;
    (void)c1;
    (void)c2;
    (void)c3;
    return -2;
#endif
  }

  /// Integrate to exactly t_stop (IDASetStopTime before the solve: the residual is never
  /// evaluated beyond t_stop, docs/theory/ggl-sampled-loop.md §5.1). Never throws; on failure `ok()` is
  /// false and `failure_message()` explains.
  AdvanceResult advance_to(double t_stop) noexcept {
    void* mem = impl_->mem.get();
    AdvanceResult result;
    result.flag = IDASetStopTime(mem, t_stop);
    if (result.flag == 0) {
      double t_reached = time_;
      result.flag = IDASolve(mem, t_stop, &t_reached, impl_->y.get(), impl_->yp.get(), IDA_NORMAL);
      time_ = t_reached;
    }
    result.time = time_;
    return result;
  }

  /// Human-readable reason of the last failure: the flag name, IDA's message, the unknowns
  /// that dominate the failed step (the weighted Newton correction after a convergence
  /// failure, the weighted local error estimate after error-test failures; named by the
  /// system's `component_name(i)` where it has one, e.g. "λ of constraint 3") and the likely fix.
  [[nodiscard]] std::string failure_message(const AdvanceResult& r) const {
    std::string msg = ida_flag_name(r.flag) + " (" + std::to_string(r.flag) + ")";
    if (!impl_->last_ida_message.empty()) msg += ": " + impl_->last_ida_message;
    const std::string dominant = dominant_components(r.flag);
    if (!dominant.empty()) msg += "; " + dominant;
    const char* fix = likely_fix(r.flag);
    if (fix[0] != '\0') msg += "; " + std::string(fix);
    return msg;
  }

  [[nodiscard]] double time() const noexcept { return time_; }
  [[nodiscard]] Eigen::Map<const StateVector> y() const noexcept { return Eigen::Map<const StateVector>(N_VGetArrayPointer(impl_->y.get())); }
  [[nodiscard]] Eigen::Map<const StateVector> yp() const noexcept { return Eigen::Map<const StateVector>(N_VGetArrayPointer(impl_->yp.get())); }

  [[nodiscard]] IdaStatistics statistics() const noexcept {
    IdaStatistics s = raw_statistics();
    s.steps += base_.steps;
    s.residual_evaluations += base_.residual_evaluations;
    s.jacobian_evaluations += base_.jacobian_evaluations;
    s.linear_solver_setups += base_.linear_solver_setups;
    s.nonlinear_iterations += base_.nonlinear_iterations;
    s.error_test_failures += base_.error_test_failures;
    s.nonlinear_convergence_failures += base_.nonlinear_convergence_failures;
    s.reinitializations = reinitializations_;
    s.initial_step = impl_->initial_step;
    return s;
  }

  /// Writes IDA's own statistics (IDAPrintAllStats) in CSV format.
  void print_statistics_csv(FILE* out) const { IDAPrintAllStats(impl_->mem.get(), out, SUN_OUTPUTFORMAT_CSV); }

 private:
  struct Impl {
    explicit Impl(S s) : system(std::move(s)) {}
    S system;
    IdaSettings settings;
    detail::ContextPtr ctx;
    detail::VectorPtr y, yp, atol, id;
    detail::MatrixPtr jac_matrix;
    detail::LinearSolverPtr linear_solver;
    detail::IdaMemPtr mem;
    std::string last_ida_message;
    double last_cj = 1.0;         // c_j of the last Jacobian evaluation (for the scaled LU)
    double initial_step = 0.0;    // h0 passed to IDASetInitStep
    double current_time = 0.0;    // t_n, for the weight callback

    /// IDA's error weights 1/(rtol |y_i| + atol_i), then the system's index-aware weights of
    /// its algebraic unknowns for the step IDA is about to take (h0 before the first step).
    static int weights_trampoline(N_Vector y, N_Vector ewt, void* user_data) {
      Impl* self = static_cast<Impl*>(user_data);
      const Eigen::Map<const StateVector> ym(N_VGetArrayPointer(y));
      Eigen::Map<StateVector> w(N_VGetArrayPointer(ewt));
      const Eigen::Map<const StateVector> atol(N_VGetArrayPointer(self->atol.get()));
      w = (self->settings.relative_tolerance * ym.cwiseAbs() + atol).cwiseInverse();
      if constexpr (HasIndexAwareWeights<S>) {
        if (self->settings.index_aware_newton) {
          long steps = 0;
          double h = 0.0, t = self->current_time;
          void* mem = self->mem.get();
          IDAGetNumSteps(mem, &steps);
          if (steps > 0) {
            IDAGetCurrentStep(mem, &h);
            IDAGetCurrentTime(mem, &t);
          }
          if (steps == 0 || !(std::abs(h) > 0.0)) h = self->initial_step > 0.0 ? self->initial_step : 1e-6;
          self->system.index_aware_weights(t, h, self->settings.relative_tolerance, ym, w);
        }
      }
      return (w.array() > 0.0).all() && w.allFinite() ? 0 : -1;
    }

    static int residual_trampoline(double t, N_Vector y, N_Vector yp, N_Vector r, void* user_data) {
      try {
        Impl* self = static_cast<Impl*>(user_data);
        return self->system.residual(t, Eigen::Map<const StateVector>(N_VGetArrayPointer(y)),
                                     Eigen::Map<const StateVector>(N_VGetArrayPointer(yp)),
                                     Eigen::Map<StateVector>(N_VGetArrayPointer(r)));
      } catch (...) {
        return -1;
      }
    }
    static int jacobian_trampoline(double t, double cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix jac, void* user_data,
                                   N_Vector, N_Vector, N_Vector) {
      try {
        Impl* self = static_cast<Impl*>(user_data);
        self->last_cj = cj;
        return self->system.jacobian(t, cj, Eigen::Map<const StateVector>(N_VGetArrayPointer(y)),
                                     Eigen::Map<const StateVector>(N_VGetArrayPointer(yp)),
                                     Eigen::Map<Matrix<double, kSize, kSize>>(SUNDenseMatrix_Data(jac)));
      } catch (...) {
        return -1;
      }
    }
    static void error_handler(int, const char* module, const char* function, char* msg, void* user_data) {  // NOLINT(readability-non-const-parameter): SUNDIALS 6.4's IDAErrHandlerFn passes msg as char*; a const char* would not convert to it
      try {
        Impl* self = static_cast<Impl*>(user_data);
        self->last_ida_message = std::string(module ? module : "") + "/" + (function ? function : "") + ": " + (msg ? msg : "");
      } catch (...) {
      }
    }
  };

  /// IDA's counters since the last (re)initialization; IDAReInit resets them.
  [[nodiscard]] IdaStatistics raw_statistics() const noexcept {
    IdaStatistics s;
    if (!initialized_) return s;
    void* mem = impl_->mem.get();
    IDAGetNumSteps(mem, &s.steps);
    IDAGetNumResEvals(mem, &s.residual_evaluations);
    IDAGetNumJacEvals(mem, &s.jacobian_evaluations);
    IDAGetNumLinSolvSetups(mem, &s.linear_solver_setups);
    IDAGetNumNonlinSolvIters(mem, &s.nonlinear_iterations);
    IDAGetNumErrTestFails(mem, &s.error_test_failures);
    IDAGetNumNonlinSolvConvFails(mem, &s.nonlinear_convergence_failures);
    IDAGetLastStep(mem, &s.last_step);
    IDAGetLastOrder(mem, &s.last_order);
    return s;
  }
  void accumulate_statistics() noexcept {
    const IdaStatistics s = raw_statistics();
    base_.steps += s.steps;
    base_.residual_evaluations += s.residual_evaluations;
    base_.jacobian_evaluations += s.jacobian_evaluations;
    base_.linear_solver_setups += s.linear_solver_setups;
    base_.nonlinear_iterations += s.nonlinear_iterations;
    base_.error_test_failures += s.error_test_failures;
    base_.nonlinear_convergence_failures += s.nonlinear_convergence_failures;
  }

  /// "largest weighted Newton correction: q5 (12), λ of constraint 3 (2.1)" — the three
  /// unknowns with the largest |x_i| · w_i of the failed step (empty when IDA has none).
  [[nodiscard]] std::string dominant_components(int flag) const {
    void* mem = impl_->mem.get();
    if (mem == nullptr || !initialized_) return "";
    StateVector weights, values;
    detail::VectorPtr tmp(N_VClone(impl_->y.get()));
    if (!tmp || IDAGetErrWeights(mem, tmp.get()) != IDA_SUCCESS) return "";
    weights = map(tmp);
    const char* what = nullptr;
    if (flag == IDA_CONV_FAIL || flag == IDA_LSETUP_FAIL || flag == IDA_LSOLVE_FAIL || flag == IDA_NLS_FAIL) {
#if DAECTL_IDA_HISTORY_SHIFT
      values = Eigen::Map<const StateVector>(N_VGetArrayPointer(static_cast<IDAMem>(mem)->ida_ee));
      what = "largest weighted Newton correction of the failed step";
#endif
    } else if (flag == IDA_ERR_FAIL || flag == IDA_TOO_MUCH_ACC || flag == IDA_TOO_MUCH_WORK) {
      if (IDAGetEstLocalErrors(mem, tmp.get()) == IDA_SUCCESS) {
        values = map(tmp);
        what = "largest weighted local error estimate of the last step";
      }
    }
    if (what == nullptr) return "";
    const StateVector weighted = values.cwiseProduct(weights).cwiseAbs();
    if (!weighted.allFinite()) {
      for (int i = 0; i < kSize; ++i) {
        if (!std::isfinite(weighted(i))) return std::string(what) + ": " + component_name_of(i) + " is not finite";
      }
    }
    double last_h = 0.0;
    IDAGetLastStep(mem, &last_h);
    std::string out = "last step h = " + format_number(last_h) + " s; " + std::string(what) + ": ";
    StateVector remaining = weighted;
    for (int k = 0; k < std::min(3, kSize); ++k) {
      Eigen::Index i = 0;
      const double largest = remaining.maxCoeff(&i);
      if (!(largest > 0.0)) break;
      out += (k > 0 ? ", " : "") + component_name_of(static_cast<int>(i)) + " (" + format_number(largest) + ")";
      remaining(i) = -1.0;
    }
    return out;
  }

  [[nodiscard]] std::string component_name_of(int i) const {
    if constexpr (requires { { S::component_name(i) } -> std::convertible_to<std::string>; }) {
      return S::component_name(i);
    } else {
      std::string name = "y";
      name += std::to_string(i);
      return name;
    }
  }

  /// What usually causes each failure, and what to change.
  static const char* likely_fix(int flag) noexcept {
    switch (flag) {
      case IDA_CONV_FAIL:
      case IDA_NLS_FAIL:
        return "likely cause: the Newton iteration does not converge on the named unknowns: a singular or "
               "near-singular configuration (rank-deficient constraints), a discontinuity of the model or the "
               "input inside a step, or an iteration matrix that does not match the residual (check the model's "
               "derivatives, or drop `cast` to use finite differences)";
      case IDA_ERR_FAIL:
        return "likely cause: a discontinuity the integrator cannot see (an input or model switch inside a step), "
               "or an absolute tolerance far below the size of the named unknowns";
      case IDA_LSETUP_FAIL:
      case IDA_LSOLVE_FAIL:
        return "likely cause: a singular iteration matrix: a singular configuration of the mechanism (the KKT "
               "matrix [M Wᵀ; G 0] loses rank) or a non-finite Jacobian";
      case IDA_TOO_MUCH_WORK:
        return "likely fix: raise IdaSettings::max_steps_per_call, or loosen relative_tolerance; if the last step is "
               "tiny, a discontinuity or a non-finite value of the model near this time stalls the steps";
      case IDA_TOO_MUCH_ACC:
        return "likely fix: loosen relative_tolerance (it is below what double precision resolves here)";
      case IDA_RES_FAIL:
      case IDA_REP_RES_ERR:
        return "likely cause: the residual failed repeatedly (a non-finite model member or controller output)";
      default:
        return "";
    }
  }

  /// IDAWFtolerances with `Impl::weights_trampoline` (rtol and atol as given to initialize).
  void set_tolerances() {
    check(IDAWFtolerances(impl_->mem.get(), &Impl::weights_trampoline), "IDAWFtolerances");
  }

  /// h0: the settings' value, else the system's estimate, else 0 (IDA's own rule).
  [[nodiscard]] double initial_step_for(const StateVector& y0, const StateVector& yp0, const StateVector& atol) const {
    if (impl_->settings.initial_step) return *impl_->settings.initial_step;
    if constexpr (requires { { impl_->system.initial_step_estimate(y0, yp0, 1.0, atol, 1.0) } -> std::convertible_to<double>; }) {
      const double h = impl_->system.initial_step_estimate(y0, yp0, impl_->settings.relative_tolerance, atol,
                                                           std::numeric_limits<double>::infinity());
      if (h > 0.0 && std::isfinite(h)) return h;
    }
    return 0.0;
  }

  static Eigen::Map<StateVector> map(const detail::VectorPtr& v) noexcept { return Eigen::Map<StateVector>(N_VGetArrayPointer(v.get())); }
  static void check(int flag, const char* what) {
    if (flag < 0) throw std::runtime_error(std::string(what) + " failed: " + ida_flag_name(flag));
  }

  std::unique_ptr<Impl> impl_;
  bool initialized_ = false;
  double time_ = 0.0;
  long reinitializations_ = 0;
  IdaStatistics base_{};
};

}  // namespace daectl::sim
