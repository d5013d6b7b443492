#pragma once
/// \file
/// Generalized-force disturbances d acting on the plant (docs/theory/delta-robot.md §17,
/// docs/theory/ggl-sampled-loop.md §5.3).
///
/// - `SinusoidalDisturbance<N>` is smooth and is evaluated inside the DAE residual.
/// - `WhiteNoise<N>` is drawn once per control sample by the simulation loop and held
///   (zero-order hold) over the sample; no random number is ever drawn inside a residual.
/// The total disturbance is the sum of both.
///
/// Both are plain values without SUNDIALS (core, `daectl::daectl`): the simulator
/// (`sim::GglSystem`, `sim::ClosedLoop`) applies them, and a test rig or a controller test can
/// use the same signals without it.

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>

#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"

namespace daectl {

/// d(t) = Σ_k a_k ⊙ sin(ω_k t + φ_k) with up to kMaxTerms terms, each with its own amplitude
/// vector (N·m or N per coordinate), angular frequency ω_k [rad/s] and phase vector φ_k [rad].
template <int N>
class SinusoidalDisturbance {
 public:
  static constexpr int kMaxTerms = 4;

  /// Adds a term; a cosine is a sine with phase π/2.
  SinusoidalDisturbance& add(const Vector<double, N>& amplitude, double angular_frequency,
                             const Vector<double, N>& phase = Vector<double, N>::Zero()) {
    if (count_ == kMaxTerms) throw std::invalid_argument("SinusoidalDisturbance: at most " + std::to_string(kMaxTerms) + " terms");
    require("SinusoidalDisturbance.amplitude", amplitude, finite_number);
    require("SinusoidalDisturbance.phase", phase, finite_number);
    require("SinusoidalDisturbance.angular_frequency", angular_frequency, non_negative_finite);
    terms_[count_++] = Term{amplitude, angular_frequency, phase};
    return *this;
  }

  /// Every term's amplitude multiplied by `factor` (used by the examples' --noise option).
  [[nodiscard]] SinusoidalDisturbance scaled(double factor) const {
    SinusoidalDisturbance out = *this;
    for (int k = 0; k < count_; ++k) out.terms_[k].amplitude *= factor;
    return out;
  }

  [[nodiscard]] Vector<double, N> operator()(double t) const noexcept {
    Vector<double, N> d = Vector<double, N>::Zero();
    for (int k = 0; k < count_; ++k) {
      const Term& term = terms_[k];
      for (int i = 0; i < N; ++i) d(i) += term.amplitude(i) * std::sin(term.angular_frequency * t + term.phase(i));
    }
    return d;
  }

  [[nodiscard]] int size() const noexcept { return count_; }

 private:
  struct Term {
    Vector<double, N> amplitude = Vector<double, N>::Zero();
    double angular_frequency = 0.0;
    Vector<double, N> phase = Vector<double, N>::Zero();
  };
  std::array<Term, kMaxTerms> terms_{};
  int count_ = 0;
};

/// Gaussian white noise d_k = σ ⊙ n_k, n_k ~ N(0, I), one draw per control sample, held
/// constant over the sample. Deterministic for a given seed (std::mt19937_64, whose output
/// sequence is fixed by the C++ standard; the Box–Muller transform below is ours so the
/// values do not depend on the standard library's normal_distribution).
template <int N>
class WhiteNoise {
 public:
  WhiteNoise() = default;
  WhiteNoise(const Vector<double, N>& standard_deviation, std::uint64_t seed)
      : sigma_(standard_deviation), engine_(seed) {
    require("WhiteNoise.standard_deviation", sigma_, non_negative_finite);
  }

  /// The next held sample (call once per control sample).
  Vector<double, N> draw() noexcept {
    Vector<double, N> d;
    for (int i = 0; i < N; ++i) d(i) = sigma_(i) * standard_normal();
    return d;
  }

  [[nodiscard]] bool is_zero() const noexcept { return (sigma_.array() == 0.0).all(); }

 private:
  double uniform_open() noexcept {
    // 53 random bits -> (0, 1)
    return (static_cast<double>(engine_() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }
  double standard_normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform_open()));
    const double phi = 2.0 * 3.14159265358979323846 * uniform_open();
    spare_ = r * std::sin(phi);
    has_spare_ = true;
    return r * std::cos(phi);
  }

  Vector<double, N> sigma_ = Vector<double, N>::Zero();
  std::mt19937_64 engine_{0};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace daectl
