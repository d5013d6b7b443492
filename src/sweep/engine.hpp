#pragma once
// The sweep engine without the CLI (docs/sweeps.md, "From C++"): a pool of std::thread that
// evaluates variants given by index and hands every result back to the calling thread, which
// alone records them (the database is written by one thread only). A variant is a value: the
// function gets an index and returns its metrics or throws; nothing is shared between variants.
//
//     sweep::VariantOutcome evaluate(std::uint64_t k, const sweep::StopFlag& stop);  // your model
//     sweep::run_variants(indices, 4, evaluate, [&](sweep::VariantOutcome&& r) { store(r); });

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "daectl/analysis/metric_set.hpp"

namespace daectl::sweep {

enum class VariantStatus { kOk, kFailed, kInterrupted };

/// What one variant gave: its metrics, or why it failed (the sweep goes on), or that it was stopped
/// before its end (not recorded: it runs again on resume).
struct VariantOutcome {
  std::uint64_t index = 0;
  VariantStatus status = VariantStatus::kOk;
  std::string message;  ///< the failure's reason
  double failure_time = std::numeric_limits<double>::quiet_NaN();  ///< simulated time of the failure [s]; NaN: not known
  analysis::MetricSet metrics;
  double wall_time = 0.0;  ///< [s] of this evaluation (filled in by run_variants)
};

/// Set once to ask every worker to stop: the running variants end at their next sample (they see
/// it through their RunMonitor) and no new one starts.
using StopFlag = std::atomic<bool>;

/// Evaluates variant k. An exception escaping it records the variant as failed with its what().
using Evaluate = std::function<VariantOutcome(std::uint64_t k, const StopFlag& stop)>;
/// Called on the calling thread, once per finished variant, in the order they finish.
using Record = std::function<void(VariantOutcome&& outcome)>;
/// Called on the calling thread about five times a second while variants run (progress, signals).
using Tick = std::function<void()>;

/// Evaluates `indices` on `threads` worker threads (at least 1) and records each result on the
/// calling thread. Returns when every index is evaluated, or, once `stop` is set, when the running
/// variants have ended (their results, finished or interrupted, are still passed to `record`).
/// An exception thrown by `record` stops the workers and is rethrown after they are joined.
void run_variants(const std::vector<std::uint64_t>& indices, unsigned threads, const Evaluate& evaluate, const Record& record,
                  StopFlag& stop, const Tick& tick = {});

}  // namespace daectl::sweep
