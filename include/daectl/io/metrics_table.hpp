#pragma once
/// \file
/// A table of the metrics of several runs (analysis::MetricSet, one per run): printed with one
/// row per metric and one column per run, and written as a CSV with one row per run — a name
/// column (e.g. `controller` or `variant`: the run's name), then the metrics in the runs'
/// order. That is the schema `scripts/plot.py` draws as bar charts (docs/examples.md, "Metrics").
///
///     io::MetricsTable table("controller");
///     table.add_run("backstepping", metrics_of_run_1);
///     table.add_run("dsc_smc", metrics_of_run_2);      // the same metric names, in the same order
///     table.print(std::cout, 30, 16);
///     table.write_csv("out/delta_compare_metrics.csv");
///
/// Reals are printed with 4 significant digits and written with `%.17g`; counts
/// (`MetricKind::kCount`) as integers. The CSV goes to `<path>.partial` and is renamed to
/// `<path>` only when complete, as io::CsvWriter does.

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "daectl/analysis/metric_set.hpp"

namespace daectl::io {

class MetricsTable {
 public:
  /// `name_column`: the CSV header of the runs' names (a metric name's rules apply).
  explicit MetricsTable(std::string name_column) : name_column_(std::move(name_column)) {
    if (!analysis::is_metric_name(name_column_)) {
      throw std::invalid_argument("MetricsTable: '" + name_column_ + "' is not a column name");
    }
  }

  /// One run: its name (a column head of the printed table, the first cell of its CSV row) and
  /// its metrics. Every run must report the same metrics in the same order as the first.
  void add_run(std::string name, analysis::MetricSet metrics) {
    if (name.empty() || name.find_first_of(",\"\n\r") != std::string::npos) {
      throw std::invalid_argument("MetricsTable: run name '" + name + "' is empty or holds a CSV separator");
    }
    if (!runs_.empty()) {
      const analysis::MetricSet& first = runs_.front().metrics;
      if (metrics.names() != first.names()) {
        throw std::invalid_argument("MetricsTable: run '" + name + "' reports " + describe(metrics) + ", run '" +
                                    runs_.front().name + "' reports " + describe(first));
      }
    }
    runs_.push_back({std::move(name), std::move(metrics)});
  }

  [[nodiscard]] std::size_t runs() const noexcept { return runs_.size(); }

  /// Metric names left-aligned in `name_width`, each run right-aligned in `column_width`.
  void print(std::ostream& os, int name_width, int column_width) const {
    os << std::left << std::setw(name_width) << "metric";
    for (const Run& r : runs_) os << std::right << std::setw(column_width) << r.name;
    os << "\n";
    if (runs_.empty()) return;
    for (std::size_t i = 0; i < runs_.front().metrics.size(); ++i) {
      os << std::left << std::setw(name_width) << runs_.front().metrics[i].name;
      for (const Run& r : runs_) os << std::right << std::setw(column_width) << format(r.metrics[i], 4);
      os << "\n";
    }
  }

  /// The CSV text: the header, then one row per run.
  [[nodiscard]] std::string csv_text() const {
    std::string text = name_column_;
    if (!runs_.empty()) {
      for (const analysis::Metric& m : runs_.front().metrics) {
        text += ',';
        text += m.name;
      }
    }
    text += '\n';
    for (const Run& r : runs_) {
      text += r.name;
      for (const analysis::Metric& m : r.metrics) {
        text += ',';
        text += format(m, 17);
      }
      text += '\n';
    }
    return text;
  }

  /// Writes `csv_text()` to `<path>.partial` and renames it to `<path>`; throws
  /// std::runtime_error naming the file and the system's reason on failure.
  void write_csv(const std::string& path) const {
    const std::string partial = path + ".partial";
    std::FILE* f = std::fopen(partial.c_str(), "w");
    if (f == nullptr) throw std::runtime_error("cannot open '" + partial + "' for writing: " + std::strerror(errno));
    const std::string text = csv_text();
    const bool write_failed = std::fputs(text.c_str(), f) < 0 || std::fflush(f) != 0;
    const int saved_errno = errno;
    const bool close_failed = std::fclose(f) != 0;
    if (write_failed || close_failed) {
      throw std::runtime_error("writing '" + partial + "' failed: " + std::strerror(write_failed ? saved_errno : errno));
    }
    if (std::rename(partial.c_str(), path.c_str()) != 0) {
      throw std::runtime_error("cannot rename '" + partial + "' to '" + path + "': " + std::strerror(errno));
    }
  }

  /// A count as an integer (a non-integral or non-finite count is printed as a real, never
  /// hidden); a real with `digits` significant digits (17: `%.17g`, round-trip exact).
  [[nodiscard]] static std::string format(const analysis::Metric& m, int digits) {
    const double v = m.value;
    if (m.kind == analysis::MetricKind::kCount && std::isfinite(v) && v == std::round(v) && std::abs(v) < 9e15) {
      return std::to_string(static_cast<long long>(v));
    }
    if (digits >= 17) {
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "%.17g", v);
      return buffer;
    }
    std::ostringstream cell;
    cell << std::setprecision(digits) << v;
    return cell.str();
  }

 private:
  struct Run {
    std::string name;
    analysis::MetricSet metrics;
  };

  static std::string describe(const analysis::MetricSet& metrics) {
    std::string out = std::to_string(metrics.size()) + " metrics (";
    for (std::size_t i = 0; i < metrics.size(); ++i) out += (i ? ", " : "") + metrics[i].name;
    return out + ")";
  }

  std::string name_column_;
  std::vector<Run> runs_;
};

}  // namespace daectl::io
