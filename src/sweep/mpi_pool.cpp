// src/sweep/mpi_pool.hpp
#include "sweep/mpi_pool.hpp"

#include <mpi.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <thread>

#include "harness/stop_signal.hpp"
#include "sweep/variant_run.hpp"

namespace daectl::sweep::mpi {
namespace {

/// worker -> 0: one byte, 1 if the worker stops after this message (it got SIGINT/SIGTERM) and
/// expects no reply, else 0; then the last variant's outcome (none in the first request).
constexpr int kTagResult = 1;
constexpr int kTagWork = 2;    ///< 0 -> worker: the next index, or -1: stop

/// Appends / reads plain values; the ranks of one job run the same program on the same kind of
/// machine, so the bytes are the host's.
template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void put_text(std::string& out, const std::string& s) {
  put(out, static_cast<std::uint64_t>(s.size()));
  out += s;
}

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    if (pos_ + sizeof(T) > bytes_.size()) throw std::runtime_error("MPI message: truncated");
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string text() {
    const auto n = get<std::uint64_t>();
    if (pos_ + n > bytes_.size()) throw std::runtime_error("MPI message: truncated text");
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  const std::string& bytes_;
  std::size_t pos_ = 0;
};

void send_text(const std::string& s, int root) {
  std::uint64_t n = s.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD);
  MPI_Bcast(const_cast<char*>(s.data()), static_cast<int>(n), MPI_CHAR, root, MPI_COMM_WORLD);
}
std::string receive_text(int root) {
  std::uint64_t n = 0;
  MPI_Bcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD);
  std::string s(n, '\0');
  MPI_Bcast(s.data(), static_cast<int>(n), MPI_CHAR, root, MPI_COMM_WORLD);
  return s;
}

}  // namespace

bool launched() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* v = std::getenv(var)) return std::atoi(v) >= 2;
  }
  return false;
}

std::string encode(const VariantOutcome& r) {
  std::string out;
  put(out, r.index);
  put(out, static_cast<std::int32_t>(r.status));
  put(out, r.failure_time);
  put(out, r.wall_time);
  put_text(out, r.message);
  put(out, static_cast<std::uint64_t>(r.metrics.size()));
  for (const analysis::Metric& m : r.metrics) {
    put_text(out, m.name);
    put(out, m.value);
    put(out, static_cast<std::int32_t>(m.kind));
  }
  return out;
}

VariantOutcome decode(const std::string& bytes) {
  Reader in(bytes);
  VariantOutcome r;
  r.index = in.get<std::uint64_t>();
  r.status = static_cast<VariantStatus>(in.get<std::int32_t>());
  r.failure_time = in.get<double>();
  r.wall_time = in.get<double>();
  r.message = in.text();
  const auto n = in.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::string name = in.text();
    const auto value = in.get<double>();
    const auto kind = static_cast<analysis::MetricKind>(in.get<std::int32_t>());
    r.metrics.add(name, value, kind);
  }
  return r;
}

Session::Session() {
  int provided = 0;
  // Rank 0 may run threads of its own (the worst variants' re-runs); only its main thread calls MPI.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Session::~Session() {
  if (rank_ == 0 && !decided_) refuse();
  MPI_Finalize();
}

void Session::start(const SweepSpec& spec, const std::string& out_dir) {
  int go = 1;
  MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
  send_text(out_dir, 0);
  send_text(spec.text, 0);
  send_text(spec.source, 0);
  std::uint64_t n = spec.sets.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  for (const std::string& s : spec.sets) send_text(s, 0);
  decided_ = true;
}

void Session::refuse() {
  int go = 0;
  MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
  decided_ = true;
}

void Session::run(const std::vector<std::uint64_t>& indices, const Record& record, StopFlag& stop, const Tick& tick) const {
  int active = size_ - 1;
  std::size_t next = 0;
  std::string buffer;
  while (active > 0) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &status);
    if (flag == 0) {
      // Poll instead of a blocking receive: OpenMPI's blocking calls spin, and this rank should
      // leave its core to the workers.
      if (tick) tick();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    int bytes = 0;
    MPI_Get_count(&status, MPI_BYTE, &bytes);
    buffer.assign(static_cast<std::size_t>(bytes), '\0');
    MPI_Recv(buffer.data(), bytes, MPI_BYTE, status.MPI_SOURCE, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    const bool quitting = bytes > 0 && buffer[0] == 1;
    if (bytes > 1) {
      try {
        buffer.erase(0, 1);
        record(decode(buffer));
      } catch (const std::exception& e) {
        std::cerr << "daectl: error: " << e.what() << "\n";
        MPI_Abort(MPI_COMM_WORLD, 1);
      }
    }
    if (quitting) {
      --active;
      continue;
    }
    const std::int64_t k = !stop.load() && next < indices.size() ? static_cast<std::int64_t>(indices[next++]) : -1;
    MPI_Send(&k, 1, MPI_INT64_T, status.MPI_SOURCE, kTagWork, MPI_COMM_WORLD);
    if (k < 0) --active;
  }
  // The workers remove their folders under DIR/tmp before they reach this barrier, so the
  // caller's removal of DIR/tmp never races with theirs (a concurrent remove_all fails on the
  // entry the other process deleted first and leaves the folder behind).
  MPI_Barrier(MPI_COMM_WORLD);
}

namespace {

/// Session::serve, which see; `rank` is this process's.
int serve_variants(int rank) {
  int go = 0;
  MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (go == 0) return 0;
  const std::string out_dir = receive_text(0);
  const std::string text = receive_text(0);
  const std::string source = receive_text(0);
  std::uint64_t n = 0;
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  std::vector<std::string> sets;
  for (std::uint64_t i = 0; i < n; ++i) sets.push_back(receive_text(0));
  SweepSpec spec;
  try {
    spec = parse_spec(text, source, sets);  // rank 0 checked the same text: this does not fail
  } catch (const std::exception& e) {
    std::cerr << "daectl: error: rank " << rank << ": " << e.what() << "\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  namespace fs = std::filesystem;
  fs::path tmp = fs::path(out_dir) / "tmp" / ("rank_" + std::to_string(rank));
  std::error_code made;
  fs::create_directories(tmp, made);
  if (made) tmp = fs::temp_directory_path() / ("daectl-sweep-" + std::to_string(::getpid()));
  harness::install_stop_handlers();
  StopFlag stop{false};
  std::string result(1, '\0');  // the first request: no outcome
  for (;;) {
    // A signal to this rank (mpirun forwards SIGTERM): report the last variant and stop.
    const bool quitting = harness::stop_signal() != 0;
    result[0] = quitting ? 1 : 0;
    MPI_Send(result.data(), static_cast<int>(result.size()), MPI_BYTE, 0, kTagResult, MPI_COMM_WORLD);
    if (quitting) break;
    std::int64_t k = -1;
    MPI_Recv(&k, 1, MPI_INT64_T, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (k < 0) break;
    const auto t0 = std::chrono::steady_clock::now();
    const fs::path dir = tmp / ("variant_" + std::to_string(k));
    VariantOutcome r;
    try {
      r = evaluate_variant(spec, static_cast<std::uint64_t>(k), dir, stop, false);
    } catch (const std::exception& e) {
      r = VariantOutcome{};
      r.status = VariantStatus::kFailed;
      r.message = e.what();
    }
    r.index = static_cast<std::uint64_t>(k);
    r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::error_code ec;
    fs::remove_all(dir, ec);
    result.assign(1, '\0');
    result += encode(r);
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  MPI_Barrier(MPI_COMM_WORLD);  // rank 0 removes DIR/tmp after this (Session::run)
  return 0;
}

}  // namespace

int Session::serve() const {
  // An exception must end the job here (MPI_Abort kills every rank), not reach ~Session's
  // MPI_Finalize, which would wait for rank 0 while rank 0 waits for this rank's next message.
  try {
    return serve_variants(rank_);
  } catch (const std::exception& e) {
    std::cerr << "daectl: error: rank " << rank_ << ": " << e.what() << "\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
}

}  // namespace daectl::sweep::mpi
