#pragma once
// A tuning specification (docs/tuning.md): a sweep spec (docs/sweeps.md: a scenario file with a
// [sweep] table, whose variants are the training plants) with a [tune] table naming the gains to
// vary with their bounds and scale, the objective (a weighted sum of the runs' metrics), the
// constraints (metric <= limit), the robust aggregation over the plants, the optimiser's budget
// and seed, and the size of the held-out validation set. The [tune] lines are blanked before the
// sweep spec is read (sweep::blank_table_lines), so every message keeps the file's line numbers.
// Reads TOML (toml++) only in spec.cpp.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sweep/spec.hpp"

namespace daectl::tune {

enum class GainScale { kLinear, kLog };
enum class Aggregate { kWorst, kMean };
enum class GlobalStage { kCrs2, kEsch, kNone };

const char* name(GainScale s) noexcept;
const char* name(Aggregate a) noexcept;
const char* name(GlobalStage g) noexcept;

/// One tuned gain: a real or integer scenario key, one component of a real-vector key
/// (`controller.c1_per_s[0]`), or a whole real-vector key (every component set to the same value).
struct Gain {
  std::string path;        ///< as written in [tune.gains], e.g. "controller.c1_per_s[0]"
  std::string key;         ///< the scenario key, e.g. "controller.c1_per_s"
  int component = -1;      ///< the vector component, -1: the key itself (a scalar, or all of a vector)
  bool vector = false;     ///< the key is a real vector
  bool integer = false;    ///< an integer key: values are rounded to the nearest integer
  double low = 0.0;
  double high = 0.0;
  GainScale scale = GainScale::kLinear;
  double default_value = 0.0;  ///< the base scenario's value (the first component of a whole vector)
  std::string where;           ///< "spec.toml:31:1"

  /// The gain for u in [0, 1] (linear, or geometric for a log scale); integer keys rounded.
  [[nodiscard]] double from_unit(double u) const;
  /// The inverse, clamped to [0, 1].
  [[nodiscard]] double to_unit(double value) const;
};

struct ObjectiveTerm {
  std::string metric;
  double weight = 1.0;
  std::string where;
};

struct Constraint {
  std::string metric;
  double limit = 0.0;  ///< metric <= limit on every plant
  std::string where;
};

struct TuneSpec {
  sweep::SweepSpec training;    ///< the [sweep] spec: its variants are the training plants
  sweep::SweepSpec validation;  ///< the same distributions, seed validation_seed, validation_samples samples
  std::vector<Gain> gains;      ///< in file order
  std::vector<ObjectiveTerm> objective;
  std::vector<Constraint> constraints;
  Aggregate aggregate = Aggregate::kWorst;
  GlobalStage global = GlobalStage::kCrs2;
  double global_fraction = 0.6;  ///< share of the budget for the global stage
  std::uint64_t seed = 0;        ///< the optimiser's seed (nlopt::srand)
  std::uint64_t budget = 100;    ///< evaluations (each runs every training plant)
  std::uint64_t validation_samples = 32;
  std::uint64_t validation_seed = 0;  ///< derived from the sweep seed unless given
  double penalty = 1e6;          ///< the penalised objective of an infeasible gain set starts here
  std::string resolved;          ///< the sweep's resolved spec and the [tune] table in canonical form

  /// `key=value` overrides that set the gains to `values` (in the order of `gains`): a vector key
  /// is written whole, its other components as in the base scenario.
  [[nodiscard]] std::vector<std::string> gain_overrides(const std::vector<double>& values) const;
  /// The base scenario's gains.
  [[nodiscard]] std::vector<double> default_gains() const;
  /// The base scenario (nominal plant) with the gains set, resolved: what `daectl run` accepts.
  [[nodiscard]] std::string tuned_scenario(const std::vector<double>& values, const std::string& origin) const;

  /// Base-scenario vectors (for gain_overrides), filled in by load.
  struct VectorDefault {
    std::string key;
    std::vector<double> values;
  };
  std::vector<VectorDefault> vector_defaults;
};

/// `sets`: `key.path=value` of the base scenario; `sweep.seed/samples=N` (docs/sweeps.md);
/// `tune.seed=N`, `tune.budget=N`, `tune.validation_samples=N` of the [tune] table.
/// Throws scenario::ScenarioError with every problem, each "file:line:column: tune...: message".
TuneSpec load_spec(const std::filesystem::path& file, const std::vector<std::string>& sets = {});
TuneSpec parse_spec(const std::string& text, const std::string& source, const std::vector<std::string>& sets = {});

}  // namespace daectl::tune
