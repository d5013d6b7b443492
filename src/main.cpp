// daectl: runs scenario files (docs/scenarios.md).
//
//   daectl run SCENARIO.toml [--set key.path=value]... [--out DIR]
//   daectl check SCENARIO.toml [--set key.path=value]...
//   daectl list [--markdown]
//   daectl sweep SPEC.toml --out DIR [--threads N] [--set key.path=value]... [--export-csv]
//   daectl sweep SPEC.toml --variant K --resolved
//   mpirun -n K daectl sweep SPEC.toml --out DIR     (built with MPI: rank 0 writes, the others run)
//   daectl tune SPEC.toml --out DIR [--threads N] [--set key.path=value]...   (built with NLopt)
//
// Exit status: 0 success; 1 a run-time failure (output not writable, the simulation failed:
// the CSV is left as <name>.csv.partial); 2 bad input (command line or scenario: nothing runs);
// 130 / 143 interrupted by SIGINT / SIGTERM (the CSV is left as <name>.csv.partial).
// `sweep` (docs/sweeps.md): 0 every variant ok, 1 some variant failed, 2 bad input, 130 / 143
// interrupted (the finished variants are kept). `tune` (docs/tuning.md): 0 tuned, 1 no feasible
// gain set or a run-time error, 2 bad input (also: built without NLopt), 130 / 143 interrupted.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "daectl/io/metrics_table.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/version.hpp"
#include "harness/output_files.hpp"
#include "harness/progress_line.hpp"
#include "harness/stop_signal.hpp"
#include "scenario/scenario.hpp"
#ifdef DAECTL_WITH_SWEEP
#include "sweep/sweep_command.hpp"
#endif
#ifdef DAECTL_WITH_TUNE
#include "tune/tune_command.hpp"
#endif

namespace {

namespace fs = std::filesystem;
using daectl::scenario::Scenario;
using daectl::scenario::ScenarioError;

int report(const ScenarioError& e) {
  for (const std::string& p : e.problems()) std::cerr << "daectl: error: " << p << "\n";
  std::cerr << "daectl: nothing was run\n";
  return 2;
}

/// Creates `dir` and checks that a file can be written there.
bool prepare_output_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::cerr << "daectl: error: cannot create output directory '" << dir.string() << "': " << ec.message() << "\n";
    return false;
  }
  const fs::path probe = dir / ".daectl_write_probe";
  std::FILE* f = std::fopen(probe.string().c_str(), "w");
  if (f == nullptr) {
    std::cerr << "daectl: error: output directory '" << dir.string() << "' is not writable\n";
    return false;
  }
  std::fclose(f);
  fs::remove(probe, ec);
  return true;
}

int run_command(const std::string& file, const std::vector<std::string>& sets, std::string out) {
  const auto t0 = std::chrono::steady_clock::now();
  Scenario s;
  try {
    s = daectl::scenario::load(file, sets);
  } catch (const ScenarioError& e) {
    return report(e);
  }
  const double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const std::string name = daectl::scenario::run_name(s);
  if (out.empty()) out = (fs::path("out") / name).string();
  if (!prepare_output_directory(out)) return 1;
  const daectl::harness::OutputDirectorySnapshot before(out);
  daectl::harness::install_stop_handlers();
  // The progress line goes to a terminal only (nothing extra in a pipe or a log file).
  daectl::harness::ProgressLine progress(std::cout, isatty(STDOUT_FILENO) == 1, daectl::scenario::duration(s));
  const daectl::harness::RunMonitor monitor = daectl::harness::stop_on_signal([&progress](double t) {
    progress.update(t);
    return daectl::sim::LoopDecision::kContinue;
  });
  try {
    std::ofstream resolved(fs::path(out) / "resolved.toml");
    resolved << daectl::scenario::resolved_toml(s, file);
    resolved.close();
    if (!resolved) throw std::runtime_error("cannot write '" + (fs::path(out) / "resolved.toml").string() + "'");
    const daectl::analysis::MetricSet metrics = daectl::scenario::run(s, out, monitor);
    progress.clear();
    std::cout << "daectl " << DAECTL_VERSION_STRING << ": " << file << " (model " << s.model << "), scenario loaded and validated in "
              << load_ms << " ms\n\n";
    daectl::io::MetricsTable table("controller");
    table.add_run(name, metrics);
    table.print(std::cout, 30, 16);
    std::string written;
    for (const std::string& f : before.written_files()) written += (written.empty() ? "" : ",") + f;
    std::cout << "\nwrote " << out << "/{" << written << "}\n";
    return 0;
  } catch (const daectl::harness::RunInterrupted& e) {
    progress.clear();
    std::cerr << "daectl: interrupted by " << daectl::harness::stop_signal_name() << " at t = " << e.time() << " s\n";
    before.report_incomplete("daectl", std::cerr, {"metrics.csv"});
    return 128 + daectl::harness::stop_signal();
  } catch (const daectl::sim::SimulationError& e) {
    progress.clear();
    std::cerr << "daectl: simulation failed: " << e.what() << "\n";
  } catch (const std::exception& e) {
    progress.clear();
    std::cerr << "daectl: error: " << e.what() << "\n";
  }
  before.report_incomplete("daectl", std::cerr, {"metrics.csv"});
  return 1;
}

}  // namespace

// A function-try-block: what the commands do not catch themselves (std::bad_alloc, an error of
// the command-line setup) is reported as a run-time failure, exit status 1, instead of ending
// the program in std::terminate.
int main(int argc, char** argv) try {
  CLI::App app{"daectl " DAECTL_VERSION_STRING ": runs scenario files (docs/scenarios.md)", "daectl"};
  app.set_version_flag("--version", DAECTL_VERSION_STRING);
  app.require_subcommand(1);

  std::string file;
  std::vector<std::string> sets;
  std::string out;
  bool markdown = false;

  CLI::App* run = app.add_subcommand("run", "run a scenario: writes <name>.csv, metrics.csv and resolved.toml to --out");
  run->add_option("scenario", file, "scenario file (TOML)")->required();
  run->add_option("--set", sets, "override one key, key.path=value (repeatable)")->take_all()->allow_extra_args(false);
  run->add_option("--out", out, "output directory (default out/<name>)");

  CLI::App* check = app.add_subcommand("check", "validate a scenario and print it resolved (every default filled in)");
  check->add_option("scenario", file, "scenario file (TOML)")->required();
  check->add_option("--set", sets, "override one key, key.path=value (repeatable)")->allow_extra_args(false);

  CLI::App* list = app.add_subcommand("list", "every model, controller, reference and disturbance kind with its keys");
  list->add_flag("--markdown", markdown, "as the Markdown tables of docs/scenarios.md");

#ifdef DAECTL_WITH_SWEEP
  daectl::sweep::SweepOptions sweep_options;
  std::uint64_t sweep_variant = 0;
  CLI::App* sweep = app.add_subcommand("sweep", "run every variant of a sweep spec into DIR/sweep.sqlite (docs/sweeps.md); resumes");
  sweep->add_option("spec", sweep_options.spec, "sweep spec: a scenario file with a [sweep] table")->required();
  sweep->add_option("--out", sweep_options.out, "the sweep's folder: sweep.sqlite, variants.csv, worst/");
  sweep->add_option("--threads", sweep_options.threads, "worker threads (default: the number of cores)")->check(CLI::Range(1u, 4096u));
  sweep->add_option("--set", sweep_options.sets, "override a key of the base scenario, key.path=value, or sweep.seed, sweep.samples, sweep.worst (repeatable)")
      ->allow_extra_args(false);
  sweep->add_flag("--export-csv", sweep_options.export_csv, "also write the variants table as DIR/variants.csv");
  CLI::Option* variant_option = sweep->add_option("--variant", sweep_variant, "with --resolved: the variant's index");
  sweep->add_flag("--resolved", sweep_options.resolved, "print variant K's resolved scenario (what `daectl run` reproduces it from)");
#endif

  CLI::App* tune = app.add_subcommand("tune", "tune a scenario's gains over a sweep's plants with NLopt (docs/tuning.md)");
#ifdef DAECTL_WITH_TUNE
  daectl::tune::TuneOptions tune_options;
  tune->add_option("spec", tune_options.spec, "tuning spec: a sweep spec with a [tune] table")->required();
  tune->add_option("--out", tune_options.out, "the tuning's folder: tuned.toml, tune.sqlite, history.csv, validation.csv");
  tune->add_option("--threads", tune_options.threads, "worker threads per evaluation (default: the number of cores)")->check(CLI::Range(1u, 4096u));
  tune->add_option("--set", tune_options.sets, "override a key of the base scenario, key.path=value, or sweep.seed/samples, tune.seed/budget/validation_samples (repeatable)")
      ->allow_extra_args(false);
#else
  // Registered anyway, so that the program says what is missing instead of "unknown subcommand".
  tune->allow_extras();
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (*run) return run_command(file, sets, out);
#ifdef DAECTL_WITH_SWEEP
  if (*sweep) {
    if (variant_option->count() > 0) sweep_options.variant = sweep_variant;
    return daectl::sweep::sweep_command(sweep_options);
  }
#endif
  if (*tune) {
#ifdef DAECTL_WITH_TUNE
    return daectl::tune::tune_command(tune_options);
#else
    std::cerr << "daectl: error: `daectl tune` is not built into this daectl: it needs NLopt's C++ library"
#ifndef DAECTL_WITH_SWEEP
                 " and SQLite3"
#endif
                 " when configuring (Debian: libnlopt-cxx-dev"
#ifndef DAECTL_WITH_SWEEP
                 " libsqlite3-dev"
#endif
                 "; scripts/install-deps.sh installs it), then configure again with -DDAECTL_WITH_NLOPT=ON and rebuild\n";
    return 2;
#endif
  }
  if (*check) {
    try {
      const Scenario s = daectl::scenario::load(file, sets);
      std::cout << daectl::scenario::resolved_toml(s, file);
      return 0;
    } catch (const ScenarioError& e) {
      return report(e);
    }
  }
  daectl::scenario::list(std::cout, markdown);
  return 0;
} catch (const std::exception& e) {
  std::cerr << "daectl: error: " << e.what() << "\n";
  return 1;
}
