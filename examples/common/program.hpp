#pragma once
// What every example program shares: the output directory check and the error reporting
// (exit 0 on success, 1 on a run-time failure with the CSV files left incomplete named;
// command-line mistakes exit 2 in OptionParser).

#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include "daectl/sim/closed_loop.hpp"
#include "harness/output_files.hpp"
#include "harness/run_settings.hpp"
#include "harness/stop_signal.hpp"

namespace daectl::examples {

/// Creates the output directory; prints the reason and returns false when it cannot.
inline bool prepare_output_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::cerr << "error: cannot create output directory '" << dir << "': " << ec.message() << "\n";
    return false;
  }
  const std::filesystem::path probe = std::filesystem::path(dir) / ".daectl_write_probe";
  std::FILE* f = std::fopen(probe.string().c_str(), "w");
  if (f == nullptr) {
    std::cerr << "error: output directory '" << dir << "' is not writable\n";
    return false;
  }
  std::fclose(f);
  std::filesystem::remove(probe, ec);
  return true;
}

/// Runs `body()`; reports any exception with the CSV files it left incomplete in `out` (and
/// renames an earlier run's complete file beside one of them to `<file>.previous`).
/// SIGINT and SIGTERM stop the run at the next sample (the runs pass `harness::stop_on_signal()`
/// to the harness): exit 128 + the signal, the CSV left `.partial`.
template <class Body>
int run_reporting_errors(const std::string& program, const std::string& out, Body&& body) {
  const harness::OutputDirectorySnapshot before(out);
  harness::install_stop_handlers();
  try {
    body();
    return 0;
  } catch (const harness::RunInterrupted& e) {
    std::cerr << program << ": interrupted by " << harness::stop_signal_name() << " at t = " << e.time() << " s\n";
    before.report_incomplete(program, std::cerr);
    return 128 + harness::stop_signal();
  } catch (const sim::SimulationError& e) {
    std::cerr << program << ": simulation failed: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
  }
  before.report_incomplete(program, std::cerr);
  return 1;
}

}  // namespace daectl::examples
