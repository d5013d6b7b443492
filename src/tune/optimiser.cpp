// src/tune/optimiser.hpp
#include "tune/optimiser.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <map>
#include <nlopt.hpp>
#include <stdexcept>

namespace daectl::tune {

const char* name(TrialStatus s) noexcept {
  switch (s) {
    case TrialStatus::kFeasible: return "ok";
    case TrialStatus::kInfeasible: return "infeasible";
    case TrialStatus::kFailed: return "failed";
  }
  return "?";
}

double penalised_value(const Trial& t, double penalty, TrialStatus* status) {
  if (t.failed || !std::isfinite(t.objective)) {
    if (status != nullptr) *status = TrialStatus::kFailed;
    return 10.0 * penalty * (1.0 + std::clamp(t.failed_fraction, 0.0, 1.0));
  }
  double violation = 0.0;
  for (const double g : t.constraints) violation += std::isfinite(g) ? std::max(g, 0.0) : 1.0;
  if (violation > 0.0) {
    if (status != nullptr) *status = TrialStatus::kInfeasible;
    // Graded, so that the global stage moves towards the feasible set, and below a failure:
    // penalty (2 - 1 / (1 + violation)) lies in [penalty, 2 penalty).
    return penalty * (2.0 - 1.0 / (1.0 + violation));
  }
  if (status != nullptr) *status = TrialStatus::kFeasible;
  return t.objective;
}

namespace {

const char* result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "SUCCESS";
    case nlopt::STOPVAL_REACHED: return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED: return "FTOL_REACHED";
    case nlopt::XTOL_REACHED: return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED: return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED: return "MAXTIME_REACHED";
    default: return "FAILURE";
  }
}

/// Better: feasible beats infeasible; among feasible the lower objective, else the lower penalised value.
bool better(const Evaluation& a, const Evaluation& b) {
  const bool fa = a.status == TrialStatus::kFeasible, fb = b.status == TrialStatus::kFeasible;
  if (fa != fb) return fa;
  return a.penalised < b.penalised;
}

class Driver {
 public:
  Driver(const OptimiserSettings& s, const TrialFunction& f, const EvaluationObserver& observe) : s_(s), f_(f), observe_(observe) {}

  /// The evaluation of x (clamped into the unit box), from the cache if x was seen.
  /// `counted`: an objective call (what NLopt's maxeval counts); a constraint call is not.
  const Evaluation& evaluate(const double* x, unsigned n, const std::string& stage, bool counted = true) {
    if (counted) ++result_.calls;
    std::vector<double> point(x, x + n);
    for (double& u : point) u = std::clamp(u, 0.0, 1.0);
    if (const auto it = cache_.find(point); it != cache_.end()) return result_.history[it->second];
    Evaluation e;
    e.x = point;
    e.stage = stage;
    e.trial = f_(point, stage);
    if (e.trial.constraints.size() != s_.constraints) {
      e.trial.failed = true;
      e.trial.reason = "the trial gave " + std::to_string(e.trial.constraints.size()) + " constraint values, expected " +
                       std::to_string(s_.constraints);
      e.trial.constraints.assign(s_.constraints, 1.0);
    }
    e.penalised = penalised_value(e.trial, s_.penalty, &e.status);
    result_.history.push_back(std::move(e));
    const std::size_t i = result_.history.size() - 1;
    cache_.emplace(point, i);
    if (i == 0 || better(result_.history[i], result_.history[result_.best])) result_.best = i;
    result_.feasible = result_.history[result_.best].status == TrialStatus::kFeasible;
    if (observe_) observe_(result_.history[i], result_);
    return result_.history[i];
  }

  /// Runs one NLopt stage from x; returns NLopt's result name. An exception of the trial function is rethrown.
  std::string run(nlopt::opt& opt, std::vector<double>& x) {
    current_ = &opt;
    std::string outcome;
    try {
      double f = 0.0;
      outcome = result_name(opt.optimize(x, f));
    } catch (const nlopt::roundoff_limited&) {
      outcome = "ROUNDOFF_LIMITED";
    } catch (const nlopt::forced_stop&) {
      outcome = "FORCED_STOP";
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      if (!error_) outcome = std::string("FAILURE: ") + e.what();
    }
    current_ = nullptr;
    if (error_) std::rethrow_exception(error_);
    return outcome;
  }

  // NLopt's callback types (nlopt_func, nlopt_mfunc) fix the non-const gradient pointer.
  static double penalised_objective(unsigned n, const double* x, double* grad, void* data) {  // NOLINT(readability-non-const-parameter)
    auto* d = static_cast<std::pair<Driver*, const char*>*>(data);
    (void)grad;  // derivative-free algorithms only
    return d->first->guarded([&] { return d->first->evaluate(x, n, d->second).penalised; });
  }

  /// COBYLA's objective: the objective itself unless the trial failed (the constraints are separate).
  static double plain_objective(unsigned n, const double* x, double* grad, void* data) {  // NOLINT(readability-non-const-parameter)
    auto* d = static_cast<std::pair<Driver*, const char*>*>(data);
    (void)grad;
    return d->first->guarded([&] {
      const Evaluation& e = d->first->evaluate(x, n, d->second);
      return e.status == TrialStatus::kFailed ? e.penalised : e.trial.objective;
    });
  }

  static void constraint_values(unsigned m, double* result, unsigned n, const double* x, double* grad,  // NOLINT(readability-non-const-parameter)
                                void* data) {
    auto* d = static_cast<std::pair<Driver*, const char*>*>(data);
    (void)grad;
    d->first->guarded([&] {
      const Evaluation& e = d->first->evaluate(x, n, d->second, false);
      for (unsigned i = 0; i < m; ++i) {
        const double g = i < e.trial.constraints.size() ? e.trial.constraints[i] : 1.0;
        result[i] = e.status == TrialStatus::kFailed ? std::max(1.0, g) : (std::isfinite(g) ? g : 1.0);
      }
      return 0.0;
    });
  }

  OptimiserResult& result() { return result_; }

 private:
  /// Runs `body`; an exception is kept for run() to rethrow, and NLopt is asked to stop.
  template <class Body>
  double guarded(Body&& body) {
    if (error_) return HUGE_VAL;
    try {
      return body();
    } catch (...) {
      error_ = std::current_exception();
      if (current_ != nullptr) current_->force_stop();
      return HUGE_VAL;
    }
  }

  const OptimiserSettings& s_;
  const TrialFunction& f_;
  const EvaluationObserver& observe_;
  OptimiserResult result_;
  std::map<std::vector<double>, std::size_t> cache_;
  nlopt::opt* current_ = nullptr;
  std::exception_ptr error_;
};

}  // namespace

OptimiserResult minimise(const OptimiserSettings& s, const TrialFunction& f, const EvaluationObserver& observe) {
  const auto n = static_cast<unsigned>(s.start.size());
  if (n == 0) throw std::invalid_argument("tune::minimise: no variable");
  if (s.budget == 0) throw std::invalid_argument("tune::minimise: a budget of zero evaluations");
  Driver driver(s, f, observe);
  std::vector<double> x = s.start;
  for (double& u : x) u = std::clamp(u, 0.0, 1.0);
  driver.evaluate(x.data(), n, "start");

  const std::vector<double> zeros(n, 0.0), ones(n, 1.0);
  const auto budget = static_cast<std::int64_t>(std::min<std::uint64_t>(s.budget, 1000000000ull));
  const auto used = [&] { return static_cast<std::int64_t>(driver.result().calls); };

  // Global stage on the penalised objective (bounds only): CRS2-LM or ESCH, seeded.
  const std::int64_t global_calls =
      s.global == GlobalAlgorithm::kNone ? 0 : static_cast<std::int64_t>(std::floor(static_cast<double>(budget) * s.global_fraction)) - used();
  if (global_calls > 0) {
    nlopt::srand(static_cast<unsigned long>(s.seed));
    nlopt::opt global(s.global == GlobalAlgorithm::kEsch ? nlopt::GN_ESCH : nlopt::GN_CRS2_LM, n);
    global.set_lower_bounds(zeros);
    global.set_upper_bounds(ones);
    std::pair<Driver*, const char*> data{&driver, "global"};
    global.set_min_objective(&Driver::penalised_objective, &data);
    global.set_maxeval(static_cast<int>(global_calls));
    std::vector<double> g = x;
    driver.result().global_result = driver.run(global, g);
  } else {
    driver.result().global_result = "SKIPPED";
  }

  // Local stage from the best point: COBYLA with the constraints, else BOBYQA (n >= 2; COBYLA for one gain).
  const std::int64_t local_calls = budget - used();
  if (local_calls > 0) {
    const bool constrained = s.constraints > 0;
    const nlopt::algorithm algorithm = constrained || n < 2 ? nlopt::LN_COBYLA : nlopt::LN_BOBYQA;
    nlopt::opt local(algorithm, n);
    local.set_lower_bounds(zeros);
    local.set_upper_bounds(ones);
    std::pair<Driver*, const char*> data{&driver, "local"};
    if (constrained) {
      local.set_min_objective(&Driver::plain_objective, &data);
      local.add_inequality_mconstraint(&Driver::constraint_values, &data, std::vector<double>(s.constraints, 0.0));
    } else {
      local.set_min_objective(&Driver::penalised_objective, &data);
    }
    local.set_maxeval(static_cast<int>(local_calls));
    local.set_xtol_abs(1e-7);
    std::vector<double> start = driver.result().history[driver.result().best].x;
    std::vector<double> step(n);
    for (unsigned i = 0; i < n; ++i) {
      // The initial step must keep the first simplex or trust region inside the box.
      const double room = std::max(start[i], 1.0 - start[i]);
      step[i] = std::min(s.local_initial_step, std::max(room, 1e-6));
    }
    local.set_initial_step(step);
    driver.result().local_result = driver.run(local, start);
  } else {
    driver.result().local_result = "SKIPPED";
  }
  return std::move(driver.result());
}

}  // namespace daectl::tune
