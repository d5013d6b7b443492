#pragma once
// `mpirun -n K daectl sweep ...` (docs/sweeps.md, "MPI"): rank 0 does everything the threaded
// sweep does (checks, lock, database, summary, worst re-runs) except running the variants,
// which it hands out one index at a time to ranks 1..K-1 as each asks for work, and whose
// results it records as they come back. Built when CMake finds MPI (DAECTL_WITH_MPI); the MPI
// C API appears only in mpi_pool.cpp.

#include <cstdint>
#include <string>
#include <vector>

#include "sweep/engine.hpp"
#include "sweep/spec.hpp"

namespace daectl::sweep::mpi {

/// True when the process was started by an MPI launcher with at least 2 ranks (OpenMPI's
/// OMPI_COMM_WORLD_SIZE, or PMI_SIZE / PMIX_SIZE of other launchers). Otherwise `daectl sweep`
/// runs threaded and never initializes MPI.
[[nodiscard]] bool launched();

/// MPI_Init_thread on construction, MPI_Finalize on destruction. Rank 0 must call `start` once
/// the sweep may run, or `refuse` (also done by the destructor) to release the other ranks.
class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  [[nodiscard]] int rank() const noexcept { return rank_; }
  [[nodiscard]] int size() const noexcept { return size_; }

  /// Rank 0: sends the spec (its text, source and --set) and the sweep's folder to every other rank.
  void start(const SweepSpec& spec, const std::string& out_dir);
  /// Rank 0: tells the other ranks that nothing runs (bad input, --variant).
  void refuse();

  /// Rank 0, after start: runs `indices` on ranks 1..size-1 (one variant at a time each, handed
  /// out as they ask) and records each result on this thread, as run_variants does; returns when
  /// every index is done, or, once `stop` is set, when every worker has reported its last variant;
  /// in either case only after every worker has removed its folder under DIR/tmp (a barrier).
  /// An exception of `record` aborts the job (MPI_Abort): the database keeps what was committed.
  /// (const, as serve: the messages change the job's state in MPI, not this object's members.)
  void run(const std::vector<std::uint64_t>& indices, const Record& record, StopFlag& stop, const Tick& tick) const;

  /// Ranks 1..size-1: receive the spec, then evaluate the variants rank 0 hands out until it says
  /// stop. Each variant runs in a folder of its own under DIR/tmp/rank_<r>/ (which rank 0
  /// removes when a sweep starts, so a killed job leaves nothing behind after its resume), or,
  /// where DIR cannot be written (another machine without the shared folder), under the machine's
  /// temporary directory. Returns the process's exit status.
  int serve() const;

 private:
  int rank_ = 0;
  int size_ = 1;
  bool decided_ = false;  ///< rank 0 sent start or refuse
};

/// A VariantOutcome as bytes and back (the messages between the ranks).
std::string encode(const VariantOutcome& r);
VariantOutcome decode(const std::string& bytes);

}  // namespace daectl::sweep::mpi
