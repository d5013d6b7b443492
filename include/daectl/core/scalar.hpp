#pragma once
/// \file
/// Helpers for Scalar-generic model code (double or Eigen AutoDiff) and for error messages.
///
/// - `scalar_value(x)` (types.hpp): the double value of a scalar.
/// - `scalar_cast<To>(x)`: double → AutoDiff gives zero derivatives; anything else goes
///   through the double value (dropping derivatives).
/// - `is_finite(x)`: finiteness of the value part.
/// - `format_number(x)`, `format_vector(v)`: 10 significant digits, for messages that name
///   the offending value.

#include <Eigen/Core>
#include <cmath>
#include <sstream>
#include <string>
#include <type_traits>

#include "daectl/core/types.hpp"

namespace daectl {

template <class To, class From>
To scalar_cast(const From& x) {
  if constexpr (std::is_same_v<To, From>) {
    return x;
  } else if constexpr (std::is_arithmetic_v<From>) {
    return To(x);
  } else {
    return To(scalar_value(x));
  }
}

template <class T>
bool is_finite(const T& x) {
  return std::isfinite(scalar_value(x));
}

inline std::string format_number(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

/// "(a, b, c)" with the double values of the entries.
template <class Vec>
std::string format_vector(const Vec& v) {
  std::string out = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) out += ", ";
    out += format_number(scalar_value(v(i)));
  }
  return out + ")";
}

}  // namespace daectl
