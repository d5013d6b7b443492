// src/sweep/sampler.hpp
#include "sweep/sampler.hpp"

#include "harness/key_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace daectl::sweep {

const char* name(DistributionKind k) noexcept {
  switch (k) {
    case DistributionKind::kUniform: return "uniform";
    case DistributionKind::kNormal: return "normal";
    case DistributionKind::kLogUniform: return "log_uniform";
    case DistributionKind::kGrid: return "grid";
  }
  return "?";
}

std::string format_param(const ParamValue& v) {
  char buf[40];
  if (const auto* i = std::get_if<std::int64_t>(&v)) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(*i));
    return buf;
  }
  // The shortest text that reads back as the same double, always a TOML float ("2.0", not "2",
  // which an integer key would accept).
  return harness::format_real(std::get<double>(v));
}

double as_double(const ParamValue& v) noexcept {
  // get_if, not get: get throws bad_variant_access on a valueless variant, which would end a
  // noexcept function in std::terminate; a variant of an integer and a double is never
  // valueless (neither can throw while it is made), so one of the two pointers is set.
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return *std::get_if<double>(&v);
}

double normal_mass(double mean, double std, double low, double high) noexcept {
  const double a = (low - mean) / (std * std::sqrt(2.0));
  const double b = (high - mean) / (std * std::sqrt(2.0));
  return 0.5 * (std::erf(b) - std::erf(a));
}

namespace {

/// Uniform over the integers of [low, high] by rejection (no modulo bias).
std::int64_t uniform_integer(std::int64_t low, std::int64_t high, std::uint64_t seed, std::uint64_t sample, std::uint64_t key) {
  const std::uint64_t span = static_cast<std::uint64_t>(high) - static_cast<std::uint64_t>(low);  // count - 1
  if (span == ~0ull) return static_cast<std::int64_t>(stream_bits(seed, sample, key, 0));
  const std::uint64_t count = span + 1;
  const std::uint64_t limit = ~0ull - (~0ull % count);  // accept bits < limit: a whole number of blocks
  for (std::uint64_t draw = 0;; ++draw) {
    const std::uint64_t bits = stream_bits(seed, sample, key, draw);
    if (bits < limit) return static_cast<std::int64_t>(static_cast<std::uint64_t>(low) + bits % count);
  }
}

/// A standard normal from two uniforms of the stream (Box-Muller, the cosine branch).
double standard_normal(std::uint64_t seed, std::uint64_t sample, std::uint64_t key, std::uint64_t pair) {
  const double u1 = 1.0 - unit_interval(stream_bits(seed, sample, key, 2 * pair));  // (0, 1]: log finite
  const double u2 = unit_interval(stream_bits(seed, sample, key, 2 * pair + 1));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

}  // namespace

ParamValue draw(const Distribution& d, std::uint64_t seed, std::uint64_t sample, std::uint64_t key) {
  switch (d.kind) {
    case DistributionKind::kUniform: {
      if (d.integer) {
        return uniform_integer(d.int_low, d.int_high, seed, sample, key);
      }
      const double u = unit_interval(stream_bits(seed, sample, key, 0));
      return std::clamp(d.low + (d.high - d.low) * u, d.low, d.high);
    }
    case DistributionKind::kLogUniform: {
      const double u = unit_interval(stream_bits(seed, sample, key, 0));
      const double ll = std::log(d.low), lh = std::log(d.high);
      const double x = std::clamp(std::exp(ll + (lh - ll) * u), d.low, d.high);
      if (d.integer) return static_cast<std::int64_t>(std::clamp(std::round(x), d.low, d.high));
      return x;
    }
    case DistributionKind::kNormal: {
      // Truncation by rejection: the spec check requires >= 1 % of the mass inside [low, high].
      for (std::uint64_t pair = 0; pair < 100000; ++pair) {
        double x = d.mean + d.std * standard_normal(seed, sample, key, pair);
        if (d.integer) x = std::round(x);
        if (x >= d.low && x <= d.high) {
          if (d.integer) return static_cast<std::int64_t>(x);
          return x;
        }
      }
      throw std::runtime_error("normal distribution: no draw inside [low, high] in 100000 tries");
    }
    case DistributionKind::kGrid: break;
  }
  throw std::logic_error("sweep::draw: a grid has no random draw");
}

}  // namespace daectl::sweep
