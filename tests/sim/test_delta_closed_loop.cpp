// The Delta robot in GGL form under IDA: passive energy balance and constraint residual,
// sampled and continuous closed loops, and the error reports of the simulator.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "daectl/controllers/backstepping.hpp"
#include "daectl/controllers/dsc_smc.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/consistent_ic.hpp"
#include "daectl/sim/ggl_system.hpp"
#include "daectl/sim/ida_stepper.hpp"
#include "daectl/trajectories/cartesian_path.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"

namespace {

using daectl::Vector;
using daectl::Vector3d;
using daectl::models::DeltaRobotd;
using Reference = daectl::trajectories::DeltaJointReference<daectl::trajectories::FigureEight>;
using daectl::controllers::Backstepping;
using daectl::controllers::DscSmc;
using daectl::sim::LoopSettings;

static_assert(daectl::sim::DaeSystem<daectl::sim::GglSystem<DeltaRobotd>>);

Vector<double, 6> small_offset_start(const DeltaRobotd& model, const Reference& reference) {
  // docs/theory/delta-robot.md §16, small-transient case: P(0) = P_d(0) + (0.01, -0.01, 0.005) m.
  const Vector3d p0 = reference.at(0.0).cartesian.position + Vector3d(0.01, -0.01, 0.005);
  Vector<double, 6> s0;
  s0 << daectl::models::inverse_kinematics(model, p0), p0;
  return s0;
}

/// The library's default settings: only the duration, Ts and rtol are chosen.
LoopSettings delta_settings(double duration, double rtol = 1e-8) {
  LoopSettings s;
  s.duration = duration;
  s.sample_period = 1e-3;
  s.ida.relative_tolerance = rtol;
  return s;
}

/// Joint-error history of one closed-loop run.
struct ErrorTrace {
  double max_after = 0.0;   // max ‖θ − θ_d‖∞ for t ≥ t_after
  double final_error = 0.0; // at the last sample
  double max_residual = 0.0;
};

/// The controller follows `reference`; the error is taken against the reference sample the
/// loop handed to the controller.
template <class Controller>
ErrorTrace run(const Controller& controller, const Reference& reference, const DeltaRobotd& plant, const LoopSettings& s,
               double t_after, daectl::sim::Disturbances<6> disturbances = {}) {
  ErrorTrace trace;
  const Vector<double, 6> s0 = small_offset_start(plant, reference);
  const auto result = daectl::sim::simulate(plant, controller, reference, s0, Vector<double, 6>::Zero(), disturbances, s,
                                            [&](const auto& sample) {
    const double e = (sample.q.template head<3>() - sample.reference.position).cwiseAbs().maxCoeff();
    if (sample.t >= t_after - 1e-12) trace.max_after = std::max(trace.max_after, e);
    trace.final_error = e;
  });
  trace.max_residual = result.max_constraint_residual;
  return trace;
}

TEST(DeltaPassive, EnergyIsConservedAndConstraintsHold) {
  // No torque, gravity only, from rest at an off-centre pose: T + Π is constant and GGL keeps
  // the loop constraints (scaled: metres) at the Newton tolerance, far below 1e-9 m.
  const DeltaRobotd model;
  using System = daectl::sim::GglSystem<DeltaRobotd>;
  daectl::sim::IdaSettings settings;
  settings.relative_tolerance = 1e-8;
  settings.initial_step = 1e-6;
  settings.max_steps_per_call = 100000;
  daectl::sim::IdaStepper<System> stepper(System(model), settings);
  const Vector3d p0(0.05, -0.03, -0.7);
  Vector<double, 6> s0;
  s0 << daectl::models::inverse_kinematics(model, p0), p0;
  System::StateVector y, yp;
  daectl::sim::consistent_state(stepper.system(), 0.0, s0, Vector<double, 6>::Zero(), Vector<double, 0>{}, y, yp);
  daectl::sim::GglTolerances tol;
  tol.position = 1e-9;
  tol.velocity = 1e-8;
  stepper.initialize(0.0, y, yp, stepper.system().absolute_tolerances(tol, settings.relative_tolerance, y));

  auto energy = [&](const auto& state) {
    const Vector<double, 6> q = state.template head<6>();
    const Vector<double, 6> v = state.template segment<6>(6);
    return model.kinetic_energy(q, v) + model.potential_energy(q);
  };
  const double e0 = energy(y);
  double max_drift = 0.0, max_kinetic = 0.0, max_residual = 0.0;
  for (int k = 1; k <= 200; ++k) {
    const auto r = stepper.advance_to(0.01 * k);
    ASSERT_TRUE(r.ok()) << stepper.failure_message(r);
    const System::StateVector yk = stepper.y();
    max_drift = std::max(max_drift, std::abs(energy(yk) - e0));
    max_kinetic = std::max(max_kinetic, model.kinetic_energy(yk.head<6>(), yk.segment<6>(6)));
    max_residual = std::max(max_residual, stepper.system().constraint_residual(0.01 * k, yk));
  }
  RecordProperty("relative_energy_drift", testing::PrintToString(max_drift / std::abs(e0)));
  ASSERT_GT(max_kinetic, 0.1) << "the robot must actually move for the test to mean anything";
  EXPECT_LE(max_drift / std::abs(e0), 1e-6) << "E0 = " << e0 << " J, max drift " << max_drift << " J";
  EXPECT_LE(max_drift / max_kinetic, 1e-6) << "drift relative to the energy exchanged";
  EXPECT_LE(max_residual, 1e-9);
}

class DeltaClosedLoop : public ::testing::Test {
 protected:
  DeltaRobotd model{};
  Reference reference{model, daectl::trajectories::FigureEight{}};
};

TEST_F(DeltaClosedLoop, SampledBacksteppingSettlesToTheZohFloor) {
  // docs/theory/delta-robot.md §14: the backstepping residual at Ts = 1 ms is of order 1e-4 rad; the
  // test allows ten times that. The loop must also keep the constraints at the solver level.
  const ErrorTrace t = run(Backstepping(model), reference, model, delta_settings(2.0), 1.0);
  EXPECT_LT(t.max_after, 1e-3);
  EXPECT_LT(t.max_residual, 1e-9);
}

TEST_F(DeltaClosedLoop, SampledDscSmcSettlesToTheFilterLagFloor) {
  // docs/theory/delta-robot.md §14: the DSC-SMC residual ≈ 2e-3 rad is dominated by the filter lag
  // (∝ T = 5 ms); the test allows 2.5 times that.
  const ErrorTrace t = run(DscSmc(model), reference, model, delta_settings(2.0), 1.0);
  EXPECT_LT(t.max_after, 5e-3);
  EXPECT_LT(t.max_residual, 1e-9);
}

TEST_F(DeltaClosedLoop, ContinuousBacksteppingConvergesExponentially) {
  // Evaluated inside the residual, backstepping on the exact model gives V̇ = −z1ᵀc1z1 −
  // z2ᵀc2z2 ≤ −2·min(c)·V: from a 1.4 cm offset the joint error is below 1e-6 rad within 2 s.
  LoopSettings s = delta_settings(2.0, 1e-9);
  s.mode = daectl::sim::ControllerMode::kContinuous;
  const ErrorTrace t = run(Backstepping(model), reference, model, s, 2.0);
  EXPECT_LT(t.final_error, 1e-6);
}

TEST_F(DeltaClosedLoop, ContinuousDscSmcRuns) {
  LoopSettings s = delta_settings(1.0);
  s.mode = daectl::sim::ControllerMode::kContinuous;
  const ErrorTrace t = run(DscSmc(model), reference, model, s, 0.5);
  EXPECT_LT(t.max_after, 5e-3);
}

TEST_F(DeltaClosedLoop, WhiteNoiseKeepsTheErrorBounded) {
  // σ = 0.5 N·m per motor, held per 1 ms sample; both controllers stay within 2e-2 rad
  // (docs/theory/delta-robot.md §14 gives ≈4e-2 rad for backstepping under the larger mismatch case).
  daectl::sim::Disturbances<6> d;
  d.noise = daectl::WhiteNoise<6>((Vector<double, 6>() << 0.5, 0.5, 0.5, 0, 0, 0).finished(), 7);
  const ErrorTrace b = run(Backstepping(model), reference, model, delta_settings(2.0), 1.0, d);
  const ErrorTrace c = run(DscSmc(model), reference, model, delta_settings(2.0), 1.0, d);
  EXPECT_LT(b.max_after, 2e-2);
  EXPECT_LT(c.max_after, 2e-2);
  EXPECT_GT(b.max_after, 0.0);
}

TEST_F(DeltaClosedLoop, HistoryShiftAgreesWithATightReinitializedReference) {
  // The default settings (history shift, derived tolerances and h0) at rtol 1e-8 against the
  // same sampled loop re-initialized at every sample at rtol 1e-11 with h0 = 1e-6 s (no history
  // crosses a jump): the joint trajectories agree within 1e-6 rad, and the constraints hold to
  // 1e-9 m. The noise makes every sample's jump large (σ = 0.5 N·m).
  daectl::sim::Disturbances<6> d;
  d.noise = daectl::WhiteNoise<6>((Vector<double, 6>() << 0.5, 0.5, 0.5, 0, 0, 0).finished(), 11);
  auto trajectory = [&](daectl::sim::RestartPolicy policy, double rtol, std::optional<double> h0, double& residual) {
    LoopSettings s = delta_settings(1.0, rtol);
    s.restart = policy;
    s.ida.initial_step = h0;
    s.ida.max_steps_per_call = 100000;
    std::vector<Vector3d> theta;
    const auto result = daectl::sim::simulate(model, Backstepping(model), reference, small_offset_start(model, reference),
                                              Vector<double, 6>::Zero(), d, s,
                                              [&](const auto& sample) { theta.push_back(sample.q.template head<3>()); });
    residual = result.max_constraint_residual;
    return theta;
  };
  double residual_shift = 0.0, residual_ref = 0.0;
  const std::vector<Vector3d> shifted = trajectory(daectl::sim::RestartPolicy::kShiftHistory, 1e-8, std::nullopt, residual_shift);
  const std::vector<Vector3d> reference_run = trajectory(daectl::sim::RestartPolicy::kReinitialize, 1e-11, 1e-6, residual_ref);
  ASSERT_EQ(shifted.size(), reference_run.size());
  double max_diff = 0.0;
  for (std::size_t k = 0; k < shifted.size(); ++k) max_diff = std::max(max_diff, (shifted[k] - reference_run[k]).cwiseAbs().maxCoeff());
  RecordProperty("max_difference_rad", testing::PrintToString(max_diff));
  EXPECT_LT(max_diff, 1e-6);
  EXPECT_LT(residual_shift, 1e-9);
}

TEST_F(DeltaClosedLoop, HistoryShiftReportsTheMultipliersOfTheNewInput) {
  // At a sample the observer sees the right limit: the rod forces λ consistent with the input
  // held from that sample on (as after a re-initialization), i.e. the KKT multipliers at the
  // sampled (q, v) for f = B u + d. Before the fix the shifted history carried the jump Δλ but
  // the state returned by y() did not (docs/ida-sampled-loops.md). The noise makes every jump
  // large; the bound 1e-6 of max |λ| is far below the jumps (≈ 1e-2 of max |λ| here).
  daectl::sim::Disturbances<6> d;
  d.noise = daectl::WhiteNoise<6>((Vector<double, 6>() << 0.5, 0.5, 0.5, 0, 0, 0).finished(), 3);
  LoopSettings s = delta_settings(0.3);
  s.restart = daectl::sim::RestartPolicy::kShiftHistory;
  double max_diff = 0.0, max_lambda = 0.0, max_jump = 0.0;
  Vector3d previous = Vector3d::Zero();
  (void)daectl::sim::simulate(model, Backstepping(model), reference, small_offset_start(model, reference),
                              Vector<double, 6>::Zero(), d, s, [&](const auto& sample) {
                                const daectl::sim::detail::KktFactor<DeltaRobotd> kkt(model, sample.q);
                                const Vector<double, 6> f = model.input_matrix(sample.q) * sample.u + sample.disturbance;
                                const Vector3d lambda = kkt.solve(model, sample.q, sample.v, f).template tail<3>();
                                max_diff = std::max(max_diff, (lambda - sample.lambda).cwiseAbs().maxCoeff());
                                max_lambda = std::max(max_lambda, lambda.cwiseAbs().maxCoeff());
                                if (sample.index > 0) max_jump = std::max(max_jump, (lambda - previous).cwiseAbs().maxCoeff());
                                previous = lambda;
                              });
  ASSERT_GT(max_jump, 1e-4 * max_lambda) << "the test needs input jumps that move λ";
  EXPECT_LT(max_diff, 1e-6 * max_lambda) << "max |λ| = " << max_lambda << ", max sample-to-sample change " << max_jump;
}

TEST_F(DeltaClosedLoop, UnreachableReferenceNamesTimeAndPose) {
  // An amplitude of 1.2 m leaves the workspace part-way through the first half period.
  const Reference far(model, daectl::trajectories::FigureEight(1.2, 0.1));
  try {
    (void)run(Backstepping(model), far, model, delta_settings(1.0), 1.0);
    FAIL() << "expected a SimulationError";
  } catch (const daectl::sim::SimulationError& e) {
    const std::string what = e.what();
    EXPECT_GT(e.time(), 0.0);
    EXPECT_NE(what.find("t = "), std::string::npos) << what;
    EXPECT_NE(what.find("P = ("), std::string::npos) << what;
    EXPECT_NE(what.find("unreachable"), std::string::npos) << what;
  }
}

TEST_F(DeltaClosedLoop, IntegratorFailureNamesTimeAndFlag) {
  LoopSettings s = delta_settings(0.01);
  s.ida.max_steps_per_call = 1;  // IDA_TOO_MUCH_WORK at the first sample
  try {
    (void)run(Backstepping(model), reference, model, s, 1.0);
    FAIL() << "expected a SimulationError";
  } catch (const daectl::sim::SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("IDA failed at t = "), std::string::npos) << what;
    EXPECT_NE(what.find("IDA_TOO_MUCH_WORK"), std::string::npos) << what;
  }
}

TEST_F(DeltaClosedLoop, InvalidLoopSettingsNameTheField) {
  LoopSettings s = delta_settings(1.0);
  s.sample_period = -1e-3;
  try {
    s.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample_period = -0.001"), std::string::npos) << e.what();
  }
}

}  // namespace
