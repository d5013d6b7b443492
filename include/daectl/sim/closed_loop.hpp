#pragma once
/// \file
/// Closed-loop simulation of a constrained plant under a controller (style.md P4, P5;
/// dae-with-ida.md §5).
///
/// Sampled mode (default): at every sample t_k = t0 + k·Ts the controller reads the plant
/// state, computes u_k, advances its own discrete state, and u_k is held (zero-order hold)
/// while IDA integrates exactly to t_{k+1} (`IDASetStopTime` before every solve).
///
/// Continuous mode: a smooth `ContinuousController` is evaluated inside the DAE residual and
/// its internal state is integrated by IDA as extra differential unknowns. The loop still
/// stops at every sample to hold the white-noise disturbance and to call the observer.
///
/// Restart policy at the samples: `kContinue` keeps the BDF history across the input jump;
/// `kReinitialize` recomputes a consistent (y, ẏ) for the new input and restarts IDA at
/// order 1 with the initial step h0 (dae-with-ida.md §5.2); `kShiftHistory` solves the KKT
/// system for the jump [Δa; Δλ] caused by the change of the applied force and shifts IDA's
/// history by it, so BDF keeps its order and step (docs/ida-sampled-loops.md).
///
/// The observer is called once every `samples_per_output` samples (and at the final time)
/// with a `LoopSample`; the input in a sample is the one held from that time to the next.
/// Nothing here allocates per sample except the observer's own work.

#include <chrono>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "daectl/core/constrained_model.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/sim/consistent_ic.hpp"
#include "daectl/sim/disturbance.hpp"
#include "daectl/sim/ggl_system.hpp"
#include "daectl/sim/ida_stepper.hpp"

namespace daectl::sim {

enum class ControllerMode { kSampled, kContinuous };
/// What the integrator does at a sample, where the held input (and noise) jumps.
enum class RestartPolicy {
  kContinue,      ///< keep the BDF history as it is (IDA sees an unannounced discontinuity)
  kReinitialize,  ///< consistent (y, ẏ) for the new input, IDAReInit: order 1, step h0
  kShiftHistory,  ///< shift the BDF history by the jump's effect (IdaStepper::shift_history)
};

/// Raised when the closed loop cannot go on; `time()` is where it stopped.
class SimulationError : public std::runtime_error {
 public:
  SimulationError(double t, const std::string& what) : std::runtime_error(what), time_(t) {}
  [[nodiscard]] double time() const noexcept { return time_; }

 private:
  double time_;
};

struct LoopSettings {
  double start_time = 0.0;
  double duration = 1.0;        ///< [s]
  double sample_period = 1e-3;  ///< Ts [s], controller and noise hold period
  ControllerMode mode = ControllerMode::kSampled;
  RestartPolicy restart = RestartPolicy::kContinue;
  int samples_per_output = 1;   ///< observer every k samples
  IdaSettings ida{};
  GglTolerances tolerances{};

  void validate() const {
    auto bad = [](const char* field, double value, const char* why) {
      std::ostringstream os;
      os.precision(17);
      os << "LoopSettings." << field << " = " << value << ": " << why;
      throw std::invalid_argument(os.str());
    };
    if (!std::isfinite(start_time)) bad("start_time", start_time, "must be finite");
    if (!(sample_period > 0.0 && std::isfinite(sample_period))) bad("sample_period", sample_period, "must be positive and finite");
    if (!(duration >= 0.0 && std::isfinite(duration))) bad("duration", duration, "must be non-negative and finite");
    const double samples = duration / sample_period;
    if (std::abs(samples - std::round(samples)) > 1e-9 * std::max(1.0, samples)) {
      bad("duration", duration, "must be a whole number of sample periods");
    }
    if (samples_per_output < 1) bad("samples_per_output", samples_per_output, "must be at least 1");
    ida.validate();
  }
  [[nodiscard]] long num_samples() const { return std::lround(duration / sample_period); }
};

/// Disturbances acting on the plant: a smooth part evaluated in the residual and white noise
/// drawn once per sample and held.
template <int N>
struct Disturbances {
  SinusoidalDisturbance<N> smooth{};
  WhiteNoise<N> noise{};
};

/// What the observer sees at one output time.
template <int N, int M, int NU, int NC>
struct LoopSample {
  long index = 0;  ///< sample number k
  double t = 0.0;
  Vector<double, N> q, v;
  Vector<double, M> lambda;
  Vector<double, NU> u;  ///< input held on [t, t + Ts)
  Vector<double, N> disturbance;
  Vector<double, NC> controller_state;
  double constraint_residual = 0.0;           ///< ‖g(q)‖∞
  double velocity_constraint_residual = 0.0;  ///< ‖G(q) v‖∞
};

struct LoopResult {
  IdaStatistics ida{};
  long samples = 0;
  double wall_seconds = 0.0;  ///< controller + integrator, observer time excluded
  double max_constraint_residual = 0.0;
  double max_velocity_constraint_residual = 0.0;
  [[nodiscard]] double microseconds_per_sample() const { return samples > 0 ? 1e6 * wall_seconds / samples : 0.0; }
};

namespace detail {

template <class Stepper>
[[noreturn]] void throw_integrator_failure(const Stepper& stepper, const typename Stepper::AdvanceResult& r, double t_from,
                                           double t_to) {
  std::ostringstream os;
  os.precision(10);
  os << "IDA failed at t = " << r.time << " s while integrating [" << t_from << ", " << t_to
     << "] s: " << stepper.failure_message(r);
  const auto& sys = stepper.system();
  if (sys.last_failure() == ResidualFailure::kControllerStatus) {
    os << "; last residual failure at t = " << sys.last_failure_time() << " s: controller reports "
       << to_string(sys.last_control_status());
  } else if (sys.last_failure() == ResidualFailure::kNotFinite) {
    os << "; last residual failure at t = " << sys.last_failure_time() << " s: non-finite residual or Jacobian";
  }
  throw SimulationError(r.time, os.str());
}

/// Throws the SimulationError for a failed `compute`; a controller with the optional member
/// `describe_failure(t, y, x) -> std::string` adds the details (e.g. the unreachable pose).
template <class Controller, class Measurement, class State>
[[noreturn]] void throw_control_failure(const Controller& controller, double t, ControlStatus status,
                                        const Measurement& y, const State& x) {
  std::ostringstream os;
  os.precision(10);
  os << "controller failed at t = " << t << " s: " << to_string(status);
  if constexpr (requires { { controller.describe_failure(t, y, x) } -> std::convertible_to<std::string>; }) {
    os << ": " << controller.describe_failure(t, y, x);
  }
  throw SimulationError(t, os.str());
}

/// Shifts the stepper's BDF history across a jump of the applied generalized force at t
/// (from force_before(q, v, t) to force_after(q, v, t)): the KKT jumps of v̇, λ and their rates give
/// δq = Δa τ²/2 + Δȧ τ³/6, δv = Δa τ + Δȧ τ²/2, δλ = Δλ + Δλ̇ τ (ida-sampled-loops.md).
template <class Stepper, class Model, class ForceBefore, class ForceAfter>
void shift_history_across_jump(Stepper& stepper, const Model& plant, double t, ForceBefore&& force_before,
                               ForceAfter&& force_after) {
  using System = std::remove_cvref_t<decltype(stepper.system())>;
  constexpr int n = System::n;
  constexpr int m = System::m;
  const Vector<double, n> q = stepper.y().template segment<n>(System::kQ);
  const Vector<double, n> v = stepper.y().template segment<n>(System::kV);
  const InputJump<Model> jump = input_jump(plant, t, q, v, force_before, force_after);
  if (!jump.ok) throw SimulationError(t, "input jump at t = " + std::to_string(t) + " s: singular KKT matrix");
  typename System::StateVector c0, c1, c2, c3;
  c0.setZero();
  c1.setZero();
  c2.setZero();
  c3.setZero();
  c2.template segment<n>(System::kQ) = 0.5 * jump.acceleration;
  c3.template segment<n>(System::kQ) = jump.acceleration_rate / 6.0;
  c1.template segment<n>(System::kV) = jump.acceleration;
  c2.template segment<n>(System::kV) = 0.5 * jump.acceleration_rate;
  if constexpr (m > 0) {
    c0.template segment<m>(System::kLambda) = jump.multipliers;
    c1.template segment<m>(System::kLambda) = jump.multiplier_rate;
  }
  if (stepper.shift_history(c0, c1, c2, c3) != 0) {
    throw SimulationError(t, "shifting the IDA history failed at t = " + std::to_string(t) + " s");
  }
}

}  // namespace detail

/// Simulates `plant` under `controller` from (q0, v0) (projected onto the constraints).
/// Throws `SimulationError` naming the time and the reason if the controller or IDA fails.
template <ConstrainedModel Model, class Controller, class Observer>
LoopResult simulate(const Model& plant, const Controller& controller, const Vector<double, Model::kNumCoordinates>& q0,
                    const Vector<double, Model::kNumCoordinates>& v0, Disturbances<Model::kNumCoordinates> disturbances,
                    const LoopSettings& settings, Observer&& observer) {
  constexpr int n = Model::kNumCoordinates;
  constexpr int m = Model::kNumConstraints;
  constexpr int nu = Model::kNumInputs;
  constexpr int nc = Controller::kNumStates;
  static_assert(SampledController<Controller, n, m, nu>, "the controller must satisfy daectl::SampledController");
  settings.validate();
  using Clock = std::chrono::steady_clock;
  using Sample = LoopSample<n, m, nu, nc>;

  const long num_samples = settings.num_samples();
  const double ts = settings.sample_period;
  const double t0 = settings.start_time;
  auto sample_time = [&](long k) { return t0 + static_cast<double>(k) * ts; };
  LoopResult result;
  double observer_seconds = 0.0;
  const Clock::time_point wall_start = Clock::now();

  auto emit = [&](const auto& system, const auto& y, long k, const Vector<double, nu>& u, const Vector<double, nc>& xc) {
    const Clock::time_point obs_start = Clock::now();
    Sample s;
    s.index = k;
    s.t = sample_time(k);
    s.q = y.template segment<n>(0);
    s.v = y.template segment<n>(n);
    s.lambda = y.template segment<m>(2 * n);
    s.u = u;
    s.disturbance = system.disturbance(s.t);
    s.controller_state = xc;
    s.constraint_residual = system.constraint_residual(y);
    s.velocity_constraint_residual = system.velocity_constraint_residual(y);
    observer(static_cast<const Sample&>(s));
    observer_seconds += std::chrono::duration<double>(Clock::now() - obs_start).count();
  };
  auto track_residual = [&](const auto& system, const auto& y) {
    result.max_constraint_residual = std::max(result.max_constraint_residual, system.constraint_residual(y));
    result.max_velocity_constraint_residual =
        std::max(result.max_velocity_constraint_residual, system.velocity_constraint_residual(y));
  };
  const bool has_noise = !disturbances.noise.is_zero();

  if (settings.mode == ControllerMode::kSampled) {
    using System = GglSystem<Model>;
    System system(plant);
    system.set_smooth_disturbance(disturbances.smooth);
    typename System::StateVector y, yp;
    const Vector<double, 0> no_state;
    consistent_state(system, t0, q0, v0, no_state, y, yp);
    Vector<double, nc> xc = controller.initial_state(t0, System::measurement(y));
    IdaStepper<System> stepper(std::move(system), settings.ida);

    for (long k = 0; k <= num_samples; ++k) {
      const double tk = sample_time(k);
      const Vector<double, n> q = (k == 0) ? y.template segment<n>(0).eval() : stepper.y().template segment<n>(0).eval();
      const Vector<double, n> v = (k == 0) ? y.template segment<n>(n).eval() : stepper.y().template segment<n>(n).eval();
      typename System::Measurement meas = (k == 0) ? System::measurement(y) : System::measurement(stepper.y());
      System& sys = stepper.system();
      const Vector<double, nu> u_before = sys.held_input();
      const Vector<double, n> d_before = sys.held_force();
      if (has_noise) sys.set_held_force(disturbances.noise.draw());
      if constexpr (feeds_through_multipliers<Controller>() && m > 0) {
        // λ_k consistent with u_k = U(λ_k) on the plant (arm-on-wall.md §9.1).
        const detail::KktFactor<Model> kkt(plant, q);
        const Vector<double, n> d_now = sys.disturbance(tk);
        const bool converged = solve_multiplier_loop(meas.lambda, [&](const Vector<double, m>& trial) {
          typename System::Measurement mt = meas;
          mt.lambda = trial;
          const Vector<double, n> f = plant.input_matrix(q) * controller.compute(tk, mt, xc).u + d_now;
          return Vector<double, m>(kkt.solve(plant, q, v, f).template tail<m>());
        });
        if (!converged || !kkt.ok) {
          throw SimulationError(tk, "the contact-force/control loop did not converge at t = " + std::to_string(tk) + " s");
        }
      }
      const ControlOutput<nu> control = controller.compute(tk, meas, xc);
      if (control.status != ControlStatus::kOk) detail::throw_control_failure(controller, tk, control.status, meas, xc);
      sys.set_held_input(control.u);
      // Without support for the history shift (another SUNDIALS major version) re-initialize.
      const RestartPolicy restart = (settings.restart == RestartPolicy::kShiftHistory && !IdaStepper<System>::kHistoryShiftSupported)
                                        ? RestartPolicy::kReinitialize
                                        : settings.restart;
      if (k > 0 && restart == RestartPolicy::kShiftHistory) {
        const Vector<double, nu> u_after = control.u;
        const Vector<double, n> d_after = sys.held_force();
        detail::shift_history_across_jump(
            stepper, plant, tk,
            [&](const Vector<double, n>& qq, const Vector<double, n>&, double tt) {
              return (plant.input_matrix(qq) * u_before + d_before + disturbances.smooth(tt)).eval();
            },
            [&](const Vector<double, n>& qq, const Vector<double, n>&, double tt) {
              return (plant.input_matrix(qq) * u_after + d_after + disturbances.smooth(tt)).eval();
            });
      }
      if (k == 0) {
        consistent_state(sys, tk, q, v, no_state, y, yp);
        stepper.initialize(tk, y, yp, sys.absolute_tolerances(settings.tolerances));
      } else if (restart == RestartPolicy::kReinitialize) {
        consistent_state(sys, tk, q, v, no_state, y, yp);
        if (stepper.reinitialize(tk, y, yp) != 0) throw SimulationError(tk, "IDAReInit failed at t = " + std::to_string(tk) + " s");
      }
      const auto& y_now = stepper.y();
      track_residual(sys, y_now);
      if (k % settings.samples_per_output == 0 || k == num_samples) emit(sys, y_now, k, control.u, xc);
      if (k == num_samples) break;
      const double t_next = sample_time(k + 1);
      const auto r = stepper.advance_to(t_next);
      if (!r.ok()) detail::throw_integrator_failure(stepper, r, tk, t_next);
      controller.advance_state(tk, ts, meas, xc);
      ++result.samples;
    }
    result.ida = stepper.statistics();
  } else {
    if constexpr (ContinuousController<Controller, n, m, nu>) {
      using System = GglSystem<Model, Controller>;
      System system(plant, controller);
      system.set_smooth_disturbance(disturbances.smooth);
      typename System::StateVector y, yp;
      {
        // Controller states start from its own initial_state at the projected plant state.
        GglSystem<Model> probe(plant);
        typename GglSystem<Model>::StateVector yq, ypq;
        consistent_state(probe, t0, q0, v0, Vector<double, 0>{}, yq, ypq);
        const Vector<double, nc> xc0 = controller.initial_state(t0, GglSystem<Model>::measurement(yq));
        if (has_noise) system.set_held_force(disturbances.noise.draw());
        consistent_state(system, t0, q0, v0, xc0, y, yp);
      }
      IdaStepper<System> stepper(std::move(system), settings.ida);
      stepper.initialize(t0, y, yp, stepper.system().absolute_tolerances(settings.tolerances));
      for (long k = 0; k <= num_samples; ++k) {
        const double tk = sample_time(k);
        System& sys = stepper.system();
        if (k > 0 && has_noise) {
          const Vector<double, n> d_before = sys.held_force();
          sys.set_held_force(disturbances.noise.draw());
          const Vector<double, n> d_after = sys.held_force();
          const bool shift = settings.restart == RestartPolicy::kShiftHistory && IdaStepper<System>::kHistoryShiftSupported;
          if (shift) {
            // Only the held noise jumps; the controller output u(t, q, v, λ, x_c) is continuous,
            // but its rate is not (it follows v̇), so it is evaluated along each branch.
            const typename System::StateVector y_now = stepper.y();
            auto force_with = [&](const Vector<double, n>& d_held) {
              return [&, d_held](const Vector<double, n>& qq, const Vector<double, n>& vv, double tt) {
                typename System::StateVector yy = y_now;
                yy.template segment<n>(System::kQ) = qq;
                yy.template segment<n>(System::kV) = vv;
                return (plant.input_matrix(qq) * sys.input(tt, yy).u + d_held + disturbances.smooth(tt)).eval();
              };
            };
            detail::shift_history_across_jump(stepper, plant, tk, force_with(d_before), force_with(d_after));
          } else if (settings.restart != RestartPolicy::kContinue) {
            const Vector<double, n> q = stepper.y().template segment<n>(0);
            const Vector<double, n> v = stepper.y().template segment<n>(n);
            const Vector<double, nc> xc = stepper.y().template segment<nc>(System::kXc);
            consistent_state(sys, tk, q, v, xc, y, yp);
            if (stepper.reinitialize(tk, y, yp) != 0) throw SimulationError(tk, "IDAReInit failed at t = " + std::to_string(tk) + " s");
          }
        }
        const auto& y_now = stepper.y();
        const ControlOutput<nu> control = sys.input(tk, y_now);
        const Vector<double, nc> xc = y_now.template segment<nc>(System::kXc);
        if (control.status != ControlStatus::kOk) {
          detail::throw_control_failure(controller, tk, control.status, System::measurement(y_now), xc);
        }
        track_residual(sys, y_now);
        if (k % settings.samples_per_output == 0 || k == num_samples) emit(sys, y_now, k, control.u, xc);
        if (k == num_samples) break;
        const double t_next = sample_time(k + 1);
        const auto r = stepper.advance_to(t_next);
        if (!r.ok()) detail::throw_integrator_failure(stepper, r, tk, t_next);
        ++result.samples;
      }
      result.ida = stepper.statistics();
    } else {
      throw std::invalid_argument("LoopSettings.mode = continuous: this controller has no state_derivative (it must run sampled)");
    }
  }
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count() - observer_seconds;
  return result;
}

}  // namespace daectl::sim
