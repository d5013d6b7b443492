#pragma once
/// \file
/// The columns of a per-sample CSV, each declared once as (name, accessor), so that the header
/// and every row come from the same list and cannot drift apart (docs/design.md P8).
///
///     io::SampleSchema<Sample> schema;
///     schema.add("t_s", [](const Sample& s) { return s.t; })
///           .add_indexed("theta", 3, "_rad", [](const Sample& s, int i) { return s.q(i); });
///     io::SampleCsvWriter<Sample> csv(path, schema);   // header: t_s,theta1_rad,theta2_rad,theta3_rad
///     csv.write(sample);                                // one row, in the same order
///     csv.commit();
///
/// Names follow the programs' vocabulary (docs/examples.md): snake_case, then the unit suffix
/// (`_s`, `_m`, `_rad`, `_m_per_s`, `_rad_per_s`, `_N`, `_Nm`, ...). A name that is empty,
/// repeated or holds a CSV separator is refused with std::invalid_argument at `add`. Writing a
/// row does not allocate (the row buffer is allocated once).

#include <cstddef>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "daectl/io/csv_writer.hpp"

namespace daectl::io {

template <class Record>
class SampleSchema {
 public:
  using Read = std::function<double(const Record&)>;
  using ReadEntry = std::function<double(const Record&, int)>;

  /// One column `name` with the value `read(record)`.
  SampleSchema& add(std::string name, Read read) {
    check_name(name);
    if (!read) throw std::invalid_argument("SampleSchema: column '" + name + "' has no accessor");
    columns_.push_back({std::move(name), std::move(read)});
    return *this;
  }

  /// `count` columns `<stem>1<unit>` … `<stem><count><unit>` (1-based, as in θ1..θ3), entry i
  /// (0-based) read by `read(record, i)`.
  SampleSchema& add_indexed(std::string_view stem, int count, std::string_view unit, ReadEntry read) {
    if (count < 1) {
      throw std::invalid_argument("SampleSchema: '" + std::string(stem) + "' needs at least one column, got " +
                                  std::to_string(count));
    }
    if (!read) throw std::invalid_argument("SampleSchema: columns '" + std::string(stem) + "' have no accessor");
    for (int i = 0; i < count; ++i) {
      add(std::string(stem) + std::to_string(i + 1) + std::string(unit),
          [read, i](const Record& r) { return read(r, i); });
    }
    return *this;
  }

  [[nodiscard]] std::size_t size() const noexcept { return columns_.size(); }

  [[nodiscard]] std::vector<std::string> names() const {
    std::vector<std::string> out;
    out.reserve(columns_.size());
    for (const Column& c : columns_) out.push_back(c.name);
    return out;
  }

  /// The values of one record, in column order; `row.size()` must be `size()`.
  void fill(const Record& record, std::span<double> row) const {
    if (row.size() != columns_.size()) {
      throw std::invalid_argument("SampleSchema::fill: a row of " + std::to_string(row.size()) + " values for " +
                                  std::to_string(columns_.size()) + " columns");
    }
    for (std::size_t i = 0; i < columns_.size(); ++i) row[i] = columns_[i].read(record);
  }

 private:
  struct Column {
    std::string name;
    Read read;
  };

  void check_name(const std::string& name) const {
    if (name.empty() || name.find_first_of(",\"\n\r") != std::string::npos) {
      throw std::invalid_argument("SampleSchema: column name '" + name + "' is empty or holds a CSV separator");
    }
    for (const Column& c : columns_) {
      if (c.name == name) throw std::invalid_argument("SampleSchema: column '" + name + "' is declared twice");
    }
  }

  std::vector<Column> columns_;
};

/// A CSV file whose header and rows come from one `SampleSchema` (complete or left as
/// `.partial`, as `CsvWriter`).
template <class Record>
class SampleCsvWriter {
 public:
  SampleCsvWriter(std::string path, SampleSchema<Record> schema)
      : schema_(std::move(schema)), file_(std::move(path), schema_.names()), row_(schema_.size()) {}

  void write(const Record& record) {
    schema_.fill(record, row_);
    file_.write_row(row_);
  }
  void commit() { file_.commit(); }

  [[nodiscard]] const SampleSchema<Record>& schema() const noexcept { return schema_; }
  [[nodiscard]] const CsvWriter& file() const noexcept { return file_; }

 private:
  SampleSchema<Record> schema_;
  CsvWriter file_;
  std::vector<double> row_;
};

}  // namespace daectl::io
