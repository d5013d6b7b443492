// The optimiser driver of daectl tune without scenarios (src/tune/optimiser.hpp) on analytic
// functions whose minimum is known: a quadratic bowl through a log-scaled gain (the minimum at
// gain 3.0 of [0.1, 100]), two basins where the start lies in the worse one (only the global
// stage finds the better), a constrained minimum on the constraint's boundary (COBYLA), a
// region where the trial fails next to the minimum; the budget holds, the same seed repeats
// the history bit for bit and another seed does not, a set with no feasible point says so, an
// exception of the trial function stops the optimiser and comes out of minimise.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "tune/optimiser.hpp"
#include "tune/spec.hpp"

namespace {

namespace tn = daectl::tune;

tn::Trial value(double f) {
  tn::Trial t;
  t.objective = f;
  return t;
}

double sq(double x) { return x * x; }

tn::OptimiserSettings settings(std::vector<double> start, std::uint64_t budget, std::uint64_t seed = 1) {
  tn::OptimiserSettings s;
  s.start = std::move(start);
  s.budget = budget;
  s.seed = seed;
  return s;
}

TEST(TuneOptimiser, FindsTheMinimumOfABowlThroughALogScaledGain) {
  tn::Gain g;
  g.low = 0.1;
  g.high = 100.0;
  g.scale = tn::GainScale::kLog;
  // f = (log10 gain - log10 3)^2 + (y - 0.7)^2: the minimum at gain 3, y = 0.7.
  const auto f = [&](const std::vector<double>& x, const std::string&) {
    return value(sq(std::log10(g.from_unit(x[0])) - std::log10(3.0)) + sq(x[1] - 0.7));
  };
  const tn::OptimiserResult r = tn::minimise(settings({g.to_unit(20.0), 0.1}, 150), f);
  ASSERT_TRUE(r.feasible);
  const tn::Evaluation& best = r.history[r.best];
  EXPECT_NEAR(g.from_unit(best.x[0]), 3.0, 3.0 * 1e-3);  // within 0.1 % of the gain
  EXPECT_NEAR(best.x[1], 0.7, 1e-3);
  EXPECT_LT(best.trial.objective, 1e-6);
  EXPECT_LE(r.calls, 150u);
  EXPECT_LE(r.history.size(), 150u);
  EXPECT_EQ(r.history.front().stage, "start");
  EXPECT_NEAR(g.from_unit(r.history.front().x[0]), 20.0, 1e-9);  // the default is evaluated first
}

TEST(TuneOptimiser, TheGlobalStageLeavesTheBasinOfTheStart) {
  // A narrow basin A at (0.2, 0.5) with value 0.05, a wide one B at (0.8, 0.3) with value 0;
  // the start lies at A's minimum.
  const auto f = [](const std::vector<double>& x, const std::string&) {
    const double a = 0.05 + 4.0 * (sq(x[0] - 0.2) + sq(x[1] - 0.5));
    const double b = 0.5 * (sq(x[0] - 0.8) + sq(x[1] - 0.3));
    return value(std::min(a, b));
  };
  const tn::OptimiserResult r = tn::minimise(settings({0.2, 0.5}, 200), f);
  const tn::Evaluation& best = r.history[r.best];
  EXPECT_NEAR(best.x[0], 0.8, 2e-3);
  EXPECT_NEAR(best.x[1], 0.3, 2e-3);
  // Without the global stage the local one stays in A (the check that the case can fail).
  tn::OptimiserSettings local_only = settings({0.2, 0.5}, 200);
  local_only.global = tn::GlobalAlgorithm::kNone;
  local_only.local_initial_step = 0.05;
  const tn::OptimiserResult l = tn::minimise(local_only, f);
  EXPECT_NEAR(l.history[l.best].x[0], 0.2, 0.05);
  for (const tn::GlobalAlgorithm a : {tn::GlobalAlgorithm::kEsch}) {
    tn::OptimiserSettings s = settings({0.2, 0.5}, 300);
    s.global = a;
    const tn::OptimiserResult e = tn::minimise(s, f);
    EXPECT_NEAR(e.history[e.best].x[0], 0.8, 1e-2);
  }
}

TEST(TuneOptimiser, AConstrainedMinimumOnTheBoundary) {
  // min (x - 0.8)^2 + (y - 0.8)^2 subject to x + y <= 1: at (0.5, 0.5), f = 0.18.
  tn::OptimiserSettings s = settings({0.1, 0.1}, 200);
  s.constraints = 1;
  const auto f = [](const std::vector<double>& x, const std::string&) {
    tn::Trial t = value(sq(x[0] - 0.8) + sq(x[1] - 0.8));
    t.constraints = {x[0] + x[1] - 1.0};
    if (t.constraints[0] > 0) t.reason = "x + y > 1";
    return t;
  };
  const tn::OptimiserResult r = tn::minimise(s, f);
  ASSERT_TRUE(r.feasible);
  const tn::Evaluation& best = r.history[r.best];
  EXPECT_NEAR(best.x[0], 0.5, 2e-3);
  EXPECT_NEAR(best.x[1], 0.5, 2e-3);
  EXPECT_LE(best.x[0] + best.x[1], 1.0 + 1e-12);
  EXPECT_NEAR(best.trial.objective, 0.18, 2e-3);
  std::size_t infeasible = 0;
  for (const tn::Evaluation& e : r.history) {
    if (e.status != tn::TrialStatus::kInfeasible) continue;
    ++infeasible;
    EXPECT_EQ(e.trial.reason, "x + y > 1");
    EXPECT_GE(e.penalised, s.penalty);  // ranked after every feasible point
  }
  EXPECT_GT(infeasible, 0u);
}

TEST(TuneOptimiser, FailedTrialsArePenalisedDataNotCrashes) {
  // The loop "fails" for x > 0.9; the minimum (0.85, 0.5) lies next to that region.
  int failures = 0;
  const auto f = [&](const std::vector<double>& x, const std::string&) {
    if (x[0] > 0.9) {
      ++failures;
      tn::Trial t;
      t.failed = true;
      t.failed_fraction = 0.5;
      t.reason = "IDA gave up";
      return t;
    }
    return value(sq(x[0] - 0.85) + sq(x[1] - 0.5));
  };
  const tn::OptimiserResult r = tn::minimise(settings({0.1, 0.1}, 200), f);
  ASSERT_TRUE(r.feasible);
  EXPECT_GT(failures, 0);
  EXPECT_NEAR(r.history[r.best].x[0], 0.85, 5e-3);
  EXPECT_NEAR(r.history[r.best].x[1], 0.5, 5e-3);
  for (const tn::Evaluation& e : r.history) {
    if (e.status != tn::TrialStatus::kFailed) continue;
    EXPECT_EQ(e.trial.reason, "IDA gave up");
    EXPECT_DOUBLE_EQ(e.penalised, 10.0 * 1e6 * 1.5);
  }
}

TEST(TuneOptimiser, NoFeasiblePointIsReported) {
  tn::OptimiserSettings s = settings({0.5, 0.5}, 40);
  s.constraints = 1;
  const auto f = [](const std::vector<double>& x, const std::string&) {
    tn::Trial t = value(x[0]);
    t.constraints = {0.5 + x[1]};  // never <= 0
    return t;
  };
  const tn::OptimiserResult r = tn::minimise(s, f);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.history[r.best].status, tn::TrialStatus::kInfeasible);
  EXPECT_LE(r.calls, 40u);
}

TEST(TuneOptimiser, TheSameSeedRepeatsTheHistoryAnotherDoesNot) {
  const auto f = [](const std::vector<double>& x, const std::string&) {
    return value(sq(x[0] - 0.3) + 0.5 * sq(x[1] - 0.6) + 0.1 * std::sin(20.0 * x[0]));
  };
  const tn::OptimiserResult a = tn::minimise(settings({0.5, 0.5}, 80, 42), f);
  const tn::OptimiserResult b = tn::minimise(settings({0.5, 0.5}, 80, 42), f);
  const tn::OptimiserResult c = tn::minimise(settings({0.5, 0.5}, 80, 43), f);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].x, b.history[i].x) << i;  // bit for bit
    EXPECT_EQ(a.history[i].stage, b.history[i].stage) << i;
  }
  bool differs = a.history.size() != c.history.size();
  for (std::size_t i = 0; !differs && i < a.history.size(); ++i) differs = a.history[i].x != c.history[i].x;
  EXPECT_TRUE(differs);
}

TEST(TuneOptimiser, OneGainUsesCobylaAndFindsItsMinimum) {
  const auto f = [](const std::vector<double>& x, const std::string&) { return value(sq(x[0] - 0.37)); };
  const tn::OptimiserResult r = tn::minimise(settings({0.9}, 60), f);
  EXPECT_NEAR(r.history[r.best].x[0], 0.37, 1e-3);
}

TEST(TuneOptimiser, AnExceptionOfTheTrialStopsTheOptimiser) {
  int calls = 0;
  const auto f = [&](const std::vector<double>& x, const std::string&) {
    if (++calls == 7) throw std::runtime_error("interrupted");
    return value(x[0]);
  };
  EXPECT_THROW(
      {
        try {
          (void)tn::minimise(settings({0.5, 0.5}, 100), f);
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "interrupted");
          throw;
        }
      },
      std::runtime_error);
  EXPECT_EQ(calls, 7);
}

TEST(TuneGain, UnitMapsOfLinearLogAndIntegerGains) {
  tn::Gain lin;
  lin.low = -2.0;
  lin.high = 6.0;
  EXPECT_DOUBLE_EQ(lin.from_unit(0.25), 0.0);
  EXPECT_DOUBLE_EQ(lin.to_unit(0.0), 0.25);
  tn::Gain log;
  log.low = 0.01;
  log.high = 100.0;
  log.scale = tn::GainScale::kLog;
  EXPECT_NEAR(log.from_unit(0.5), 1.0, 1e-12);
  EXPECT_NEAR(log.to_unit(10.0), 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(log.to_unit(1e6), 1.0);  // clamped
  tn::Gain integer = lin;
  integer.integer = true;
  EXPECT_DOUBLE_EQ(integer.from_unit(0.3), 0.0);  // -2 + 2.4 = 0.4 -> 0
}

}  // namespace
