// The tuner on a simulated plant whose optimum is known (issue 13; docs/tuning.md, "A case with
// a known optimum"): the oscillator m ẍ + c ẋ + k x = u (tests/models/oscillator.hpp) under the
// PD law u = −kp x − kd ẋ, cost J = ∫₀^T (x² + ρ u²) dt. LQR with Q = diag(1, 0), R = ρ is optimal
// over every control law and for every initial state, and its gain is a PD law, so the PD gains
// that minimise J, and the mean or the worst case of J over several initial states, are the LQR
// gains, in closed form (the Riccati equation of a 2×2 companion system):
//     kp* = √(k² + 1/ρ) − k,   kd* = √(c² + 2 m kp*) − c,   J*(s0) = s0ᵀ P* s0,
//     P* = ρ [k kd* + c kp* + kp* kd*,  m kp*;  m kp*,  m kd*].
// The plants run through daectl::sim in continuous mode (the law inside the DAE residual); the
// controller's one state integrates the running cost, so IDA's error control covers J. The
// closed form is checked against the Riccati residual and a Lyapunov-equation evaluation of J at
// the optimum and at perturbed gains, the simulation against that evaluation; then
// daectl::tune::minimise (CRS2 then BOBYQA, log-scaled bounds [0.1, 100], 150 calls) with the
// plants aggregated by daectl::tune::aggregate (mean, then worst) finds the LQR gains.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "daectl/core/controller.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "sweep/engine.hpp"
#include "tests/models/oscillator.hpp"
#include "tune/optimiser.hpp"
#include "tune/robust_objective.hpp"
#include "tune/spec.hpp"

namespace {

namespace tn = daectl::tune;
using Plant = daectl_test_models::Oscillator<double>;  // m = 2 kg, c = 0.3 N s/m, k = 8 N/m
using Measurement = daectl::PlantMeasurement<1, 0>;

constexpr double kRho = 0.01;      // R [m²/N²]: the input's weight against x² [m²]
constexpr double kHorizon = 12.0;  // T [s]: the tail beyond it is below 1e-10 J near the optimum (checked)
constexpr double kRtol = 1e-9;     // IDA's relative tolerance
// The simulated J against the exact one: IDA's global error is typically 10 to 100 rtol.
constexpr double kSimulationTolerance = 100 * kRtol;
constexpr std::uint64_t kBudget = 150;  // NLopt calls of one tuning

/// u = −kp x − kd ẋ, continuous; its one state z integrates the running cost, ż = x² + ρ u²
/// (a quadrature: it does not act on u). Continuous mode only: a sampled run would not integrate z.
struct PdWithCost {
  static constexpr int kNumStates = 1;
  using State = daectl::Vector<double, 1>;
  double kp = 1.0, kd = 1.0;  // [N/m], [N s/m]
  double rho = kRho;

  [[nodiscard]] double input(const Measurement& y) const noexcept { return -kp * y.q(0) - kd * y.v(0); }
  State initial_state(double, const Measurement&) const { return State::Zero(); }
  daectl::ControlOutput<1> compute(double, const Measurement& y, const State&) const noexcept {
    daectl::ControlOutput<1> out;
    out.u(0) = input(y);
    return out;
  }
  State state_derivative(double, const Measurement& y, const State&) const noexcept {
    const double u = input(y);
    return State(y.q(0) * y.q(0) + rho * u * u);
  }
  void advance_state(double, double, const Measurement&, State&) const noexcept {}
};
static_assert(daectl::ContinuousController<PdWithCost, 1, 0, 1>);

/// An initial state s0 = (x0, ẋ0) [m, m/s].
struct Start {
  double x0 = 0.0, v0 = 0.0;
};

/// What one simulated run gave: J over [0, T] and the final state.
struct CostRun {
  double cost = 0.0;
  double x_end = 0.0, v_end = 0.0;
  long ida_steps = 0;
};

CostRun simulate_cost(double kp, double kd, const Start& s0) {
  daectl::sim::LoopSettings s;
  s.mode = daectl::sim::ControllerMode::kContinuous;
  s.duration = kHorizon;
  s.sample_period = 1.0;  // nothing is held (no noise): the samples only mark the observer's times
  s.samples_per_output = 12;
  s.ida.relative_tolerance = kRtol;
  // z starts at 0 (scale 1 by default): its atol relative to the cost it reaches, ~0.5 |s0|².
  s.tolerances.controller_state = 1e-2 * kRtol * (s0.x0 * s0.x0 + s0.v0 * s0.v0);
  CostRun run;
  const auto r = daectl::sim::simulate(Plant{}, PdWithCost{kp, kd}, daectl::Vector<double, 1>(s0.x0), daectl::Vector<double, 1>(s0.v0),
                                       {}, s, [&](const auto& smp) {
                                         run.cost = smp.controller_state(0);
                                         run.x_end = smp.q(0);
                                         run.v_end = smp.v(0);
                                       });
  run.ida_steps = r.ida.steps;
  return run;
}

/// P of the closed loop ẋ = (A − B K) x under K = (kp, kd): the solution of the Lyapunov equation
/// A_cᵀ P + P A_c + Q + Kᵀ ρ K = 0, A_c = [0 1; −a −b], a = (k + kp)/m, b = (c + kd)/m, by its three
/// scalar equations (1,1), (2,2), (1,2) solved in turn. J(s0) = s0ᵀ P s0 over [0, ∞).
Eigen::Matrix2d lyapunov(double kp, double kd) {
  const Plant p;
  const double a = (p.stiffness + kp) / p.mass, b = (p.damping + kd) / p.mass;
  const double q11 = 1.0 + kRho * kp * kp, q12 = kRho * kp * kd, q22 = kRho * kd * kd;
  const double p12 = q11 / (2.0 * a);                 // (1,1): −2 a p12 + q11 = 0
  const double p22 = (2.0 * p12 + q22) / (2.0 * b);   // (2,2): 2 p12 − 2 b p22 + q22 = 0
  const double p11 = b * p12 + a * p22 - q12;         // (1,2): p11 − b p12 − a p22 + q12 = 0
  Eigen::Matrix2d out;
  out << p11, p12, p12, p22;
  return out;
}

double quadratic(const Eigen::Matrix2d& p, const Start& s0) {
  const Eigen::Vector2d s(s0.x0, s0.v0);
  return s.dot(p * s);
}

/// The LQR gain and P* in closed form (docs/tuning.md, "A case with a known optimum").
struct Lqr {
  double kp = 0.0, kd = 0.0;
  Eigen::Matrix2d p;
};

Lqr lqr() {
  const Plant pl;
  const double m = pl.mass, c = pl.damping, k = pl.stiffness;
  Lqr out;
  out.kp = std::sqrt(k * k + 1.0 / kRho) - k;
  out.kd = std::sqrt(c * c + 2.0 * m * out.kp) - c;
  out.p << kRho * (k * out.kd + c * out.kp + out.kp * out.kd), kRho * m * out.kp, kRho * m * out.kp, kRho * m * out.kd;
  return out;
}

// Three initial states (m, m/s): different sizes and directions, so the plants' costs are not
// proportional; every one is minimised by the same gain.
const std::array<Start, 3> kPlants{{{0.1, 0.0}, {-0.2, 0.0}, {0.05, 0.4}}};

double aggregate_of(tn::Aggregate a, const std::array<double, 3>& j) {
  return a == tn::Aggregate::kMean ? (j[0] + j[1] + j[2]) / 3.0 : std::max({j[0], j[1], j[2]});
}

double exact_objective(tn::Aggregate a, double kp, double kd) {
  const Eigen::Matrix2d p = lyapunov(kp, kd);
  return aggregate_of(a, {quadratic(p, kPlants[0]), quadratic(p, kPlants[1]), quadratic(p, kPlants[2])});
}

TEST(TuneKnownOptimum, TheClosedFormLqrGainSolvesTheRiccatiEquationAndMinimisesJ) {
  const Plant pl;
  const Lqr opt = lqr();
  Eigen::Matrix2d a;
  a << 0.0, 1.0, -pl.stiffness / pl.mass, -pl.damping / pl.mass;
  const Eigen::Vector2d b(0.0, 1.0 / pl.mass);
  const Eigen::Matrix2d q = Eigen::Vector2d(1.0, 0.0).asDiagonal();
  const Eigen::Matrix2d care = a.transpose() * opt.p + opt.p * a - opt.p * b * b.transpose() * opt.p / kRho + q;
  EXPECT_LT(care.cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_GT(opt.p(0, 0), 0.0);
  EXPECT_GT(opt.p(0, 0) * opt.p(1, 1) - opt.p(0, 1) * opt.p(1, 0), 0.0);  // P* > 0
  const Eigen::RowVector2d gain = b.transpose() * opt.p / kRho;  // K = R⁻¹ Bᵀ P
  EXPECT_NEAR(gain(0), opt.kp, 1e-12);
  EXPECT_NEAR(gain(1), opt.kd, 1e-12);
  EXPECT_NEAR(opt.kp, 4.80625, 1e-5);
  EXPECT_NEAR(opt.kd, 4.09488, 1e-5);
  // The Lyapunov equation of the closed loop under K* gives P* back ...
  EXPECT_LT((lyapunov(opt.kp, opt.kd) - opt.p).cwiseAbs().maxCoeff(), 1e-15);
  // ... and every perturbed gain costs more, on every plant.
  for (const double fp : {0.9, 1.0, 1.1}) {
    for (const double fd : {0.9, 1.0, 1.1}) {
      if (fp == 1.0 && fd == 1.0) continue;
      const Eigen::Matrix2d p = lyapunov(fp * opt.kp, fd * opt.kd);
      for (const Start& s0 : kPlants) EXPECT_GT(quadratic(p, s0), quadratic(opt.p, s0)) << fp << " " << fd;
    }
  }
}

TEST(TuneKnownOptimum, TheSimulatedCostEqualsTheLyapunovValue) {
  // J over [0, T] plus the tail s(T)ᵀ P s(T) is J over [0, ∞) exactly; the simulated sum agrees
  // with s0ᵀ P s0 to kSimulationTolerance. At the gains here with kd >= kd* the closed loop is
  // underdamped and decays at σ = (c + kd)/2m >= 1.10 /s, so the tail, ~e^{−2σT}, is below 1e-10 J.
  const Lqr opt = lqr();
  double worst = 0.0;
  for (const std::array<double, 2> k : {std::array<double, 2>{opt.kp, opt.kd}, {1.2 * opt.kp, opt.kd}, {opt.kp, 1.2 * opt.kd},
                                         {opt.kp, 0.8 * opt.kd}, {10.0, 1.0}}) {
    const Eigen::Matrix2d p = lyapunov(k[0], k[1]);
    for (const Start& s0 : kPlants) {
      const CostRun r = simulate_cost(k[0], k[1], s0);
      const double tail = quadratic(p, {r.x_end, r.v_end});
      const double exact = quadratic(p, s0);
      worst = std::max(worst, std::abs((r.cost + tail) / exact - 1.0));
      EXPECT_NEAR((r.cost + tail) / exact, 1.0, kSimulationTolerance) << k[0] << " " << k[1] << " x0 " << s0.x0;
      if (k[1] >= opt.kd) {
        EXPECT_LT(tail / exact, 1e-10) << k[0] << " " << k[1];
      }
    }
  }
  RecordProperty("max_relative_cost_error", testing::PrintToString(worst));
  std::printf("simulated J against the Lyapunov value: largest relative error %.2e\n", worst);
}

struct TuningOutcome {
  tn::OptimiserResult result;
  double kp = 0.0, kd = 0.0, objective = 0.0, start_objective = 0.0;
  long runs = 0;
};

TuningOutcome tune(tn::Aggregate aggregate) {
  tn::Gain gkp, gkd;  // as a user would bound them: log scale over three decades
  for (tn::Gain* g : {&gkp, &gkd}) {
    g->low = 0.1;
    g->high = 100.0;
    g->scale = tn::GainScale::kLog;
  }
  tn::TuneSpec spec;
  spec.aggregate = aggregate;
  spec.objective = {tn::ObjectiveTerm{"lq_cost", 1.0, "test"}};
  tn::OptimiserSettings s;
  s.start = {gkp.to_unit(10.0), gkd.to_unit(1.0)};  // the default gains
  s.budget = kBudget;  // the default split: 60 % CRS2, then BOBYQA
  s.seed = 1;
  TuningOutcome out;
  const auto trial = [&](const std::vector<double>& x, const std::string&) {
    const double kp = gkp.from_unit(x[0]), kd = gkd.from_unit(x[1]);
    std::vector<daectl::sweep::VariantOutcome> plants(kPlants.size());
    for (std::size_t v = 0; v < kPlants.size(); ++v) {
      plants[v].index = v;
      try {
        plants[v].metrics.add("lq_cost", simulate_cost(kp, kd, kPlants[v]).cost);
      } catch (const std::exception& e) {
        plants[v].status = daectl::sweep::VariantStatus::kFailed;
        plants[v].message = e.what();
      }
      ++out.runs;
    }
    return tn::aggregate(spec, plants).trial;
  };
  out.result = tn::minimise(s, trial);
  const tn::Evaluation& best = out.result.history[out.result.best];
  out.kp = gkp.from_unit(best.x[0]);
  out.kd = gkd.from_unit(best.x[1]);
  out.objective = best.trial.objective;
  out.start_objective = out.result.history.front().trial.objective;
  return out;
}

// The tuned objective within 1e-6 of the optimum: ten times the simulation's accuracy
// (kSimulationTolerance), below which no tuner can tell gain sets apart. The gains' tolerance follows
// from how flat J is at K* (docs/tuning.md): in δ = (ln kp/kp*, ln kd/kd*) the excess is
// J/J* − 1 ≈ ½ δᵀ H δ, so J within τ of J* holds gain i within √(2 τ (H⁻¹)ᵢᵢ).
constexpr double kObjectiveTolerance = 1e-6;  // relative

/// H of the exact aggregated objective (relative) in log gains at K*, by central differences.
Eigen::Matrix2d log_gain_hessian(tn::Aggregate a) {
  const Lqr opt = lqr();
  const double j0 = exact_objective(a, opt.kp, opt.kd);
  const auto f = [&](double dp, double dd) { return exact_objective(a, opt.kp * std::exp(dp), opt.kd * std::exp(dd)) / j0; };
  const double h = 1e-3;
  Eigen::Matrix2d out;
  out(0, 0) = (f(h, 0) - 2.0 * f(0, 0) + f(-h, 0)) / (h * h);
  out(1, 1) = (f(0, h) - 2.0 * f(0, 0) + f(0, -h)) / (h * h);
  out(0, 1) = out(1, 0) = (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4.0 * h * h);
  return out;
}

void check(tn::Aggregate aggregate, const TuningOutcome& t) {
  const Lqr opt = lqr();
  const double optimum = exact_objective(aggregate, opt.kp, opt.kd);
  const Eigen::Matrix2d h = log_gain_hessian(aggregate);
  const double det = h(0, 0) * h(1, 1) - h(0, 1) * h(1, 0);
  ASSERT_GT(h(0, 0), 0.0);  // K* is a strict minimum of the exact objective
  ASSERT_GT(det, 0.0);
  const double tol_kp = std::sqrt(2.0 * kObjectiveTolerance * h(1, 1) / det);  // (H⁻¹)₁₁ = H₂₂ / det
  const double tol_kd = std::sqrt(2.0 * kObjectiveTolerance * h(0, 0) / det);
  ASSERT_TRUE(t.result.feasible);
  EXPECT_LE(t.result.calls, kBudget);
  EXPECT_LT(std::abs(std::log(t.kp / opt.kp)), tol_kp) << "kp " << t.kp << " against " << opt.kp;
  EXPECT_LT(std::abs(std::log(t.kd / opt.kd)), tol_kd) << "kd " << t.kd << " against " << opt.kd;
  // The simulated objective: within the tolerance above J*, and not below it by more than the
  // simulation's error (nothing beats the LQR gain).
  EXPECT_LT(t.objective / optimum - 1.0, kObjectiveTolerance);
  EXPECT_GT(t.objective / optimum - 1.0, -kSimulationTolerance);
  // The exact excess of the tuned gains (no simulation): nonnegative, within the tolerance.
  const double excess = exact_objective(aggregate, t.kp, t.kd) / optimum - 1.0;
  EXPECT_GE(excess, 0.0);
  EXPECT_LT(excess, kObjectiveTolerance);
  // The default gains (10, 1) are clearly worse: the check that this test can fail. (Their
  // closed loop decays at σ = 0.325 /s: J over T = 12 s falls short of J over [0, ∞) by ~4e-4.)
  EXPECT_GT(t.start_objective, 2.0 * optimum);
  testing::Test::RecordProperty("kp", testing::PrintToString(t.kp));
  testing::Test::RecordProperty("kd", testing::PrintToString(t.kd));
  testing::Test::RecordProperty("evaluations", testing::PrintToString(t.result.history.size()));
  std::printf("tune %s: H = [%.3f %.3f; %.3f %.3f], tolerances kp %.2e kd %.2e; kp %.6f (LQR %.6f, %+.2e), kd %.6f (LQR %.6f, "
              "%+.2e), J %.10g (J* %.10g, %+.2e; exact excess %.2e), default J %.6g (%.2f J*); %zu evaluations, %llu calls, "
              "%ld runs; global %s, local %s\n",
              tn::name(aggregate), h(0, 0), h(0, 1), h(1, 0), h(1, 1), tol_kp, tol_kd, t.kp, opt.kp, t.kp / opt.kp - 1.0, t.kd,
              opt.kd, t.kd / opt.kd - 1.0, t.objective, optimum, t.objective / optimum - 1.0, excess, t.start_objective,
              t.start_objective / optimum, t.result.history.size(), static_cast<unsigned long long>(t.result.calls), t.runs,
              t.result.global_result.c_str(), t.result.local_result.c_str());
}

TEST(TuneKnownOptimum, TheMeanOverThreeInitialStatesFindsTheLqrGains) {
  const TuningOutcome t = tune(tn::Aggregate::kMean);
  check(tn::Aggregate::kMean, t);
}

TEST(TuneKnownOptimum, TheWorstCaseOverThreeInitialStatesFindsTheLqrGains) {
  const TuningOutcome t = tune(tn::Aggregate::kWorst);
  check(tn::Aggregate::kWorst, t);
}

}  // namespace
