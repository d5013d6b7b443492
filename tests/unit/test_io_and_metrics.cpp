// CSV writer (never a silently truncated file), the per-sample schema (header and rows from one
// list), disturbances (seeded, held, smooth) and the
// metric accumulators of the examples.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "daectl/io/csv_writer.hpp"
#include "daectl/io/sample_schema.hpp"
#include "daectl/core/disturbance.hpp"
#include "daectl/sim/metrics.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("daectl_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(CsvWriter, WritesHeaderAndRoundTripExactValuesOnlyAfterCommit) {
  const fs::path dir = scratch_dir("csv_commit");
  const fs::path path = dir / "run.csv";
  daectl::io::CsvWriter csv(path.string(), {"t", "x"});
  csv.write_row({0.1, 1.0 / 3.0});
  csv.write_row({0.2, -2.5e-300});
  EXPECT_FALSE(fs::exists(path)) << "the final name appears only at commit";
  EXPECT_TRUE(fs::exists(csv.partial_path()));
  csv.commit();
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(csv.partial_path()));
  const std::string text = read_file(path);
  EXPECT_EQ(text.substr(0, 4), "t,x\n");
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  std::getline(lines, line);
  const auto comma = line.find(',');
  ASSERT_NE(comma, std::string::npos);
  EXPECT_EQ(std::stod(line.substr(comma + 1)), 1.0 / 3.0) << "%.17g must round-trip: " << line;
  EXPECT_NE(line.back(), ',') << "no trailing comma";
}

TEST(CsvWriter, AnAbandonedRunLeavesOnlyThePartialFile) {
  const fs::path dir = scratch_dir("csv_abandon");
  const fs::path path = dir / "run.csv";
  {
    daectl::io::CsvWriter csv(path.string(), {"t"});
    csv.write_row({1.0});
  }  // destroyed without commit, as when a simulation throws
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::exists(dir / "run.csv.partial"));
}

TEST(CsvWriter, RejectsWrongRowWidthAndUnwritablePaths) {
  const fs::path dir = scratch_dir("csv_errors");
  daectl::io::CsvWriter csv((dir / "a.csv").string(), {"t", "x"});
  EXPECT_THROW(csv.write_row({1.0}), std::invalid_argument);
  try {
    daectl::io::CsvWriter bad((dir / "missing_dir" / "b.csv").string(), {"t"});
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing_dir"), std::string::npos) << e.what();
  }
}

struct Record {
  double t = 0.0;
  daectl::Vector3d q = daectl::Vector3d::Zero();
};

daectl::io::SampleSchema<Record> record_schema() {
  daectl::io::SampleSchema<Record> schema;
  schema.add("t_s", [](const Record& r) { return r.t; })
      .add_indexed("theta", 3, "_rad", [](const Record& r, int i) { return r.q(i); })
      .add("theta_norm_rad", [](const Record& r) { return r.q.norm(); });
  return schema;
}

TEST(SampleSchema, HeaderAndRowsComeFromTheSameDeclaration) {
  const daectl::io::SampleSchema<Record> schema = record_schema();
  EXPECT_EQ(schema.names(), (std::vector<std::string>{"t_s", "theta1_rad", "theta2_rad", "theta3_rad", "theta_norm_rad"}));
  const fs::path path = scratch_dir("schema") / "run.csv";
  daectl::io::SampleCsvWriter<Record> csv(path.string(), schema);
  csv.write({0.5, daectl::Vector3d(1.0, -2.0, 2.0)});
  csv.write({1.0, daectl::Vector3d(0.25, 0.0, 1.0 / 3.0)});
  csv.commit();
  EXPECT_EQ(read_file(path),
            "t_s,theta1_rad,theta2_rad,theta3_rad,theta_norm_rad\n"
            "0.5,1,-2,2,3\n"
            "1,0.25,0,0.33333333333333331,0.41666666666666669\n");  // |(1/4, 0, 1/3)| = 5/12
}

TEST(SampleSchema, RefusesEmptyRepeatedOrSeparatorNamesAndWrongRows) {
  daectl::io::SampleSchema<Record> schema = record_schema();
  auto t = [](const Record& r) { return r.t; };
  EXPECT_THROW(schema.add("theta2_rad", t), std::invalid_argument);  // declared by add_indexed
  EXPECT_THROW(schema.add("", t), std::invalid_argument);
  EXPECT_THROW(schema.add("a,b", t), std::invalid_argument);
  EXPECT_THROW(schema.add("t2_s", nullptr), std::invalid_argument);
  EXPECT_THROW(schema.add_indexed("u", 0, "_N", [](const Record&, int) { return 0.0; }), std::invalid_argument);
  std::vector<double> row(schema.size() - 1);
  EXPECT_THROW(schema.fill(Record{}, row), std::invalid_argument);
  EXPECT_EQ(schema.size(), 5u);  // nothing was added by the refused calls
}

TEST(WhiteNoise, IsReproducibleForASeedAndHasTheRequestedSpread) {
  daectl::Vector<double, 2> sigma(0.5, 2.0);
  daectl::WhiteNoise<2> a(sigma, 42), b(sigma, 42), c(sigma, 43);
  const daectl::Vector<double, 2> first = a.draw();
  EXPECT_EIGEN_NEAR(first, b.draw(), 0.0, 0.0);
  EXPECT_GT((first - c.draw()).norm(), 0.0);
  // Sample statistics of 20000 draws: mean within 4 standard errors, σ within 3 %.
  constexpr int kDraws = 20000;
  daectl::Vector<double, 2> sum = first, sum_sq = first.cwiseAbs2();
  for (int k = 1; k < kDraws; ++k) {
    const daectl::Vector<double, 2> d = a.draw();
    sum += d;
    sum_sq += d.cwiseAbs2();
  }
  for (int i = 0; i < 2; ++i) {
    const double mean = sum(i) / kDraws;
    const double sd = std::sqrt(sum_sq(i) / kDraws - mean * mean);
    EXPECT_LT(std::abs(mean), 4.0 * sigma(i) / std::sqrt(double(kDraws)));
    EXPECT_NEAR(sd, sigma(i), 0.03 * sigma(i));
  }
}

TEST(WhiteNoise, InvalidSigmaNamesTheComponent) {
  try {
    daectl::WhiteNoise<3> bad(daectl::Vector<double, 3>(0.1, -1.0, 0.0), 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("standard_deviation[1]"), std::string::npos) << e.what();
  }
}

TEST(SinusoidalDisturbance, SumsItsTerms) {
  daectl::SinusoidalDisturbance<2> d;
  d.add(daectl::Vector<double, 2>(0.5, 1.0), 20.0, daectl::Vector<double, 2>(0.0, M_PI / 2));
  d.add(daectl::Vector<double, 2>(0.1, 0.0), 3.0);
  const double t = 0.37;
  EXPECT_NEAR(d(t)(0), 0.5 * std::sin(20 * t) + 0.1 * std::sin(3 * t), 1e-15);
  EXPECT_NEAR(d(t)(1), std::cos(20 * t), 1e-15);
  EXPECT_NEAR(d.scaled(2.0)(t)(1), 2.0 * std::cos(20 * t), 1e-15);
  EXPECT_THROW(d.add(daectl::Vector<double, 2>::Ones(), -1.0), std::invalid_argument);
}

TEST(Metrics, RmsMaxSettlingAndTotalVariation) {
  daectl::sim::RmsMax r;
  EXPECT_TRUE(std::isnan(r.rms()) && std::isnan(r.max())) << "an empty window has no value, not 0";
  r.add(3.0);
  r.add(-4.0);
  EXPECT_DOUBLE_EQ(r.rms(), std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(r.max(), 4.0);

  daectl::sim::SettlingTime s(0.1, 0.0);
  const double errors[] = {1.0, 0.5, 0.05, 0.2, 0.05, 0.01};
  for (int k = 0; k < 6; ++k) s.add(0.1 * k, errors[k], 0.1 * (k + 1));
  EXPECT_DOUBLE_EQ(s.time(), 0.4) << "last violation at t = 0.3, inside the band from 0.4 on";
  daectl::sim::SettlingTime never(0.1, 0.0);
  never.add(0.0, 0.05, 0.1);
  never.add(0.1, 1.0, 0.2);
  EXPECT_TRUE(std::isnan(never.time()));

  daectl::sim::TotalVariation<2> tv;
  tv.add(0.0, daectl::Vector<double, 2>(0.0, 0.0));
  tv.add(0.5, daectl::Vector<double, 2>(1.0, -1.0));
  tv.add(1.0, daectl::Vector<double, 2>(0.0, -1.0));
  EXPECT_DOUBLE_EQ(tv.total(), 3.0);
  EXPECT_DOUBLE_EQ(tv.per_second(), 3.0);
}

}  // namespace
