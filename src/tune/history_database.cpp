// src/tune/history_database.hpp
#include "tune/history_database.hpp"

#include <sqlite3.h>

#include <cmath>
#include <system_error>

namespace daectl::tune {
namespace {

std::string quoted(const std::string& identifier) {
  std::string out = "\"";
  for (const char c : identifier) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

HistoryDatabase::HistoryDatabase(const std::filesystem::path& path) : path_(path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(path.string() + suffix, ec);
  if (sqlite3_open_v2(path.string().c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string why = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw sweep::DatabaseError("cannot open the database '" + path.string() + "': " + why);
  }
  // Wait for a reader's momentary lock instead of failing (sweep/database.cpp says why).
  sqlite3_busy_timeout(db_, 10'000);
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=NORMAL");
}

HistoryDatabase::~HistoryDatabase() { sqlite3_close(db_); }

void HistoryDatabase::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err != nullptr ? err : "unknown error";
    sqlite3_free(err);
    throw sweep::DatabaseError("database '" + path_.string() + "': " + why + " (in: " + sql.substr(0, 120) + ")");
  }
}

void HistoryDatabase::create(const std::string& name, const std::vector<std::string>& columns, const std::vector<std::string>& types) {
  std::string sql = "CREATE TABLE " + quoted(name) + " (";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    sql += (i ? ", " : "") + quoted(columns[i]) + " " + (i < types.size() ? types[i] : std::string("REAL"));
  }
  exec(sql + ")");
}

void HistoryDatabase::insert_row(const std::string& name, const std::vector<sweep::Cell>& row) {
  std::string sql = "INSERT INTO " + quoted(name) + " VALUES (";
  for (std::size_t i = 0; i < row.size(); ++i) sql += i ? ", ?" : "?";
  sql += ")";
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
    throw sweep::DatabaseError("database '" + path_.string() + "': " + sqlite3_errmsg(db_));
  }
  for (std::size_t i = 0; i < row.size(); ++i) {
    const int c = static_cast<int>(i + 1);
    if (const auto* v = std::get_if<std::int64_t>(&row[i])) sqlite3_bind_int64(stmt, c, *v);
    else if (const auto* d = std::get_if<double>(&row[i]); d != nullptr && !std::isnan(*d)) sqlite3_bind_double(stmt, c, *d);
    else if (const auto* s = std::get_if<std::string>(&row[i])) sqlite3_bind_text(stmt, c, s->c_str(), -1, SQLITE_TRANSIENT);
    else sqlite3_bind_null(stmt, c);
  }
  const int rc = sqlite3_step(stmt);
  sqlite3_finalize(stmt);
  if (rc != SQLITE_DONE) throw sweep::DatabaseError("database '" + path_.string() + "': " + sqlite3_errmsg(db_));
}

void HistoryDatabase::insert(const std::string& name, const std::vector<sweep::Cell>& row) {
  exec("BEGIN");
  insert_row(name, row);
  exec("COMMIT");
}

void HistoryDatabase::write(const std::string& name, const sweep::Table& table, const std::vector<std::string>& types) {
  create(name, table.columns, types);
  exec("BEGIN");
  for (const auto& row : table.rows) insert_row(name, row);
  exec("COMMIT");
}

}  // namespace daectl::tune
