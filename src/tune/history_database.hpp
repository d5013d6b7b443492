#pragma once
// The record of one tuning in SQLite, DIR/tune.sqlite (docs/tuning.md, "Outputs"): tables made
// from column names and written row by row, each row its own transaction, so that a killed
// tuning keeps every evaluation it finished. Rows are sweep::Cell values (NULL, integer, real,
// text), the same as the sweep database's, so sweep::write_csv writes any of them as CSV.
// SQLite's C API only in history_database.cpp.

#include <filesystem>
#include <string>
#include <vector>

#include "sweep/database.hpp"

struct sqlite3;

namespace daectl::tune {

class HistoryDatabase {
 public:
  /// Creates `path` afresh (an older file of that name is replaced).
  explicit HistoryDatabase(const std::filesystem::path& path);
  ~HistoryDatabase();
  HistoryDatabase(const HistoryDatabase&) = delete;
  HistoryDatabase& operator=(const HistoryDatabase&) = delete;

  /// CREATE TABLE `name` with `columns` (types from `types`: "INTEGER", "REAL", "TEXT").
  void create(const std::string& name, const std::vector<std::string>& columns, const std::vector<std::string>& types);
  /// One row of `name`, in its own transaction (NaN stored as NULL).
  void insert(const std::string& name, const std::vector<sweep::Cell>& row);
  /// A whole table (created, then every row in one transaction).
  void write(const std::string& name, const sweep::Table& table, const std::vector<std::string>& types);

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  void exec(const std::string& sql);
  void insert_row(const std::string& name, const std::vector<sweep::Cell>& row);
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

}  // namespace daectl::tune
