#pragma once
/// \file
/// The one way daectl checks a parameter: a field name, its value, a predicate and the text of
/// what the predicate demands. A failed check throws `std::invalid_argument` with the message
///
///     <field> = <value>: must be <requirement>
///
/// e.g. `DscSmcGains.lambda1[2] = -1: must be positive and finite`. The field is spelled as a
/// user writes it (`Type.member`, `Type.member[i]` for a vector entry), the value with 10
/// significant digits (`format_number`).
///
///     require("IdaSettings.max_order", max_order, [](double k) { return k >= 1 && k <= 5; }, "in 1..5");
///     require("BacksteppingGains.c1", c1, positive_finite);   // checks c1[0], c1[1], c1[2]
///
/// The common requirements are named constants (`positive_finite`, `non_negative_finite`,
/// `finite_number`, `probability`, `open_unit_interval`); any other is a predicate and its
/// text. Scalars may be double, integers or Eigen AutoDiff (the value part is checked). The
/// value may also be an Eigen vector or matrix, a range of scalars (`std::array`,
/// `std::vector`: each entry, named `field[i]`) or a `std::optional` (checked when set).
/// Validation runs at construction, never in a control law, so the message may allocate.

#include <Eigen/Core>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <optional>
#include <ranges>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include "daectl/core/scalar.hpp"
#include "daectl/core/types.hpp"

namespace daectl {

/// A predicate on one value and the words that complete "must be …".
template <class Predicate>
struct Requirement {
  Predicate holds;
  std::string_view must_be;
};

template <class Predicate>
Requirement(Predicate, std::string_view) -> Requirement<Predicate>;

namespace detail {
inline bool is_positive_finite(double x) noexcept { return std::isfinite(x) && x > 0.0; }
inline bool is_non_negative_finite(double x) noexcept { return std::isfinite(x) && x >= 0.0; }
inline bool is_finite_value(double x) noexcept { return std::isfinite(x); }
inline bool is_probability(double x) noexcept { return x >= 0.0 && x <= 1.0; }
inline bool is_in_open_unit_interval(double x) noexcept { return x > 0.0 && x < 1.0; }

template <class T>
inline constexpr bool is_optional_v = false;
template <class T>
inline constexpr bool is_optional_v<std::optional<T>> = true;

template <class T>
concept EigenObject = std::is_base_of_v<Eigen::EigenBase<T>, T>;
/// A range of scalars (std::array, std::vector, ...) that is not an Eigen object.
template <class T>
concept ScalarRange = std::ranges::input_range<T> && !EigenObject<T>;
/// One scalar: anything that is not an Eigen object, a range or an optional.
template <class T>
concept SingleValue = !EigenObject<T> && !std::ranges::range<T> && !is_optional_v<T>;

template <class T>
double value_of(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<double>(x);
  } else {
    return scalar_value(x);
  }
}
}  // namespace detail

inline constexpr Requirement positive_finite{&detail::is_positive_finite, "positive and finite"};
inline constexpr Requirement non_negative_finite{&detail::is_non_negative_finite, "non-negative and finite"};
inline constexpr Requirement finite_number{&detail::is_finite_value, "finite"};
inline constexpr Requirement probability{&detail::is_probability, "in [0, 1]"};
inline constexpr Requirement open_unit_interval{&detail::is_in_open_unit_interval, "in (0, 1)"};

/// Throws std::invalid_argument("<field> = <value>: must be <must_be>").
[[noreturn]] inline void throw_invalid_parameter(std::string_view field, double value, std::string_view must_be) {
  std::string message(field);
  message += " = ";
  message += format_number(value);
  message += ": must be ";
  message += must_be;
  throw std::invalid_argument(message);
}

/// Checks one value (a double, an integer or an AutoDiff scalar).
template <detail::SingleValue T, class Predicate>
void require(std::string_view field, const T& value, Predicate&& holds, std::string_view must_be) {
  const double x = detail::value_of(value);
  if (!holds(x)) throw_invalid_parameter(field, x, must_be);
}

/// Checks an optional value when it is set; an unset one passes.
template <class T, class Predicate>
void require(std::string_view field, const std::optional<T>& value, Predicate&& holds, std::string_view must_be) {
  if (value) require(field, *value, holds, must_be);
}

/// Checks every entry of a range of scalars (std::array, std::vector); the message names the
/// first bad one as `field[i]`.
template <detail::ScalarRange R, class Predicate>
void require(std::string_view field, const R& values, Predicate&& holds, std::string_view must_be) {
  std::size_t i = 0;
  for (const auto& value : values) {
    const double x = detail::value_of(value);
    if (!holds(x)) throw_invalid_parameter(std::string(field) + "[" + std::to_string(i) + "]", x, must_be);
    ++i;
  }
}

/// Checks every entry of a vector or matrix; the message names the first bad one as
/// `field[i]` (vectors) or `field(i, j)` (matrices).
template <class Derived, class Predicate>
void require(std::string_view field, const Eigen::DenseBase<Derived>& values, Predicate&& holds,
             std::string_view must_be) {
  const bool is_vector = values.rows() == 1 || values.cols() == 1;
  for (Eigen::Index j = 0; j < values.cols(); ++j) {
    for (Eigen::Index i = 0; i < values.rows(); ++i) {
      const double x = detail::value_of(values(i, j));
      if (holds(x)) continue;
      std::string name(field);
      if (is_vector) {
        name += "[" + std::to_string(values.rows() == 1 ? j : i) + "]";
      } else {
        name += "(" + std::to_string(i) + ", " + std::to_string(j) + ")";
      }
      throw_invalid_parameter(name, x, must_be);
    }
  }
}

/// The same checks with a named requirement, e.g. `require("GglTolerances.position", position, positive_finite)`.
template <class T, class Predicate>
void require(std::string_view field, const T& value, const Requirement<Predicate>& r) {
  require(field, value, r.holds, r.must_be);
}

}  // namespace daectl
