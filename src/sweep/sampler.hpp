#pragma once
// The random draws of a sweep (docs/sweeps.md, "Random draws"): counter-based, so that a
// variant's parameters depend only on (sweep seed, sample index, key) and never on the order in
// which threads or processes ran the variants. No std::*_distribution: their algorithms are
// implementation-defined, so the same seed would give other plants with another standard
// library. Everything here is plain arithmetic on uint64 and double.

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace daectl::sweep {

/// splitmix64's output function applied to x + golden gamma: a bijective 64-bit mixer.
[[nodiscard]] constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// FNV-1a of a key path: a key's stream is named by its path, so adding, removing or
/// reordering other varied keys leaves its draws unchanged.
[[nodiscard]] constexpr std::uint64_t key_hash(std::string_view key) noexcept {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (const char c : key) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ull;
  }
  return h;
}

/// The `draw`-th 64-bit number of the stream (seed, sample, key).
[[nodiscard]] constexpr std::uint64_t stream_bits(std::uint64_t seed, std::uint64_t sample, std::uint64_t key,
                                                  std::uint64_t draw) noexcept {
  return splitmix64(splitmix64(splitmix64(splitmix64(seed) ^ sample) ^ key) ^ draw);
}

/// A double uniform on [0, 1) from the top 53 bits.
[[nodiscard]] constexpr double unit_interval(std::uint64_t bits) noexcept {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

enum class DistributionKind { kUniform, kNormal, kLogUniform, kGrid };

/// "uniform", "normal", "log_uniform", "grid".
const char* name(DistributionKind k) noexcept;

/// A value of a varied key: an integer key draws integers, a real key doubles.
using ParamValue = std::variant<std::int64_t, double>;

/// As the value of a `--set key=value` override and in messages: integers as integers, doubles
/// as the shortest text that reads back as the same double, always a TOML float ("2.0", "1e-08").
std::string format_param(const ParamValue& v);
[[nodiscard]] double as_double(const ParamValue& v) noexcept;

/// One varied key's distribution. `low`/`high` bound every kind but the grid (the normal is
/// truncated to them); `values` is the grid's list.
struct Distribution {
  DistributionKind kind = DistributionKind::kUniform;
  bool integer = false;  ///< the key is an integer key: draws are integers in [low, high]
  double low = 0.0;
  double high = 0.0;
  std::int64_t int_low = 0;   ///< low and high of an integer key, exact
  std::int64_t int_high = 0;
  double mean = 0.0;  ///< normal
  double std = 0.0;   ///< normal, > 0
  std::vector<ParamValue> values;  ///< grid
};

/// The value of a random (non-grid) distribution for (seed, sample) on the stream of `key`.
/// Integer keys: uniform over the integers of [low, high]; a normal or log-uniform real rounded
/// to the nearest integer (the normal redrawn until it lies in [low, high], the log-uniform
/// clamped to it). Throws std::runtime_error if a truncated normal finds no value in 10^5 draws
/// (the spec check refuses intervals holding less than 1 % of the mass, so this does not happen).
ParamValue draw(const Distribution& d, std::uint64_t seed, std::uint64_t sample, std::uint64_t key);

/// P(low <= X <= high) for X ~ N(mean, std^2).
[[nodiscard]] double normal_mass(double mean, double std, double low, double high) noexcept;

}  // namespace daectl::sweep
