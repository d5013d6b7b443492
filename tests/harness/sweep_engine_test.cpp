// The sweep's thread pool and database without the CLI (src/sweep/engine.hpp, database.hpp):
// every index is evaluated once whatever the thread count, results are recorded on the calling
// thread, an exception of a variant is its failure, a stop ends the pool after the running
// variants, an exception of the recorder is rethrown; the database stores parameters, status,
// message and metrics (NaN as NULL), counts, adds metric columns and refuses another spec.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "sweep/database.hpp"
#include "sweep/engine.hpp"
#include "sweep/spec.hpp"

namespace {

namespace sw = daectl::sweep;

std::vector<std::uint64_t> iota(std::uint64_t n) {
  std::vector<std::uint64_t> v;
  for (std::uint64_t i = 0; i < n; ++i) v.push_back(i);
  return v;
}

TEST(SweepEngine, EveryIndexOnceOnTheCallingThread) {
  for (const unsigned threads : {1u, 2u, 4u}) {
    const std::thread::id caller = std::this_thread::get_id();
    std::atomic<int> calls{0};
    std::set<std::thread::id> workers;
    std::mutex m;
    std::multiset<std::uint64_t> seen;
    sw::StopFlag stop{false};
    sw::run_variants(
        iota(50), threads,
        [&](std::uint64_t k, const sw::StopFlag&) {
          ++calls;
          {
            const std::lock_guard<std::mutex> lock(m);
            workers.insert(std::this_thread::get_id());
          }
          sw::VariantOutcome r;
          r.metrics.add("twice_m", 2.0 * static_cast<double>(k));
          return r;
        },
        [&](sw::VariantOutcome&& r) {
          EXPECT_EQ(std::this_thread::get_id(), caller);
          EXPECT_EQ(r.metrics.at("twice_m"), 2.0 * static_cast<double>(r.index));
          EXPECT_GE(r.wall_time, 0.0);
          seen.insert(r.index);
        },
        stop);
    EXPECT_EQ(calls.load(), 50) << threads;
    EXPECT_EQ(seen.size(), 50u);
    EXPECT_EQ(std::set<std::uint64_t>(seen.begin(), seen.end()).size(), 50u);  // each once
    EXPECT_EQ(workers.count(caller), 0u);  // the calling thread only records
    EXPECT_LE(workers.size(), threads);
  }
}

TEST(SweepEngine, AnExceptionIsTheVariantsFailure) {
  sw::StopFlag stop{false};
  std::vector<sw::VariantOutcome> got;
  sw::run_variants(
      iota(6), 2,
      [](std::uint64_t k, const sw::StopFlag&) {
        if (k == 3) throw std::runtime_error("variant three is broken");
        return sw::VariantOutcome{};
      },
      [&](sw::VariantOutcome&& r) { got.push_back(std::move(r)); }, stop);
  ASSERT_EQ(got.size(), 6u);
  for (const sw::VariantOutcome& r : got) {
    EXPECT_EQ(r.status == sw::VariantStatus::kFailed, r.index == 3) << r.index;
    if (r.index == 3) {
      EXPECT_EQ(r.message, "variant three is broken");
    }
  }
}

TEST(SweepEngine, StopEndsAfterTheRunningVariants) {
  sw::StopFlag stop{false};
  std::atomic<int> started{0};
  int recorded = 0;
  sw::run_variants(
      iota(1000), 2,
      [&](std::uint64_t, const sw::StopFlag& s) {
        ++started;
        // A running variant sees the flag and ends early (as a RunMonitor does).
        for (int i = 0; i < 1000 && !s.load(); ++i) std::this_thread::sleep_for(std::chrono::microseconds(100));
        return sw::VariantOutcome{};
      },
      [&](sw::VariantOutcome&&) {
        if (++recorded == 5) stop.store(true);
      },
      stop);
  EXPECT_LT(started.load(), 20);
  EXPECT_EQ(recorded, started.load());  // what ran was handed back, nothing else started
}

TEST(SweepEngine, ARecorderExceptionIsRethrownAfterTheWorkersEnd) {
  sw::StopFlag stop{false};
  EXPECT_THROW(sw::run_variants(
                   iota(100), 2, [](std::uint64_t, const sw::StopFlag&) { return sw::VariantOutcome{}; },
                   [](sw::VariantOutcome&& r) {
                     if (r.index >= 2) throw std::runtime_error("disk full");
                   },
                   stop),
               std::runtime_error);
  EXPECT_TRUE(stop.load());
}

sw::SweepSpec small_spec(const std::string& seed) {
  return sw::parse_spec("duration_s = 0.1\n[sweep]\nseed = " + seed +
                            "\nsamples = 3\n[sweep.vary]\n"
                            "\"plant.mismatch\" = { distribution = \"uniform\", low = -0.2, high = 0.2 }\n"
                            "\"disturbance.white_noise.seed\" = { distribution = \"uniform\", low = 1, high = 9 }\n",
                        "db.toml");
}

TEST(SweepDatabase, RecordsReadsBackAndRefusesAnotherSpec) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("daectl_sweep_db_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const sw::SweepSpec spec = small_spec("5");
  {
    sw::Database db(dir / "sweep.sqlite");
    db.prepare(spec);
    EXPECT_TRUE(db.recorded().empty());
    sw::VariantOutcome ok;
    ok.index = 2;
    ok.wall_time = 0.25;
    ok.metrics.add("max_joint_error_rad", 1.25e-3).add("settling_time_s", std::nan("")).add("ida_steps", 1842,
                                                                                              daectl::analysis::MetricKind::kCount);
    db.record(ok, spec.parameters(2));
    sw::VariantOutcome bad;
    bad.index = 0;
    bad.status = sw::VariantStatus::kFailed;
    bad.message = "IDA failed at t = 0.5 s, badly";
    bad.failure_time = 0.5;
    db.record(bad, spec.parameters(0));
    EXPECT_THROW(db.record(bad, spec.parameters(0)), sw::DatabaseError);  // the index is the key
    EXPECT_EQ(db.counts(), std::make_pair(std::uint64_t{1}, std::uint64_t{1}));
    EXPECT_EQ(db.recorded(), (std::set<std::uint64_t>{0, 2}));
  }
  sw::Database db(dir / "sweep.sqlite");
  db.prepare(spec);  // the same spec: accepted
  const sw::Table t = db.variants();
  ASSERT_EQ(t.rows.size(), 2u);
  const std::vector<std::string> want = {"variant", "plant.mismatch", "disturbance.white_noise.seed", "status", "message",
                                         "failure_time_s", "wall_time_s", "max_joint_error_rad", "settling_time_s", "ida_steps"};
  EXPECT_EQ(t.columns, want);
  const auto& failed = t.rows[0];  // ordered by index
  EXPECT_EQ(std::get<std::int64_t>(failed[0]), 0);
  EXPECT_EQ(std::get<std::string>(failed[3]), "failed");
  EXPECT_EQ(std::get<std::string>(failed[4]), "IDA failed at t = 0.5 s, badly");
  EXPECT_EQ(std::get<double>(failed[5]), 0.5);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(failed[7]));
  const auto& ok = t.rows[1];
  EXPECT_EQ(std::get<double>(ok[1]), std::get<double>(spec.parameters(2)[0]));  // bit for bit
  EXPECT_EQ(std::get<std::int64_t>(ok[2]), std::get<std::int64_t>(spec.parameters(2)[1]));
  EXPECT_TRUE(std::holds_alternative<std::monostate>(ok[4]));  // no message
  EXPECT_TRUE(std::holds_alternative<std::monostate>(ok[5]));  // no failure time
  EXPECT_EQ(std::get<double>(ok[7]), 1.25e-3);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(ok[8]));  // NaN: NULL
  EXPECT_EQ(std::get<std::int64_t>(ok[9]), 1842);              // a count: INTEGER

  sw::Database other(dir / "sweep.sqlite");
  try {
    other.prepare(small_spec("6"));
    ADD_FAILURE() << "another seed was accepted";
  } catch (const sw::SpecMismatch& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("made from 'db.toml'"), std::string::npos) << what;
    EXPECT_NE(what.find("stored `seed    = 5`, now `seed    = 6`"), std::string::npos) << what;
  }
  sw::write_csv(t, dir / "variants.csv");
  std::ifstream csv(dir / "variants.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  EXPECT_EQ(header.rfind("variant,plant.mismatch,disturbance.white_noise.seed,status,", 0), 0u);
  EXPECT_NE(first.find(",failed,\"IDA failed at t = 0.5 s, badly\",0.5,"), std::string::npos) << first;
  std::filesystem::remove_all(dir);
}

}  // namespace
