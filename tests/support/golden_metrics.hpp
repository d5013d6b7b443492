#pragma once
/// Compares the metrics of a run (analysis::MetricSet) with one row of a stored metrics CSV
/// (tests/data/*_metrics.csv, the schema of io::MetricsTable) within per-metric tolerances:
/// the in-process counterpart of tests/tools/compare_csv for tests that call library code.
///
///     GoldenTolerances tol;
///     tol.default_tolerance = {1e-4, 1e-12};
///     tol.per_metric["settling_time_s"] = {0.0, 0.0021};
///     tol.at_most.insert("ida_steps");   // a work counter: fewer is never a regression
///     tol.ignored.insert("wall_us_per_sample");
///     EXPECT_TRUE(matches_golden(metrics, golden_row(path, "controller", "backstepping"), tol));
///
/// A value passes if |actual - stored| <= atol + rtol |stored| (NaN equals NaN); an at-most
/// metric passes if actual <= stored + atol + rtol |stored|. The run must report exactly the
/// stored metrics, in the stored order.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "daectl/analysis/metric_set.hpp"

namespace daectl::testing {

struct Tolerance {
  double rtol = 0.0;
  double atol = 0.0;
};

struct GoldenTolerances {
  Tolerance default_tolerance{};
  std::map<std::string, Tolerance> per_metric;
  std::set<std::string> at_most;
  std::set<std::string> ignored;
};

/// The stored metrics of the run `run` (its cell in the first column, headed `name_column`).
/// Fails the test (and returns an empty list) when the file, the column or the row is missing.
inline std::vector<std::pair<std::string, double>> golden_row(const std::string& path, const std::string& name_column,
                                                              const std::string& run) {
  std::ifstream in(path);
  std::vector<std::pair<std::string, double>> out;
  if (!in) {
    ADD_FAILURE() << "cannot open " << path;
    return out;
  }
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    return cells;
  };
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split(line);
  if (header.empty() || header.front() != name_column) {
    ADD_FAILURE() << path << ": the first column is not '" << name_column << "'";
    return out;
  }
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    if (cells.empty() || cells.front() != run) continue;
    if (cells.size() != header.size()) {
      ADD_FAILURE() << path << ": the row of '" << run << "' has " << cells.size() << " cells for " << header.size()
                    << " columns";
      return out;
    }
    for (std::size_t j = 1; j < cells.size(); ++j) out.emplace_back(header[j], std::strtod(cells[j].c_str(), nullptr));
    return out;
  }
  ADD_FAILURE() << path << ": no row for '" << run << "'";
  return out;
}

inline ::testing::AssertionResult matches_golden(const analysis::MetricSet& actual,
                                                 const std::vector<std::pair<std::string, double>>& stored,
                                                 const GoldenTolerances& tol) {
  std::vector<std::string> stored_names;
  for (const auto& [name, value] : stored) stored_names.push_back(name);
  if (actual.names() != stored_names) {
    auto list = [](const std::vector<std::string>& names) {
      std::string s;
      for (const std::string& n : names) s += (s.empty() ? "" : ",") + n;
      return s;
    };
    return ::testing::AssertionFailure() << "the run reports the metrics\n  " << list(actual.names())
                                         << "\nbut the stored row has\n  " << list(stored_names);
  }
  std::ostringstream failures;
  for (std::size_t i = 0; i < stored.size(); ++i) {
    const auto& [name, expected] = stored[i];
    if (tol.ignored.count(name)) continue;
    const double got = actual[i].value;
    const auto it = tol.per_metric.find(name);
    const Tolerance t = it != tol.per_metric.end() ? it->second : tol.default_tolerance;
    const double bound = t.atol + t.rtol * std::abs(expected);
    const bool ok = (std::isnan(expected) && std::isnan(got)) ||
                    (tol.at_most.count(name) ? got <= expected + bound : std::abs(got - expected) <= bound);
    if (!ok) {
      failures.precision(17);
      failures << "  " << name << ": " << got << (tol.at_most.count(name) ? " > " : " vs stored ") << expected
               << " (allowed " << bound << ")\n";
    }
  }
  if (failures.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "metrics outside their tolerance:\n" << failures.str();
}

}  // namespace daectl::testing
