#pragma once
// The results of one sweep in one SQLite database, DIR/sweep.sqlite (docs/sweeps.md,
// "Database"): table `sweep` (one row: the resolved spec, the library version, the seed and the
// counts) and table `variants` (one row per finished variant: its index, every varied key as its
// own column, status, failure message and time, wall time, every metric as its own column).
// Each recorded variant is one transaction, so a killed sweep loses only the variants in flight.
// One thread writes (the sweep's main thread); SQLite's C API only in database.cpp.

#include <cstdint>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "sweep/engine.hpp"
#include "sweep/spec.hpp"

struct sqlite3;

namespace daectl::sweep {

/// A database that cannot be opened, read or written (the message names the file and SQLite's reason).
class DatabaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The database holds another spec's sweep (the message names both sources and the first
/// differing line).
class SpecMismatch : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A cell read back: NULL (also a NaN metric), an integer, a real or a text.
using Cell = std::variant<std::monostate, std::int64_t, double, std::string>;

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
  /// The index of `name` in `columns`, or columns.size().
  [[nodiscard]] std::size_t column(const std::string& name) const;
};

class Database {
 public:
  /// Opens (creating if needed) `path`.
  explicit Database(const std::filesystem::path& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  /// A new database: creates both tables for `spec`. An existing one: checks that it holds the
  /// sweep of the same resolved spec (else SpecMismatch).
  void prepare(const SweepSpec& spec);

  /// The indices of the variants already recorded.
  [[nodiscard]] std::set<std::uint64_t> recorded() const;

  /// One finished variant (ok or failed) with its parameters, in one transaction; a metric not
  /// yet a column becomes one (REAL, or INTEGER for a count).
  void record(const VariantOutcome& r, const std::vector<ParamValue>& parameters);

  /// The ok and failed counts of the `sweep` row.
  [[nodiscard]] std::pair<std::uint64_t, std::uint64_t> counts() const;

  /// The whole `variants` table ordered by index.
  [[nodiscard]] Table variants() const;

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  void exec(const std::string& sql) const;
  [[noreturn]] void fail(const std::string& what) const;

  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
  const SweepSpec* spec_ = nullptr;
  std::set<std::string> columns_;
};

/// `table` as CSV (RFC 4180 quoting; reals with 17 significant digits, NULL as an empty field).
void write_csv(const Table& table, const std::filesystem::path& path);

}  // namespace daectl::sweep
