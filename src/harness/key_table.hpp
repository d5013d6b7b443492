#pragma once
// The key tables of the harness: the single source of truth of every scenario key (name,
// type, default, unit, allowed range, documentation and where it lands in the experiment
// struct). The TOML loader (src/scenario/), the resolved-scenario writer and `daectl list`
// all read these tables, so the keys, their checks and their documentation cannot drift
// apart. No TOML and no CLI here: a table is plain C++ over an experiment type `Exp`.
//
// Shape of a scenario (docs/scenarios.md): sections (a TOML table at a dotted path, or an
// array of tables), each with one or more kinds; a section with several kinds has a selector
// key (`kind`, `model`) naming the kind, whose keys are then valid there.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace daectl::harness {

enum class ValueType { kReal, kInteger, kBoolean, kChoice, kString, kRealVector };

/// A key's value: real, integer, boolean, string (choices and strings), real vector.
using Value = std::variant<double, std::int64_t, bool, std::string, std::vector<double>>;

/// The allowed range of a real or integer (each entry of a real vector): NaN is never allowed;
/// ±inf only where the bound itself is infinite and inclusive.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_inclusive = false;
  bool max_inclusive = false;

  [[nodiscard]] bool contains(double v) const noexcept {
    if (std::isnan(v)) return false;
    const bool above = min_inclusive ? v >= min : v > min;
    const bool below = max_inclusive ? v <= max : v < max;
    return above && below;
  }
};

template <class Exp>
struct Key {
  std::string name;
  ValueType type = ValueType::kReal;
  int size = 1;                      ///< entries of a kRealVector
  std::string unit;                  ///< "" for dimensionless
  Range range{};                     ///< kReal, kInteger, kRealVector
  std::vector<std::string> choices;  ///< kChoice
  std::string doc;
  /// The value in `e` (item: the element of a repeated section).
  std::function<Value(const Exp& e, std::size_t item)> get;
  /// Stores a value that has the key's type and passed its range check.
  std::function<void(Exp& e, std::size_t item, const Value& v)> set;
};

template <class Exp>
struct Kind {
  std::string name;
  std::string doc;
  std::vector<Key<Exp>> keys;
  std::function<void(Exp&)> select = [](Exp&) {};
  std::function<bool(const Exp&)> selected = [](const Exp&) { return true; };
};

template <class Exp>
struct Section {
  std::string path;      ///< dotted TOML path; "" is the file's top level
  std::string category;  ///< what `daectl list` groups it under: experiment, model, controller, reference, disturbance
  std::string selector;  ///< the key naming the kind; empty when the section has one kind
  std::string doc;
  std::vector<Kind<Exp>> kinds;
  /// An array of tables (`[[path]]`, e.g. one sinusoid per entry) of at most `max_items`.
  bool repeated = false;
  std::size_t max_items = 0;
  std::function<std::size_t(const Exp&)> items = [](const Exp&) { return std::size_t{1}; };
  std::function<void(Exp&, std::size_t)> resize = [](Exp&, std::size_t) {};

  [[nodiscard]] const Kind<Exp>* selected_kind(const Exp& e) const {
    for (const Kind<Exp>& k : kinds) {
      if (k.selected(e)) return &k;
    }
    return kinds.empty() ? nullptr : &kinds.front();
  }
  [[nodiscard]] const Kind<Exp>* find_kind(const std::string& name) const {
    for (const Kind<Exp>& k : kinds) {
      if (k.name == name) return &k;
    }
    return nullptr;
  }
};

/// All sections of one model's experiments, in the order a resolved scenario lists them
/// (the top level, path "", first).
template <class Exp>
struct Schema {
  std::string model;
  std::string doc;
  std::vector<Section<Exp>> sections;
};

/// "(0, +inf)", "[0, 1]", ...
inline std::string describe(const Range& r) {
  auto bound = [](double b) {
    if (std::isinf(b)) return std::string(b > 0 ? "+inf" : "-inf");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", b);
    return std::string(buf);
  };
  return std::string(r.min_inclusive ? "[" : "(") + bound(r.min) + ", " + bound(r.max) + (r.max_inclusive ? "]" : ")");
}

inline const char* describe(ValueType t) {
  switch (t) {
    case ValueType::kReal: return "real";
    case ValueType::kInteger: return "integer";
    case ValueType::kBoolean: return "boolean";
    case ValueType::kChoice: return "choice";
    case ValueType::kString: return "string";
    case ValueType::kRealVector: return "real array";
  }
  return "?";
}

/// Shortest text that reads back as the same double and is a TOML float ("0.001", "1e-08",
/// "2.0", "inf", "-inf", "nan").
std::string format_real(double v);
/// A value as TOML text (strings quoted, arrays bracketed).
std::string format_value(const Value& v);

}  // namespace daectl::harness
