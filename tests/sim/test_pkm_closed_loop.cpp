// Slider PKM in closed loop (docs/theory/slider-pkm.md §9, §10): the plant is driven by the four
// held slider forces (τ = JᵀF varies within a sample), 1 kHz ZOH, the seeded held disturbance
// τ_d = 0.005·randn, the printed initial pose. The three controllers of the paper track the
// circle; the compensator reduces the DNTSMC error; the corrected exponent γ = 7/9 converges in
// finite time to the noise floor while the printed 9/7 does not; the history shift used by the
// loop agrees with a re-initialized reference solution. The circle is the loop's reference input:
// the controllers follow the samples the loop hands them, the observer reads the same ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include "daectl/controllers/decoupled_ntsmc.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_compensator_training.hpp"
#include "daectl/controllers/pkm_smc.hpp"
#include "daectl/models/slider_pm3.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/trajectories/pkm_paths.hpp"

namespace {

using daectl::Vector3d;
using daectl::controllers::DecoupledNtsmc;
using daectl::controllers::DntsmcGains;
using daectl::controllers::NoCompensation;
using daectl::controllers::PkmSmc;
using daectl::controllers::RbfCompensation;
using daectl::trajectories::PkmCircle;
using Model = daectl::models::SliderPm3<double>;

static_assert(daectl::SampledController<DecoupledNtsmc<RbfCompensation>, 3, 0, 4>);
static_assert(daectl::SampledController<PkmSmc<RbfCompensation>, 3, 0, 4>);
static_assert(std::is_same_v<DecoupledNtsmc<RbfCompensation>::Reference, daectl::trajectories::TaskSample>);

const RbfCompensation& trained_compensator() {
  static const RbfCompensation comp(daectl::controllers::train_compensator(Model{}).network);
  return comp;
}

struct PkmRun {
  Vector3d max_error_after_1s = Vector3d::Zero();  ///< over t ≥ window_start (1 s by default)
  double max_force_after_half_second = 0.0;
  double last_time_above_floor = 0.0;  ///< last sample with max_i |e_i| > 1e-5
  std::vector<Vector3d> q;             ///< every sample
  long samples_with_other_reference = 0;  ///< observed reference ≠ the circle's value at t
};

template <class Controller>
PkmRun run(const Controller& controller, double duration = 4.0,
           daectl::sim::RestartPolicy restart = daectl::sim::RestartPolicy::kShiftHistory, double rtol = 1e-8,
           const Model& plant = Model{}, double window_start = 1.0) {
  const PkmCircle path;
  daectl::sim::LoopSettings s;
  s.duration = duration;
  s.sample_period = 1e-3;
  s.restart = restart;
  s.ida.relative_tolerance = rtol;
  s.ida.initial_step = 1e-6;
  daectl::sim::Disturbances<3> d;
  d.noise = daectl::WhiteNoise<3>(Vector3d::Constant(0.005), 2015);  // §10: τ_d = 0.005·randn, held
  PkmRun r;
  daectl::sim::simulate(plant, controller, path, Model::reference_initial_pose(), Vector3d::Zero(), d, s,
                        [&](const auto& sample) {
                          const daectl::trajectories::TaskSample& ref = sample.reference;  // what the law followed
                          if (ref.position != path.evaluate(sample.t).position) ++r.samples_with_other_reference;
                          const Vector3d e = (ref.position - sample.q).cwiseAbs();
                          if (sample.t >= window_start) r.max_error_after_1s = r.max_error_after_1s.cwiseMax(e);
                          if (sample.t >= 0.5) {
                            r.max_force_after_half_second =
                                std::max(r.max_force_after_half_second, sample.u.cwiseAbs().maxCoeff());
                          }
                          if (e.maxCoeff() > 1e-5) r.last_time_above_floor = sample.t;
                          r.q.push_back(sample.q);
                        });
  return r;
}

TEST(PkmClosedLoop, AllThreeControllersTrackTheCircle) {
  // §9 working set (γ = 9/7, zu = 9e-3 m, Φz = 0.5, k = 200 at 1 ms). "Track": after the 1-s
  // transient the error stays below 1 mm / 1 mrad with the compensator (docs/theory/slider-pkm.md §9 expects
  // ≈ (1.6e-4, 1.6e-4, 8e-5) for DNTSMC); without it the gravity must be learned by the slow
  // adaptation d̂ alone, and the test only asks for a bounded error below the initial 15 mm / the
  // circle's radius, with β within 0.05 rad (docs/theory/slider-pkm.md §9 expects ≈ (7.5e-4, 6.1e-3, 1.7e-2)).
  const Model model;
  const PkmRun with = run(DecoupledNtsmc<RbfCompensation>(model, trained_compensator()));
  const PkmRun without = run(DecoupledNtsmc<NoCompensation>(model, NoCompensation{}));
  const PkmRun smc = run(PkmSmc<RbfCompensation>(model, trained_compensator()));
  EXPECT_EQ(with.samples_with_other_reference + smc.samples_with_other_reference, 0);
  RecordProperty("dntsmc_rbf", ::testing::PrintToString(with.max_error_after_1s.transpose()));
  RecordProperty("dntsmc_none", ::testing::PrintToString(without.max_error_after_1s.transpose()));
  RecordProperty("smc_rbf", ::testing::PrintToString(smc.max_error_after_1s.transpose()));
  EXPECT_LT(with.max_error_after_1s.maxCoeff(), 1e-3) << with.max_error_after_1s.transpose();
  EXPECT_LT(smc.max_error_after_1s.maxCoeff(), 1e-3) << smc.max_error_after_1s.transpose();
  EXPECT_LT(without.max_error_after_1s.head<2>().maxCoeff(), 0.015) << without.max_error_after_1s.transpose();
  EXPECT_LT(without.max_error_after_1s[2], 0.05) << without.max_error_after_1s.transpose();
  // §6.5: the compensator makes the DNTSMC error smaller on every axis.
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(with.max_error_after_1s[i], without.max_error_after_1s[i]) << "axis " << i;
  }
  // §9: with the compensator the slider forces stay near the static ≈ 260 N after 0.5 s
  // ("≤ ≈ 270 N"); 400 N leaves room for the acceleration of the circle (≈ 0.12 m/s²).
  EXPECT_LT(with.max_force_after_half_second, 400.0);
}

TEST(PkmClosedLoop, CorrectedExponentConvergesInFiniteTimeToTheNoiseFloor) {
  // γ = 7/9 without intermediate variables (zu = 0): the reaching phase takes a few 1/k = 5 ms
  // and eq. 28 bounds the sliding phase by |e(0)|^{2/9}/(30·2/9) = 0.059 s for the largest
  // initial error (15 mm). Stated: every error is below 1e-5 (the floor: the held 0.005-N noise
  // moves the platform by ≪ 1e-6 m) from t = 0.2 s on. The printed γ = 9/7 converges only
  // asymptotically (|e|^{9/7} flattens the position feedback near 0): still above 1e-5 then.
  const Model model;
  DntsmcGains corrected = DntsmcGains::corrected();
  corrected.intermediate_bound.setZero();
  ASSERT_LT(corrected.terminal_time(0, 0.015), 0.06);
  DntsmcGains printed_exponent;
  printed_exponent.intermediate_bound.setZero();
  const PkmRun fast = run(DecoupledNtsmc<RbfCompensation>(model, trained_compensator(), corrected), 2.0);
  const PkmRun slow =
      run(DecoupledNtsmc<RbfCompensation>(model, trained_compensator(), printed_exponent), 2.0);
  RecordProperty("last_time_above_1e-5_gamma_7_9", std::to_string(fast.last_time_above_floor));
  RecordProperty("last_time_above_1e-5_gamma_9_7", std::to_string(slow.last_time_above_floor));
  EXPECT_LT(fast.last_time_above_floor, 0.2);
  EXPECT_GT(slow.last_time_above_floor, 1.0);
}

TEST(PkmClosedLoop, OnlineWeightLawLearnsAMismatchedPlant) {
  // The plant's masses and inertia are 20 % above the model the network was trained on, so
  // τ̂_c misses ≈ 150 N of gravity on z. With the online weight law (Γ = 1, eq. 38's option) the
  // DNTSMC error over the last 4 s of 12 s must be smaller on every axis than with the fixed
  // network (measured (5.9e-6, 1.1e-4, 2.4e-5) against (3.6e-4, 2.3e-3, 7.2e-3)).
  const Model model;
  const Model plant(model.params().with_inertia_scale(1.2));
  const auto network = daectl::controllers::train_compensator(model).network;
  using Adaptive = daectl::controllers::AdaptiveRbfCompensation<200>;
  const PkmRun fixed = run(DecoupledNtsmc<RbfCompensation>(model, RbfCompensation(network)), 12.0,
                           daectl::sim::RestartPolicy::kShiftHistory, 1e-8, plant, 8.0);
  const PkmRun adaptive = run(DecoupledNtsmc<Adaptive>(model, Adaptive(network, 1.0)), 12.0,
                              daectl::sim::RestartPolicy::kShiftHistory, 1e-8, plant, 8.0);
  RecordProperty("fixed", ::testing::PrintToString(fixed.max_error_after_1s.transpose()));
  RecordProperty("adaptive", ::testing::PrintToString(adaptive.max_error_after_1s.transpose()));
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(adaptive.max_error_after_1s[i], 0.5 * fixed.max_error_after_1s[i]) << "axis " << i;
  }
}

TEST(PkmClosedLoop, HistoryShiftAgreesWithReinitializedReference) {
  // The default restart policy shifts IDA's BDF history across the force jumps (docs/
  // ida-sampled-loops.md). Reference: the same sampled loop re-initialized at every sample with
  // rtol 1e-11. 1 s of DNTSMC with compensator, rtol 1e-8: the trajectories agree to 1e-7 m/rad,
  // 100 × below the tracking error they are used to measure.
  const Model model;
  const DecoupledNtsmc<RbfCompensation> c(model, trained_compensator());
  const PkmRun shifted = run(c, 1.0);
  const PkmRun reference = run(c, 1.0, daectl::sim::RestartPolicy::kReinitialize, 1e-11);
  ASSERT_EQ(shifted.q.size(), reference.q.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < shifted.q.size(); ++k) {
    worst = std::max(worst, (shifted.q[k] - reference.q[k]).cwiseAbs().maxCoeff());
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.3e", worst);
  RecordProperty("max_difference", text);
  EXPECT_LT(worst, 1e-7);
}

}  // namespace
