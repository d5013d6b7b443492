#pragma once
/// \file
/// Running accumulators from which the closed-loop metrics are computed (docs/examples.md,
/// section "Metrics", defines each metric; the recorders in this folder combine them).
///
/// - `RmsMax`: root-mean-square and maximum of |x| over the accepted samples (NaN if none).
/// - `SettlingTime`: the first time after which a signal stays inside a band until the end
///   (the time of the last violation plus one sample, or the start if it never left the band).
/// - `TotalVariation<N>`: Σ_k ‖u_k − u_{k−1}‖₁ and, divided by the elapsed time, the
///   chattering index in (input units)/s.
/// All are allocation-free value types.

#include <algorithm>
#include <cmath>
#include <limits>

#include "daectl/core/types.hpp"

namespace daectl::analysis {

class RmsMax {
 public:
  void add(double x) noexcept {
    const double a = std::abs(x);
    sum_sq_ += a * a;
    max_ = std::max(max_, a);
    ++count_;
    if (!std::isfinite(x)) finite_ = false;
  }
  /// NaN over an empty window (no sample accepted): there is no value to report, and 0 would
  /// read as perfect tracking.
  [[nodiscard]] double rms() const noexcept {
    return count_ ? std::sqrt(sum_sq_ / static_cast<double>(count_)) : std::numeric_limits<double>::quiet_NaN();
  }
  [[nodiscard]] double max() const noexcept {
    if (count_ == 0) return std::numeric_limits<double>::quiet_NaN();
    return finite_ ? max_ : std::numeric_limits<double>::infinity();
  }
  [[nodiscard]] long count() const noexcept { return count_; }

 private:
  double sum_sq_ = 0.0;
  double max_ = 0.0;
  long count_ = 0;
  bool finite_ = true;
};

class SettlingTime {
 public:
  SettlingTime(double band, double start_time) : band_(band), start_(start_time), settled_at_(start_time) {}
  /// Record |signal| at time t; `next_t` is the time of the next sample.
  void add(double t, double magnitude, double next_t) noexcept {
    if (!(magnitude <= band_)) settled_at_ = next_t;
    last_t_ = t;
  }
  /// NaN if the signal was outside the band at the last sample (never settled).
  [[nodiscard]] double time() const noexcept {
    return settled_at_ > last_t_ ? std::numeric_limits<double>::quiet_NaN() : settled_at_ - start_;
  }
  [[nodiscard]] double band() const noexcept { return band_; }

 private:
  double band_;
  double start_;
  double settled_at_;
  double last_t_ = -std::numeric_limits<double>::infinity();
};

template <int N>
class TotalVariation {
 public:
  void add(double t, const Vector<double, N>& u) noexcept {
    if (count_ > 0) {
      total_ += (u - last_).cwiseAbs().sum();
    } else {
      first_t_ = t;
    }
    last_ = u;
    last_t_ = t;
    ++count_;
  }
  [[nodiscard]] double total() const noexcept { return total_; }
  /// Total variation per second of elapsed time.
  [[nodiscard]] double per_second() const noexcept {
    const double span = last_t_ - first_t_;
    return span > 0.0 ? total_ / span : 0.0;
  }

 private:
  Vector<double, N> last_ = Vector<double, N>::Zero();
  double total_ = 0.0;
  double first_t_ = 0.0;
  double last_t_ = 0.0;
  long count_ = 0;
};

}  // namespace daectl::analysis
