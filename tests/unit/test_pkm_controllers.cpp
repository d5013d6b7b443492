// Slider-PKM controllers (controllers/decoupled_ntsmc.hpp, pkm_smc.hpp, pkm_compensator.hpp;
// docs/theory/slider-pkm.md §5–§8, §12): the reaching laws hold on the decoupled model (ṡ by
// central differences along the closed-loop motion), the forces realise τ with minimum norm, the
// leaky integral and the adaptation advance as their ODEs, the singular-term guard, the
// compensator's acceleration inputs and training accuracy, failures and invalid gains; the laws
// follow the reference sample they are given (the one the loop hands them) and repeat the laws
// that owned their reference.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "daectl/controllers/decoupled_ntsmc.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_compensator_training.hpp"
#include "daectl/controllers/pkm_smc.hpp"
#include "daectl/core/bound_reference.hpp"
#include "daectl/models/slider_pm3.hpp"
#include "daectl/trajectories/pkm_paths.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

using daectl::ControlStatus;
using daectl::Vector3d;
using daectl::controllers::CompensatorAcceleration;
using daectl::controllers::DecoupledNtsmc;
using daectl::controllers::DntsmcGains;
using daectl::controllers::IntermediateRate;
using daectl::controllers::ModelCompensation;
using daectl::controllers::NoCompensation;
using daectl::controllers::PkmMeasurement;
using daectl::controllers::PkmSmc;
using daectl::controllers::PkmSmcGains;
using daectl::trajectories::PkmCircle;
using daectl::trajectories::PkmSquare;
using daectl::trajectories::TaskSample;
using Model = daectl::models::SliderPm3<double>;
using Forces = daectl::Vector<double, 4>;

/// The reference sample of the default circle at t, the input the laws follow.
TaskSample circle(double t) { return PkmCircle{}.evaluate(t); }

PkmMeasurement measurement(const Vector3d& q, const Vector3d& v) {
  PkmMeasurement y;
  y.q = q;
  y.v = v;
  return y;
}

/// q̈ of the decoupled model (§5) under the law's τ with the disturbance d = d̂:
/// M_ii q̈_i + C_ii q̇_i = τ_i − τ̂_c,i + M_ii d̂_i.
template <class Terms>
Vector3d decoupled_acceleration(const Model& model, const PkmMeasurement& y, const Terms& e, const Vector3d& d_hat) {
  const Vector3d m = model.mass_matrix(y.q).diagonal();
  const Vector3d c = model.coriolis_matrix(y.q, y.v).diagonal();
  return ((e.tau - e.tau_compensation - c.cwiseProduct(y.v)).array() / m.array()).matrix() + d_hat;
}

/// ṡ by a central difference of s along (q, v) moving with acceleration a (state x frozen).
template <class Controller>
Vector3d sliding_rate(const Controller& c, double t, const PkmMeasurement& y, const Vector3d& a,
                      const typename Controller::State& x) {
  const double h = 1e-6;
  auto s_at = [&](double dt) {
    const PkmMeasurement yy = measurement(y.q + dt * y.v + 0.5 * dt * dt * a, y.v + dt * a);
    return Vector3d(c.terms(t + dt, yy, x, circle(t + dt)).sliding);
  };
  return (s_at(h) - s_at(-h)) / (2.0 * h);
}

double sgn(double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); }

const Vector3d kQ(0.012, 0.041, 0.51);     // off the circle at t = 0.3 s
const Vector3d kV(0.05, -0.03, 0.02);

TEST(DecoupledNtsmc, ReachingLawHoldsOnTheDecoupledModelWithoutIntermediateVariables) {
  // §12: with d = d̂ the law gives ṡ_i = −k_i s_i − k_wi|ρ_i| sgn(s_i). zu = 0 makes z ≡ 0, so the
  // neglected ż is exact; both exponents (printed 9/7, corrected 7/9) and both compensators.
  const Model model;
  for (double gamma : {9.0 / 7.0, 7.0 / 9.0}) {
    DntsmcGains g;
    g.gamma.setConstant(gamma);
    g.intermediate_bound.setZero();
    const DecoupledNtsmc<ModelCompensation> c(model, ModelCompensation(model), g);
    const PkmMeasurement y = measurement(kQ, kV);
    DecoupledNtsmc<ModelCompensation>::State x = c.initial_state(0.3, y, circle(0.3));
    x.segment<3>(0) << 0.02, -0.01, 0.004;   // ρ
    x.segment<3>(3) << 0.3, -0.2, 0.1;       // d̂
    const auto e = c.terms(0.3, y, x, circle(0.3));
    ASSERT_EQ(e.status, ControlStatus::kOk);
    const Vector3d a = decoupled_acceleration(model, y, e, x.segment<3>(3));
    Vector3d expected;
    for (int i = 0; i < 3; ++i) expected[i] = -g.k[i] * e.sliding[i] - g.switching_gain[i] * std::abs(x[i]) * sgn(e.sliding[i]);
    EXPECT_EIGEN_NEAR(sliding_rate(c, 0.3, y, a, x), expected, 1e-6, 1e-6) << "gamma " << gamma;
  }
}

TEST(DecoupledNtsmc, ReachingLawHoldsWhereTheIntermediateVariablesAreSaturated) {
  // With |s_{i+1}| > Φz the intermediate variables sit at ±zu (ż = 0 exactly), so the identity
  // holds with the working set's zu = 9e-3 m as well. Φz is made small to saturate them.
  const Model model;
  DntsmcGains g;
  g.boundary_layer.setConstant(1e-4);
  const DecoupledNtsmc<NoCompensation> c(model, NoCompensation{}, g);
  const PkmMeasurement y = measurement(kQ, kV);
  auto x = c.initial_state(0.3, y, circle(0.3));
  x.segment<3>(3) << -0.1, 0.25, 0.05;
  const auto e = c.terms(0.3, y, x, circle(0.3));
  ASSERT_EQ(e.status, ControlStatus::kOk);
  ASSERT_GT(std::abs(e.sliding[1]), 10 * g.boundary_layer[0]);
  ASSERT_GT(std::abs(e.sliding[2]), 10 * g.boundary_layer[1]);
  EXPECT_NEAR(std::abs(e.intermediate[0]), g.intermediate_bound[0], 1e-15);
  EXPECT_NEAR(std::abs(e.intermediate[1]), g.intermediate_bound[1], 1e-15);
  const Vector3d a = decoupled_acceleration(model, y, e, x.segment<3>(3));
  EXPECT_EIGEN_NEAR(sliding_rate(c, 0.3, y, a, x), Vector3d(-g.k.cwiseProduct(e.sliding)), 1e-6, 1e-6);
}

TEST(DecoupledNtsmc, SurfacesFollowEquations24And25) {
  const Model model;
  const DntsmcGains g;
  const PkmCircle path;
  const DecoupledNtsmc<NoCompensation> c(model, NoCompensation{}, g);
  const PkmMeasurement y = measurement(kQ, kV);
  const auto e = c.terms(0.3, y, c.initial_state(0.3, y, circle(0.3)), circle(0.3));
  const auto r = path.evaluate(0.3);
  const Vector3d err = r.position - kQ, derr = r.velocity - kV;  // desired minus actual (§5)
  const auto sig = [](double v, double p) { return std::pow(std::abs(v), p) * sgn(v); };
  const auto sat = [](double v) { return std::max(-1.0, std::min(1.0, v)); };
  const double s3 = derr[2] + 30.0 * sig(err[2], 9.0 / 7.0);
  const double z2 = 9e-3 * sat(s3 / 0.5);
  const double s2 = derr[1] + 30.0 * sig(err[1] - z2, 9.0 / 7.0);
  const double z1 = 9e-3 * sat(s2 / 0.5);
  const double s1 = derr[0] + 30.0 * sig(err[0] - z1, 9.0 / 7.0);
  EXPECT_EIGEN_NEAR(e.sliding, Vector3d(s1, s2, s3), 1e-15, 1e-13);
  EXPECT_EIGEN_NEAR(e.intermediate, Vector3d(z1, z2, 0.0), 1e-17, 1e-13);
}

TEST(DecoupledNtsmc, ForcesRealiseTheGeneralizedForceWithMinimumNorm) {
  // §3, §12: Jᵀ F = τ and F ⟂ null(Jᵀ) (the minimum-norm solution).
  const Model model;
  const DecoupledNtsmc<ModelCompensation> c(model, ModelCompensation(model));
  const PkmMeasurement y = measurement(kQ, kV);
  const auto e = c.terms(0.3, y, c.initial_state(0.3, y, circle(0.3)), circle(0.3));
  ASSERT_EQ(e.status, ControlStatus::kOk);
  EXPECT_EIGEN_NEAR(model.input_matrix(kQ) * e.forces, e.tau, 1e-9, 1e-12);
  EXPECT_NEAR(model.internal_force_direction(kQ).dot(e.forces), 0.0, 1e-9 * e.forces.norm());
  EXPECT_EIGEN_NEAR(c.compute(0.3, y, c.initial_state(0.3, y, circle(0.3)), circle(0.3)).u, e.forces, 0.0, 0.0);
  // τ = τ_DNTSMC + τ̂_c with the exact τ_cc + G (§6.5).
  EXPECT_EIGEN_NEAR(e.tau_compensation, daectl::controllers::coupling_and_gravity(model, kQ, kV, e.desired_acceleration),
                    1e-12, 1e-14);
}

TEST(DecoupledNtsmc, AdvanceStateIntegratesTheLeakyIntegralAndTheAdaptation) {
  // ρ̇ = k_f ρ + s with s held over the sample (§6.2), compared with 10⁵ explicit Euler substeps;
  // d̂̇ = −σ s (§6.4).
  const Model model;
  DntsmcGains g;
  g.integral_leak << -1.0, -5.0, 0.0;
  const DecoupledNtsmc<NoCompensation> c(model, NoCompensation{}, g);
  const PkmMeasurement y = measurement(kQ, kV);
  auto x = c.initial_state(0.3, y, circle(0.3));
  x.segment<3>(0) << 0.01, -0.02, 0.03;
  x.segment<3>(3) << 0.1, 0.2, -0.3;
  const auto before = x;
  const Vector3d s = c.terms(0.3, y, x, circle(0.3)).sliding;
  const double ts = 0.01;
  ASSERT_EQ(c.advance_state(0.3, ts, y, x, circle(0.3)), ControlStatus::kOk);
  Vector3d rho = before.segment<3>(0);
  const int steps = 100000;
  for (int k = 0; k < steps; ++k) rho += (ts / steps) * (g.integral_leak.cwiseProduct(rho) + s);
  EXPECT_EIGEN_NEAR(x.segment<3>(0), rho, 1e-9, 1e-6);
  EXPECT_EIGEN_NEAR(x.segment<3>(3), Vector3d(before.segment<3>(3) - ts * g.adaptation_rate.cwiseProduct(s)), 1e-15,
                    1e-14);
  EXPECT_EIGEN_NEAR(x.segment<3>(6), kV, 0.0, 0.0);
  EXPECT_EQ(x[9], 0.3);
}

TEST(DecoupledNtsmc, SingularTermIsGuardedForExponentsBelowOne) {
  // §6.3: for γ < 1 the factor λγ|e − z|^{γ−1} is finite at e = z (floor) and clamped at the limit.
  const Model model;
  const PkmCircle path;
  DntsmcGains g = DntsmcGains::corrected();
  g.intermediate_bound.setZero();
  const DecoupledNtsmc<NoCompensation> c(model, NoCompensation{}, g);
  const Vector3d on_path = path.evaluate(0.3).position;
  const PkmMeasurement y = measurement(on_path, kV);
  const auto e = c.terms(0.3, y, c.initial_state(0.3, y, circle(0.3)), circle(0.3));
  ASSERT_EQ(e.status, ControlStatus::kOk);
  const double expected = 30.0 * (7.0 / 9.0) * std::pow(1e-9, 7.0 / 9.0 - 1.0);
  EXPECT_EIGEN_NEAR(e.terminal_factor, Vector3d::Constant(expected), 0.0, 1e-12);
  g.singular_gain_limit = 500.0;
  const DecoupledNtsmc<NoCompensation> clamped(model, NoCompensation{}, g);
  EXPECT_EIGEN_NEAR(clamped.terms(0.3, y, clamped.initial_state(0.3, y, circle(0.3)), circle(0.3)).terminal_factor,
                    Vector3d::Constant(500.0), 0.0, 0.0);
  // γ ≥ 1 needs no guard: at e = z the factor is 0 for γ > 1.
  const DecoupledNtsmc<NoCompensation> regular(model, NoCompensation{}, DntsmcGains{});
  DntsmcGains zero_zu;
  zero_zu.intermediate_bound.setZero();
  const DecoupledNtsmc<NoCompensation> regular0(model, NoCompensation{}, zero_zu);
  EXPECT_EIGEN_NEAR(regular0.terms(0.3, y, regular0.initial_state(0.3, y, circle(0.3)), circle(0.3)).terminal_factor,
                    Vector3d::Zero(), 0.0, 0.0);
}

TEST(DecoupledNtsmc, TerminalTimeOfEquation28) {
  // t_s = |e_z(0)|^{1−γ}/(λ(1−γ)) for γ < 1; e.g. the initial β error 0.0056 rad at γ = 7/9, λ = 30.
  const DntsmcGains c = DntsmcGains::corrected();
  EXPECT_NEAR(c.terminal_time(2, 0.0056), std::pow(0.0056, 2.0 / 9.0) / (30.0 * 2.0 / 9.0), 1e-15);
  EXPECT_TRUE(std::isinf(DntsmcGains{}.terminal_time(2, 0.0056)));
}

TEST(DecoupledNtsmc, IntermediateRateOptions) {
  // The filtered derivative is (z − z_f)/T_f; the back difference (z − z_prev)/(t − t_prev); both
  // read the memory that advance_state wrote.
  const Model model;
  for (IntermediateRate rate : {IntermediateRate::kFiltered, IntermediateRate::kBackDifference}) {
    DntsmcGains g;
    g.intermediate_rate = rate;
    const DecoupledNtsmc<NoCompensation> c(model, NoCompensation{}, g);
    const PkmMeasurement y = measurement(kQ, kV);
    auto x = c.initial_state(0.3, y, circle(0.3));
    EXPECT_EIGEN_NEAR(c.terms(0.3, y, x, circle(0.3)).intermediate_rate, Vector3d::Zero(), 1e-15, 0.0);
    x.segment<2>(10) << 1e-3, -2e-3;
    x[9] = 0.299;
    const auto e = c.terms(0.3, y, x, circle(0.3));
    const double denom = rate == IntermediateRate::kFiltered ? g.rate_filter_time_constant : 0.001;
    EXPECT_NEAR(e.intermediate_rate[0], (e.intermediate[0] - 1e-3) / denom, 1e-9);
    EXPECT_NEAR(e.intermediate_rate[1], (e.intermediate[1] + 2e-3) / denom, 1e-9);
    EXPECT_EQ(e.intermediate_rate[2], 0.0);
  }
}

TEST(PkmSmc, ReachingLawHoldsOnTheDecoupledModel) {
  // §8: ṡ_i = −k_i s_i − k_wi sw(s_i) on the decoupled model without disturbance; sgn and sat.
  const Model model;
  for (double phi : {0.0, 0.05}) {
    PkmSmcGains g;
    g.boundary_layer = phi;
    const PkmSmc<ModelCompensation> c(model, ModelCompensation(model), g);
    const PkmMeasurement y = measurement(kQ, kV);
    const auto x = c.initial_state(0.3, y, circle(0.3));
    const auto e = c.terms(0.3, y, x, circle(0.3));
    ASSERT_EQ(e.status, ControlStatus::kOk);
    const Vector3d a = decoupled_acceleration(model, y, e, Vector3d::Zero());
    Vector3d expected;
    for (int i = 0; i < 3; ++i) {
      const double sw = phi > 0 ? std::max(-1.0, std::min(1.0, e.sliding[i] / phi)) : sgn(e.sliding[i]);
      expected[i] = -g.k[i] * e.sliding[i] - g.switching_gain[i] * sw;
    }
    EXPECT_EIGEN_NEAR(sliding_rate(c, 0.3, y, a, x), expected, 1e-6, 1e-6) << "phi " << phi;
    EXPECT_EIGEN_NEAR(e.sliding, Vector3d(e.error_rate + 30.0 * e.error), 1e-15, 1e-13);
    EXPECT_EIGEN_NEAR(model.input_matrix(kQ) * e.forces, e.tau, 1e-9, 1e-12);
  }
}

TEST(PkmControllers, DelayedMeasuredAccelerationFeedsTheBackDifferenceToTheCompensator) {
  // §7: the delay-block input (q̇_k − q̇_{k−1})/(t_k − t_{k−1}); zero at the first sample.
  const Model model;
  DntsmcGains g;
  g.compensator_acceleration = CompensatorAcceleration::kDelayedMeasured;
  PkmSmcGains sg;
  sg.compensator_acceleration = CompensatorAcceleration::kDelayedMeasured;
  const DecoupledNtsmc<ModelCompensation> c(model, ModelCompensation(model), g);
  const PkmSmc<ModelCompensation> smc(model, ModelCompensation(model), sg);
  const PkmMeasurement y0 = measurement(kQ, kV);
  auto x = c.initial_state(0.3, y0, circle(0.3));
  auto xs = smc.initial_state(0.3, y0, circle(0.3));
  const Vector3d zero_acc = daectl::controllers::coupling_and_gravity(model, kQ, kV, Vector3d::Zero());
  EXPECT_EIGEN_NEAR(c.terms(0.3, y0, x, circle(0.3)).tau_compensation, zero_acc, 1e-12, 1e-14);
  EXPECT_EIGEN_NEAR(smc.terms(0.3, y0, xs, circle(0.3)).tau_compensation, zero_acc, 1e-12, 1e-14);
  ASSERT_EQ(c.advance_state(0.3, 1e-3, y0, x, circle(0.3)), ControlStatus::kOk);
  smc.advance_state(0.3, 1e-3, y0, xs, circle(0.3));
  const Vector3d v1 = kV + Vector3d(1e-4, -2e-4, 3e-4);
  const PkmMeasurement y1 = measurement(kQ + 1e-3 * kV, v1);
  const Vector3d a = (v1 - kV) / 1e-3;
  const Vector3d expected = daectl::controllers::coupling_and_gravity(model, y1.q, v1, a);
  EXPECT_EIGEN_NEAR(c.terms(0.301, y1, x, circle(0.301)).tau_compensation, expected, 1e-9, 1e-12);
  EXPECT_EIGEN_NEAR(smc.terms(0.301, y1, xs, circle(0.301)).tau_compensation, expected, 1e-9, 1e-12);
}

TEST(PkmControllers, AdvanceStateRefusesANonFiniteMeasurementAndKeepsTheState) {
  // Both laws keep the velocity memory of the delayed acceleration; DNTSMC also integrates ρ
  // and d̂. A NaN velocity must not enter that memory: the status says so and x stays.
  const Model model;
  const DecoupledNtsmc<ModelCompensation> c(model, ModelCompensation(model), DntsmcGains{});
  const PkmSmc<ModelCompensation> smc(model, ModelCompensation(model), PkmSmcGains{});
  PkmMeasurement bad = measurement(kQ, kV);
  bad.v(1) = std::nan("");
  auto x = c.initial_state(0.3, measurement(kQ, kV), circle(0.3));
  auto xs = smc.initial_state(0.3, measurement(kQ, kV), circle(0.3));
  const auto x_before = x;
  const auto xs_before = xs;
  EXPECT_EQ(c.advance_state(0.3, 1e-3, bad, x, circle(0.3)), ControlStatus::kNotFinite);
  EXPECT_EQ(smc.advance_state(0.3, 1e-3, bad, xs, circle(0.3)), ControlStatus::kNotFinite);
  EXPECT_TRUE(x == x_before);
  EXPECT_TRUE(xs == xs_before);
  EXPECT_EQ(smc.advance_state(0.3, 1e-3, measurement(kQ, kV), xs, circle(0.3)), ControlStatus::kOk);
  EXPECT_EIGEN_NEAR(xs.segment<3>(PkmSmc<ModelCompensation>::kPreviousVelocity), kV, 0.0, 0.0);
}

TEST(PkmControllers, ALawGivenAReferenceSampleRepeatsTheLawThatOwnedItsReference) {
  // The laws used to evaluate their own path at t; given that path's sample at t they must
  // compute what they computed then. The numbers were printed (17 digits) by the laws that
  // owned a PkmCircle / PkmSquare (commit edb11c6), at a state off the path with every option
  // that reads the reference or the state: delayed acceleration, filtered ż, boundary layer.
  const Model model;
  const PkmMeasurement y = measurement(kQ, kV);
  DntsmcGains g;
  g.compensator_acceleration = CompensatorAcceleration::kDelayedMeasured;
  g.intermediate_rate = IntermediateRate::kFiltered;
  const DecoupledNtsmc<ModelCompensation> c(model, ModelCompensation(model), g);
  auto x = c.initial_state(0.3, y, circle(0.3));
  x.segment<3>(0) << 0.02, -0.01, 0.004;
  x.segment<3>(3) << 0.3, -0.2, 0.1;
  x.segment<3>(6) << 0.049, -0.031, 0.021;
  x[9] = 0.299;
  EXPECT_EIGEN_NEAR(c.compute(0.3, y, x, circle(0.3)).u,
                    Forces(-582.07152802456778, 1068.5312813966984, 344.17476078715754, -1723.7334979745478), 0.0,
                    1e-13);
  ASSERT_EQ(c.advance_state(0.3, 1e-3, y, x, circle(0.3)), ControlStatus::kOk);
  daectl::Vector<double, 12> x_then;
  x_then << 0.020087164056227551, -0.0099870434503224262, 0.0040954432970775724, 0.29892792354480657,
      -0.20002963029032128, 0.099005089733202781, 0.05, -0.03, 0.02, 0.3, 5.3334522578281369e-05,
      0.0017908384802349925;
  EXPECT_EIGEN_NEAR(x, x_then, 0.0, 1e-13);

  daectl::trajectories::PkmSquareParams sp;
  sp.laps = 1;
  const PkmSquare square(sp);
  PkmSmcGains sg;
  sg.boundary_layer = 0.05;
  sg.compensator_acceleration = CompensatorAcceleration::kDelayedMeasured;
  const PkmSmc<ModelCompensation> smc(model, ModelCompensation(model), sg);
  auto xs = smc.initial_state(1.7, y, square.evaluate(1.7));
  xs << 0.049, -0.031, 0.021, 1.699;
  EXPECT_EIGEN_NEAR(smc.compute(1.7, y, xs, square.evaluate(1.7)).u,
                    Forces(1910.0649239006937, -1655.8005099139302, 580.52137012058688, 3723.85268124615), 0.0, 1e-13);
}

TEST(PkmControllers, OneLawFollowsAnyTaskReferenceAndOnlyTheSampleItIsGiven) {
  // The same controller object follows the circle and the square; bound to a generator
  // (bind_reference) it computes bit for bit what it computes from that generator's sample; a
  // non-finite sample is refused with the reason.
  const Model model;
  const PkmSquare square;
  const DecoupledNtsmc<ModelCompensation> c(model, ModelCompensation(model));
  const PkmSmc<ModelCompensation> smc(model, ModelCompensation(model));
  const PkmMeasurement y = measurement(kQ, kV);
  const auto x = c.initial_state(0.3, y, circle(0.3));
  const auto xs = smc.initial_state(0.3, y, circle(0.3));
  const Forces on_circle = c.compute(0.3, y, x, circle(0.3)).u;
  const Forces on_square = c.compute(0.3, y, x, square.evaluate(0.3)).u;
  EXPECT_GT((on_circle - on_square).norm(), 1.0);
  EXPECT_TRUE(daectl::bind_reference(c, PkmCircle{}).compute(0.3, y, x).u == on_circle);
  EXPECT_TRUE(daectl::bind_reference(c, square).compute(0.3, y, x).u == on_square);
  EXPECT_TRUE(daectl::bind_reference(smc, square).compute(0.3, y, xs).u ==
              smc.compute(0.3, y, xs, square.evaluate(0.3)).u);
  EXPECT_EQ(c.terms(0.3, y, x, square.evaluate(0.3)).desired_position, square.evaluate(0.3).position);
  // The time argument does not select the reference: the sample does.
  EXPECT_TRUE(c.terms(0.3, y, x, circle(1.1)).error == Vector3d(circle(1.1).position - kQ));

  TaskSample bad = circle(0.3);
  bad.acceleration[1] = std::nan("");
  EXPECT_EQ(c.compute(0.3, y, x, bad).status, ControlStatus::kReferenceUnavailable);
  EXPECT_EQ(smc.compute(0.3, y, xs, bad).status, ControlStatus::kReferenceUnavailable);
  EXPECT_TRUE(c.compute(0.3, y, x, bad).u.isZero());
  auto x_kept = x;
  EXPECT_EQ(c.advance_state(0.3, 1e-3, y, x_kept, bad), ControlStatus::kReferenceUnavailable);
  EXPECT_TRUE(x_kept == x);
  EXPECT_NE(c.describe_failure(0.3, y, x, bad).find("the reference is not finite at t = 0.3 s"), std::string::npos)
      << c.describe_failure(0.3, y, x, bad);
  EXPECT_THROW((void)c.initial_state(0.3, y, bad), std::domain_error);
}

TEST(PkmControllers, SingularConfigurationIsReportedWithTheReason) {
  // At j3 = r3 cos β + ζ3 = 0 (β ≈ 0.9475 rad, docs/slider-pm3-model.md) no slider force
  // produces a moment about β: the distribution is singular.
  const Model model;
  const DecoupledNtsmc<NoCompensation> c(model, NoCompensation{});
  double lo = 0.9, hi = 1.0;  // bisection on j3 = J(2, 2)
  for (int k = 0; k < 80; ++k) {
    const double mid = 0.5 * (lo + hi);
    const double j3_lo = model.actuator_jacobian(Vector3d(0.0, 0.0, lo))(2, 2);
    (j3_lo * model.actuator_jacobian(Vector3d(0.0, 0.0, mid))(2, 2) <= 0.0 ? hi : lo) = mid;
  }
  ASSERT_NEAR(lo, 0.9475, 1e-4);
  const PkmMeasurement y = measurement(Vector3d(0.0, 0.0, lo), Vector3d::Zero());
  const auto out = c.compute(0.0, y, c.initial_state(0.0, y, circle(0.0)), circle(0.0));
  EXPECT_EQ(out.status, ControlStatus::kSingularConfiguration);
  EXPECT_EQ(out.u, Forces::Zero());
  const std::string why = c.describe_failure(0.0, y, {}, circle(0.0));
  EXPECT_NE(why.find("parallel"), std::string::npos) << why;
  const PkmMeasurement nan = measurement(Vector3d::Constant(std::nan("")), Vector3d::Zero());
  EXPECT_EQ(c.compute(0.0, nan, DecoupledNtsmc<NoCompensation>::State::Zero(), circle(0.0)).status,
            ControlStatus::kNotFinite);
  EXPECT_THROW((void)c.initial_state(0.0, nan, circle(0.0)), std::domain_error);
  const PkmSmc<NoCompensation> smc(model, NoCompensation{});
  EXPECT_EQ(smc.compute(0.0, y, smc.initial_state(0.0, y, circle(0.0)), circle(0.0)).status,
            ControlStatus::kSingularConfiguration);
  const PkmMeasurement unreachable = measurement(Vector3d(0.3, 0.0, 0.5), Vector3d::Zero());
  EXPECT_NE(smc.compute(0.0, unreachable, smc.initial_state(0.0, unreachable, circle(0.0)), circle(0.0)).status,
            ControlStatus::kOk);
  EXPECT_NE(smc.describe_failure(0.0, unreachable, {}, circle(0.0)).find("unreachable"), std::string::npos);
}

std::string gains_error(const DntsmcGains& g) {
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(PkmControllers, InvalidGainsNameTheFieldAndTheValue) {
  DntsmcGains g;
  g.gamma[1] = -0.5;
  EXPECT_EQ(gains_error(g), "DntsmcGains.gamma[1] = -0.5: must be positive and finite");
  g = {};
  g.integral_leak[2] = 0.5;
  EXPECT_EQ(gains_error(g), "DntsmcGains.integral_leak[2] = 0.5: must be non-positive and finite");
  g = {};
  g.intermediate_bound[0] = std::nan("");
  EXPECT_NE(gains_error(g).find("DntsmcGains.intermediate_bound[0] = nan"), std::string::npos);
  g = {};
  g.singular_gain_limit = 0.0;
  EXPECT_NE(gains_error(g).find("singular_gain_limit = 0"), std::string::npos);
  g = {};
  g.boundary_layer[1] = 0.0;
  EXPECT_NE(gains_error(g).find("boundary_layer[1] = 0"), std::string::npos);
  const Model model;
  EXPECT_THROW((DecoupledNtsmc<NoCompensation>(model, NoCompensation{}, g)),
               std::invalid_argument);
  PkmSmcGains s;
  s.k[0] = 0.0;
  try {
    s.validate();
    ADD_FAILURE() << "k[0] = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "PkmSmcGains.k[0] = 0: must be positive and finite");
  }
  EXPECT_NO_THROW(DntsmcGains::printed().validate());
  EXPECT_NO_THROW(DntsmcGains::corrected().validate());
}

TEST(PkmCompensator, TrainedNetworkMeetsTheStatedValidationError) {
  // §7: 3000 samples of τ_cc + G on the §7 box, 70/30, m = 200, b = 2, κ = 1e-8. The reference
  // expects a validation rms ≈ (2.2, 0.08, 0.016); bound: 1.3 × that (measured 2.38, 0.074, 0.0146).
  const Model model;
  const auto fit = daectl::controllers::train_compensator(model);
  EXPECT_EQ(fit.training.num_samples, 2100);
  EXPECT_EQ(fit.validation.num_samples, 900);
  EXPECT_LE(fit.validation.rms[0], 1.3 * 2.2);
  EXPECT_LE(fit.validation.rms[1], 1.3 * 0.08);
  EXPECT_LE(fit.validation.rms[2], 1.3 * 0.016);
  // The targets span what §7 says: τ_c1 ≈ ±134, τ_c2 ≈ 765…772, τ_c3 ≈ 21…26.
  EXPECT_NEAR(fit.validation.target_max[0], 134.0, 15.0);
  EXPECT_NEAR(fit.validation.target_min[1], 765.0, 3.0);
  EXPECT_NEAR(fit.validation.target_max[2], 26.0, 1.5);
  // In the loop: the compensator of a trained network equals the network.
  const daectl::controllers::RbfCompensation comp(fit.network);
  daectl::Vector<double, 9> x;
  x << kQ, kV, Vector3d(0.1, -0.05, 0.02);
  EXPECT_EQ(comp.evaluate(kQ, kV, Vector3d(0.1, -0.05, 0.02)), fit.network.evaluate(x));
  // And it is close to the exact τ_cc + G inside the box (5 × the rms).
  const Vector3d exact = daectl::controllers::coupling_and_gravity(model, kQ, kV, Vector3d(0.1, -0.05, 0.02));
  EXPECT_LE((comp.evaluate(kQ, kV, Vector3d(0.1, -0.05, 0.02)) - exact).cwiseAbs().cwiseQuotient(fit.validation.rms).maxCoeff(),
            5.0);
}

daectl::controllers::CompensatorNetwork small_network(const Model& model, int centres) {
  daectl::controllers::CompensatorTrainingOptions o;
  o.num_samples = 400;
  o.rbf.num_centres = centres;
  return daectl::controllers::train_compensator(model, o).network;
}

TEST(PkmCompensator, AdaptiveNetworkStartsAsTheTrainedOneAndFollowsItsWeightLaw) {
  // AdaptiveRbfCompensation (pkm_compensator.hpp): with the trained weights it is the trained
  // network; one Euler step of Ŵ̇ = Γ H (r ⊙ s)ᵀ changes the output by Ts Γ ‖H‖² r_i² s_i (H the
  // hidden vector with its bias entry, r the output ranges); the leakage pulls Ŵ back to W0.
  const Model model;
  const auto net = small_network(model, 40);
  using Adaptive = daectl::controllers::AdaptiveRbfCompensation<40>;
  const double rate = 0.7, ts = 1e-3;
  const Adaptive adaptive(net, rate);
  const daectl::controllers::RbfCompensation fixed(net);
  const Vector3d a(0.1, -0.05, 0.02), s(0.02, -0.01, 0.005);
  Adaptive::Parameters w = adaptive.initial_parameters();
  const Vector3d before = adaptive.evaluate(kQ, kV, a, w);
  EXPECT_EIGEN_NEAR(before, fixed.evaluate(kQ, kV, a), 1e-10, 1e-12);
  adaptive.adapt(kQ, kV, a, s, ts, w);
  Adaptive::Network::HiddenVector h;
  daectl::Vector<double, 9> x;
  x << kQ, kV, a;
  adaptive.network().hidden_layer(adaptive.network().input_scaling().normalise(x), h);
  const Vector3d r = net.output_scaling().range();
  const Vector3d expected = before + ts * rate * h.squaredNorm() * r.cwiseProduct(r).cwiseProduct(s);
  EXPECT_EIGEN_NEAR(adaptive.evaluate(kQ, kV, a, w), expected, 1e-10, 1e-10);
  // s > 0 asks for more force on that axis (e = q_d − q): the estimate moves with s.
  EXPECT_GT((adaptive.evaluate(kQ, kV, a, w) - before).dot(s), 0.0);
  // Leakage ν: with s = 0 the weights relax to the trained ones by (1 − ν Ts) per step.
  const Adaptive leaky(net, rate, 5.0);
  Adaptive::Parameters wl = leaky.initial_parameters() + Adaptive::Parameters::Constant(0.01);
  leaky.adapt(kQ, kV, a, Vector3d::Zero(), ts, wl);
  EXPECT_EIGEN_NEAR(wl - leaky.initial_parameters(), Adaptive::Parameters::Constant(0.01 * (1.0 - 5.0 * ts)), 1e-15, 1e-12);
  EXPECT_THROW(daectl::controllers::AdaptiveRbfCompensation<41>(net, rate), std::invalid_argument);
  EXPECT_THROW(Adaptive(net, -1.0), std::invalid_argument);
  // In the DNTSMC the weights are state entries 12.. and advance with the sample's s.
  const DecoupledNtsmc<Adaptive> c(model, adaptive);
  static_assert(DecoupledNtsmc<Adaptive>::kNumStates == 12 + 3 * 41);
  const PkmMeasurement y = measurement(kQ, kV);
  auto xc = c.initial_state(0.3, y, circle(0.3));
  EXPECT_EQ(xc.tail<3 * 41>(), adaptive.initial_parameters());
  const auto e = c.terms(0.3, y, xc, circle(0.3));
  Adaptive::Parameters w2 = adaptive.initial_parameters();
  adaptive.adapt(kQ, kV, e.desired_acceleration, e.sliding, 1e-3, w2);
  ASSERT_EQ(c.advance_state(0.3, 1e-3, y, xc, circle(0.3)), ControlStatus::kOk);
  EXPECT_EIGEN_NEAR(xc.tail<3 * 41>(), w2, 0.0, 0.0);
}

TEST(PkmCompensator, SamplesAreDeterministicAndOutOfWorkspaceBoxesAreRejected) {
  const Model model;
  const daectl::controllers::CompensatorSampleBox box;
  const auto a = daectl::controllers::sample_compensator_targets(model, box, 50, 7);
  const auto b = daectl::controllers::sample_compensator_targets(model, box, 50, 7);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_LE((a.x.col(2).array() - std::numbers::pi / 6).abs().maxCoeff(), 0.05);
  daectl::controllers::CompensatorSampleBox wide = box;
  wide.position_half_width[0] = 0.3;  // |y| ≥ 0.153 m is out of reach of leg 1
  EXPECT_THROW((void)daectl::controllers::sample_compensator_targets(model, wide, 3000, 7), std::domain_error);
  wide = box;
  wide.velocity_half_width[1] = -1.0;
  try {
    (void)daectl::controllers::sample_compensator_targets(model, wide, 10, 7);
    ADD_FAILURE() << "negative half width accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "CompensatorSampleBox.velocity_half_width[1] = -1: must be positive and finite");
  }
}

}  // namespace
