#pragma once
// Error handling shared by the Delta example programs: exit 0 on success, 1 on a run-time
// failure (unwritable output, unreachable pose, controller or integrator failure), 2 on a
// command-line mistake (OptionParser).

#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include "common/delta_scenario.hpp"

namespace daectl::examples {

/// Runs `body()`; reports any exception with the CSV files left incomplete in `out`.
template <class Body>
int run_reporting_errors(const std::string& program, const std::string& out, Body&& body) {
  try {
    body();
    return 0;
  } catch (const sim::SimulationError& e) {
    std::cerr << program << ": simulation failed: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
  }
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(out, ec)) {
    if (entry.path().extension() == ".partial") {
      std::cerr << program << ": incomplete output left in " << entry.path().string() << "\n";
    }
  }
  return 1;
}

}  // namespace daectl::examples
