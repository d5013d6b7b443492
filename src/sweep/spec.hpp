#pragma once
// A sweep specification (docs/sweeps.md): a scenario file with a `[sweep]` table naming the
// sweep seed, the Monte Carlo sample count and one distribution per varied scenario key. The
// variants are scenarios: variant k is the base scenario (the file without its [sweep] table,
// same line numbers) loaded by scenario::load_text with `key=value` overrides, so every check
// of the loader applies to every variant. Reads TOML (toml++) only in spec.cpp.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "scenario/scenario_error.hpp"
#include "sweep/sampler.hpp"

namespace daectl::scenario {
struct Scenario;  // scenario/scenario.hpp: only spec.cpp and the callers of variant() need it
}  // namespace daectl::scenario

namespace daectl::sweep {

/// One varied scenario key and its distribution.
struct VariedKey {
  std::string path;  ///< scenario key path, e.g. "plant.mismatch", "disturbance.sinusoid[0].phase_rad"
  Distribution distribution;
  std::string where;  ///< "spec.toml:12:1", the key's line in [sweep.vary]
  std::uint64_t stream = 0;  ///< key_hash(path): the key's random stream
};

/// A checked specification. Variant k (0 <= k < variants) is grid point g = k / samples (the grid
/// keys in file order, the last varying fastest) and Monte Carlo sample s = k % samples; the
/// random keys' values depend on (seed, s, key) only, so every grid point sees the same random
/// draws (common random numbers).
struct SweepSpec {
  std::string source;              ///< the spec file as named on the command line
  std::string text;                ///< its text (what MPI ranks parse: they need not read the file)
  std::string base_text;           ///< its text with the [sweep] table blanked (same line numbers)
  std::vector<std::string> sets;       ///< the command's --set overrides, all (what MPI ranks get)
  std::vector<std::string> base_sets;  ///< those of the base scenario (all but sweep.seed/samples/worst)
  std::uint64_t seed = 0;
  std::uint64_t samples = 1;       ///< Monte Carlo samples per grid point (1 without random keys)
  std::uint64_t grid_points = 1;   ///< product of the grid sizes (1 without grid keys)
  std::uint64_t variants = 1;      ///< grid_points x samples
  std::vector<VariedKey> keys;     ///< in file order
  std::uint64_t worst = 0;         ///< re-run the worst `worst` variants of each of worst_metrics
  std::vector<std::string> worst_metrics;
  /// What identifies the sweep (stored in the database, compared on resume): the resolved base
  /// scenario (every default filled in, the --set overrides applied, the library version) and the
  /// [sweep] table in canonical form. `worst` and `worst_metrics` are not part of it: they do not
  /// change any variant.
  std::string resolved;

  /// The values of the varied keys of variant k, in the order of `keys`.
  [[nodiscard]] std::vector<ParamValue> parameters(std::uint64_t k) const;
  /// The overrides that make variant k from the base text: `base_sets`, then `key=value` per key.
  [[nodiscard]] std::vector<std::string> overrides(std::uint64_t k) const;
  /// Variant k as a scenario (scenario::load_text); throws scenario::ScenarioError when the
  /// combination of values is invalid (a value alone was checked by load_spec).
  /// `extra` overrides go last (the sweep's own, e.g. the CSV decimation).
  [[nodiscard]] scenario::Scenario variant(std::uint64_t k, const std::vector<std::string>& extra = {}) const;
  /// Its resolved scenario (what `daectl run` reproduces it from).
  [[nodiscard]] std::string variant_resolved(std::uint64_t k) const;
};

/// `text` with the lines of the table `[table]` and its sub-tables (`[table.vary]`, ...) made empty,
/// so that what is left keeps the file's line numbers in every message (the base scenario of a
/// sweep spec; daectl tune blanks its `[tune]` table the same way).
std::string blank_table_lines(const std::string& text, const std::string& table);

/// `sets`: `key.path=value` of the base scenario, or `sweep.seed=N`, `sweep.samples=N`,
/// `sweep.worst=N` of the [sweep] table.
/// Reads `file`, checks the [sweep] table (unknown keys, distributions, bounds, counts) and every
/// varied key against the base scenario: the key exists, has a real or integer type, and each
/// bound and grid value alone is a valid value of it. Throws scenario::ScenarioError with every
/// problem, each "file:line:column: sweep...: message".
SweepSpec load_spec(const std::filesystem::path& file, const std::vector<std::string>& sets = {});
/// The same from text (`source` names it in messages).
SweepSpec parse_spec(const std::string& text, const std::string& source, const std::vector<std::string>& sets = {});

}  // namespace daectl::sweep
