// Golden regressions through library code: each robot's paper scenario built from the library's
// models, laws and references, simulated with sim::simulate, measured with the analysis/
// recorders and sim::append_loop_metrics, and compared with the stored metrics in
// tests/data/*_metrics.csv — the same rows the example programs' end-to-end tests compare their
// output with (docs/testing.md, "Regression"). A change of library behaviour fails here, in
// the library's own terms, before any program is involved; a change of a program's set-up
// fails its end-to-end test only.
//
// The scenarios repeat the example programs' defaults (examples/common/delta_scenario.hpp,
// examples/pkm_compare.cpp, examples/arm_force_position.cpp) over the durations the
// end-to-end tests run; the tolerances are theirs (tests/CMakeLists.txt, docs/testing.md).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "daectl/analysis/delta_tracking_metrics.hpp"
#include "daectl/analysis/force_position_tracking_metrics.hpp"
#include "daectl/analysis/slider_pkm_tracking_metrics.hpp"
#include "daectl/controllers/backstepping.hpp"
#include "daectl/controllers/decoupled_ntsmc.hpp"
#include "daectl/controllers/dsc_smc.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_smc.hpp"
#include "daectl/controllers/tsm_force_position.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/models/slider_pm3.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/loop_metrics.hpp"
#include "daectl/trajectories/cartesian_path.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"
#include "daectl/trajectories/pkm_paths.hpp"
#include "tests/support/golden_metrics.hpp"

namespace {

using namespace daectl;
namespace golden = daectl::testing;
using golden::GoldenTolerances;

std::string data_file(const std::string& name) { return std::string(DAECTL_SOURCE_DIR) + "/tests/data/" + name; }

/// The IDA work counters may only fall (by 25 % of the stored value plus `slack`), never rise.
void counters_at_most(GoldenTolerances& tol, double slack_failures, double slack_jacobians = 0.0) {
  for (const char* c : {"ida_steps", "ida_residual_evals"}) tol.per_metric[c] = {0.25, 0.0};
  tol.per_metric["ida_jacobian_evals"] = {0.25, slack_jacobians};
  tol.per_metric["ida_error_test_failures"] = {0.25, slack_failures};
  tol.per_metric["ida_convergence_failures"] = {0.25, slack_failures};
  for (const char* c : {"ida_steps", "ida_residual_evals", "ida_jacobian_evals", "ida_error_test_failures",
                        "ida_convergence_failures"}) {
    tol.at_most.insert(c);
  }
}

// ---- Delta robot: figure-eight, white-noise torque, 1 kHz, 2 s (delta_compare --duration 2) ---

using DeltaReference = trajectories::DeltaJointReference<trajectories::FigureEight>;

template <class Controller>
analysis::MetricSet run_delta(const Controller& controller, const models::DeltaRobotd& plant,
                              const DeltaReference& reference) {
  sim::LoopSettings s;
  s.duration = 2.0;
  s.sample_period = 1e-3;
  s.restart = sim::RestartPolicy::kShiftHistory;
  s.ida.relative_tolerance = 1e-8;
  sim::Disturbances<6> d;
  d.noise = WhiteNoise<6>((Vector<double, 6>() << 0.5, 0.5, 0.5, 0, 0, 0).finished(), 1);
  const Vector3d p0 = reference.at(0.0).cartesian.position + Vector3d(0.01, -0.01, 0.005);
  Vector<double, 6> s0;
  s0 << models::inverse_kinematics(plant, p0), p0;  // the plant is the nominal model here
  analysis::DeltaTrackingMetrics tracking({.start_time = 0.0, .transient = 1.0, .settle_band = 1e-2, .sample_period = 1e-3});
  const sim::LoopResult result = sim::simulate(plant, controller, reference, s0, Vector<double, 6>::Zero(), d, s,
                                               [&](const auto& sample) { tracking.add(sample); });
  analysis::MetricSet m = tracking.metrics();
  sim::append_loop_metrics(m, result);
  return m;
}

GoldenTolerances delta_tolerances() {
  GoldenTolerances tol;
  tol.default_tolerance = {1e-4, 1e-12};
  tol.per_metric["settling_time_s"] = {0.0, 0.0021};
  tol.per_metric["max_constraint_residual_m"] = {0.0, 1e-9};
  counters_at_most(tol, 20.0);
  tol.ignored.insert(sim::kWallTimeMetric);
  return tol;
}

TEST(ClosedLoopRegression, DeltaBacksteppingAndDscSmcOnTheFigureEight) {
  const models::DeltaRobotd model{};
  const DeltaReference reference(model, trajectories::FigureEight(0.2, 0.1, std::numbers::pi, -0.7));
  const std::string golden = data_file("delta_compare_metrics.csv");
  const analysis::MetricSet backstepping = run_delta(controllers::Backstepping(model, {}), model, reference);
  EXPECT_TRUE(golden::matches_golden(backstepping, golden::golden_row(golden, "controller", "backstepping"),
                                      delta_tolerances()));
  const analysis::MetricSet dsc_smc = run_delta(controllers::DscSmc(model, {}), model, reference);
  EXPECT_TRUE(
      golden::matches_golden(dsc_smc, golden::golden_row(golden, "controller", "dsc_smc"), delta_tolerances()));
}

// ---- Slider PKM: the circle, held disturbance, 1 kHz, 2 s (pkm_compare --duration 2) --------

using Pkm = models::SliderPm3<double>;

template <class Controller>
analysis::MetricSet run_pkm(const Controller& controller, const Pkm& plant) {
  sim::LoopSettings s;
  s.duration = 2.0;
  s.sample_period = 1e-3;
  s.restart = sim::RestartPolicy::kShiftHistory;
  s.ida.relative_tolerance = 1e-8;
  s.ida.initial_step = 1e-6;
  s.ida.max_steps_per_call = 100000;
  s.tolerances.position = 1e-10;
  s.tolerances.velocity = 1e-8;
  sim::Disturbances<3> d;
  d.noise = WhiteNoise<3>(Vector3d::Constant(0.005), 2015);
  const trajectories::PkmCircle circle;
  analysis::SliderPkmTrackingMetrics tracking({.start_time = 0.0, .transient = 1.0});
  const sim::LoopResult result = sim::simulate(plant, controller, circle, Pkm::reference_initial_pose(),
                                               Vector3d::Zero(), d, s, [&](const auto& sample) { tracking.add(sample); });
  analysis::MetricSet m = tracking.metrics();
  sim::append_loop_metrics(m, result);
  return m;
}

TEST(ClosedLoopRegression, SliderPkmDntsmcAndSmcOnTheCircle) {
  const Pkm model;
  const controllers::CompensatorNetwork network = controllers::train_compensator(model).network;
  const controllers::RbfCompensation rbf(network);
  const controllers::DntsmcGains g = controllers::DntsmcGains::working_set();
  controllers::PkmSmcGains sg;  // the same λ, k and k_w as the DNTSMC
  sg.lambda = g.lambda;
  sg.k = g.k;
  sg.switching_gain = g.switching_gain;

  GoldenTolerances tol;
  tol.default_tolerance = {1e-4, 1e-12};
  tol.per_metric["chattering_index_N_per_s"] = {1e-3, 0.0};
  counters_at_most(tol, 20.0);
  tol.ignored.insert(sim::kWallTimeMetric);
  const std::string golden = data_file("pkm_compare_metrics.csv");
  EXPECT_TRUE(golden::matches_golden(run_pkm(controllers::DecoupledNtsmc<controllers::RbfCompensation>(model, rbf, g), model),
                                      golden::golden_row(golden, "controller", "dntsmc_rbf"), tol));
  EXPECT_TRUE(golden::matches_golden(
      run_pkm(controllers::DecoupledNtsmc<controllers::NoCompensation>(model, controllers::NoCompensation{}, g), model),
      golden::golden_row(golden, "controller", "dntsmc_none"), tol));
  EXPECT_TRUE(golden::matches_golden(run_pkm(controllers::PkmSmc<controllers::RbfCompensation>(model, rbf, sg), model),
                                      golden::golden_row(golden, "controller", "smc_rbf"), tol));
}

// ---- Arm on the wall: Set S sampled at 1 kHz, 3 s, without and with the perturbation ----------

TEST(ClosedLoopRegression, ArmSampledForcePositionWithAndWithoutPerturbation) {
  using controllers::TsmForcePosition;
  using Arm = TsmForcePosition::Arm;
  const Arm model(models::PlanarArmParams<2>::two_link_paper(), models::InclinedWall<double>(0.804, 1.0));
  const trajectories::WallTrajectory reference(model);
  const TsmForcePosition controller(model, controllers::TsmForcePositionGains::sampled_set());
  controller.check_partition(reference);
  const double theta_w = model.surface().slope_angle();
  const Vector<double, 2> q0 = model.inverse_kinematics(reference.at(0.0).cartesian +
                                                        0.05 * Vector<double, 2>(-std::cos(theta_w), std::sin(theta_w)));
  sim::LoopSettings s;
  s.duration = 3.0;
  s.sample_period = 1e-3;
  s.restart = sim::RestartPolicy::kReinitialize;
  s.ida.initial_step = 1e-7;
  s.ida.relative_tolerance = 1e-9;
  s.ida.max_steps_per_call = 100000;
  s.tolerances.position = 1e-11;
  s.tolerances.velocity = 1e-9;
  s.tolerances.controller_state = 1e-9;

  GoldenTolerances tol;
  tol.default_tolerance = {1e-5, 0.0};
  for (const char* c : {"max_cartesian_error_m", "rms_cartesian_error_m"}) tol.per_metric[c] = {1e-4, 1e-9};
  for (const char* c : {"max_force_error_Nm2", "rms_force_error_Nm2"}) tol.per_metric[c] = {1e-4, 1e-5};
  tol.per_metric["settling_time_s"] = {0.0, 0.0021};
  tol.per_metric["max_torque_jump_Nm"] = {0.0, 4e-4};
  tol.per_metric["max_constraint_residual_m"] = {0.0, 1e-9};
  counters_at_most(tol, 20.0, 200.0);
  tol.ignored.insert(sim::kWallTimeMetric);

  for (const bool perturbed : {false, true}) {
    sim::Disturbances<2> d;
    if (perturbed) d.smooth.add(Vector<double, 2>::Constant(10.0), 1.0);
    analysis::ForcePositionTrackingMetrics<2> tracking(
        {.start_time = 0.0, .transient = 2.0, .torque_jump_from = 1.0, .settle_band = 1e-6, .sample_period = 1e-3});
    const sim::LoopResult result =
        sim::simulate(model, controller, reference, q0, Vector<double, 2>::Zero(), d, s, [&](const auto& sample) {
          tracking.add(sample.t, model.forward_kinematics(sample.q), sample.reference.cartesian, sample.lambda(0),
                       sample.reference.force, sample.u);
        });
    analysis::MetricSet m = tracking.metrics();
    sim::append_loop_metrics(m, result);
    const std::string variant = perturbed ? "sampled_pert" : "sampled";
    EXPECT_TRUE(golden::matches_golden(
        m, golden::golden_row(data_file("arm_force_position_sampled_metrics.csv"), "variant", variant), tol))
        << variant;
  }
}

}  // namespace
