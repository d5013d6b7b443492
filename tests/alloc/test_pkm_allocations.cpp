// The slider-PKM controllers compute without heap allocation (issue 4), with the trained RBF
// compensator (dynamic centre count, fixed-capacity stack blocks), and so does the sampled loop
// per sample (history shift across the held-force jumps).
#include <gtest/gtest.h>

#include "daectl/controllers/decoupled_ntsmc.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_compensator_training.hpp"
#include "daectl/controllers/pkm_smc.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/trajectories/pkm_paths.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using daectl::Vector3d;
using daectl::controllers::CompensatorAcceleration;
using daectl::controllers::DecoupledNtsmc;
using daectl::controllers::DntsmcGains;
using daectl::controllers::PkmSmc;
using daectl::controllers::RbfCompensation;
using daectl::trajectories::PkmCircle;
using Model = daectl::models::SliderPm3<double>;

RbfCompensation small_compensator(const Model& model) {
  daectl::controllers::CompensatorTrainingOptions o;
  o.num_samples = 400;
  o.rbf.num_centres = 40;
  return RbfCompensation(daectl::controllers::train_compensator(model, o).network);
}

/// The hot path as the loop runs it: the path's sample, then the law with it.
template <class Controller>
void expect_hot_path_allocation_free(const Controller& c) {
  const PkmCircle path;
  daectl::controllers::PkmMeasurement y;
  y.q = Model::reference_initial_pose();
  y.v = Vector3d(0.01, -0.02, 0.03);
  auto x = c.initial_state(0.0, y, path.evaluate(0.0));
  (void)c.compute(0.001, y, x, path.evaluate(0.001));  // warm-up
  {
    daectl::testing::AllocationGuard guard;
    const auto out = c.compute(0.001, y, x, path.evaluate(0.001));
    c.advance_state(0.001, 1e-3, y, x, path.evaluate(0.001));
    const auto out2 = c.compute(0.002, y, x, path.evaluate(0.002));
    daectl::testing::do_not_optimize(&out);
    daectl::testing::do_not_optimize(&out2);
    EXPECT_EQ(out.status, daectl::ControlStatus::kOk);
  }
}

TEST(PkmAllocations, ControllersComputeWithoutHeapAllocation) {
  const Model model;
  const RbfCompensation comp = small_compensator(model);
  for (auto acc : {CompensatorAcceleration::kDesired, CompensatorAcceleration::kDelayedMeasured}) {
    DntsmcGains g;
    g.compensator_acceleration = acc;
    expect_hot_path_allocation_free(DecoupledNtsmc<RbfCompensation>(model, comp, g));
    daectl::controllers::PkmSmcGains sg;
    sg.compensator_acceleration = acc;
    expect_hot_path_allocation_free(PkmSmc<RbfCompensation>(model, comp, sg));
  }
  expect_hot_path_allocation_free(
      DecoupledNtsmc<RbfCompensation>(model, comp, DntsmcGains::corrected()));
  using Adaptive = daectl::controllers::AdaptiveRbfCompensation<40>;
  expect_hot_path_allocation_free(
      DecoupledNtsmc<Adaptive>(model, Adaptive(comp.network(), 1.0, 0.1)));
  daectl::testing::ScopedAllocationCounter control;
  auto* p = new double(1.0);
  daectl::testing::do_not_optimize(p);
  delete p;
  EXPECT_GT(control.count(), 0u) << "positive control";
}

TEST(PkmAllocations, SampledLoopAllocatesNothingPerSample) {
  const Model model;
  const DecoupledNtsmc<RbfCompensation> c(model, small_compensator(model));
  daectl::sim::LoopSettings s;
  s.duration = 0.2;
  s.restart = daectl::sim::RestartPolicy::kShiftHistory;
  daectl::sim::Disturbances<3> d;
  d.noise = daectl::WhiteNoise<3>(Vector3d::Constant(0.005), 1);
  daectl::testing::SampleWindowAllocationCounter window(20, 180);
  (void)daectl::sim::simulate(model, c, PkmCircle{}, Model::reference_initial_pose(), Vector3d::Zero(), d, s,
                              [&](const auto& sample) { window.observe(sample.index); });
  EXPECT_TRUE(window.reached_end());
  EXPECT_EQ(window.count(), 0u);
}

}  // namespace
