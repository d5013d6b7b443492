#pragma once
// Builders of the key tables' entries (src/harness/key_table.hpp) for an experiment type E:
// each takes the key's name, unit, range and documentation and a function returning a
// reference to the field it sets, `ref(E& e, std::size_t item) -> T&` (item: the element of a
// repeated section). The DAECTL_FIELD / DAECTL_ITEM macros write such a function for a field
// of `e` or of `e.<items>[i]`, with E the experiment alias in scope.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "harness/key_table.hpp"

namespace daectl::harness {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr Range kPositive{0.0, kInf, false, false};      // (0, +inf)
inline constexpr Range kNonNegative{0.0, kInf, true, false};    // [0, +inf)
inline constexpr Range kFinite{-kInf, kInf, false, false};      // (-inf, +inf)
inline constexpr Range kPositiveOrInf{0.0, kInf, false, true};  // (0, +inf]
inline constexpr Range kSeedRange{0.0, 9.2233720368547758e18, true, false};

template <class E>
struct KeyBuilder {
  using K = Key<E>;

  template <class Ref>
  static K real(std::string name, std::string unit, Range range, std::string doc, Ref ref) {
    return K{std::move(name), ValueType::kReal, 1, std::move(unit), range, {}, std::move(doc),
             [ref](const E& e, std::size_t i) { return Value(ref(const_cast<E&>(e), i)); },
             [ref](E& e, std::size_t i, const Value& v) { ref(e, i) = std::get<double>(v); }};
  }

  template <class Ref>
  static K integer(std::string name, std::string unit, Range range, std::string doc, Ref ref) {
    using T = std::remove_reference_t<decltype(ref(std::declval<E&>(), 0))>;
    return K{std::move(name), ValueType::kInteger, 1, std::move(unit), range, {}, std::move(doc),
             [ref](const E& e, std::size_t i) { return Value(static_cast<std::int64_t>(ref(const_cast<E&>(e), i))); },
             [ref](E& e, std::size_t i, const Value& v) { ref(e, i) = static_cast<T>(std::get<std::int64_t>(v)); }};
  }

  template <class Ref>
  static K boolean(std::string name, std::string doc, Ref ref) {
    return K{std::move(name), ValueType::kBoolean, 1, "", {}, {}, std::move(doc),
             [ref](const E& e, std::size_t i) { return Value(static_cast<bool>(ref(const_cast<E&>(e), i))); },
             [ref](E& e, std::size_t i, const Value& v) { ref(e, i) = std::get<bool>(v); }};
  }

  template <class Ref>
  static K string(std::string name, std::string doc, Ref ref) {
    return K{std::move(name), ValueType::kString, 1, "", {}, {}, std::move(doc),
             [ref](const E& e, std::size_t i) { return Value(ref(const_cast<E&>(e), i)); },
             [ref](E& e, std::size_t i, const Value& v) { ref(e, i) = std::get<std::string>(v); }};
  }

  /// A fixed-size Eigen vector of N entries, each checked against `range`.
  template <int N, class Ref>
  static K vector(std::string name, std::string unit, Range range, std::string doc, Ref ref) {
    return K{std::move(name), ValueType::kRealVector, N, std::move(unit), range, {}, std::move(doc),
             [ref](const E& e, std::size_t i) {
               const auto& x = ref(const_cast<E&>(e), i);
               return Value(std::vector<double>(x.data(), x.data() + N));
             },
             [ref](E& e, std::size_t i, const Value& v) {
               const auto& a = std::get<std::vector<double>>(v);
               auto& x = ref(e, i);
               for (int j = 0; j < N; ++j) x(j) = a[static_cast<std::size_t>(j)];
             }};
  }

  /// One of named enum values.
  template <class Enum, class Ref>
  static K choice(std::string name, std::string doc, std::vector<std::pair<std::string, Enum>> options, Ref ref) {
    std::vector<std::string> names;
    names.reserve(options.size());
    for (const auto& o : options) names.push_back(o.first);
    return K{std::move(name), ValueType::kChoice, 1, "", {}, std::move(names), std::move(doc),
             [ref, options](const E& e, std::size_t i) {
               for (const auto& o : options) {
                 if (o.second == ref(const_cast<E&>(e), i)) return Value(o.first);
               }
               return Value(std::string("?"));
             },
             [ref, options](E& e, std::size_t i, const Value& v) {
               for (const auto& o : options) {
                 if (o.first == std::get<std::string>(v)) ref(e, i) = o.second;
               }
             }};
  }
};

/// Makes `kind` the one chosen when the experiment's `field` holds `value`: selecting it stores
/// the value, and it is the selected kind exactly then (one statement of the pair).
template <class E, class Enum>
void select_by(Kind<E>& kind, Enum E::*field, Enum value) {
  kind.select = [field, value](E& e) { e.*field = value; };
  kind.selected = [field, value](const E& e) { return e.*field == value; };
}

}  // namespace daectl::harness

// A reference to a field of the experiment `e` (E: the experiment alias in scope).
#define DAECTL_FIELD(expr) ([](E & e, std::size_t) -> auto& { return expr; })
