// CSV writer (never a silently truncated file), the per-sample schema (header and rows from one
// list), disturbances (seeded, held, smooth), the metric accumulators, the named metric set, the
// metrics table, and the tracking-metric recorders of the three robots on hand-computed inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "daectl/analysis/accumulators.hpp"
#include "daectl/analysis/delta_tracking_metrics.hpp"
#include "daectl/analysis/force_position_tracking_metrics.hpp"
#include "daectl/analysis/metric_set.hpp"
#include "daectl/analysis/slider_pkm_tracking_metrics.hpp"
#include "daectl/core/disturbance.hpp"
#include "daectl/io/csv_writer.hpp"
#include "daectl/io/metrics_table.hpp"
#include "daectl/io/sample_schema.hpp"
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
  daectl::analysis::RmsMax r;
  EXPECT_TRUE(std::isnan(r.rms()) && std::isnan(r.max())) << "an empty window has no value, not 0";
  r.add(3.0);
  r.add(-4.0);
  EXPECT_DOUBLE_EQ(r.rms(), std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(r.max(), 4.0);

  daectl::analysis::SettlingTime s(0.1, 0.0);
  const double errors[] = {1.0, 0.5, 0.05, 0.2, 0.05, 0.01};
  for (int k = 0; k < 6; ++k) s.add(0.1 * k, errors[k], 0.1 * (k + 1));
  EXPECT_DOUBLE_EQ(s.time(), 0.4) << "last violation at t = 0.3, inside the band from 0.4 on";
  daectl::analysis::SettlingTime never(0.1, 0.0);
  never.add(0.0, 0.05, 0.1);
  never.add(0.1, 1.0, 0.2);
  EXPECT_TRUE(std::isnan(never.time()));

  daectl::analysis::TotalVariation<2> tv;
  tv.add(0.0, daectl::Vector<double, 2>(0.0, 0.0));
  tv.add(0.5, daectl::Vector<double, 2>(1.0, -1.0));
  tv.add(1.0, daectl::Vector<double, 2>(0.0, -1.0));
  EXPECT_DOUBLE_EQ(tv.total(), 3.0);
  EXPECT_DOUBLE_EQ(tv.per_second(), 3.0);
}

TEST(MetricSet, KeepsOrderAndRefusesMalformedOrRepeatedNames) {
  using daectl::analysis::MetricKind;
  daectl::analysis::MetricSet m;
  m.add("rms_error_m", 0.25).add("ida_steps", 12, MetricKind::kCount);
  EXPECT_EQ(m.names(), (std::vector<std::string>{"rms_error_m", "ida_steps"}));
  EXPECT_DOUBLE_EQ(m.at("rms_error_m"), 0.25);
  EXPECT_EQ(m[1].kind, MetricKind::kCount);
  EXPECT_FALSE(m.find("max_torque_Nm").has_value());
  try {
    (void)m.at("max_torque_Nm");
    ADD_FAILURE() << "at() of a missing metric must throw";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("'max_torque_Nm'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(m.add("rms_error_m", 1.0), std::invalid_argument) << "repeated name";
  for (const char* bad : {"", "Rms", "1st", "rms error", "rms,error", "rms-error"}) {
    EXPECT_THROW(m.add(bad, 1.0), std::invalid_argument) << "'" << bad << "'";
  }
  daectl::analysis::MetricSet tail;
  tail.add("samples", 3, MetricKind::kCount);
  m.append(tail);
  EXPECT_EQ(m.size(), 3u);
  EXPECT_THROW(m.append(tail), std::invalid_argument) << "append applies the same checks";
}

TEST(MetricsTable, OneCsvRowPerRunCountsAsIntegersAndTheSameMetricsInEveryRun) {
  using daectl::analysis::MetricKind;
  daectl::analysis::MetricSet a, b, other;
  a.add("rms_error_m", 0.1).add("ida_steps", 1842, MetricKind::kCount).add("settling_time_s", std::nan(""));
  b.add("rms_error_m", 0.2).add("ida_steps", 2.5, MetricKind::kCount).add("settling_time_s", 1.0);
  other.add("ida_steps", 1, MetricKind::kCount).add("rms_error_m", 0.1).add("settling_time_s", 1.0);
  daectl::io::MetricsTable table("controller");
  table.add_run("smc", a);
  table.add_run("dntsmc", b);
  EXPECT_EQ(table.csv_text(),
            "controller,rms_error_m,ida_steps,settling_time_s\n"
            "smc,0.10000000000000001,1842,nan\n"
            "dntsmc,0.20000000000000001,2.5,1\n")
      << "a non-integral count is written as a real, never rounded away";
  try {
    table.add_run("swapped", other);
    ADD_FAILURE() << "a run with other metrics must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("run 'swapped' reports 3 metrics (ida_steps, rms_error_m"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(table.add_run("a,b", a), std::invalid_argument);
  EXPECT_THROW(daectl::io::MetricsTable("run name"), std::invalid_argument);

  std::ostringstream printed;
  table.print(printed, 18, 8);
  EXPECT_NE(printed.str().find("ida_steps             1842     2.5"), std::string::npos) << printed.str();

  const fs::path dir = fs::temp_directory_path() / "daectl_metrics_table_test";
  fs::create_directories(dir);
  const fs::path file = dir / "metrics.csv";
  table.write_csv(file.string());
  EXPECT_EQ(read_file(file), table.csv_text());
  EXPECT_FALSE(fs::exists(dir / "metrics.csv.partial"));
  fs::remove_all(dir);
}

TEST(TrackingMetrics, DeltaRecorderOnHandComputedSamples) {
  using daectl::Vector3d;
  daectl::analysis::DeltaTrackingMetrics m(
      {.start_time = 0.0, .transient = 1.0, .settle_band = 0.1, .sample_period = 0.5});
  const Vector3d zero = Vector3d::Zero();
  // t = 0: joint error (0.3, 0, 0); t = 0.5: (0, -0.2, 0); t = 1 - 1e-13 (counts as the
  // transient's end): (0.05, 0, 0), Cartesian error (0, 0.3, 0.4); t = 1.5: (0, 0, 0.05).
  m.add(0.0, Vector3d(0.3, 0, 0), zero, zero, zero, Vector3d(1, 0, 0));
  m.add(0.5, Vector3d(0, -0.2, 0), zero, zero, zero, Vector3d(1, 2, 0));
  m.add(1.0 - 1e-13, Vector3d(0.05, 0, 0), zero, Vector3d(0, 0.3, 0.4), zero, Vector3d(1, 2, -2));
  m.add(1.5, zero, Vector3d(0, 0, -0.05), zero, zero, Vector3d(1, 2, -2));
  const daectl::analysis::MetricSet r = m.metrics();
  EXPECT_DOUBLE_EQ(r.at("rms_joint_error_rad"), std::sqrt((0.05 * 0.05 + 0.05 * 0.05) / 6.0));
  EXPECT_DOUBLE_EQ(r.at("max_joint_error_rad"), 0.05);
  EXPECT_DOUBLE_EQ(r.at("max_joint_error_total_rad"), 0.3);
  EXPECT_DOUBLE_EQ(r.at("rms_cartesian_error_m"), std::sqrt(0.25 / 2.0));
  EXPECT_DOUBLE_EQ(r.at("max_cartesian_error_m"), 0.5);
  EXPECT_DOUBLE_EQ(r.at("settling_time_s"), 1.0) << "last sample outside 0.1 rad at t = 0.5";
  EXPECT_DOUBLE_EQ(r.at("max_torque_Nm"), 2.0);
  EXPECT_DOUBLE_EQ(r.at("rms_torque_Nm"), std::sqrt((1 + 5 + 9 + 9) / 12.0));
  EXPECT_DOUBLE_EQ(r.at("chattering_index_Nm_per_s"), (2.0 + 2.0) / 1.5);
  EXPECT_THROW(daectl::analysis::DeltaTrackingMetrics({.settle_band = 0.0}), std::invalid_argument);
}

TEST(TrackingMetrics, SliderPkmRecorderOnHandComputedSamples) {
  using daectl::Vector3d;
  daectl::analysis::SliderPkmTrackingMetrics m({.start_time = 0.0, .transient = 1.0});
  const daectl::Vector<double, 4> f0(10, 0, 0, 0), f1(10, -30, 0, 0);
  m.add(0.0, Vector3d(1, 1, 1), Vector3d::Zero(), f0);   // before the transient: forces only
  m.add(1.0, Vector3d(0.001, -0.002, 0.01), Vector3d::Zero(), f1);
  m.add(2.0, Vector3d(0.003, 0.0, 0.0), Vector3d::Zero(), f0);
  const daectl::analysis::MetricSet r = m.metrics();
  EXPECT_DOUBLE_EQ(r.at("max_error_y_m"), 0.003);
  EXPECT_DOUBLE_EQ(r.at("max_error_z_m"), 0.002);
  EXPECT_DOUBLE_EQ(r.at("max_error_beta_rad"), 0.01);
  EXPECT_DOUBLE_EQ(r.at("rms_error_y_m"), std::sqrt((1e-6 + 9e-6) / 2.0));
  EXPECT_DOUBLE_EQ(r.at("max_slider_force_N"), 30.0);
  EXPECT_DOUBLE_EQ(r.at("max_slider_force_after_transient_N"), 30.0);
  EXPECT_DOUBLE_EQ(r.at("rms_slider_force_N"), std::sqrt((100.0 + 100.0 + 900.0 + 100.0) / 12.0));
  EXPECT_DOUBLE_EQ(r.at("chattering_index_N_per_s"), 60.0 / 2.0);
  EXPECT_THROW(daectl::analysis::SliderPkmTrackingMetrics({.transient = -1.0}), std::invalid_argument);
}

TEST(TrackingMetrics, ForcePositionRecorderOnHandComputedSamples) {
  using V2 = daectl::Vector<double, 2>;
  daectl::analysis::ForcePositionTrackingMetrics<2> m(
      {.start_time = 0.0, .transient = 2.0, .torque_jump_from = 1.0, .settle_band = 1e-3, .sample_period = 1.0});
  m.add(0.0, V2(1, 0), V2(0, 0), 5.0, 0.0, V2(0, 0));       // errors not yet counted, no jump yet
  m.add(1.0, V2(0, 0), V2(0, 0), 1.0, 0.0, V2(4, -1));      // jump 4 counts from t = 1
  m.add(2.0, V2(0.003, 0.004), V2(0, 0), -2.0, 0.0, V2(3, -1));
  m.add(3.0, V2(0, 0), V2(0, 0), 1.0, 0.0, V2(3, -1));
  const daectl::analysis::MetricSet r = m.metrics();
  EXPECT_DOUBLE_EQ(r.at("max_cartesian_error_m"), 0.005);
  EXPECT_DOUBLE_EQ(r.at("rms_cartesian_error_m"), std::sqrt(0.005 * 0.005 / 2.0));
  EXPECT_DOUBLE_EQ(r.at("max_force_error_Nm2"), 2.0);
  EXPECT_DOUBLE_EQ(r.at("rms_force_error_Nm2"), std::sqrt(5.0 / 2.0));
  EXPECT_DOUBLE_EQ(r.at("settling_time_s"), 3.0) << "outside 1e-3 m at t = 2";
  EXPECT_DOUBLE_EQ(r.at("max_torque_jump_Nm"), 4.0);
  EXPECT_DOUBLE_EQ(r.at("max_torque_Nm"), 4.0);
  EXPECT_DOUBLE_EQ(r.at("chattering_index_Nm_per_s"), (5.0 + 1.0) / 3.0);
  try {
    daectl::analysis::ForcePositionTrackingMetrics<2> bad({.sample_period = -1.0});
    ADD_FAILURE() << "a negative sample period must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ForcePositionTrackingMetricSettings.sample_period = -1"), std::string::npos)
        << e.what();
  }
}

}  // namespace
