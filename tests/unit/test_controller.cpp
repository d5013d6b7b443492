// core/controller.hpp: the factories that build a law's output from its terms (u held only on
// success, zero u with the status on failure; the reference and error kept as given).
#include <gtest/gtest.h>

#include <limits>
#include <type_traits>

#include "daectl/core/controller.hpp"

namespace {

using daectl::ControlOutput;
using daectl::ControlOutputWithTerms;
using daectl::ControlStatus;
using daectl::Vector;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The loop logs the terms of any output type with a ControlOutputWithTerms base, also of one
// derived from it; an output without that base has none.
struct OutputWithMoreTerms : daectl::ControlOutputWithTerms<2, 3> {
  double surface_norm = 0.0;
};
static_assert(daectl::detail::control_terms_size<daectl::ControlOutputWithTerms<2, 3>>::value == 3);
static_assert(daectl::detail::control_terms_size<OutputWithMoreTerms>::value == 3);
static_assert(daectl::detail::control_terms_size<daectl::ControlOutput<2>>::value == 0);
static_assert(daectl::detail::control_terms_size<double>::value == 0);

TEST(ControlOutput, FromKeepsTheInputOnSuccessBitForBit) {
  const Vector<double, 3> u(0.1, -2.5e-17, 3.0e8);
  const ControlOutput<3> out = ControlOutput<3>::from(ControlStatus::kOk, u);
  EXPECT_EQ(out.status, ControlStatus::kOk);
  EXPECT_TRUE(out.u == u);
}

TEST(ControlOutput, FromGivesZeroInputAndTheStatusOnFailureWithoutReadingTheInput) {
  for (const ControlStatus s : {ControlStatus::kNotFinite, ControlStatus::kReferenceUnavailable,
                                ControlStatus::kSingularConfiguration}) {
    const ControlOutput<2> out = ControlOutput<2>::from(s, Vector<double, 2>(kNaN, 1.0));
    EXPECT_EQ(out.status, s);
    EXPECT_TRUE(out.u.isZero(0.0)) << out.u.transpose();
  }
}

TEST(ControlOutput, FromTakesAnExpressionAndIsNoexcept) {
  const Vector<double, 2> u(1.0, 2.0);
  const auto twice = 2.0 * u;  // an Eigen expression, evaluated into the output
  static_assert(noexcept(ControlOutput<2>::from(ControlStatus::kOk, twice)));
  static_assert(std::is_same_v<decltype(ControlOutput<2>::from(ControlStatus::kOk, u)), ControlOutput<2>>);
  EXPECT_TRUE((ControlOutput<2>::from(ControlStatus::kOk, twice).u == Vector<double, 2>(2.0, 4.0)));
}

TEST(ControlOutput, FromEqualsTheOutputBuiltByHand) {
  // What the laws wrote before the factory: Output out; out.status = e.status; if ok, out.u = e.u.
  for (const ControlStatus s : {ControlStatus::kOk, ControlStatus::kNotFinite}) {
    const Vector<double, 4> u(0.3, 1.0 / 3.0, -7.0, 1e-300);
    ControlOutput<4> by_hand;
    by_hand.status = s;
    if (s == ControlStatus::kOk) by_hand.u = u;
    const ControlOutput<4> out = ControlOutput<4>::from(s, u);
    EXPECT_EQ(out.status, by_hand.status);
    EXPECT_TRUE(out.u == by_hand.u);
  }
}

TEST(ControlOutputWithTerms, FromKeepsTheReferenceAndTheErrorWhateverTheStatus) {
  const Vector<double, 2> u(4.0, -1.0);
  const Vector<double, 1> reference(0.5), error(-0.25);
  using Output = ControlOutputWithTerms<2, 1>;
  static_assert(std::is_base_of_v<ControlOutput<2>, Output>);
  static_assert(noexcept(Output::from(ControlStatus::kOk, u, reference, error)));

  const Output ok = Output::from(ControlStatus::kOk, u, reference, error);
  EXPECT_EQ(ok.status, ControlStatus::kOk);
  EXPECT_TRUE(ok.u == u);
  EXPECT_TRUE(ok.reference == reference);
  EXPECT_TRUE(ok.error == error);

  const Output failed = Output::from(ControlStatus::kSingularConfiguration, u, reference, -2.0 * error);
  EXPECT_EQ(failed.status, ControlStatus::kSingularConfiguration);
  EXPECT_TRUE(failed.u.isZero(0.0));
  EXPECT_TRUE(failed.reference == reference);
  EXPECT_TRUE((failed.error == Vector<double, 1>(0.5)));
}

}  // namespace
