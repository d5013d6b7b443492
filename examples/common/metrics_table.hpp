#pragma once
/// \file
/// The metrics table of the example programs: one row per metric, one column per run, printed
/// to a stream and written as a CSV with one row per run (an index column, then the metrics),
/// the schema `scripts/plot.py` plots as bar charts.

#include <iomanip>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "daectl/io/csv_writer.hpp"

namespace daectl::examples {

class MetricsTable {
 public:
  explicit MetricsTable(std::vector<std::string> metric_names) : names_(std::move(metric_names)) {}

  /// One run: its name (the table's column head), its index in the CSV, its metric values.
  void add_run(std::string name, double index, std::vector<double> values) {
    if (values.size() != names_.size()) {
      throw std::logic_error("MetricsTable::add_run: " + std::to_string(values.size()) + " values for " +
                             std::to_string(names_.size()) + " metrics");
    }
    runs_.push_back({std::move(name), index, std::move(values)});
  }

  /// Metric names left-aligned in `name_width`, each run right-aligned in `column_width`, 4 digits.
  void print(std::ostream& os, int name_width, int column_width) const {
    os << std::left << std::setw(name_width) << "metric";
    for (const Run& r : runs_) os << std::right << std::setw(column_width) << r.name;
    os << "\n";
    for (std::size_t i = 0; i < names_.size(); ++i) {
      os << std::left << std::setw(name_width) << names_[i];
      for (const Run& r : runs_) {
        std::ostringstream cell;
        cell << std::setprecision(4) << r.values[i];
        os << std::right << std::setw(column_width) << cell.str();
      }
      os << "\n";
    }
  }

  /// CSV: `index_column` (each run's index), then the metrics; complete or left as .partial.
  void write_csv(const std::string& path, const std::string& index_column) const {
    std::vector<std::string> columns = names_;
    columns.insert(columns.begin(), index_column);
    io::CsvWriter csv(path, columns);
    for (const Run& r : runs_) {
      std::vector<double> row = r.values;
      row.insert(row.begin(), r.index);
      csv.write_row(row);
    }
    csv.commit();
  }

 private:
  struct Run {
    std::string name;
    double index;
    std::vector<double> values;
  };
  std::vector<std::string> names_;
  std::vector<Run> runs_;
};

}  // namespace daectl::examples
