#pragma once
/// \file
/// Central differences with an error bound computed from the difference quotients themselves,
/// for checking derivatives of any model against its own function values (tests/conformance,
/// docs/testing.md "Model conformance").
///
/// For a curve s ↦ f(s) (a vector function of one variable: g(q + s e_j), G(q + s v) v,
/// E(q + s v, v + s a), ...) the central difference D(h) = (f(h) − f(−h)) / (2h) has the
/// expansion D(h) = f'(0) + c h² + O(h⁴) + e(h), with a rounding error |e(h)| ≤ R/h when each
/// evaluation of f is accurate to R. With D(2h) = f'(0) + 4 c h² + O(h⁴) + e(2h):
///
///     |D(h) − f'(0)| ≤ |D(2h) − D(h)|/3 + (4/3 + 1/6) R/h + O(h⁴)
///
/// (c h² = (D(2h) − D(h) − e(2h) + e(h))/3). The bound used is |D(2h) − D(h)| + 2 R/h: three
/// times the Richardson estimate of the truncation error (the margin covers the neglected
/// O(h⁴) while h is in the asymptotic range, which the step choice below ensures for functions
/// that vary on scales ≫ 1e-5 of their argument) plus the rounding of both quotients.
/// R = kRoundingUlps ε S, with S the magnitude of the terms that make up f: the largest |f| on
/// the stencil plus the caller's `term_scale` (on a constraint manifold g ≈ 0 while its terms
/// are O(1), so |f| alone is not a scale; the callers pass (1 + |x|) |f'| and the like, which
/// also covers the rounding of the argument x + s d). A wrong derivative differs from f' by
/// O(|f'|); the bound is ≈ 1e-9 of the scale.
///
/// Everything is plain loops over fixed-size Eigen vectors (no decompositions), so this header
/// costs nothing to compile beyond <Eigen/Core>.

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace daectl::testing {

inline constexpr double kEps = std::numeric_limits<double>::epsilon();
/// Rounding of one evaluation of a model member, in units of ε times the magnitude of its
/// terms: libm sin/cos/sqrt are within 1 ulp, and each entry is a short sum of products (a
/// few roundings of ≤ ε each).
inline constexpr double kRoundingUlps = 8.0;
/// Default step of a central difference in units of the argument's scale: ε^(1/3) balances
/// the truncation (∝ h²) against the rounding (∝ ε/h).
inline const double kCentralStep = std::cbrt(kEps);

/// D(h) and its componentwise error bound as an estimate of f'(0).
template <class Value>
struct DifferenceQuotient {
  Value value;
  Value bound;
  double step = 0.0;
};

/// Central difference of the curve f at s = 0 with step h (f(±h), f(±2h) are evaluated; h, 2h
/// are exact in binary, so the steps are too). `term_scale` (componentwise, ≥ 0) is added to
/// the stencil's largest |f| to make S.
template <class F, class Derived>
DifferenceQuotient<typename Derived::PlainObject> central_difference(F&& f, double h, const Eigen::MatrixBase<Derived>& term_scale) {
  using Value = typename Derived::PlainObject;
  const Value fp = f(h), fm = f(-h), fp2 = f(2.0 * h), fm2 = f(-2.0 * h);
  DifferenceQuotient<Value> out;
  out.step = h;
  out.value = (fp - fm) / (2.0 * h);
  const Value coarse = (fp2 - fm2) / (4.0 * h);
  const Value magnitude = fp.cwiseAbs().cwiseMax(fm.cwiseAbs()).cwiseMax(fp2.cwiseAbs()).cwiseMax(fm2.cwiseAbs());
  out.bound = (out.value - coarse).cwiseAbs() + (2.0 * kRoundingUlps * kEps / h) * (magnitude + term_scale);
  return out;
}

}  // namespace daectl::testing
