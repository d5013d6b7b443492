// src/sweep/database.hpp
#include "sweep/database.hpp"

#include <sqlite3.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "daectl/version.hpp"

namespace daectl::sweep {
namespace {

std::string quote_id(const std::string& name) {
  std::string out = "\"";
  for (const char c : name) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

/// A prepared statement, finalized at scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      throw DatabaseError(std::string(sqlite3_errmsg(db)) + " (in: " + sql + ")");
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void bind(int i, std::int64_t v) { check(sqlite3_bind_int64(stmt_, i, v)); }
  void bind(int i, double v) {
    // SQLite stores a NaN as NULL anyway; say so explicitly.
    check(std::isnan(v) ? sqlite3_bind_null(stmt_, i) : sqlite3_bind_double(stmt_, i, v));
  }
  void bind(int i, const std::string& v) { check(sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT)); }
  void bind_null(int i) { check(sqlite3_bind_null(stmt_, i)); }
  /// True while a row is there.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw DatabaseError(sqlite3_errmsg(db_));
  }
  [[nodiscard]] Cell cell(int i) const {
    switch (sqlite3_column_type(stmt_, i)) {
      case SQLITE_INTEGER: return {static_cast<std::int64_t>(sqlite3_column_int64(stmt_, i))};
      case SQLITE_FLOAT: return {sqlite3_column_double(stmt_, i)};
      case SQLITE_TEXT: return {std::string(reinterpret_cast<const char*>(sqlite3_column_text(stmt_, i)))};
      default: return Cell{};
    }
  }
  [[nodiscard]] int columns() const { return sqlite3_column_count(stmt_); }
  [[nodiscard]] std::string column_name(int i) const { return sqlite3_column_name(stmt_, i); }

 private:
  void check(int rc) const {
    if (rc != SQLITE_OK) throw DatabaseError(sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

const char* status_text(VariantStatus s) { return s == VariantStatus::kOk ? "ok" : "failed"; }

/// The first line where two texts differ, as "line N: stored `a`, now `b`".
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ga = static_cast<bool>(std::getline(ia, la));
    const bool gb = static_cast<bool>(std::getline(ib, lb));
    if (!ga && !gb) return "no line differs";
    if (!ga) la = "(end)";
    if (!gb) lb = "(end)";
    if (!ga || !gb || la != lb) return "line " + std::to_string(line) + " of the resolved spec: stored `" + la + "`, now `" + lb + "`";
  }
}

}  // namespace

std::size_t Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  return columns.size();
}

Database::Database(const std::filesystem::path& path) : path_(path) {
  if (sqlite3_open_v2(path.string().c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string why = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw DatabaseError("cannot open the database '" + path.string() + "': " + why);
  }
  // A reader that opened the file first (sqlite3, a plot script, a test polling the row
  // count) holds a shared lock for a moment; switching to WAL needs the file to itself, so wait
  // for it (up to 10 s) instead of failing with "database is locked".
  sqlite3_busy_timeout(db_, 10'000);
  // WAL with synchronous=NORMAL: a committed variant survives the process being killed (only a
  // power loss may lose the last commits); once in WAL, readers never block the sweep.
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=NORMAL");
}

Database::~Database() { sqlite3_close(db_); }

void Database::fail(const std::string& what) const {
  throw DatabaseError("database '" + path_.string() + "': " + what + ": " + sqlite3_errmsg(db_));
}

void Database::exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err != nullptr ? err : "unknown error";
    sqlite3_free(err);
    throw DatabaseError("database '" + path_.string() + "': " + why + " (in: " + sql.substr(0, 120) + ")");
  }
}

void Database::prepare(const SweepSpec& spec) {
  spec_ = &spec;
  bool exists = false;
  {
    Statement q(db_, "SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'sweep'");
    exists = q.step() && std::get<std::int64_t>(q.cell(0)) > 0;
  }
  if (exists) {
    Statement q(db_, "SELECT spec, source FROM sweep");
    if (!q.step()) throw DatabaseError("database '" + path_.string() + "': the table sweep has no row");
    const std::string stored = std::get<std::string>(q.cell(0));
    const std::string source = std::get<std::string>(q.cell(1));
    if (stored != spec.resolved) {
      throw SpecMismatch("'" + path_.string() + "' holds the sweep of another spec: it was made from '" + source + "', and '" +
                         spec.source + "'" + (spec.sets.empty() ? "" : " (with this command's --set)") + " differs from it at " + first_difference(stored, spec.resolved) +
                         ". Use another --out folder, or remove the old one to start afresh");
    }
  } else {
    exec("BEGIN");
    exec("CREATE TABLE sweep (spec TEXT NOT NULL, source TEXT NOT NULL, daectl_version TEXT NOT NULL, seed INTEGER NOT NULL, "
         "samples INTEGER NOT NULL, grid_points INTEGER NOT NULL, variants INTEGER NOT NULL, ok INTEGER NOT NULL, "
         "failed INTEGER NOT NULL)");
    std::string cols = "variant INTEGER PRIMARY KEY";
    for (const VariedKey& k : spec.keys) cols += ", " + quote_id(k.path) + (k.distribution.integer ? " INTEGER" : " REAL");
    cols += ", status TEXT NOT NULL CHECK (status IN ('ok', 'failed')), message TEXT, failure_time_s REAL, wall_time_s REAL NOT NULL";
    exec("CREATE TABLE variants (" + cols + ")");
    Statement ins(db_, "INSERT INTO sweep VALUES (?, ?, ?, ?, ?, ?, ?, 0, 0)");
    ins.bind(1, spec.resolved);
    ins.bind(2, spec.source);
    ins.bind(3, std::string(DAECTL_VERSION_STRING));
    // The seed is stored as the int64 of its bits (TOML integers are at most 2^63 - 1 anyway).
    ins.bind(4, static_cast<std::int64_t>(spec.seed));
    ins.bind(5, static_cast<std::int64_t>(spec.samples));
    ins.bind(6, static_cast<std::int64_t>(spec.grid_points));
    ins.bind(7, static_cast<std::int64_t>(spec.variants));
    ins.step();
    exec("COMMIT");
  }
  columns_.clear();
  Statement info(db_, "SELECT name FROM pragma_table_info('variants')");
  while (info.step()) columns_.insert(std::get<std::string>(info.cell(0)));
}

std::set<std::uint64_t> Database::recorded() const {
  std::set<std::uint64_t> out;
  Statement q(db_, "SELECT variant FROM variants");
  while (q.step()) out.insert(static_cast<std::uint64_t>(std::get<std::int64_t>(q.cell(0))));
  return out;
}

void Database::record(const VariantOutcome& r, const std::vector<ParamValue>& parameters) {
  if (spec_ == nullptr) throw std::logic_error("Database::record before prepare");
  exec("BEGIN IMMEDIATE");
  try {
    std::vector<const analysis::Metric*> metrics;
    if (r.status == VariantStatus::kOk) {
      for (const analysis::Metric& m : r.metrics) {
        if (!columns_.contains(m.name)) {
          exec("ALTER TABLE variants ADD COLUMN " + quote_id(m.name) + (m.kind == analysis::MetricKind::kCount ? " INTEGER" : " REAL"));
          columns_.insert(m.name);
        }
        metrics.push_back(&m);
      }
    }
    std::string names = "variant", marks = "?";
    for (const VariedKey& k : spec_->keys) names += ", " + quote_id(k.path), marks += ", ?";
    names += ", status, message, failure_time_s, wall_time_s";
    marks += ", ?, ?, ?, ?";
    for (const analysis::Metric* m : metrics) names += ", " + quote_id(m->name), marks += ", ?";
    Statement ins(db_, "INSERT INTO variants (" + names + ") VALUES (" + marks + ")");
    int i = 1;
    ins.bind(i++, static_cast<std::int64_t>(r.index));
    for (const ParamValue& p : parameters) {
      if (const auto* v = std::get_if<std::int64_t>(&p)) ins.bind(i++, *v);
      else ins.bind(i++, std::get<double>(p));
    }
    ins.bind(i++, std::string(status_text(r.status)));
    if (r.status == VariantStatus::kOk) ins.bind_null(i++);
    else ins.bind(i++, r.message);
    ins.bind(i++, r.failure_time);
    ins.bind(i++, r.wall_time);
    for (const analysis::Metric* m : metrics) {
      // A count is exact in a double up to 2^53.
      if (m->kind == analysis::MetricKind::kCount && std::isfinite(m->value)) ins.bind(i++, static_cast<std::int64_t>(m->value));
      else ins.bind(i++, m->value);
    }
    ins.step();
    exec(r.status == VariantStatus::kOk ? "UPDATE sweep SET ok = ok + 1" : "UPDATE sweep SET failed = failed + 1");
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::pair<std::uint64_t, std::uint64_t> Database::counts() const {
  Statement q(db_, "SELECT ok, failed FROM sweep");
  if (!q.step()) fail("the table sweep has no row");
  return {static_cast<std::uint64_t>(std::get<std::int64_t>(q.cell(0))), static_cast<std::uint64_t>(std::get<std::int64_t>(q.cell(1)))};
}

Table Database::variants() const {
  Table t;
  Statement q(db_, "SELECT * FROM variants ORDER BY variant");
  for (int c = 0; c < q.columns(); ++c) t.columns.push_back(q.column_name(c));
  while (q.step()) {
    std::vector<Cell> row;
    row.reserve(t.columns.size());
    for (int c = 0; c < q.columns(); ++c) row.push_back(q.cell(c));
    t.rows.push_back(std::move(row));
  }
  return t;
}

void write_csv(const Table& table, const std::filesystem::path& path) {
  auto field = [](const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string out = "\"";
    for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
  };
  const std::filesystem::path partial = path.string() + ".partial";
  std::ofstream out(partial, std::ios::binary | std::ios::trunc);
  for (std::size_t c = 0; c < table.columns.size(); ++c) out << (c ? "," : "") << field(table.columns[c]);
  out << "\n";
  char buf[40];
  for (const std::vector<Cell>& row : table.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c) out << ",";
      if (const auto* i = std::get_if<std::int64_t>(&row[c])) {
        out << *i;
      } else if (const auto* d = std::get_if<double>(&row[c])) {
        std::snprintf(buf, sizeof buf, "%.17g", *d);
        out << buf;
      } else if (const auto* s = std::get_if<std::string>(&row[c])) {
        out << field(*s);
      }
    }
    out << "\n";
  }
  out.close();
  if (!out) throw DatabaseError("cannot write '" + partial.string() + "'");
  std::filesystem::rename(partial, path);
}

}  // namespace daectl::sweep
