// src/sweep/sweep_command.hpp
#include "sweep/sweep_command.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "daectl/sim/closed_loop.hpp"
#include "harness/stop_signal.hpp"
#include "scenario/scenario.hpp"
#include "sweep/database.hpp"
#include "sweep/engine.hpp"
#include "sweep/progress.hpp"
#include "sweep/spec.hpp"
#include "sweep/summary.hpp"
#include "sweep/variant_run.hpp"
#ifdef DAECTL_WITH_MPI
#include "sweep/mpi_pool.hpp"
#endif

namespace daectl::sweep {

double quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return std::nan("");
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// sweep/variant_run.hpp
VariantOutcome evaluate_variant(const SweepSpec& spec, std::uint64_t k, const std::filesystem::path& dir, const StopFlag& stop,
                                bool keep_trajectory) {
  VariantOutcome r;
  r.index = k;
  scenario::Scenario s;
  try {
    s = keep_trajectory ? spec.variant(k) : spec.variant(k, {"output.every=2147483647"});
  } catch (const scenario::ScenarioError& e) {
    r.status = VariantStatus::kFailed;
    r.message = "invalid variant:";
    for (const std::string& p : e.problems()) r.message += " " + p + ";";
    r.message.pop_back();
    return r;
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create '" + dir.string() + "': " + ec.message());
  if (keep_trajectory) {
    std::ofstream os(dir / "resolved.toml");
    os << scenario::resolved_toml(s, spec.source + ", variant " + std::to_string(k) + " of its sweep");
  }
  const harness::RunMonitor monitor =
      harness::stop_on_signal([&stop](double) { return stop.load() ? sim::LoopDecision::kStop : sim::LoopDecision::kContinue; });
  try {
    r.metrics = scenario::run(s, dir, monitor);
  } catch (const harness::RunInterrupted& e) {
    r.status = VariantStatus::kInterrupted;
    r.failure_time = e.time();
  } catch (const sim::SimulationError& e) {
    r.status = VariantStatus::kFailed;
    r.message = e.what();
    r.failure_time = e.time();
  } catch (const std::exception& e) {
    r.status = VariantStatus::kFailed;
    r.message = e.what();
  }
  return r;
}

/// 4 significant digits; a whole number below 10^9 (a count, a median of counts) in full.
namespace {

namespace fs = std::filesystem;

constexpr const char* kProgram = "daectl";

int report(const scenario::ScenarioError& e) {
  for (const std::string& p : e.problems()) std::cerr << kProgram << ": error: " << p << "\n";
  std::cerr << kProgram << ": nothing was run\n";
  return 2;
}

/// An exclusive flock on DIR/sweep.lock for the life of the sweep; the kernel releases it when the
/// process ends in any way (SIGKILL included), so a stale lock file never blocks a resume.
class DirectoryLock {
 public:
  explicit DirectoryLock(const fs::path& file) : file_(file) {
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      error_ = "cannot open '" + file.string() + "': " + std::strerror(errno);
      return;
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      char pid[32] = {0};
      const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
      std::string holder = n > 0 ? std::string(pid, static_cast<std::size_t>(n)) : std::string();
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
      error_ = err == EWOULDBLOCK ? "another sweep is writing '" + file.parent_path().string() + "'" +
                                        (holder.empty() ? "" : " (process " + holder + " holds '" + file.string() + "')") +
                                        ": wait for it to end, or give another --out folder"
                                  : "cannot lock '" + file.string() + "': " + std::strerror(err);
      ::close(fd_);
      fd_ = -1;
      return;
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd_, 0) == 0) {
      [[maybe_unused]] const ssize_t w = ::pwrite(fd_, pid.data(), pid.size(), 0);
    }
  }
  ~DirectoryLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  [[nodiscard]] bool held() const noexcept { return fd_ >= 0; }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }

 private:
  fs::path file_;
  int fd_ = -1;
  std::string error_;
};

/// "1 thread", "2 threads"
std::string count_of(std::uint64_t n, const std::string& what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string short_number(double v) {
  char buf[32];
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e9) std::snprintf(buf, sizeof buf, "%.0f", v);
  else std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string cell_text(const Cell& c) {
  if (const auto* i = std::get_if<std::int64_t>(&c)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&c)) return short_number(*d);
  if (const auto* s = std::get_if<std::string>(&c)) return *s;
  return "NULL";
}

double cell_value(const Cell& c) {
  if (const auto* i = std::get_if<std::int64_t>(&c)) return static_cast<double>(*i);
  if (const auto* d = std::get_if<double>(&c)) return *d;
  return std::nan("");
}

/// "plant.mismatch=0.1834, disturbance.white_noise.seed=4411"
std::string parameters_text(const SweepSpec& spec, const Table& t, const std::vector<Cell>& row) {
  std::string out;
  for (const VariedKey& k : spec.keys) out += (out.empty() ? "" : ", ") + k.path + "=" + cell_text(row[t.column(k.path)]);
  return out;
}

/// The metric columns: everything after the fixed columns.
std::vector<std::string> metric_columns(const Table& t) {
  const std::size_t first = t.column("wall_time_s") + 1;
  return first <= t.columns.size() ? std::vector<std::string>(t.columns.begin() + static_cast<std::ptrdiff_t>(first), t.columns.end())
                                   : std::vector<std::string>{};
}

/// The ok rows with a value of `metric`, worst (largest) first, the lower index first on ties.
std::vector<std::size_t> ranked(const Table& t, const std::string& metric) {
  const std::size_t c = t.column(metric), st = t.column("status");
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (std::get<std::string>(t.rows[r][st]) == "ok" && !std::isnan(cell_value(t.rows[r][c]))) rows.push_back(r);
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [&](std::size_t a, std::size_t b) { return cell_value(t.rows[a][c]) > cell_value(t.rows[b][c]); });
  return rows;
}

void print_summary(const SweepSpec& spec, const Table& t, std::ostream& os) {
  const std::size_t st = t.column("status"), msg = t.column("message"), ft = t.column("failure_time_s");
  std::size_t ok = 0;
  std::vector<std::size_t> failed;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (std::get<std::string>(t.rows[r][st]) == "ok") ++ok;
    else failed.push_back(r);
  }
  os << "\n" << t.rows.size() << " of " << spec.variants << " variants recorded: " << ok << " ok, " << failed.size() << " failed\n";
  const std::vector<std::string> metrics = metric_columns(t);
  if (!metrics.empty() && ok > 0) {
    std::size_t width = 6;
    for (const std::string& m : metrics) width = std::max(width, m.size());
    char line[512];
    std::snprintf(line, sizeof line, "\n%-*s %6s %4s %11s %11s %11s %11s  %s\n", static_cast<int>(width), "metric", "n", "NaN", "min",
                  "median", "p95", "max", "worst variant (the largest value)");
    os << line;
    for (const std::string& m : metrics) {
      const std::vector<std::size_t> order = ranked(t, m);
      std::vector<double> v;
      v.reserve(order.size());
      for (const std::size_t r : order) v.push_back(cell_value(t.rows[r][t.column(m)]));
      std::sort(v.begin(), v.end());
      const std::string worst =
          order.empty() ? "-"
                        : std::to_string(std::get<std::int64_t>(t.rows[order.front()][0])) + ": " + parameters_text(spec, t, t.rows[order.front()]);
      std::snprintf(line, sizeof line, "%-*s %6zu %4zu %11s %11s %11s %11s  ", static_cast<int>(width), m.c_str(), v.size(),
                    ok - v.size(), short_number(quantile(v, 0.0)).c_str(), short_number(quantile(v, 0.5)).c_str(),
                    short_number(quantile(v, 0.95)).c_str(), short_number(quantile(v, 1.0)).c_str());
      os << line << worst << "\n";
    }
  }
  if (!failed.empty()) {
    os << "\nfailed variants:\n";
    for (std::size_t i = 0; i < failed.size() && i < 10; ++i) {
      const auto& row = t.rows[failed[i]];
      os << "  " << std::get<std::int64_t>(row[0]) << " (" << parameters_text(spec, t, row) << ")";
      if (!std::holds_alternative<std::monostate>(row[ft])) os << " at t = " << cell_text(row[ft]) << " s";
      os << ": " << cell_text(row[msg]) << "\n";
    }
    if (failed.size() > 10) os << "  ... and " << failed.size() - 10 << " more (the table variants, status = 'failed')\n";
  }
}

/// Re-runs the worst `spec.worst` variants of each of spec.worst_metrics into DIR/worst/variant_<k>/
/// (their CSV, metrics.csv and resolved.toml) and lists them in DIR/worst/worst.csv. A rerun is
/// the same deterministic run: a metric that differs from the database (wall times aside) is an
/// error. Returns the exit status (0, 1: a rerun failed or differs, 2: an unknown metric, 128+s).
int rerun_worst(const SweepSpec& spec, const Table& t, const fs::path& out, unsigned threads, StopFlag& stop) {
  const std::vector<std::string> metrics = metric_columns(t);
  int status = 0;
  std::vector<std::tuple<std::string, std::size_t, std::size_t>> picks;  // metric, rank, row
  std::set<std::uint64_t> indices;
  std::map<std::uint64_t, std::size_t> row_of;
  for (const std::string& m : spec.worst_metrics) {
    if (std::find(metrics.begin(), metrics.end(), m) == metrics.end()) {
      std::cerr << kProgram << ": error: " << spec.source << ": sweep.worst_metrics: no metric named '" << m
                << "' in this sweep (its metrics: " << join(metrics, ", ") << ")\n";
      status = 2;
      continue;
    }
    const std::vector<std::size_t> order = ranked(t, m);
    for (std::size_t i = 0; i < order.size() && i < spec.worst; ++i) {
      const auto k = static_cast<std::uint64_t>(std::get<std::int64_t>(t.rows[order[i]][0]));
      picks.emplace_back(m, i + 1, order[i]);
      indices.insert(k);
      row_of[k] = order[i];
    }
  }
  const fs::path dir = out / "worst";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) {
    std::cerr << kProgram << ": error: cannot create '" << dir.string() << "': " << ec.message() << "\n";
    return 1;
  }
  const std::vector<std::uint64_t> todo(indices.begin(), indices.end());
  auto evaluate = [&](std::uint64_t k, const StopFlag& s) {
    VariantOutcome r = evaluate_variant(spec, k, dir / ("variant_" + std::to_string(k)), s, true);
    if (r.status == VariantStatus::kInterrupted) stop.store(true);
    return r;
  };
  auto record = [&](VariantOutcome&& r) {
    if (r.status == VariantStatus::kInterrupted) return;
    if (r.status == VariantStatus::kFailed) {
      std::cerr << kProgram << ": error: the re-run of variant " << r.index << " failed: " << r.message << "\n";
      status = std::max(status, 1);
      return;
    }
    const auto& row = t.rows[row_of.at(r.index)];
    for (const analysis::Metric& m : r.metrics) {
      if (m.name.rfind("wall_", 0) == 0) continue;
      const std::size_t c = t.column(m.name);
      const double stored = c < t.columns.size() ? cell_value(row[c]) : std::nan("");
      const bool same = (std::isnan(stored) && std::isnan(m.value)) || stored == m.value;
      if (!same) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "the re-run of variant %llu gives %s = %.17g, the database %.17g: the run is not reproducible",
                      static_cast<unsigned long long>(r.index), m.name.c_str(), m.value, stored);
        std::cerr << kProgram << ": error: " << buf << "\n";
        status = std::max(status, 1);
      }
    }
  };
  run_variants(todo, threads, evaluate, record, stop, [&] {
    if (harness::stop_signal() != 0) stop.store(true);
  });
  if (harness::stop_signal() != 0) return 128 + harness::stop_signal();
  std::ofstream csv(dir / "worst.csv");
  csv << "metric,rank,variant,value,folder\n";
  for (const auto& [m, rank, r] : picks) {
    char value[40];
    std::snprintf(value, sizeof value, "%.17g", cell_value(t.rows[r][t.column(m)]));
    const auto k = std::get<std::int64_t>(t.rows[r][0]);
    csv << m << "," << rank << "," << k << "," << value << ",variant_" << k << "\n";
  }
  csv.close();
  if (!csv) {
    std::cerr << kProgram << ": error: cannot write '" << (dir / "worst.csv").string() << "'\n";
    status = std::max(status, 1);
  }
  return status;
}

}  // namespace

#ifndef DAECTL_WITH_MPI
namespace mpi {
class Session {  // never made: threaded only
 public:
  [[nodiscard]] int size() const noexcept { return 1; }
};
}  // namespace mpi
#endif

/// The sweep on this process: its variants on a thread pool, or (session) on the other MPI ranks.
int sweep_main(const SweepOptions& o, mpi::Session* session) {
  SweepSpec spec;
  try {
    spec = load_spec(o.spec, o.sets);
  } catch (const scenario::ScenarioError& e) {
    return report(e);
  }
  if (o.variant.has_value() != o.resolved) {
    std::cerr << kProgram << ": error: --variant K and --resolved go together (they print variant K's resolved scenario)\n";
    return 2;
  }
  if (o.variant) {
    if (*o.variant >= spec.variants) {
      std::cerr << kProgram << ": error: --variant " << *o.variant << ": the sweep has variants 0 to " << spec.variants - 1 << "\n";
      return 2;
    }
    try {
      std::cout << spec.variant_resolved(*o.variant);
      return 0;
    } catch (const scenario::ScenarioError& e) {
      return report(e);
    }
  }
  if (o.out.empty()) {
    std::cerr << kProgram << ": error: --out DIR is required (the folder of the sweep's database)\n";
    return 2;
  }
  const fs::path out = o.out;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) {
    std::cerr << kProgram << ": error: cannot create output directory '" << out.string() << "'" << (ec ? ": " + ec.message() : "") << "\n";
    return 1;
  }
  const DirectoryLock lock(out / "sweep.lock");
  if (!lock.held()) {
    std::cerr << kProgram << ": error: " << lock.error() << "\n" << kProgram << ": nothing was run\n";
    return 2;
  }
  const unsigned threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  try {
    Database db(out / "sweep.sqlite");
    try {
      db.prepare(spec);
    } catch (const SpecMismatch& e) {
      std::cerr << kProgram << ": error: " << e.what() << "\n" << kProgram << ": nothing was run\n";
      return 2;
    }
    const std::set<std::uint64_t> recorded = db.recorded();
    std::vector<std::uint64_t> todo;
    for (std::uint64_t k = 0; k < spec.variants; ++k) {
      if (!recorded.contains(k)) todo.push_back(k);
    }
    // Each variant runs in its own folder under DIR/tmp, removed when it ends; a killed sweep's
    // leftovers are removed here (the lock says no other sweep uses them).
    const fs::path tmp = out / "tmp";
    fs::remove_all(tmp, ec);
    std::cout << kProgram << " sweep: " << spec.source << ": " << count_of(spec.variants, "variant") << " ("
              << count_of(spec.grid_points, "grid point") << " x " << count_of(spec.samples, "sample") << ", seed " << spec.seed << ")";
    if (!recorded.empty()) std::cout << ", " << recorded.size() << " already in " << db.path().string();
    std::cout << "; running " << todo.size() << " on ";
    if (session != nullptr) {
#ifdef DAECTL_WITH_MPI
      std::cout << count_of(static_cast<std::uint64_t>(session->size() - 1), "MPI worker rank") << std::endl;
#endif
    } else {
      std::cout << count_of(std::min<std::size_t>(threads, std::max<std::size_t>(todo.size(), 1)), "thread") << std::endl;
    }

    harness::install_stop_handlers();
    StopFlag stop{false};
    std::uint64_t ok = db.counts().first, failed = db.counts().second;
    // Not under MPI: OpenMPI gives rank 0 a pseudo-terminal even when mpirun writes to a file.
    SweepProgress progress(std::cout, isatty(STDOUT_FILENO) == 1 && session == nullptr, recorded.size(), spec.variants);
    std::uint64_t in_flight = 0;
    double db_seconds = 0.0;       // in Database::record (the main thread's share of each variant)
    double variant_seconds = 0.0;  // the recorded variants' own wall times, on the workers
    bool metrics_checked = false;
    std::vector<std::string> unknown_worst, reported_metrics;
    const auto t0 = std::chrono::steady_clock::now();
    auto evaluate = [&](std::uint64_t k, const StopFlag& s) {
      const fs::path dir = tmp / ("variant_" + std::to_string(k));
      VariantOutcome r = evaluate_variant(spec, k, dir, s, false);
      std::error_code rm;
      fs::remove_all(dir, rm);
      // A signal stopped this run: no worker may start another (the engine checks `stop`).
      if (r.status == VariantStatus::kInterrupted) stop.store(true);
      return r;
    };
    auto record = [&](VariantOutcome&& r) {
      if (r.status == VariantStatus::kInterrupted) {
        ++in_flight;  // not recorded: it runs again on resume
        return;
      }
      const auto w0 = std::chrono::steady_clock::now();
      db.record(r, spec.parameters(r.index));
      db_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      variant_seconds += r.wall_time;
      (r.status == VariantStatus::kOk ? ok : failed) += 1;
      progress.update(ok + failed, failed);
      if (harness::stop_signal() != 0) stop.store(true);
      // A misspelt worst_metrics name is found with the first metrics, not after the whole sweep.
      if (r.status == VariantStatus::kOk && !metrics_checked) {
        metrics_checked = true;
        for (const std::string& m : spec.worst_metrics) {
          if (!r.metrics.find(m)) unknown_worst.push_back(m);
        }
        if (!unknown_worst.empty()) {
          reported_metrics = r.metrics.names();
          stop.store(true);
        }
      }
    };
    const Tick tick = [&] {
      if (harness::stop_signal() != 0) stop.store(true);
      progress.draw();
    };
    if (session != nullptr) {
#ifdef DAECTL_WITH_MPI
      session->start(spec, out.string());
      session->run(todo, record, stop, tick);
#endif
    } else {
      run_variants(todo, threads, evaluate, record, stop, tick);
    }
    progress.clear();
    fs::remove_all(tmp, ec);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::uint64_t ran = ok + failed - recorded.size();
    if (!unknown_worst.empty() && harness::stop_signal() == 0) {
      for (const std::string& m : unknown_worst) {
        std::cerr << kProgram << ": error: " << spec.source << ": sweep.worst_metrics: no metric named '" << m
                  << "' (the variants report: " << join(reported_metrics, ", ") << ")\n";
      }
      std::cerr << kProgram << ": the sweep stopped after " << ran << " variants, kept in " << db.path().string()
                << " (worst_metrics is not part of the spec): correct the name and run the same command to resume\n";
      return 2;
    }
    if (harness::stop_signal() != 0) {
      std::cerr << kProgram << ": interrupted by " << harness::stop_signal_name() << ": " << ran << " variants recorded by this run, "
                << in_flight << " stopped in flight, " << spec.variants - ok - failed << " still to run; " << db.path().string()
                << " keeps every finished variant: the same command resumes\n";
      return 128 + harness::stop_signal();
    }
    // What the sweep costs besides the variants: the workers' idle share (scheduling, waiting
    // for the main thread) and the database's commits.
    const double workers = session != nullptr ? static_cast<double>(session->size() - 1)
                                              : static_cast<double>(std::min<std::size_t>(threads, std::max<std::size_t>(todo.size(), 1)));
    char rate[256];
    std::snprintf(rate, sizeof rate, " in %.3g s (%.3g variants/s); workers busy %.1f %% of the time, database %.3g ms per variant",
                  wall, wall > 0 ? static_cast<double>(ran) / wall : 0.0,
                  wall > 0 ? 100.0 * variant_seconds / (workers * wall) : 0.0, ran > 0 ? 1e3 * db_seconds / static_cast<double>(ran) : 0.0);
    std::cout << "ran " << count_of(ran, "variant") << (ran > 0 ? rate : "") << "\n";

    const Table table = db.variants();
    print_summary(spec, table, std::cout);
    int status = 0;
    std::string written = "sweep.sqlite";
    if (o.export_csv) {
      write_csv(table, out / "variants.csv");
      written += ", variants.csv";
    }
    if (spec.worst > 0) {
      status = rerun_worst(spec, table, out, threads, stop);
      if (status >= 128) {
        std::cerr << kProgram << ": interrupted by " << harness::stop_signal_name() << " while re-running the worst variants\n";
        return status;
      }
      written += ", worst/";
    }
    std::cout << "\nwrote " << out.string() << "/{" << written << "}\n";
    if (failed > 0) {
      std::cerr << kProgram << ": " << failed << " of " << spec.variants << " variants failed (their reasons are in " << db.path().string()
                << ", status = 'failed')\n";
      status = std::max(status, 1);
    }
    return status;
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": error: " << e.what() << "\n";
    return 1;
  }
}

int sweep_command(const SweepOptions& o) {
#ifdef DAECTL_WITH_MPI
  if (mpi::launched()) {
    mpi::Session session;
    if (session.rank() != 0) return session.serve();
    return sweep_main(o, &session);
  }
#endif
  return sweep_main(o, nullptr);
}

}  // namespace daectl::sweep
