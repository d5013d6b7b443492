#pragma once
// One variant of a sweep spec run as a scenario (used by the threads of `daectl sweep` and by its
// MPI ranks alike; defined in sweep_command.cpp).

#include <cstdint>
#include <filesystem>

#include "sweep/engine.hpp"
#include "sweep/spec.hpp"

namespace daectl::sweep {

/// Runs variant k of `spec` into `dir` (created; the caller removes it). `keep_trajectory`: its CSV
/// as the spec says and its resolved scenario beside it (the worst variants' re-runs); otherwise
/// only the metrics are kept, and the CSV is cut to its first and last rows (`output.every` =
/// 2^31 - 1: the metrics use every sample whatever the decimation, docs/scenarios.md), which
/// saves a third of a 10-s Delta variant's time. The failures that are the variant's own (an
/// invalid combination of values, a SimulationError, any other error of the run) are its
/// outcome; a run stopped by `stop` or a signal is kInterrupted. Throws only when `dir` cannot
/// be created.
VariantOutcome evaluate_variant(const SweepSpec& spec, std::uint64_t k, const std::filesystem::path& dir, const StopFlag& stop,
                                bool keep_trajectory);

}  // namespace daectl::sweep
