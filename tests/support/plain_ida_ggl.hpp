#pragma once
/// \file
/// The GGL (stabilized index-2) form of any `daectl::ConstrainedModel` integrated with plain
/// SUNDIALS IDA (6.4), the way an engineer would write it by hand, as a baseline for daectl's
/// `IdaStepper` + `GglSystem`:
///
/// - serial N_Vector, `SUNDenseMatrix` + `SUNLinSol_Dense`, IDA's internal difference-quotient
///   Jacobian (no user Jacobian);
/// - `IDASStolerances(rtol, atol)` with one scalar atol for every unknown;
/// - `IDASetId`: q, v differential, λ, μ algebraic; `IDASetSuppressAlg(SUNTRUE)`;
/// - consistent (y0, ẏ0) supplied by the caller (no IDACalcIC);
/// - `IDASetStopTime(t_end)` and one `IDASolve(t_end, IDA_NORMAL)`.
///
/// Unknowns y = [q (n); v (n); λ (m); μ (m)], residual
///
///     r_q  = q̇ − v + G(q, t)ᵀ μ
///     r_v  = M(q) v̇ + h(q, v[, t]) − B(q) u + W(q, t)ᵀ λ
///     r_g  = g(q, t)
///     r_gv = G(q, t) v + ∂g/∂t(q, t)
///
/// with the constraint terms from `daectl::constraint_values`, `constraint_jacobian`,
/// `constraint_time_derivative` and `constraint_force_matrix` (core/constrained_model.hpp), so
/// scleronomic and rheonomic models are handled alike. The input u is held constant (zero by
/// default; a passive model has nu = 0).
///
/// No exception crosses a SUNDIALS frame: the residual callback catches everything and returns
/// −1, and setup failures are reported as a flag, not thrown.

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_types.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Core>
#include <chrono>
#include <cstdlib>
#include <string>

#include "daectl/core/constrained_model.hpp"
#include "daectl/core/types.hpp"

namespace daectl_test_support {

/// Options of one plain-IDA run.
struct PlainIdaOptions {
  double relative_tolerance = 1e-6;
  double absolute_tolerance = 1e-6;  ///< one scalar atol for every unknown (IDASStolerances)
  double initial_step = 0.0;         ///< h0 [s]; 0 leaves IDA's own choice
  long max_steps = 100000;           ///< IDASetMaxNumSteps (IDA's default 500 is far too few here)
};

/// Outcome of one run: the IDA flag (≥ 0 success), where it stopped, the final state, counters
/// and the wall time of the integration (IDASolve only, not the setup).
template <int N>
struct PlainIdaResult {
  int flag = 0;
  std::string flag_name;
  std::string message;  ///< IDA's last error message, if any
  double t_reached = 0.0;
  daectl::Vector<double, N> y = daectl::Vector<double, N>::Zero();
  daectl::Vector<double, N> yp = daectl::Vector<double, N>::Zero();
  long steps = 0;
  long residual_evaluations = 0;      ///< by the nonlinear solver (IDAGetNumResEvals)
  long jacobian_residual_evaluations = 0;  ///< for the difference-quotient Jacobian (IDAGetNumLinResEvals)
  long jacobian_evaluations = 0;
  long error_test_failures = 0;
  long convergence_failures = 0;
  double last_step = 0.0;
  double wall_ms = 0.0;
  [[nodiscard]] bool ok() const noexcept { return flag >= 0; }
};

namespace detail {

template <daectl::ConstrainedModel Model>
struct PlainIdaUserData {
  static constexpr int n = Model::kNumCoordinates, m = Model::kNumConstraints, nu = Model::kNumInputs;
  static constexpr int kSize = 2 * n + 2 * m;
  const Model* model = nullptr;
  daectl::Vector<double, nu> input = daectl::Vector<double, nu>::Zero();
  std::string last_message;
};

template <daectl::ConstrainedModel Model>
int plain_ggl_residual(sunrealtype t, N_Vector y_vec, N_Vector yp_vec, N_Vector r_vec, void* user_data) {
  using Data = PlainIdaUserData<Model>;
  constexpr int n = Data::n, m = Data::m, kSize = Data::kSize;
  try {
    const Data& data = *static_cast<const Data*>(user_data);
    const Model& model = *data.model;
    const Eigen::Map<const daectl::Vector<double, kSize>> y(N_VGetArrayPointer(y_vec));
    const Eigen::Map<const daectl::Vector<double, kSize>> yp(N_VGetArrayPointer(yp_vec));
    Eigen::Map<daectl::Vector<double, kSize>> r(N_VGetArrayPointer(r_vec));
    const daectl::Vector<double, n> q = y.template segment<n>(0);
    const daectl::Vector<double, n> v = y.template segment<n>(n);
    const daectl::Vector<double, n> qdot = yp.template segment<n>(0);
    const daectl::Vector<double, n> vdot = yp.template segment<n>(n);
    daectl::Vector<double, n> rq = qdot - v;
    daectl::Vector<double, n> bias;
    if constexpr (requires { model.bias_forces(q, v, t); }) {
      bias = model.bias_forces(q, v, t);  // a model with explicitly time-dependent forces
    } else {
      bias = model.bias_forces(q, v);
    }
    daectl::Vector<double, n> rv = model.mass_matrix(q) * vdot + bias;
    // No n×0 product for a passive model: Eigen offsets a null pointer there (UB, UBSan reports it).
    if constexpr (Data::nu > 0) rv -= model.input_matrix(q) * data.input;
    if constexpr (m > 0) {
      const daectl::Vector<double, m> lambda = y.template segment<m>(2 * n);
      const daectl::Vector<double, m> mu = y.template segment<m>(2 * n + m);
      const daectl::Matrix<double, m, n> g_jac = daectl::constraint_jacobian(model, q, t);
      rq += g_jac.transpose() * mu;
      rv += daectl::constraint_force_matrix(model, q, t).transpose() * lambda;
      r.template segment<m>(2 * n) = daectl::constraint_values(model, q, t);
      r.template segment<m>(2 * n + m) = g_jac * v + daectl::constraint_time_derivative(model, q, t);
    }
    r.template segment<n>(0) = rq;
    r.template segment<n>(n) = rv;
    return r.allFinite() ? 0 : 1;  // a non-finite residual is recoverable: IDA retries with a smaller step
  } catch (...) {
    return -1;
  }
}

template <daectl::ConstrainedModel Model>
void plain_ida_error_handler(int, const char* module, const char* function, char* msg, void* user_data) {
  try {
    auto* data = static_cast<PlainIdaUserData<Model>*>(user_data);
    data->last_message = std::string(module ? module : "") + "/" + (function ? function : "") + ": " + (msg ? msg : "");
  } catch (...) {
  }
}

inline std::string plain_ida_flag_name(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string out = name ? name : "IDA_UNKNOWN";
  std::free(name);
  return out;
}

}  // namespace detail

/// Integrates the GGL form of `model` from a consistent (y0, ẏ0) at t0 to t_end.
template <daectl::ConstrainedModel Model>
PlainIdaResult<2 * Model::kNumCoordinates + 2 * Model::kNumConstraints> integrate_plain_ida_ggl(
    const Model& model, double t0, const daectl::Vector<double, 2 * Model::kNumCoordinates + 2 * Model::kNumConstraints>& y0,
    const daectl::Vector<double, 2 * Model::kNumCoordinates + 2 * Model::kNumConstraints>& yp0, double t_end,
    const PlainIdaOptions& options,
    const daectl::Vector<double, Model::kNumInputs>& input = daectl::Vector<double, Model::kNumInputs>::Zero()) {
  using Data = detail::PlainIdaUserData<Model>;
  constexpr int n = Data::n, kSize = Data::kSize;
  PlainIdaResult<kSize> result;
  result.t_reached = t0;
  Data data;
  data.model = &model;
  data.input = input;

  SUNContext ctx = nullptr;
  N_Vector y = nullptr, yp = nullptr, id = nullptr;
  SUNMatrix jac = nullptr;
  SUNLinearSolver solver = nullptr;
  void* mem = nullptr;
  auto cleanup = [&] {
    if (mem) IDAFree(&mem);
    if (solver) SUNLinSolFree(solver);
    if (jac) SUNMatDestroy(jac);
    if (id) N_VDestroy(id);
    if (yp) N_VDestroy(yp);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  };
  auto fail = [&](int flag, const char* what) {
    result.flag = flag < 0 ? flag : IDA_MEM_FAIL;
    result.flag_name = detail::plain_ida_flag_name(result.flag);
    result.message = std::string(what) + " failed" + (data.last_message.empty() ? "" : ": " + data.last_message);
    cleanup();
    return result;
  };

  if (SUNContext_Create(nullptr, &ctx) != 0 || ctx == nullptr) return fail(IDA_MEM_FAIL, "SUNContext_Create");
  y = N_VNew_Serial(kSize, ctx);
  yp = N_VNew_Serial(kSize, ctx);
  id = N_VNew_Serial(kSize, ctx);
  if (!y || !yp || !id) return fail(IDA_MEM_FAIL, "N_VNew_Serial");
  Eigen::Map<daectl::Vector<double, kSize>>(N_VGetArrayPointer(y)) = y0;
  Eigen::Map<daectl::Vector<double, kSize>>(N_VGetArrayPointer(yp)) = yp0;
  Eigen::Map<daectl::Vector<double, kSize>> id_map(N_VGetArrayPointer(id));
  id_map.setZero();
  id_map.template head<2 * n>().setOnes();  // q, v differential; λ, μ algebraic

  mem = IDACreate(ctx);
  if (!mem) return fail(IDA_MEM_FAIL, "IDACreate");
  int flag = IDASetErrHandlerFn(mem, &detail::plain_ida_error_handler<Model>, &data);
  if (flag == IDA_SUCCESS) flag = IDAInit(mem, &detail::plain_ggl_residual<Model>, t0, y, yp);
  if (flag != IDA_SUCCESS) return fail(flag, "IDAInit");
  if ((flag = IDASetUserData(mem, &data)) != IDA_SUCCESS) return fail(flag, "IDASetUserData");
  if ((flag = IDASStolerances(mem, options.relative_tolerance, options.absolute_tolerance)) != IDA_SUCCESS) {
    return fail(flag, "IDASStolerances");
  }
  jac = SUNDenseMatrix(kSize, kSize, ctx);
  if (!jac) return fail(IDA_MEM_FAIL, "SUNDenseMatrix");
  solver = SUNLinSol_Dense(y, jac, ctx);
  if (!solver) return fail(IDA_MEM_FAIL, "SUNLinSol_Dense");
  if ((flag = IDASetLinearSolver(mem, solver, jac)) != IDA_SUCCESS) return fail(flag, "IDASetLinearSolver");
  // No IDASetJacFn: IDA's difference-quotient Jacobian.
  if ((flag = IDASetId(mem, id)) != IDA_SUCCESS) return fail(flag, "IDASetId");
  if ((flag = IDASetSuppressAlg(mem, SUNTRUE)) != IDA_SUCCESS) return fail(flag, "IDASetSuppressAlg");
  if ((flag = IDASetMaxNumSteps(mem, options.max_steps)) != IDA_SUCCESS) return fail(flag, "IDASetMaxNumSteps");
  if (options.initial_step > 0.0 && (flag = IDASetInitStep(mem, options.initial_step)) != IDA_SUCCESS) {
    return fail(flag, "IDASetInitStep");
  }
  if ((flag = IDASetStopTime(mem, t_end)) != IDA_SUCCESS) return fail(flag, "IDASetStopTime");

  const auto start = std::chrono::steady_clock::now();
  double t_reached = t0;
  result.flag = IDASolve(mem, t_end, &t_reached, y, yp, IDA_NORMAL);
  result.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  result.flag_name = detail::plain_ida_flag_name(result.flag);
  if (result.flag < 0) result.message = data.last_message;
  result.t_reached = t_reached;
  result.y = Eigen::Map<const daectl::Vector<double, kSize>>(N_VGetArrayPointer(y));
  result.yp = Eigen::Map<const daectl::Vector<double, kSize>>(N_VGetArrayPointer(yp));
  IDAGetNumSteps(mem, &result.steps);
  IDAGetNumResEvals(mem, &result.residual_evaluations);
  IDAGetNumLinResEvals(mem, &result.jacobian_residual_evaluations);
  IDAGetNumJacEvals(mem, &result.jacobian_evaluations);
  IDAGetNumErrTestFails(mem, &result.error_test_failures);
  IDAGetNumNonlinSolvConvFails(mem, &result.convergence_failures);
  IDAGetLastStep(mem, &result.last_step);
  cleanup();
  return result;
}

}  // namespace daectl_test_support
