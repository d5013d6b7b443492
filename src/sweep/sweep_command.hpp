#pragma once
// `daectl sweep SPEC.toml --out DIR [--threads N] [--set k=v]... [--export-csv]`
// (docs/sweeps.md): runs every variant of a sweep spec not yet in DIR/sweep.sqlite on a thread
// pool, records each as it finishes, prints a summary per metric; optionally re-runs the worst
// variants of named metrics into DIR/worst/ and writes DIR/variants.csv.
//
// Exit status: 0 every variant ok; 1 some variant failed (recorded with its reason) or a
// run-time error (the folder or database cannot be written); 2 bad input (the spec, the command
// line, a database of another spec, DIR in use by another sweep): nothing runs, or a misspelt
// worst_metrics name found with the first variant; 130 / 143 interrupted by SIGINT / SIGTERM
// (the finished variants are kept: the same command resumes). Under mpirun (built with MPI,
// sweep/mpi_pool.hpp) rank 0 does all this and the other ranks run the variants.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace daectl::sweep {

struct SweepOptions {
  std::string spec;
  std::string out;
  unsigned threads = 0;  ///< 0: std::thread::hardware_concurrency()
  std::vector<std::string> sets;
  bool export_csv = false;
  std::optional<std::uint64_t> variant;  ///< with `resolved`: print this variant's resolved scenario
  bool resolved = false;
};

/// Runs the command; returns the exit status.
int sweep_command(const SweepOptions& options);

}  // namespace daectl::sweep
