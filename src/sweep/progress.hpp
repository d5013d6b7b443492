#pragma once
// The progress line of `daectl sweep` on a terminal: variants done of the total, failed, rate
// (variants per second of this run) and the time left. Like harness/progress_line.hpp (which
// counts simulated seconds of one run), it draws nothing during the first second and redraws at
// most five times a second; the caller enables it only when the stream is a terminal.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <string>

namespace daectl::sweep {

class SweepProgress {
 public:
  using Clock = std::chrono::steady_clock;

  /// `already`: variants recorded before this run (resumed); `total`: all variants of the sweep.
  SweepProgress(std::ostream& os, bool enabled, std::uint64_t already, std::uint64_t total)
      : os_(os), enabled_(enabled), already_(already), total_(total), start_(Clock::now()), next_draw_(start_ + std::chrono::seconds(1)) {}

  /// The counts after a variant finished (done includes `already`), then redraws if due.
  void update(std::uint64_t done, std::uint64_t failed) {
    done_ = done;
    failed_ = failed;
    draw();
  }

  /// Redraws if due (called periodically while variants run).
  void draw() {
    if (!enabled_) return;
    const Clock::time_point now = Clock::now();
    if (now < next_draw_) return;
    next_draw_ = now + std::chrono::milliseconds(200);
    const double wall = std::chrono::duration<double>(now - start_).count();
    const double rate = wall > 0.0 ? static_cast<double>(done_ - already_) / wall : 0.0;
    char eta[32] = "ETA -";
    if (rate > 0.0) std::snprintf(eta, sizeof eta, "ETA %.0f s", static_cast<double>(total_ - done_) / rate);
    char line[160];
    std::snprintf(line, sizeof line, "\r  %llu / %llu variants  %llu failed  %.3g variants/s  %s   ",
                  static_cast<unsigned long long>(done_), static_cast<unsigned long long>(total_),
                  static_cast<unsigned long long>(failed_), rate, eta);
    os_ << line << std::flush;
    drawn_ = true;
  }

  /// Erases the line (before anything else is printed).
  void clear() {
    if (!drawn_) return;
    os_ << '\r' << std::string(78, ' ') << '\r' << std::flush;
    drawn_ = false;
  }

 private:
  std::ostream& os_;
  bool enabled_;
  std::uint64_t already_;
  std::uint64_t total_;
  std::uint64_t done_ = 0;
  std::uint64_t failed_ = 0;
  Clock::time_point start_;
  Clock::time_point next_draw_;
  bool drawn_ = false;
};

}  // namespace daectl::sweep
