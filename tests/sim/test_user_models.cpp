// The simulator on models and controllers a user writes: an unconstrained (m = 0) actuated
// oscillator under a sampled PD controller with an internal state, checked against the exact
// solution of the sampled (zero-order-hold) linear loop.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <vector>

#include "daectl/core/constrained_model.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/sim/closed_loop.hpp"

namespace {

using daectl::Vector;

/// m ẍ + c ẋ + k x = u: n = 1, no constraint, one input.
template <class ScalarType = double>
struct Oscillator {
  using Scalar = ScalarType;
  static constexpr int kNumCoordinates = 1, kNumConstraints = 0, kNumInputs = 1;
  double mass = 2.0, damping = 0.3, stiffness = 8.0;
  daectl::Matrix<Scalar, 1, 1> mass_matrix(const Vector<Scalar, 1>&) const { return daectl::Matrix<Scalar, 1, 1>::Constant(Scalar(mass)); }
  Vector<Scalar, 1> bias_forces(const Vector<Scalar, 1>& q, const Vector<Scalar, 1>& v) const { return Vector<Scalar, 1>(damping * v(0) + stiffness * q(0)); }
  daectl::Matrix<Scalar, 1, 1> input_matrix(const Vector<Scalar, 1>&) const { return daectl::Matrix<Scalar, 1, 1>::Constant(Scalar(1)); }
  Vector<Scalar, 0> constraints(const Vector<Scalar, 1>&) const { return {}; }
  daectl::Matrix<Scalar, 0, 1> constraint_jacobian(const Vector<Scalar, 1>&) const { return {}; }
  Vector<Scalar, 0> constraint_bias(const Vector<Scalar, 1>&, const Vector<Scalar, 1>&) const { return {}; }
  template <class T>
  Oscillator<T> cast() const {
    return Oscillator<T>{mass, damping, stiffness};
  }
};
static_assert(daectl::ConstrainedModel<Oscillator<double>>);

/// u_k = −kp x_k − kd ẋ_k − ki z_k, with the discrete integrator z_{k+1} = z_k + Ts x_k.
struct SampledPid {
  static constexpr int kNumStates = 1;
  using State = Vector<double, 1>;
  double kp = 20.0, kd = 3.0, ki = 5.0;
  State initial_state(double, const daectl::PlantMeasurement<1, 0>&) const { return State::Zero(); }
  daectl::ControlOutput<1> compute(double, const daectl::PlantMeasurement<1, 0>& y, const State& z) const noexcept {
    daectl::ControlOutput<1> out;
    out.u(0) = -kp * y.q(0) - kd * y.v(0) - ki * z(0);
    return out;
  }
  void advance_state(double, double ts, const daectl::PlantMeasurement<1, 0>& y, State& z) const noexcept { z(0) += ts * y.q(0); }
};
static_assert(daectl::SampledController<SampledPid, 1, 0, 1>);

TEST(UserModels, SampledPidOnAnUnconstrainedOscillatorMatchesTheExactDiscreteLoop) {
  const Oscillator<double> plant;
  const SampledPid pid;
  const double ts = 0.01;
  // Exact zero-order-hold discretization: x_{k+1} = Φ x_k + Γ u_k with [Φ Γ; 0 1] = exp([A B; 0 0] Ts).
  Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
  aug.block<2, 2>(0, 0) << 0, 1, -plant.stiffness / plant.mass, -plant.damping / plant.mass;
  aug(1, 2) = 1.0 / plant.mass;
  const Eigen::Matrix3d e = (aug * ts).exp();
  Eigen::Vector2d x(0.3, -0.5);
  double z = 0.0;
  std::vector<Eigen::Vector2d> exact;
  for (int k = 0; k <= 200; ++k) {
    exact.push_back(x);
    const double u = -pid.kp * x(0) - pid.kd * x(1) - pid.ki * z;
    z += ts * x(0);
    x = e.block<2, 2>(0, 0) * x + e.block<2, 1>(0, 2) * u;
  }
  for (auto policy : {daectl::sim::RestartPolicy::kShiftHistory, daectl::sim::RestartPolicy::kReinitialize,
                      daectl::sim::RestartPolicy::kContinue}) {
    daectl::sim::LoopSettings s;
    s.duration = 2.0;
    s.sample_period = ts;
    s.restart = policy;
    s.ida.relative_tolerance = 1e-10;
    s.ida.initial_step = 1e-5;
    s.tolerances.position = 1e-11;
    s.tolerances.velocity = 1e-10;
    double max_err = 0.0;
    (void)daectl::sim::simulate(plant, pid, Vector<double, 1>(0.3), Vector<double, 1>(-0.5), {}, s, [&](const auto& sample) {
      const Eigen::Vector2d xs(sample.q(0), sample.v(0));
      max_err = std::max(max_err, (xs - exact[static_cast<std::size_t>(sample.index)]).cwiseAbs().maxCoeff());
    });
    EXPECT_LT(max_err, 1e-7) << "policy " << static_cast<int>(policy);
  }
}

}  // namespace
