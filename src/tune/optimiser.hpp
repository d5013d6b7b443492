#pragma once
// The optimiser of daectl tune without scenarios (docs/tuning.md, "Optimiser"): minimises a
// trial function over the unit box [0, 1]^n with NLopt, a derivative-free global stage (CRS2-LM
// or ESCH, bounds only, on the penalised objective) and then a local one from the best point
// found (BOBYQA on the penalised objective; COBYLA with the constraints as such when there are
// any), within one evaluation budget, reproducibly for a seed (nlopt::srand). Every trial is
// recorded; a repeated point is not evaluated again. A trial that fails is data (a penalised
// value and its reason), never an exception; an exception of the trial function (e.g. an
// interruption) stops the optimiser and is rethrown. NLopt is included only in optimiser.cpp.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace daectl::tune {

/// What one evaluation of a point gave.
struct Trial {
  double objective = 0.0;           ///< the aggregated objective (meaningless when failed)
  std::vector<double> constraints;  ///< g_i <= 0 holds, normalised (e.g. (value - limit) / |limit|)
  bool failed = false;              ///< a run failed or a metric was NaN: no objective
  double failed_fraction = 0.0;     ///< the share of the plants whose run failed (grades the penalty)
  std::string reason;               ///< why it failed or which constraint it violates
};

enum class TrialStatus { kFeasible, kInfeasible, kFailed };
const char* name(TrialStatus s) noexcept;

/// One recorded evaluation (a distinct point).
struct Evaluation {
  std::vector<double> x;  ///< in the unit box
  Trial trial;
  TrialStatus status = TrialStatus::kFeasible;
  double penalised = 0.0;  ///< what the bound-only stages minimise
  std::string stage;       ///< "start", "global", "local"
};

enum class GlobalAlgorithm { kCrs2, kEsch, kNone };

struct OptimiserSettings {
  std::vector<double> start;     ///< the first point evaluated, in the unit box (the default gains)
  std::size_t constraints = 0;   ///< the size of every Trial::constraints
  std::uint64_t budget = 100;    ///< objective calls, the start and cached repeats included (NLopt's maxeval)
  double global_fraction = 0.6;  ///< the global stage's share of the budget
  GlobalAlgorithm global = GlobalAlgorithm::kCrs2;
  std::uint64_t seed = 0;
  double penalty = 1e6;          ///< infeasible: penalty (2 - 1 / (1 + v)), v the sum of violations; failed: 10 penalty (1 + failed share)
  double local_initial_step = 0.1;  ///< of the unit box
};

struct OptimiserResult {
  std::vector<Evaluation> history;  ///< every distinct point in the order evaluated
  std::size_t best = 0;             ///< index into history: the feasible one with the least objective, else the least penalised
  bool feasible = false;            ///< history[best] is feasible
  std::uint64_t calls = 0;          ///< objective calls by NLopt (cached ones included), at most the budget
  std::string global_result, local_result;  ///< NLopt's result of each stage, e.g. "MAXEVAL_REACHED"
};

/// Evaluates a point of the unit box. `stage`: "start", "global" or "local".
using TrialFunction = std::function<Trial(const std::vector<double>& x, const std::string& stage)>;
/// Called after every new evaluation (progress, recording), with the result so far.
using EvaluationObserver = std::function<void(const Evaluation& e, const OptimiserResult& so_far)>;

/// The penalised value of a trial (see OptimiserSettings::penalty).
[[nodiscard]] double penalised_value(const Trial& t, double penalty, TrialStatus* status = nullptr);

/// Minimises `f` over [0, 1]^n, n = settings.start.size() >= 1.
OptimiserResult minimise(const OptimiserSettings& settings, const TrialFunction& f, const EvaluationObserver& observe = {});

}  // namespace daectl::tune
