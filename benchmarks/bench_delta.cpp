// Google Benchmark programs for the Delta robot: the pieces of one IDA step (residual,
// iteration matrix, LU of the 18x18 matrix) and the controllers' compute(). The closed-loop
// cost per control sample is measured by benchmarks/bench_delta_loop.cpp and by the examples.
#include <benchmark/benchmark.h>

#include <Eigen/LU>

#include "daectl/controllers/backstepping.hpp"
#include "daectl/controllers/dsc_smc.hpp"
#include "daectl/core/dense_lu.hpp"
#include "daectl/models/delta_dynamics.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/sim/consistent_ic.hpp"
#include "daectl/sim/ggl_system.hpp"
#include "daectl/trajectories/cartesian_path.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"

namespace {

using daectl::Vector;
using daectl::Vector3d;
using daectl::models::DeltaRobotd;
using System = daectl::sim::GglSystem<DeltaRobotd>;
using Reference = daectl::trajectories::DeltaJointReference<daectl::trajectories::FigureEight>;

struct DeltaFixture {
  DeltaRobotd model{};
  System system{model};
  System::StateVector y, yp;
  DeltaFixture() {
    const Vector3d p(0.05, -0.03, -0.7);
    Vector<double, 6> s0;
    s0 << daectl::models::inverse_kinematics(model, p), p;
    Vector<double, 6> v0;
    v0 << 0.3, -0.2, 0.1, 0, 0, 0;
    system.set_held_input(Vector3d(-2.5, -2.7, -2.9));
    daectl::sim::consistent_state(system, 0.0, s0, v0, Vector<double, 0>{}, y, yp);
  }
};

void BM_DeltaGglResidual(benchmark::State& state) {
  DeltaFixture f;
  System::StateVector r;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.system.residual(0.0, f.y, f.yp, r));
    benchmark::DoNotOptimize(r.data());
  }
}
BENCHMARK(BM_DeltaGglResidual);

void BM_DeltaGglJacobianAutoDiff(benchmark::State& state) {
  DeltaFixture f;
  System::JacobianMatrix jac;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.system.jacobian(0.0, 1e4, f.y, f.yp, jac));
    benchmark::DoNotOptimize(jac.data());
  }
}
BENCHMARK(BM_DeltaGglJacobianAutoDiff);

void BM_DeltaIterationMatrixEigenLu(benchmark::State& state) {
  DeltaFixture f;
  System::JacobianMatrix jac;
  f.system.jacobian(0.0, 1e4, f.y, f.yp, jac);
  Eigen::PartialPivLU<System::JacobianMatrix> lu;
  System::StateVector b = System::StateVector::Ones(), x;
  for (auto _ : state) {
    lu.compute(jac);
    x = lu.solve(b);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_DeltaIterationMatrixEigenLu);

/// The same with the simulator's own LU (what IdaStepper's linear solver runs).
void BM_DeltaIterationMatrixDenseLu(benchmark::State& state) {
  DeltaFixture f;
  System::JacobianMatrix jac;
  f.system.jacobian(0.0, 1e4, f.y, f.yp, jac);
  daectl::DenseLu<System::kSize> lu;
  const System::StateVector b = System::StateVector::Ones();
  for (auto _ : state) {
    lu.compute(jac);
    System::StateVector x = b;
    lu.solve_in_place(x);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_DeltaIterationMatrixDenseLu);

/// One sample's control work as the loop does it: the reference (IK of the path point) and
/// the law.
template <class Controller>
void run_compute(benchmark::State& state, const Controller& c) {
  DeltaFixture f;
  const Reference reference(f.model, daectl::trajectories::FigureEight{});
  daectl::PlantMeasurement<6, 3> meas;
  meas.q = f.y.head<6>();
  meas.v = f.y.segment<6>(6);
  daectl::trajectories::JointReference r = reference.at(0.0);
  typename Controller::State x = c.initial_state(0.0, meas, r);
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    const daectl::KinematicStatus status = reference.evaluate(t, r);
    benchmark::DoNotOptimize(status);
    const auto out = c.compute(t, meas, x, r);
    benchmark::DoNotOptimize(out.u.data());
  }
}

void BM_BacksteppingCompute(benchmark::State& state) {
  const DeltaRobotd model;
  const daectl::controllers::Backstepping c(model);
  run_compute(state, c);
}
BENCHMARK(BM_BacksteppingCompute);

void BM_DscSmcCompute(benchmark::State& state) {
  const DeltaRobotd model;
  const daectl::controllers::DscSmc c(model);
  run_compute(state, c);
}
BENCHMARK(BM_DscSmcCompute);

void BM_DeltaReducedDynamics(benchmark::State& state) {
  const DeltaRobotd model;
  const Vector3d theta = daectl::models::inverse_kinematics(model, Vector3d(0.05, -0.03, -0.7));
  for (auto _ : state) {
    const auto rd = daectl::models::reduced_dynamics(model, theta, Vector3d(0.3, -0.2, 0.1));
    benchmark::DoNotOptimize(rd.mass_matrix.data());
  }
}
BENCHMARK(BM_DeltaReducedDynamics);

}  // namespace

BENCHMARK_MAIN();
