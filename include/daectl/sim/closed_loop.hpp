#pragma once
/// \file
/// Closed-loop simulation of a constrained plant under a controller (docs/design.md P4, P5;
/// docs/theory/ggl-sampled-loop.md §5).
///
/// `ClosedLoop<Model, Controller>` is the loop as an object: `initialize(q0, v0)`,
/// `step()`, `advance_to(t)`, `sample()`, `run(observer)`; `simulate(...)` is its one-call form.
///
/// Sampled mode (default): at every sample t_k = t0 + k·Ts the controller reads the plant
/// state, computes u_k, advances its own discrete state, and u_k is held (zero-order hold)
/// while IDA integrates exactly to t_{k+1} (`IDASetStopTime` before every solve).
///
/// Continuous mode: a smooth `ContinuousController` is evaluated inside the DAE residual and
/// its internal state is integrated by IDA as extra differential unknowns. The loop still
/// stops at every sample to hold the white-noise disturbance and to call the observer.
///
/// Restart policy at the samples: `kShiftHistory` (the default) solves the KKT system for the
/// jump [Δa; Δλ] caused by the change of the applied force and shifts IDA's history by it, so
/// BDF keeps its order and step (docs/ida-sampled-loops.md); `kReinitialize` recomputes a
/// consistent (y, ẏ) for the new input and restarts IDA at order 1 with the initial step h0;
/// `kContinue` keeps the BDF history across the input jump. The shift reads SUNDIALS 6.x
/// internals; with another SUNDIALS major version the loop re-initializes instead and says so
/// in `LoopResult::restart_policy` (and CMake says so at configure time).
///
/// Defaults (docs/ida-sampled-loops.md, "Default settings"): with nothing set but
/// `ida.relative_tolerance` and `sample_period`, the absolute tolerances come from the initial
/// state (`GglTolerances`), λ and μ get index-aware Newton weights, and h0 is the GGL system's
/// estimate capped at Ts/100.
///
/// The observer is called once every `samples_per_output` samples (and at the final time)
/// with a `LoopSample`; the input in a sample is the one held from that time to the next. An
/// observer that returns `LoopDecision` may stop the run (`LoopDecision::kStop`); one that
/// returns nothing watches. With `LoopSettings::record_trajectory` the same samples are also
/// stored in `LoopResult::trajectory` as Eigen matrices (allocated once, before the first
/// sample). Nothing here allocates per sample except the observer's own work.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

#include "daectl/core/bound_reference.hpp"
#include "daectl/core/constrained_model.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/core/reference.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/sim/consistent_ic.hpp"
#include "daectl/core/disturbance.hpp"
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
  RestartPolicy restart = RestartPolicy::kShiftHistory;
  int samples_per_output = 1;   ///< observer every k samples
  IdaSettings ida{};
  GglTolerances tolerances{};
  /// Largest correction of the initial state by the projection onto the constraints, relative
  /// to the scale of each entry (GglTolerances): max_i |Δq_i| / scale_qi and the same for v.
  /// A start farther from the constraints is refused (`ConsistencyError`): it is an input error.
  double max_initial_projection = 1e-3;
  /// Store every observed sample in `LoopResult::trajectory` (one allocation before the run).
  bool record_trajectory = false;

  /// The most samples one run may have: 1e12 (about 32 years at 1 kHz) keeps the count exact
  /// in a double and far inside `long`.
  static constexpr double kMaxSamples = 1e12;

  /// Throws std::invalid_argument naming the field and the value.
  void validate() const {
    require("LoopSettings.start_time", start_time, finite_number);
    require("LoopSettings.sample_period", sample_period, positive_finite);
    require("LoopSettings.duration", duration, non_negative_finite);
    const double samples = duration / sample_period;
    require("LoopSettings.duration", duration, [&](double) { return samples <= kMaxSamples; },
            "at most 1e12 sample periods (LoopSettings.sample_period = " + format_number(sample_period) + " s)");
    require("LoopSettings.duration", duration,
            [&](double) { return std::abs(samples - std::round(samples)) <= 1e-9 * std::max(1.0, samples); },
            "a whole number of sample periods (LoopSettings.sample_period = " + format_number(sample_period) + " s)");
    require("LoopSettings.samples_per_output", samples_per_output, [](double k) { return k >= 1; }, "at least 1");
    require("LoopSettings.max_initial_projection", max_initial_projection, [](double x) { return x >= 0.0; },
            "non-negative (+inf accepts any start)");
    ida.validate();
    tolerances.validate();
  }
  [[nodiscard]] long num_samples() const { return std::lround(duration / sample_period); }
};

/// What an observer returns to go on or to end the run after the sample it was shown.
enum class LoopDecision { kContinue, kStop };

/// Disturbances acting on the plant: a smooth part evaluated in the residual and white noise
/// drawn once per sample and held.
template <int N>
struct Disturbances {
  SinusoidalDisturbance<N> smooth{};
  WhiteNoise<N> noise{};
};

/// What the observer sees at one output time.
template <int N, int M, int NU, int NC, class Reference = NoReference, class Output = ControlOutput<NU>>
struct LoopSample {
  long index = 0;  ///< sample number k
  double t = 0.0;
  Vector<double, N> q, v;
  Vector<double, M> lambda;
  Vector<double, NU> u;  ///< input held on [t, t + Ts)
  Vector<double, N> disturbance;
  Vector<double, NC> controller_state;
  /// The reference sample the controller followed for this u: the generator's value at t,
  /// evaluated once and handed to the controller (`NoReference` for a law that tracks nothing).
  Reference reference{};
  /// Everything `compute` returned for this u: u, the status and the terms a controller's
  /// output type carries (e.g. `ControlOutputWithTerms`' reference and error vectors).
  Output control{};
  double constraint_residual = 0.0;           ///< ‖g(q, t)‖∞
  double velocity_constraint_residual = 0.0;  ///< ‖G(q, t) v + ∂g/∂t‖∞
};

/// The observed samples of a run (`LoopSettings::record_trajectory`), one row per sample.
struct LoopTrajectory {
  Eigen::VectorXd t;              ///< [s]
  Eigen::VectorXi index;          ///< sample number k of each row
  Eigen::MatrixXd q, v;           ///< n columns
  Eigen::MatrixXd lambda;         ///< m columns (model units)
  Eigen::MatrixXd u;              ///< nu columns: the input held from t on
  Eigen::MatrixXd disturbance;    ///< n columns
  /// The vector terms of a controller whose output is `ControlOutputWithTerms<NU, NR>`: NR
  /// columns each (0 for other controllers).
  Eigen::MatrixXd reference, error;
  Eigen::VectorXd constraint_residual, velocity_constraint_residual;
  [[nodiscard]] Eigen::Index size() const noexcept { return t.size(); }
};

struct LoopResult {
  IdaStatistics ida{};
  long samples = 0;
  double wall_seconds = 0.0;  ///< controller + integrator, observer time excluded
  double max_constraint_residual = 0.0;
  double max_velocity_constraint_residual = 0.0;
  /// The restart policy that actually ran (kShiftHistory falls back to kReinitialize where the
  /// SUNDIALS version does not support the history shift).
  RestartPolicy restart_policy = RestartPolicy::kShiftHistory;
  /// How far the projection moved the initial state onto the constraints: max_i |Δq_i| and
  /// max_i |Δv_i| in model units.
  double initial_position_projection = 0.0;
  double initial_velocity_projection = 0.0;
  /// The observer returned `LoopDecision::kStop`; `final_time` is the sample where it did.
  bool stopped_by_observer = false;
  double final_time = 0.0;  ///< [s] the current sample's time (after `run`: the last one shown to the observer)
  LoopTrajectory trajectory;  ///< filled when `LoopSettings::record_trajectory`
  [[nodiscard]] double microseconds_per_sample() const { return samples > 0 ? 1e6 * wall_seconds / static_cast<double>(samples) : 0.0; }
};

constexpr std::string_view to_string(RestartPolicy p) noexcept {
  switch (p) {
    case RestartPolicy::kContinue: return "continue";
    case RestartPolicy::kReinitialize: return "reinitialize";
    case RestartPolicy::kShiftHistory: return "shift history";
  }
  return "unknown";
}

/// The policy that runs for a requested one on this SUNDIALS build.
constexpr RestartPolicy effective_restart_policy(RestartPolicy requested) noexcept {
  return requested == RestartPolicy::kShiftHistory && !kIdaHistoryShiftSupported ? RestartPolicy::kReinitialize : requested;
}

namespace detail {

/// Projects (q0, v0) onto the constraints at t0, records the distance in `result` and refuses a
/// start farther than `settings.max_initial_projection` (relative to the entry scales).
template <class Model>
void check_initial_projection(const Model& plant, double t0, const Vector<double, Model::kNumCoordinates>& q0,
                              const Vector<double, Model::kNumCoordinates>& v0, const LoopSettings& settings,
                              LoopResult& result) {
  constexpr int n = Model::kNumCoordinates;
  if constexpr (Model::kNumConstraints > 0) {
    if (!q0.allFinite() || !v0.allFinite()) {
      throw ConsistencyError("initial state at t = " + format_number(t0) + " s is not finite: q0 = " + format_vector(q0) +
                             ", v0 = " + format_vector(v0));
    }
    const Vector<double, n> q = project_positions(plant, q0, t0);
    const Vector<double, n> v = project_velocities(plant, q, v0, t0);
    const Vector<double, n> q_scale = entry_scales<n>(q0);
    const Vector<double, n> v_scale = velocity_scales<n>(q0, v0);
    const Vector<double, n> dq = (q - q0).cwiseAbs(), dv = (v - v0).cwiseAbs();
    result.initial_position_projection = dq.maxCoeff();
    result.initial_velocity_projection = dv.maxCoeff();
    Eigen::Index iq = 0, iv = 0;
    const double rq = dq.cwiseQuotient(q_scale).maxCoeff(&iq);
    const double rv = dv.cwiseQuotient(v_scale).maxCoeff(&iv);
    if (rq > settings.max_initial_projection || rv > settings.max_initial_projection) {
      const bool pos = rq > settings.max_initial_projection;
      throw ConsistencyError(
          "initial state at t = " + format_number(t0) + " s is too far from the constraints: projecting it moves " +
          (pos ? "q" + std::to_string(iq) + " by " + format_number(dq(iq)) : "v" + std::to_string(iv) + " by " + format_number(dv(iv))) +
          ", " + format_number(pos ? rq : rv) + " of its scale (LoopSettings.max_initial_projection = " +
          format_number(settings.max_initial_projection) + "); start from a state that satisfies g(q, t0) = 0 and G v + ∂g/∂t = 0" +
          " (q0 = " + format_vector(q0) + ", projected " + format_vector(q) + ")");
    }
  } else {
    (void)plant;
    (void)t0;
    (void)q0;
    (void)v0;
    (void)settings;
    (void)result;
  }
}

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
    const std::string culprit = sys.describe_non_finite();
    if (!culprit.empty()) os << ": " << culprit;
  } else {
    os << sys.describe_rank_loss();
  }
  throw SimulationError(r.time, os.str());
}

/// Throws the SimulationError for a failed `compute`; a controller with the optional member
/// `describe_failure(t, y, x[, r]) -> std::string` adds the details (e.g. the singular pose).
template <class Controller, class Measurement>
[[noreturn]] void throw_control_failure(const Controller& controller, double t, ControlStatus status,
                                        const Measurement& y, const typename Controller::State& x,
                                        const reference_of_t<Controller>& r) {
  std::ostringstream os;
  os.precision(10);
  os << "controller failed at t = " << t << " s: " << to_string(status);
  const std::string details = describe_control_failure(controller, t, y, x, r);
  if (!details.empty()) os << ": " << details;
  throw SimulationError(t, os.str());
}

/// Evaluates the reference at t into `out`; a SimulationError naming the time and the
/// generator's reason if it is unavailable.
template <class Generator, class Reference>
void evaluate_loop_reference(const Generator& generator, double t, Reference& out) {
  const KinematicStatus status = evaluate_reference(generator, t, out);
  if (status != KinematicStatus::kOk) {
    throw SimulationError(t, "reference unavailable at t = " + format_number(t) +
                                 " s: " + describe_reference_failure(generator, t, status));
  }
}

/// Shifts the stepper's BDF history across a jump of the applied generalized force at t
/// (from force_before(q, v, t) to force_after(q, v, t)): the KKT jumps of v̇, λ and their rates give
/// δq = Δa τ²/2 + Δȧ τ³/6, δv = Δa τ + Δȧ τ²/2, δλ = Δλ + Δλ̇ τ (docs/theory/ggl-sampled-loop.md (10)–(11); measurements in docs/ida-sampled-loops.md).
template <class Stepper, class Model, class ForceBefore, class ForceAfter>
void shift_history_across_jump(Stepper& stepper, const Model& plant, double t, ForceBefore&& force_before,
                               ForceAfter&& force_after) {
  using System = std::remove_cvref_t<decltype(stepper.system())>;
  constexpr int n = System::n;
  constexpr int m = System::m;
  const Vector<double, n> q = stepper.y().template segment<n>(System::kQ);
  const Vector<double, n> v = stepper.y().template segment<n>(System::kV);
  const InputJump<Model> jump = input_jump(plant, t, q, v, force_before, force_after);
  if (!jump.ok) {
    // The jump evaluates the KKT system at (q, v, t) and one step ahead along v (the rates).
    constexpr double kAhead = 1e-6;  // the step of input_jump's rates
    std::string why = detail::non_finite_kkt_member(plant, q, v, t);
    if (why.empty()) why = detail::non_finite_kkt_member(plant, (q + kAhead * v).eval(), v, t + kAhead);
    if (why.empty()) why = detail::non_finite_return("the applied force before the jump", force_before(q, v, t), t);
    if (why.empty()) why = detail::non_finite_return("the applied force after the jump", force_after(q, v, t), t);
    if (why.empty()) {
      why = "the KKT matrix [M Wᵀ; G 0] is singular at q = " + format_vector(q);
      if constexpr (m > 0) why += detail::rank_deficiency_detail<m, n>(constraint_jacobian(plant, q, t));
    }
    throw SimulationError(t, "input jump at t = " + format_number(t) + " s: " + why);
  }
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
    throw SimulationError(t, "shifting the IDA history failed at t = " + format_number(t) + " s");
  }
}

}  // namespace detail

/// A closed loop of a plant under a controller, advanced sample by sample.
///
///     ClosedLoop loop(plant, controller, settings, disturbances);
///     loop.initialize(q0, v0);          // sample 0: projected start, u_0 computed, IDA ready
///     loop.advance_to(0.5);             // integrate up to the sample at t = 0.5 s
///     const auto& s = loop.sample();    // q, v, λ, u held from s.t, the controller's terms
///     LoopResult r = loop.run(observer);  // the rest, with an observer that may stop it
///
/// The current sample k is the state at t_k = t0 + k·Ts together with the input u_k that the
/// controller computed there and that is held on [t_k, t_k + Ts). `step()` integrates one
/// period, advances the controller's discrete state and computes u_{k+1}. Sampled and
/// continuous controllers (`LoopSettings::mode`) are two private engines behind the same
/// interface; `simulate()` is `initialize` + `run`.
///
/// Errors: `SimulationError` (time and reason) when the controller or IDA fails, after which
/// the loop refuses to go on (`std::logic_error`); `ConsistencyError` for a start that is not
/// consistent; `std::invalid_argument` for invalid settings, at construction.
template <ConstrainedModel Model, class Controller, class Generator = NoReferenceGenerator>
class ClosedLoop {
 public:
  static constexpr int n = Model::kNumCoordinates;
  static constexpr int m = Model::kNumConstraints;
  static constexpr int nu = Model::kNumInputs;
  static constexpr int nc = Controller::kNumStates;
  static_assert(SampledController<Controller, n, m, nu>, "the controller must satisfy daectl::SampledController");
  /// The reference sample the controller follows (`NoReference` if it follows none).
  using Reference = reference_of_t<Controller>;
  static_assert(!(FollowsReference<Controller> && std::is_same_v<Generator, NoReferenceGenerator>),
                "this controller follows a reference: pass its generator, ClosedLoop(plant, controller, reference, "
                "settings[, disturbances])");
  static_assert(FollowsReference<Controller> || std::is_same_v<Generator, NoReferenceGenerator>,
                "this controller follows no reference: construct the loop without a generator");
  static_assert(std::is_same_v<Generator, NoReferenceGenerator> || ReferenceGenerator<Generator, Reference>,
                "the generator must produce the controller's Reference (daectl::ReferenceGenerator)");
  /// What the controller's `compute` returns (logged whole in `Sample::control`).
  using Output = std::remove_cvref_t<decltype(compute_control(
      std::declval<const Controller&>(), 0.0, std::declval<const PlantMeasurement<n, m>&>(),
      std::declval<const typename Controller::State&>(), std::declval<const Reference&>()))>;
  /// NR of an `Output` that is `ControlOutputWithTerms<nu, NR>` (its reference and error
  /// columns in the recorded trajectory), else 0.
  static constexpr int nr = daectl::detail::control_terms_size<Output>::value;
  /// Whether this controller can run inside the residual (`ControllerMode::kContinuous`).
  static constexpr bool kCanRunContinuous = ContinuousController<Controller, n, m, nu>;

  using Sample = LoopSample<n, m, nu, nc, Reference, Output>;
  using Coordinates = Vector<double, n>;

  /// A loop of a controller that follows no reference.
  ClosedLoop(Model plant, Controller controller, const LoopSettings& settings,
             Disturbances<n> disturbances = Disturbances<n>{})
      : ClosedLoop(std::move(plant), std::move(controller), Generator{}, settings, std::move(disturbances)) {}

  /// A loop whose controller follows the samples of `reference` (evaluated once per sample).
  ClosedLoop(Model plant, Controller controller, Generator reference, const LoopSettings& settings,
             Disturbances<n> disturbances = Disturbances<n>{})
      : plant_(std::move(plant)),
        controller_(std::move(controller)),
        generator_(std::move(reference)),
        settings_(settings),
        disturbances_(std::move(disturbances)) {
    settings_.validate();
    if (settings_.mode == ControllerMode::kContinuous && !kCanRunContinuous) {
      throw std::invalid_argument(
          "LoopSettings.mode = continuous: this controller has no state_derivative (it must run sampled)");
    }
    num_samples_ = settings_.num_samples();
    result_.restart_policy = effective_restart_policy(settings_.restart);
    has_noise_ = !disturbances_.noise.is_zero();
  }

  /// Projects (q0, v0) onto the constraints at the start time (refusing a start farther than
  /// `LoopSettings::max_initial_projection`), computes u_0 and initializes IDA. Once.
  void initialize(const Coordinates& q0, const Coordinates& v0) {
    if (state_ != State::kCreated) throw std::logic_error("ClosedLoop::initialize: the loop is already initialized");
    const WallTimer timer(compute_seconds_);
    guarded(settings_.start_time, [&] {
      detail::check_initial_projection(plant_, settings_.start_time, q0, v0, settings_, result_);
      allocate_trajectory();
      if (settings_.mode == ControllerMode::kSampled) {
        initialize_sampled(q0, v0);
      } else if constexpr (kCanRunContinuous) {
        initialize_continuous(q0, v0);
      }
    });
  }

  /// Integrates one sample period and computes the input of the next sample.
  void step() {
    require_running("step");
    if (finished()) throw std::logic_error("ClosedLoop::step: the loop is at its final time " + format_number(sample_.t) + " s");
    const WallTimer timer(compute_seconds_);
    guarded(sample_.t, [&] {
      if (settings_.mode == ControllerMode::kSampled) {
        step_sampled();
      } else if constexpr (kCanRunContinuous) {
        step_continuous();
      }
    });
  }

  /// Steps up to the last sample at or before t (and at most to the final time).
  void advance_to(double t) {
    require_running("advance_to");
    const double k = std::floor((t - settings_.start_time) / settings_.sample_period + 1e-9);
    const long target = k >= static_cast<double>(num_samples_) ? num_samples_ : static_cast<long>(k);
    while (index_ < target) step();
  }

  /// Runs the remaining samples, showing every `samples_per_output`-th one (and the final one)
  /// to the observer, which may return `LoopDecision::kStop`. Returns the result of the run;
  /// its wall time counts `initialize` and every `step`, not the observer.
  template <class Observer>
  LoopResult run(Observer&& observer) {
    require_running("run");
    while (true) {
      if (is_output_sample(index_)) {
        bool stop = false;
        guarded(sample_.t, [&] { stop = observe(observer); });
        if (stop) {
          result_.stopped_by_observer = true;
          break;
        }
      }
      if (finished()) break;
      step();
    }
    return take_result();
  }

  [[nodiscard]] bool initialized() const noexcept { return state_ != State::kCreated; }
  /// At the final sample t0 + duration (no further `step()`).
  [[nodiscard]] bool finished() const noexcept { return index_ == num_samples_; }
  [[nodiscard]] long sample_index() const noexcept { return index_; }
  [[nodiscard]] long num_samples() const noexcept { return num_samples_; }
  [[nodiscard]] double time() const noexcept { return sample_.t; }
  [[nodiscard]] const LoopSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] const Controller& controller() const noexcept { return controller_; }
  [[nodiscard]] const Generator& reference_generator() const noexcept { return generator_; }

  /// The current sample (after `initialize`).
  [[nodiscard]] const Sample& sample() const {
    if (state_ == State::kCreated) throw std::logic_error("ClosedLoop::sample: initialize(q0, v0) first");
    return sample_;
  }

  /// IDA's counters so far.
  [[nodiscard]] IdaStatistics statistics() const {
    if (sampled_) return sampled_->stepper.statistics();
    if constexpr (kCanRunContinuous) {
      if (continuous_) return continuous_->stepper.statistics();
    }
    return {};
  }

  /// The result so far (a copy, with the rows of the trajectory recorded up to now).
  [[nodiscard]] LoopResult result() const {
    LoopResult out = result_;
    finish_result(out);
    return out;
  }

  /// The result, moving the recorded trajectory out of the loop.
  [[nodiscard]] LoopResult take_result() {
    LoopResult out = std::move(result_);
    result_.trajectory = LoopTrajectory{};
    finish_result(out);
    return out;
  }

 private:
  using Clock = std::chrono::steady_clock;
  enum class State { kCreated, kRunning, kFailed };

  /// Adds the wall time of its scope to a counter (controller and integrator time).
  struct WallTimer {
    explicit WallTimer(double& total) : total_(total), start_(Clock::now()) {}
    WallTimer(const WallTimer&) = delete;
    WallTimer& operator=(const WallTimer&) = delete;
    ~WallTimer() { total_ += std::chrono::duration<double>(Clock::now() - start_).count(); }
    double& total_;
    Clock::time_point start_;
  };

  struct SampledEngine {
    using System = GglSystem<Model>;
    SampledEngine(System system, const IdaSettings& ida) : stepper(std::move(system), ida) {}
    IdaStepper<System> stepper;
    typename System::StateVector y, yp;  ///< consistent values at the start and at re-initializations
    typename System::Measurement measurement;  ///< what the controller read at the current sample
    Reference reference{};                     ///< the reference it followed there
    Vector<double, nc> controller_state;
  };

  /// The law inside the residual: the controller, fused with its generator if it follows one.
  template <class C, bool = FollowsReference<C>>
  struct ContinuousLaw {
    using type = C;
    static const C& make(const C& c, const Generator&) { return c; }
  };
  template <class C>
  struct ContinuousLaw<C, true> {
    using type = BoundReference<C, Generator>;
    static type make(const C& c, const Generator& g) { return type(c, g); }
  };

  template <class C>
  struct ContinuousEngine {
    using System = GglSystem<Model, typename ContinuousLaw<C>::type>;
    ContinuousEngine(System system, const IdaSettings& ida) : stepper(std::move(system), ida) {}
    IdaStepper<System> stepper;
    typename System::StateVector y, yp;
    Reference reference{};  ///< the reference at the current sample, as the loop evaluated it (for the log)
  };
  using ContinuousEngineType = std::conditional_t<kCanRunContinuous, ContinuousEngine<Controller>, std::monostate>;

  /// Runs `work`; if it throws, the loop is failed for good at the error's time (or at `t`).
  template <class Work>
  void guarded(double t, Work&& work) {
    state_ = State::kFailed;
    failure_time_ = t;
    try {
      work();
    } catch (const SimulationError& e) {
      failure_time_ = e.time();
      throw;
    }
    state_ = State::kRunning;
  }

  /// Shows the current sample to the observer; whatever it throws becomes a SimulationError
  /// naming the sample (the observer's exception nested in it, std::rethrow_if_nested).
  template <class Observer>
  bool observe(Observer& observer) {
    try {
      if constexpr (std::is_same_v<std::invoke_result_t<Observer&, const Sample&>, LoopDecision>) {
        return observer(static_cast<const Sample&>(sample_)) == LoopDecision::kStop;
      } else {
        observer(static_cast<const Sample&>(sample_));
        return false;
      }
    } catch (const SimulationError&) {
      throw;
    } catch (const std::exception& e) {
      std::throw_with_nested(SimulationError(sample_.t, observer_failure() + e.what()));
    } catch (...) {
      std::throw_with_nested(SimulationError(sample_.t, observer_failure() + "an exception not derived from std::exception"));
    }
  }
  [[nodiscard]] std::string observer_failure() const {
    return "the observer failed at t = " + format_number(sample_.t) + " s (sample " + std::to_string(sample_.index) + "): ";
  }

  /// Runs `work` at sample time tk after the start: a ConsistencyError of a re-initialization
  /// there is a SimulationError at tk (only the start is refused as inconsistent).
  template <class Work>
  static void at_sample(double tk, Work&& work) {
    try {
      work();
    } catch (const ConsistencyError& e) {
      throw SimulationError(tk, "re-initializing at t = " + format_number(tk) + " s failed: " + e.what());
    }
  }

  void require_running(const char* what) const {
    if (state_ == State::kCreated) {
      throw std::logic_error(std::string("ClosedLoop::") + what + ": initialize(q0, v0) first");
    }
    if (state_ == State::kFailed) {
      throw std::logic_error(std::string("ClosedLoop::") + what + ": the loop failed at t = " + format_number(failure_time_) +
                             " s and cannot go on");
    }
  }

  [[nodiscard]] double sample_time(long k) const noexcept {
    return settings_.start_time + static_cast<double>(k) * settings_.sample_period;
  }
  [[nodiscard]] bool is_output_sample(long k) const noexcept {
    return k % settings_.samples_per_output == 0 || k == num_samples_;
  }

  // ---- sampled controller -----------------------------------------------------------------
  void initialize_sampled(const Coordinates& q0, const Coordinates& v0) {
    using System = typename SampledEngine::System;
    const double t0 = settings_.start_time;
    System system(plant_);
    system.set_smooth_disturbance(disturbances_.smooth);
    typename System::StateVector y, yp;
    consistent_state(system, t0, q0, v0, Vector<double, 0>{}, y, yp);
    Reference r0{};
    detail::evaluate_loop_reference(generator_, t0, r0);
    const Vector<double, nc> xc = controller_initial_state(controller_, t0, System::measurement(y), r0);
    sampled_.emplace(std::move(system), settings_.ida);
    sampled_->y = y;
    sampled_->yp = yp;
    sampled_->reference = r0;  // sample 0's, for u_0 too
    sampled_->controller_state = xc;
    arrive_sampled(0);
  }

  void step_sampled() {
    SampledEngine& e = *sampled_;
    const double tk = sample_time(index_);
    integrate_one_period(e.stepper);
    const ControlStatus status = advance_controller_state(controller_, tk, settings_.sample_period, e.measurement,
                                                          e.controller_state, e.reference);
    if (status != ControlStatus::kOk) {
      throw SimulationError(tk, "controller failed at t = " + format_number(tk) + " s: advance_state reports " +
                                    std::string(to_string(status)));
    }
    if (!e.controller_state.allFinite()) {
      throw SimulationError(tk, "controller failed at t = " + format_number(tk) +
                                    " s: advance_state returned status ok but a non-finite state x = " +
                                    format_vector(e.controller_state) + " at q = " + format_vector(e.measurement.q) +
                                    ", v = " + format_vector(e.measurement.v));
    }
    ++result_.samples;
    ++index_;
    arrive_sampled(index_);
  }

  /// At sample k: read the plant, compute u_k (consistent with λ_k for a controller that reads
  /// the contact force), hold it, and restart IDA across the jump by the restart policy.
  void arrive_sampled(long k) {
    using System = typename SampledEngine::System;
    SampledEngine& e = *sampled_;
    const double tk = sample_time(k);
    // The plant state at t_k: the consistent start at k = 0, IDA's solution after that.
    const typename System::StateVector y_k = (k == 0) ? e.y : typename System::StateVector(e.stepper.y());
    const Coordinates q = y_k.template segment<n>(System::kQ);
    const Coordinates v = y_k.template segment<n>(System::kV);
    e.measurement = System::measurement(y_k);
    typename System::Measurement& meas = e.measurement;
    // Once per sample: at k = 0 initialize_sampled has evaluated it for the initial state.
    if (k > 0) detail::evaluate_loop_reference(generator_, tk, e.reference);
    const Reference& r = e.reference;
    const Vector<double, nc>& xc = e.controller_state;
    System& sys = e.stepper.system();
    const Vector<double, nu> u_before = sys.held_input();
    const Coordinates d_before = sys.held_force();
    if (has_noise_) sys.set_held_force(disturbances_.noise.draw());
    if constexpr (feeds_through_multipliers<Controller>() && m > 0) {
      // λ_k consistent with u_k = U(λ_k) on the plant (docs/theory/arm-on-wall.md (34)).
      const detail::KktFactor<Model> kkt(plant_, q, tk);
      const Coordinates d_now = sys.disturbance(tk);
      const bool converged = solve_multiplier_loop(meas.lambda, [&](const Vector<double, m>& trial) {
        typename System::Measurement mt = meas;
        mt.lambda = trial;
        const Coordinates f = daectl::input_force(plant_, q, compute_control(controller_, tk, mt, xc, r).u) + d_now;
        return Vector<double, m>(kkt.solve(plant_, q, v, f).template tail<m>());
      });
      if (!converged || !kkt.ok) {
        throw SimulationError(tk, "the contact-force/control loop did not converge at t = " + format_number(tk) + " s");
      }
    }
    const Output control = compute_control(controller_, tk, meas, xc, r);
    if (control.status != ControlStatus::kOk) detail::throw_control_failure(controller_, tk, control.status, meas, xc, r);
    if (!control.u.allFinite()) {
      throw SimulationError(tk, "controller failed at t = " + format_number(tk) + " s: compute returned status ok but a "
                                "non-finite input u = " + format_vector(control.u) + " at q = " + format_vector(meas.q) +
                                ", v = " + format_vector(meas.v));
    }
    sys.set_held_input(control.u);
    const RestartPolicy restart = result_.restart_policy;
    if (k > 0 && restart == RestartPolicy::kShiftHistory) {
      const Vector<double, nu> u_after = control.u;
      const Coordinates d_after = sys.held_force();
      detail::shift_history_across_jump(
          e.stepper, plant_, tk,
          [&](const Coordinates& qq, const Coordinates&, double tt) {
            return (daectl::input_force(plant_, qq, u_before) + d_before + disturbances_.smooth(tt)).eval();
          },
          [&](const Coordinates& qq, const Coordinates&, double tt) {
            return (daectl::input_force(plant_, qq, u_after) + d_after + disturbances_.smooth(tt)).eval();
          });
    }
    if (k == 0) {
      consistent_state(sys, tk, q, v, Vector<double, 0>{}, e.y, e.yp);
      const typename System::StateVector atol =
          sys.absolute_tolerances(settings_.tolerances, settings_.ida.relative_tolerance, e.y);
      e.stepper.initialize(tk, e.y, e.yp, atol, initial_step(sys, e.y, e.yp, atol));
    } else if (restart == RestartPolicy::kReinitialize) {
      at_sample(tk, [&] { consistent_state(sys, tk, q, v, Vector<double, 0>{}, e.y, e.yp); });
      if (e.stepper.reinitialize(tk, e.y, e.yp) != 0) {
        throw SimulationError(tk, "IDAReInit failed at t = " + format_number(tk) + " s");
      }
    }
    record_sample(sys, e.stepper.y(), k, control, xc, r);
  }

  // ---- continuous controller --------------------------------------------------------------
  void initialize_continuous(const Coordinates& q0, const Coordinates& v0) {
    using Engine = ContinuousEngine<Controller>;
    using System = typename Engine::System;
    const double t0 = settings_.start_time;
    System system(plant_, ContinuousLaw<Controller>::make(controller_, generator_));
    system.set_smooth_disturbance(disturbances_.smooth);
    typename System::StateVector y, yp;
    Reference r0{};
    {
      // The controller's states start from its own initial_state at the projected plant state.
      GglSystem<Model> probe(plant_);
      typename GglSystem<Model>::StateVector yq, ypq;
      consistent_state(probe, t0, q0, v0, Vector<double, 0>{}, yq, ypq);
      detail::evaluate_loop_reference(generator_, t0, r0);
      const Vector<double, nc> xc0 = controller_initial_state(controller_, t0, GglSystem<Model>::measurement(yq), r0);
      if (has_noise_) system.set_held_force(disturbances_.noise.draw());
      consistent_state(system, t0, q0, v0, xc0, y, yp);
    }
    continuous_.emplace(std::move(system), settings_.ida);
    Engine& e = *continuous_;
    e.y = y;
    e.yp = yp;
    e.reference = r0;  // sample 0's, for the log of u_0 too
    System& sys = e.stepper.system();
    const typename System::StateVector atol =
        sys.absolute_tolerances(settings_.tolerances, settings_.ida.relative_tolerance, e.y);
    e.stepper.initialize(t0, e.y, e.yp, atol, initial_step(sys, e.y, e.yp, atol));
    arrive_continuous(0);
  }

  void step_continuous() {
    try {
      integrate_one_period(continuous_->stepper);
    } catch (const SimulationError& e) {
      // The law ran inside the residual; name the generator's reason if it was the reference.
      const auto& sys = continuous_->stepper.system();
      Reference r{};
      const double tf = sys.last_failure_time();
      const KinematicStatus status = sys.last_failure() == ResidualFailure::kControllerStatus &&
                                             sys.last_control_status() == ControlStatus::kReferenceUnavailable
                                         ? evaluate_reference(generator_, tf, r)
                                         : KinematicStatus::kOk;
      if (status != KinematicStatus::kOk) {
        throw SimulationError(e.time(), std::string(e.what()) + "; reference unavailable at t = " + format_number(tf) +
                                            " s: " + describe_reference_failure(generator_, tf, status));
      }
      // The path may leave the workspace just after the failure: approaching the boundary, the
      // joint reference's rates grow without bound and the steps stall before the law sees an
      // unreachable pose. Name it when the reference is unavailable at the period's end.
      const double t_end = sample_time(index_ + 1);
      const KinematicStatus at_end = evaluate_reference(generator_, t_end, r);
      if (at_end == KinematicStatus::kOk) throw;
      throw SimulationError(e.time(), std::string(e.what()) + "; the likely cause: the reference is unavailable at t = " +
                                          format_number(t_end) + " s, the end of this sample period: " +
                                          describe_reference_failure(generator_, t_end, at_end));
    }
    ++result_.samples;
    ++index_;
    arrive_continuous(index_);
  }

  /// At sample k: hold the next noise value (shifting or restarting IDA across its jump) and
  /// evaluate the controller for the sample's log.
  void arrive_continuous(long k) {
    using Engine = ContinuousEngine<Controller>;
    using System = typename Engine::System;
    Engine& e = *continuous_;
    const double tk = sample_time(k);
    System& sys = e.stepper.system();
    if (k > 0 && has_noise_) {
      const Coordinates d_before = sys.held_force();
      sys.set_held_force(disturbances_.noise.draw());
      const Coordinates d_after = sys.held_force();
      if (result_.restart_policy == RestartPolicy::kShiftHistory) {
        // Only the held noise jumps; the controller output u(t, q, v, λ, x_c) is continuous,
        // but its rate is not (it follows v̇), so it is evaluated along each branch.
        const typename System::StateVector y_now = e.stepper.y();
        auto force_with = [&](const Coordinates& d_held) {
          return [&, d_held](const Coordinates& qq, const Coordinates& vv, double tt) {
            typename System::StateVector yy = y_now;
            yy.template segment<n>(System::kQ) = qq;
            yy.template segment<n>(System::kV) = vv;
            return (daectl::input_force(plant_, qq, sys.input(tt, yy).u) + d_held + disturbances_.smooth(tt)).eval();
          };
        };
        detail::shift_history_across_jump(e.stepper, plant_, tk, force_with(d_before), force_with(d_after));
      } else if (result_.restart_policy != RestartPolicy::kContinue) {
        const Coordinates q = e.stepper.y().template segment<n>(0);
        const Coordinates v = e.stepper.y().template segment<n>(n);
        const Vector<double, nc> xc = e.stepper.y().template segment<nc>(System::kXc);
        at_sample(tk, [&] { consistent_state(sys, tk, q, v, xc, e.y, e.yp); });
        if (e.stepper.reinitialize(tk, e.y, e.yp) != 0) {
          throw SimulationError(tk, "IDAReInit failed at t = " + format_number(tk) + " s");
        }
      }
    }
    const auto& y_now = e.stepper.y();
    const Vector<double, nc> xc = y_now.template segment<nc>(System::kXc);
    // Once per sample (outside the residual): at k = 0 initialize_continuous has evaluated it.
    if (k > 0) detail::evaluate_loop_reference(generator_, tk, e.reference);
    const Reference& r = e.reference;
    const Output control = compute_control(controller_, tk, System::measurement(y_now), xc, r);
    if (control.status != ControlStatus::kOk) {
      detail::throw_control_failure(controller_, tk, control.status, System::measurement(y_now), xc, r);
    }
    record_sample(sys, y_now, k, control, xc, r);
  }

  // ---- shared -----------------------------------------------------------------------------
  /// IDA from the current sample's time exactly to the next one's.
  template <class Stepper>
  void integrate_one_period(Stepper& stepper) {
    const double tk = sample_time(index_);
    const double t_next = sample_time(index_ + 1);
    const auto r = stepper.advance_to(t_next);
    if (!r.ok()) detail::throw_integrator_failure(stepper, r, tk, t_next);
  }

  /// h0: the settings' value, else the GGL estimate from the tolerances, at most Ts/100.
  template <class System, class State>
  double initial_step(const System& system, const State& y, const State& yp, const State& atol) const {
    return settings_.ida.initial_step
               ? *settings_.ida.initial_step
               : system.initial_step_estimate(y, yp, settings_.ida.relative_tolerance, atol,
                                              settings_.sample_period / 100.0);
  }

  /// Rows of the recorded trajectory: every samples_per_output-th sample and the last one.
  void allocate_trajectory() {
    if (!settings_.record_trajectory) return;
    const long spo = settings_.samples_per_output;
    const auto rows = static_cast<Eigen::Index>(num_samples_ / spo + 1 + (num_samples_ % spo != 0 ? 1 : 0));
    LoopTrajectory& tr = result_.trajectory;
    tr.t.resize(rows);
    tr.index.resize(rows);
    tr.q.resize(rows, n);
    tr.v.resize(rows, n);
    tr.lambda.resize(rows, m);
    tr.u.resize(rows, nu);
    tr.disturbance.resize(rows, n);
    tr.reference.resize(rows, nr);
    tr.error.resize(rows, nr);
    tr.constraint_residual.resize(rows);
    tr.velocity_constraint_residual.resize(rows);
  }

  /// Makes sample k the current one, tracks the residuals and records it if it is an output.
  template <class System, class State>
  void record_sample(const System& system, const State& y, long k, const Output& control, const Vector<double, nc>& xc,
                     const Reference& reference) {
    Sample& s = sample_;
    s.index = k;
    s.t = sample_time(k);
    s.q = y.template segment<n>(0);
    s.v = y.template segment<n>(n);
    s.lambda = y.template segment<m>(2 * n);
    s.u = control.u;
    s.control = control;
    s.reference = reference;
    s.disturbance = system.disturbance(s.t);
    s.controller_state = xc;
    s.constraint_residual = system.constraint_residual(s.t, y);
    s.velocity_constraint_residual = system.velocity_constraint_residual(s.t, y);
    result_.max_constraint_residual = std::max(result_.max_constraint_residual, s.constraint_residual);
    result_.max_velocity_constraint_residual =
        std::max(result_.max_velocity_constraint_residual, s.velocity_constraint_residual);
    result_.final_time = s.t;
    if (settings_.record_trajectory && is_output_sample(k) && recorded_ < result_.trajectory.size()) {
      LoopTrajectory& tr = result_.trajectory;
      tr.t(recorded_) = s.t;
      tr.index(recorded_) = static_cast<int>(k);
      tr.q.row(recorded_) = s.q.transpose();
      tr.v.row(recorded_) = s.v.transpose();
      tr.lambda.row(recorded_) = s.lambda.transpose();
      tr.u.row(recorded_) = s.u.transpose();
      tr.disturbance.row(recorded_) = s.disturbance.transpose();
      if constexpr (nr > 0) {
        tr.reference.row(recorded_) = s.control.reference.transpose();
        tr.error.row(recorded_) = s.control.error.transpose();
      }
      tr.constraint_residual(recorded_) = s.constraint_residual;
      tr.velocity_constraint_residual(recorded_) = s.velocity_constraint_residual;
      ++recorded_;
    }
  }

  /// IDA's counters, the wall time (observer excluded) and the recorded rows only.
  void finish_result(LoopResult& out) const {
    out.ida = statistics();
    out.wall_seconds = compute_seconds_;
    if (settings_.record_trajectory && recorded_ < out.trajectory.size()) {
      LoopTrajectory& tr = out.trajectory;
      tr.t.conservativeResize(recorded_);
      tr.index.conservativeResize(recorded_);
      tr.q.conservativeResize(recorded_, Eigen::NoChange);
      tr.v.conservativeResize(recorded_, Eigen::NoChange);
      tr.lambda.conservativeResize(recorded_, Eigen::NoChange);
      tr.u.conservativeResize(recorded_, Eigen::NoChange);
      tr.disturbance.conservativeResize(recorded_, Eigen::NoChange);
      tr.reference.conservativeResize(recorded_, Eigen::NoChange);
      tr.error.conservativeResize(recorded_, Eigen::NoChange);
      tr.constraint_residual.conservativeResize(recorded_);
      tr.velocity_constraint_residual.conservativeResize(recorded_);
    }
  }

  Model plant_;
  Controller controller_;
  Generator generator_;
  LoopSettings settings_;
  Disturbances<n> disturbances_;
  long num_samples_ = 0;
  long index_ = 0;
  bool has_noise_ = false;
  State state_ = State::kCreated;
  std::optional<SampledEngine> sampled_;
  std::optional<ContinuousEngineType> continuous_;
  Sample sample_{};
  LoopResult result_{};
  Eigen::Index recorded_ = 0;
  double compute_seconds_ = 0.0;
  double failure_time_ = 0.0;
};

/// Simulates `plant` under `controller` from (q0, v0) (projected onto the constraints): a
/// `ClosedLoop` initialized and run with `observer`. Throws `SimulationError` naming the time
/// and the reason if the controller or IDA fails.
template <class Model, class Controller, class Observer>
LoopResult simulate(const Model& plant, const Controller& controller, const Vector<double, Model::kNumCoordinates>& q0,
                    const Vector<double, Model::kNumCoordinates>& v0, Disturbances<Model::kNumCoordinates> disturbances,
                    const LoopSettings& settings, Observer&& observer) {
  static_assert(check_constrained_model<Model>(), "the plant must satisfy daectl::ConstrainedModel");
  if constexpr (ConstrainedModel<Model>) {
    ClosedLoop<Model, Controller> loop(plant, controller, settings, std::move(disturbances));
    loop.initialize(q0, v0);
    return loop.run(std::forward<Observer>(observer));
  } else {
    return {};
  }
}

/// The same for a controller that follows the samples of `reference`.
template <class Model, class Controller, class Generator, class Observer>
  requires FollowsReference<Controller>
LoopResult simulate(const Model& plant, const Controller& controller, const Generator& reference,
                    const Vector<double, Model::kNumCoordinates>& q0, const Vector<double, Model::kNumCoordinates>& v0,
                    Disturbances<Model::kNumCoordinates> disturbances, const LoopSettings& settings,
                    Observer&& observer) {
  static_assert(check_constrained_model<Model>(), "the plant must satisfy daectl::ConstrainedModel");
  if constexpr (ConstrainedModel<Model>) {
    ClosedLoop<Model, Controller, Generator> loop(plant, controller, reference, settings, std::move(disturbances));
    loop.initialize(q0, v0);
    return loop.run(std::forward<Observer>(observer));
  } else {
    return {};
  }
}

}  // namespace daectl::sim
