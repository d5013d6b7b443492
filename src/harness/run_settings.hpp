#pragma once
// What every harness experiment has besides its model, controller and reference: the run's
// name, duration and sampling, the integrator choices, the CSV decimation, and the
// disturbances (white noise held per sample, sinusoids). Plain C++ values mapped onto the
// library's sim::LoopSettings and sim::Disturbances; no TOML, no CLI. The key tables of these
// fields are src/harness/common_sections.hpp.

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "daectl/core/disturbance.hpp"
#include "daectl/core/types.hpp"
#include "daectl/sim/closed_loop.hpp"

namespace daectl::harness {

enum class LoopMode { kSampled, kContinuous };
enum class RestartKind { kShift, kContinue, kReinit };

/// The run itself. Each experiment type sets its own defaults (those of its example program).
struct RunSettings {
  std::string name;             ///< <out>/<name>.csv and the metrics row: 1 to 64 of [A-Za-z0-9_-]
  double duration = 10.0;       ///< [s], a whole number of sample periods
  double sample_period = 1e-3;  ///< Ts [s]
  LoopMode mode = LoopMode::kSampled;
  RestartKind restart = RestartKind::kShift;
  double rtol = 1e-8;             ///< IDA relative tolerance
  std::int64_t output_every = 1;  ///< a CSV row every k samples and at the end

  /// The library's loop settings for these values; everything not set here keeps the library's
  /// default, and the experiment may tighten more (absolute tolerances, first step).
  [[nodiscard]] sim::LoopSettings loop_settings() const {
    sim::LoopSettings s;
    s.duration = duration;
    s.sample_period = sample_period;
    s.mode = mode == LoopMode::kContinuous ? sim::ControllerMode::kContinuous : sim::ControllerMode::kSampled;
    s.restart = restart == RestartKind::kReinit     ? sim::RestartPolicy::kReinitialize
                : restart == RestartKind::kContinue ? sim::RestartPolicy::kContinue
                                                    : sim::RestartPolicy::kShiftHistory;
    s.ida.relative_tolerance = rtol;
    return s;
  }

  /// The name and the decimation; the rest is checked by sim::LoopSettings::validate.
  void validate() const {
    bool ok = !name.empty() && name.size() <= 64;
    for (char c : name) {
      ok = ok && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-');
    }
    if (!ok) {
      throw std::invalid_argument("name = \"" + name + "\": must be 1 to 64 letters, digits, '_' or '-' (it names the CSV file)");
    }
    if (output_every < 1) throw std::invalid_argument("output.every = " + std::to_string(output_every) + ": must be at least 1");
  }

  /// True for the last sample of the run (written to the CSV whatever the decimation).
  [[nodiscard]] bool is_last_sample(double t, double start_time) const noexcept {
    return t >= start_time + duration - 0.5 * sample_period;
  }
};

/// One term a_i sin(ω t + φ_i) per coordinate i of SinusoidalDisturbance<N>.
template <int N>
struct SinusoidTerm {
  Vector<double, N> amplitude = Vector<double, N>::Zero();
  double angular_frequency = 1.0;                        ///< [rad/s]
  Vector<double, N> phase = Vector<double, N>::Zero();   ///< [rad]
};

/// White noise drawn once per sample and held (all σ 0: none) plus smooth sinusoids.
template <int N>
struct DisturbanceSettings {
  Vector<double, N> noise_sigma = Vector<double, N>::Zero();
  std::uint64_t seed = 1;
  std::vector<SinusoidTerm<N>> sinusoids{};

  /// The library's disturbances; the library checks σ, amplitudes, frequencies and phases.
  [[nodiscard]] sim::Disturbances<N> build() const {
    if (sinusoids.size() > static_cast<std::size_t>(SinusoidalDisturbance<N>::kMaxTerms)) {
      throw std::invalid_argument("disturbance.sinusoid: at most " + std::to_string(SinusoidalDisturbance<N>::kMaxTerms) +
                                  " terms, got " + std::to_string(sinusoids.size()));
    }
    sim::Disturbances<N> d;
    if (!(noise_sigma.array() == 0.0).all()) d.noise = WhiteNoise<N>(noise_sigma, seed);
    for (const SinusoidTerm<N>& term : sinusoids) d.smooth.add(term.amplitude, term.angular_frequency, term.phase);
    return d;
  }
};

/// Called after every simulated sample with its time [s]; returning LoopDecision::kStop ends
/// the run there (`daectl` stops on SIGINT/SIGTERM and draws its progress line with it).
using RunMonitor = std::function<sim::LoopDecision(double t)>;

/// A run that a RunMonitor stopped: its CSV is left as `<name>.csv.partial`.
class RunInterrupted : public std::runtime_error {
 public:
  explicit RunInterrupted(double t)
      : std::runtime_error("run stopped at t = " + std::to_string(t) + " s before its end"), time_(t) {}
  [[nodiscard]] double time() const noexcept { return time_; }

 private:
  double time_;
};

}  // namespace daectl::harness
