#pragma once
// `daectl tune SPEC.toml --out DIR [--threads N] [--set k=v]...` (docs/tuning.md): minimises the
// robust objective of a tuning spec over its gains (tune/optimiser.hpp), each evaluation running
// every training plant on a thread pool (sweep::run_variants), then compares the default and the
// tuned gains on the held-out validation plants. Writes DIR/tuned.toml (a scenario `daectl run`
// accepts), DIR/tune.sqlite, DIR/history.csv and DIR/validation.csv.
//
// Exit status: 0 a feasible gain set was found (tuned.toml written); 1 none was found within the
// budget (the history is kept and the message names the commonest reason), or a run-time error;
// 2 bad input (the spec, the command line, a metric name that the runs do not report): nothing,
// or only the first evaluation, ran; 130 / 143 interrupted by SIGINT / SIGTERM (the evaluations
// finished so far are kept in DIR/tune.sqlite).

#include <string>
#include <vector>

namespace daectl::tune {

struct TuneOptions {
  std::string spec;
  std::string out;
  unsigned threads = 0;  ///< 0: std::thread::hardware_concurrency()
  std::vector<std::string> sets;
};

/// Runs the command; returns the exit status.
int tune_command(const TuneOptions& options);

}  // namespace daectl::tune
