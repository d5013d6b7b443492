#pragma once
// A one-line progress display for long runs on a terminal: simulated time, the share done, the
// rate (simulated seconds per wall-clock second) and the time left. It draws nothing during the
// first second of a run (short runs print no progress at all) and redraws at most five times a
// second; the caller enables it only when the stream is a terminal.

#include <chrono>
#include <cstdio>
#include <ostream>
#include <string>

namespace daectl::harness {

class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;

  /// `duration`: the simulated time of the whole run [s].
  ProgressLine(std::ostream& os, bool enabled, double duration)
      : os_(os), enabled_(enabled && duration > 0.0), duration_(duration), start_(Clock::now()), next_draw_(start_ + kDelay) {}

  /// Called with every sample's time [s]; reads the clock once every kCallsPerClockRead calls.
  void update(double t) {
    if (!enabled_ || ++calls_ % kCallsPerClockRead != 0) return;
    const Clock::time_point now = Clock::now();
    if (now < next_draw_) return;
    next_draw_ = now + kInterval;
    const double wall = std::chrono::duration<double>(now - start_).count();
    const double rate = wall > 0.0 ? t / wall : 0.0;
    const double left = rate > 0.0 ? (duration_ - t) / rate : 0.0;
    char line[128];
    std::snprintf(line, sizeof line, "\r  t = %.3f / %.3f s  %3.0f %%  %.3g s simulated per s  ETA %.1f s   ", t, duration_,
                  100.0 * t / duration_, rate, left);
    os_ << line << std::flush;
    drawn_ = true;
  }

  /// Erases the line (before the program prints anything else).
  void clear() {
    if (!drawn_) return;
    os_ << '\r' << std::string(78, ' ') << '\r' << std::flush;
    drawn_ = false;
  }

 private:
  static constexpr unsigned kCallsPerClockRead = 64;
  static constexpr Clock::duration kDelay = std::chrono::seconds(1);
  static constexpr Clock::duration kInterval = std::chrono::milliseconds(200);

  std::ostream& os_;
  bool enabled_;
  double duration_;
  Clock::time_point start_;
  Clock::time_point next_draw_;
  unsigned calls_ = 0;
  bool drawn_ = false;
};

}  // namespace daectl::harness
