#pragma once
// The progress line of `daectl tune` on a terminal: evaluations done of the budget, the stage,
// the best objective so far (feasible or not), failed and infeasible counts and the rate. Like
// sweep/progress.hpp it draws nothing during the first second and redraws at most five times a
// second; the caller enables it only when the stream is a terminal.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <string>

namespace daectl::tune {

class TuneProgress {
 public:
  using Clock = std::chrono::steady_clock;

  TuneProgress(std::ostream& os, bool enabled, std::uint64_t budget)
      : os_(os), enabled_(enabled), budget_(budget), start_(Clock::now()), next_draw_(start_ + std::chrono::seconds(1)) {}

  void update(std::uint64_t done, const std::string& stage, double best, bool feasible, std::uint64_t failed, std::uint64_t infeasible) {
    done_ = done;
    stage_ = stage;
    best_ = best;
    feasible_ = feasible;
    failed_ = failed;
    infeasible_ = infeasible;
    draw();
  }

  void draw() {
    if (!enabled_) return;
    const Clock::time_point now = Clock::now();
    if (now < next_draw_) return;
    next_draw_ = now + std::chrono::milliseconds(200);
    const double wall = std::chrono::duration<double>(now - start_).count();
    char line[200];
    std::snprintf(line, sizeof line, "\r  %llu / %llu evaluations (%s)  best %.4g%s  %llu failed  %llu infeasible  %.3g eval/s   ",
                  static_cast<unsigned long long>(done_), static_cast<unsigned long long>(budget_), stage_.c_str(), best_,
                  feasible_ ? "" : " (infeasible)", static_cast<unsigned long long>(failed_), static_cast<unsigned long long>(infeasible_),
                  wall > 0 ? static_cast<double>(done_) / wall : 0.0);
    os_ << line << std::flush;
    drawn_ = true;
  }

  void clear() {
    if (!drawn_) return;
    os_ << '\r' << std::string(100, ' ') << '\r' << std::flush;
    drawn_ = false;
  }

 private:
  std::ostream& os_;
  bool enabled_;
  std::uint64_t budget_;
  std::uint64_t done_ = 0;
  std::string stage_ = "start";
  double best_ = 0.0;
  bool feasible_ = false;
  std::uint64_t failed_ = 0;
  std::uint64_t infeasible_ = 0;
  Clock::time_point start_;
  Clock::time_point next_draw_;
  bool drawn_ = false;
};

}  // namespace daectl::tune
