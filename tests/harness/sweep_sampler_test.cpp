// The sweep's random draws and variant numbering (src/sweep/sampler.hpp, spec.hpp): the moments
// of each distribution from many draws (loose bounds: several standard errors), the bounds, the
// integer draws, the determinism of (seed, sample, key), the grid product order and the common
// random numbers across grid points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "sweep/sampler.hpp"
#include "sweep/spec.hpp"
#include "sweep/summary.hpp"

namespace {

using daectl::sweep::Distribution;
using daectl::sweep::DistributionKind;
using daectl::sweep::ParamValue;

constexpr int kDraws = 20000;
constexpr std::uint64_t kSeed = 12345;

std::vector<double> draws(const Distribution& d, std::uint64_t key = daectl::sweep::key_hash("plant.mismatch")) {
  std::vector<double> v;
  for (int s = 0; s < kDraws; ++s) v.push_back(daectl::sweep::as_double(daectl::sweep::draw(d, kSeed, static_cast<std::uint64_t>(s), key)));
  return v;
}

double mean(const std::vector<double>& v) {
  double m = 0.0;
  for (const double x : v) m += x;
  return m / static_cast<double>(v.size());
}

double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0.0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

TEST(SweepSampler, Splitmix64KnownAnswer) {
  // The first output of splitmix64 seeded with 0 (Vigna's reference implementation).
  EXPECT_EQ(daectl::sweep::splitmix64(0), 0xE220A8397B1DCDAFull);
  EXPECT_NE(daectl::sweep::key_hash("plant.mismatch"), daectl::sweep::key_hash("plant.mismatcH"));
}

TEST(SweepSampler, UniformMomentsAndBounds) {
  Distribution d;
  d.kind = DistributionKind::kUniform;
  d.low = -0.2;
  d.high = 0.6;
  const std::vector<double> v = draws(d);
  // mean 0.2, sd 0.8 / sqrt(12) = 0.2309; standard error of the mean 0.0016.
  EXPECT_NEAR(mean(v), 0.2, 0.008);
  EXPECT_NEAR(stddev(v), 0.8 / std::sqrt(12.0), 0.005);
  EXPECT_GE(*std::min_element(v.begin(), v.end()), -0.2);
  EXPECT_LE(*std::max_element(v.begin(), v.end()), 0.6);
  EXPECT_LT(*std::min_element(v.begin(), v.end()), -0.19);  // fills the interval
  EXPECT_GT(*std::max_element(v.begin(), v.end()), 0.59);
}

TEST(SweepSampler, IntegerUniformHitsEveryValueEvenly) {
  Distribution d;
  d.kind = DistributionKind::kUniform;
  d.integer = true;
  d.int_low = 1;
  d.int_high = 6;
  std::map<std::int64_t, int> count;
  for (int s = 0; s < kDraws; ++s) {
    const ParamValue p = daectl::sweep::draw(d, kSeed, static_cast<std::uint64_t>(s), 99);
    ASSERT_TRUE(std::holds_alternative<std::int64_t>(p));
    ++count[std::get<std::int64_t>(p)];
  }
  ASSERT_EQ(count.size(), 6u);
  EXPECT_EQ(count.begin()->first, 1);
  EXPECT_EQ(count.rbegin()->first, 6);
  for (const auto& [face, n] : count) EXPECT_NEAR(static_cast<double>(n) / kDraws, 1.0 / 6.0, 0.015) << face;
}

TEST(SweepSampler, NormalMomentsAndTruncation) {
  Distribution d;
  d.kind = DistributionKind::kNormal;
  d.mean = 1.0;
  d.std = 0.5;
  d.low = -10.0;
  d.high = 10.0;
  std::vector<double> v = draws(d);
  EXPECT_NEAR(mean(v), 1.0, 0.02);  // standard error 0.0035
  EXPECT_NEAR(stddev(v), 0.5, 0.02);
  // Truncated to [0, +10] around mean 0: the half-normal, mean sqrt(2/pi) sd.
  d.mean = 0.0;
  d.std = 1.0;
  d.low = 0.0;
  v = draws(d);
  EXPECT_GE(*std::min_element(v.begin(), v.end()), 0.0);
  EXPECT_NEAR(mean(v), std::sqrt(2.0 / 3.14159265358979323846), 0.02);
  EXPECT_NEAR(daectl::sweep::normal_mass(0.0, 1.0, -1.0, 1.0), 0.682689492, 1e-8);
}

TEST(SweepSampler, LogUniformIsUniformInTheLogarithm) {
  Distribution d;
  d.kind = DistributionKind::kLogUniform;
  d.low = 1e-3;
  d.high = 10.0;
  std::vector<double> v = draws(d);
  EXPECT_GE(*std::min_element(v.begin(), v.end()), 1e-3);
  EXPECT_LE(*std::max_element(v.begin(), v.end()), 10.0);
  for (double& x : v) x = std::log10(x);
  EXPECT_NEAR(mean(v), -1.0, 0.05);                      // uniform on [-3, 1]
  EXPECT_NEAR(stddev(v), 4.0 / std::sqrt(12.0), 0.03);
}

TEST(SweepSampler, DeterministicPerSeedSampleAndKey) {
  Distribution d;
  d.kind = DistributionKind::kUniform;
  d.low = 0.0;
  d.high = 1.0;
  const auto at = [&](std::uint64_t seed, std::uint64_t s, const char* key) {
    return std::get<double>(daectl::sweep::draw(d, seed, s, daectl::sweep::key_hash(key)));
  };
  EXPECT_EQ(at(1, 5, "a"), at(1, 5, "a"));
  EXPECT_NE(at(1, 5, "a"), at(1, 6, "a"));
  EXPECT_NE(at(1, 5, "a"), at(2, 5, "a"));
  EXPECT_NE(at(1, 5, "a"), at(1, 5, "b"));
  // Streams of neighbouring samples and keys are not correlated (a crude check of the mixer).
  std::vector<double> x, y;
  for (std::uint64_t s = 0; s < 5000; ++s) x.push_back(at(7, s, "a")), y.push_back(at(7, s, "b"));
  double c = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) c += (x[i] - 0.5) * (y[i] - 0.5);
  EXPECT_NEAR(c / static_cast<double>(x.size()) * 12.0, 0.0, 0.06);
}

TEST(SweepSampler, FormatParamReadsBack) {
  EXPECT_EQ(daectl::sweep::format_param(ParamValue(2.0)), "2.0");
  EXPECT_EQ(daectl::sweep::format_param(ParamValue(std::int64_t{42})), "42");
  const double x = 0.1 + 0.2;
  EXPECT_EQ(std::stod(daectl::sweep::format_param(ParamValue(x))), x);
}

TEST(SweepSummary, QuantileInterpolatesBetweenRanks) {
  const std::vector<double> v = {1.0, 2.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(daectl::sweep::quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(daectl::sweep::quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(daectl::sweep::quantile(v, 0.95), 3.85);
  EXPECT_DOUBLE_EQ(daectl::sweep::quantile(v, 1.0), 4.0);
  EXPECT_TRUE(std::isnan(daectl::sweep::quantile({}, 0.5)));
}

const char* kVectorKeySpec = R"(duration_s = 0.1

[sweep]
seed    = 11
samples = 3

[sweep.vary]
"controller.c1_per_s" = { distribution = "uniform", low = 1, high = 2 }
)";

std::string spec_text(const std::string& vary) {
  return "duration_s = 0.1\n\n[sweep]\nseed = 11\nsamples = 3\n\n[sweep.vary]\n" + vary;
}

TEST(SweepSpec, GridProductOrderAndCommonRandomNumbers) {
  const daectl::sweep::SweepSpec s = daectl::sweep::parse_spec(
      spec_text("\"plant.mismatch\" = { distribution = \"grid\", values = [0.0, 0.1] }\n"
                "\"disturbance.white_noise.seed\" = { distribution = \"uniform\", low = 1, high = 1000000000 }\n"
                "\"reference.z0_m\" = { distribution = \"grid\", values = [-0.7, -0.72, -0.74] }\n"),
      "grid.toml");
  ASSERT_EQ(s.keys.size(), 3u);
  EXPECT_EQ(s.keys[0].path, "plant.mismatch");  // file order
  EXPECT_EQ(s.keys[2].path, "reference.z0_m");
  EXPECT_TRUE(s.keys[1].distribution.integer);
  EXPECT_FALSE(s.keys[0].distribution.integer);
  EXPECT_EQ(s.grid_points, 6u);
  EXPECT_EQ(s.variants, 18u);
  const double mismatch[] = {0.0, 0.0, 0.0, 0.1, 0.1, 0.1};
  const double z0[] = {-0.7, -0.72, -0.74, -0.7, -0.72, -0.74};
  std::set<std::int64_t> seeds;
  for (std::uint64_t k = 0; k < s.variants; ++k) {
    const std::vector<ParamValue> p = s.parameters(k);
    const std::uint64_t g = k / 3, sample = k % 3;
    EXPECT_EQ(std::get<double>(p[0]), mismatch[g]) << k;  // the last grid key varies fastest
    EXPECT_EQ(std::get<double>(p[2]), z0[g]) << k;
    // Every grid point sees the same random draws: the seed of sample s is that of variant s.
    EXPECT_EQ(std::get<std::int64_t>(p[1]), std::get<std::int64_t>(s.parameters(sample)[1])) << k;
    seeds.insert(std::get<std::int64_t>(p[1]));
  }
  EXPECT_EQ(seeds.size(), 3u);
  EXPECT_THROW((void)s.parameters(18), std::out_of_range);
}

TEST(SweepSpec, ParametersDependOnlyOnSeedAndIndex) {
  const std::string vary = "\"plant.mismatch\" = { distribution = \"uniform\", low = -0.2, high = 0.2 }\n";
  const daectl::sweep::SweepSpec a = daectl::sweep::parse_spec(spec_text(vary), "a.toml");
  const daectl::sweep::SweepSpec b = daectl::sweep::parse_spec(spec_text(vary), "b.toml");
  // Another key added before it leaves its draws unchanged (its stream is named by its path).
  const daectl::sweep::SweepSpec c = daectl::sweep::parse_spec(
      spec_text("\"reference.omega_rad_per_s\" = { distribution = \"uniform\", low = 3, high = 4 }\n" + vary), "c.toml");
  for (std::uint64_t k = 0; k < 3; ++k) {
    EXPECT_EQ(std::get<double>(a.parameters(k)[0]), std::get<double>(b.parameters(k)[0]));
    EXPECT_EQ(std::get<double>(a.parameters(k)[0]), std::get<double>(c.parameters(k)[1]));
  }
  EXPECT_NE(std::get<double>(a.parameters(0)[0]), std::get<double>(a.parameters(1)[0]));
  EXPECT_EQ(a.overrides(1).back(), "plant.mismatch=" + daectl::sweep::format_param(a.parameters(1)[0]));
  EXPECT_EQ(a.resolved, b.resolved);  // the file's name is not part of the identity
  EXPECT_NE(a.resolved, c.resolved);
}

TEST(SweepSpec, BadSpecsNameTheKeyAndLine) {
  const auto problems = [](const std::string& text) {
    try {
      (void)daectl::sweep::parse_spec(text, "bad.toml");
    } catch (const daectl::scenario::ScenarioError& e) {
      std::string all;
      for (const std::string& p : e.problems()) all += p + "\n";
      return all;
    }
    return std::string("no error");
  };
  EXPECT_NE(problems(kVectorKeySpec).find("bad.toml:8:"), std::string::npos);  // a vector key cannot vary
  EXPECT_NE(problems(spec_text("\"plant.mismatch\" = { distribution = \"uniform\", low = 0.3, high = 0.2 }\n"))
                .find("bad.toml:8:54: sweep.vary.\"plant.mismatch\": low = 0.3 > high = 0.2"),
            std::string::npos);
  EXPECT_NE(problems("duration_s = 0.1\n[sweep]\nseed = 1\nsamples = 0\n[sweep.vary]\n"
                     "\"plant.mismatch\" = { distribution = \"uniform\", low = 0, high = 0.2 }\n")
                .find("bad.toml:4:11: sweep.samples = 0: must be at least 1"),
            std::string::npos);
  EXPECT_NE(problems("duration_s = 0.1\n[sweep]\nsamples = 2\n[sweep.vary]\n"
                     "\"plant.mismatch\" = { distribution = \"uniform\", low = 0, high = 0.2 }\n")
                .find("missing 'seed'"),
            std::string::npos);
  EXPECT_NE(problems("duration_s = 0.1\n").find("no [sweep] table"), std::string::npos);
  // A [sweep] written as dotted keys cannot be cut from the base scenario line by line.
  EXPECT_NE(problems("duration_s = 0.1\nsweep.seed = 1\nsweep.samples = 2\n"
                     "sweep.vary.\"plant.mismatch\" = { distribution = \"uniform\", low = 0, high = 0.2 }\n")
                .find("table headers"),
            std::string::npos);
}

}  // namespace
