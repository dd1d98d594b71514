// The DDS-free parts of `teleop`: the hz/delay windows and the run lookup by run.json.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "run_lookup.hpp"
#include "temp_dir.hpp"
#include "topic_stats.hpp"

namespace teleop::cli {
namespace {

TEST(Window, FiguresOfTheNewestValuesOnly) {
  Window w(3);
  EXPECT_EQ(w.figures().samples, 0u);
  for (double v : {100.0, 1.0, 2.0, 3.0}) w.add(v);  // 100 falls out of the window
  const auto f = w.figures();
  EXPECT_EQ(f.samples, 3u);
  EXPECT_DOUBLE_EQ(f.mean, 2.0);
  EXPECT_DOUBLE_EQ(f.min, 1.0);
  EXPECT_DOUBLE_EQ(f.max, 3.0);
  EXPECT_NEAR(f.stddev, std::sqrt(2.0 / 3.0), 1e-15);
}

TEST(RateMeter, PeriodsBySourceAndArrivalAndGapsBySequenceNumber) {
  RateMeter m(100);
  // Stamped every 1 ms, arriving every 2 ms; sequence 1, 2, 5 (two missing), 6.
  const uint64_t seq[] = {1, 2, 5, 6};
  for (int i = 0; i < 4; ++i) m.add(1'000'000LL * i, 2'000'000LL * i, seq[i]);
  EXPECT_EQ(m.samples(), 4u);
  EXPECT_EQ(m.sequence_gaps(), 2u);
  EXPECT_EQ(m.source_periods().samples, 3u);
  EXPECT_NEAR(m.source_periods().mean, 1e-3, 1e-15);
  EXPECT_NEAR(m.arrival_periods().mean, 2e-3, 1e-15);
  RateMeter no_sequence(10);  // a type without a sequence number counts no gaps
  no_sequence.add(0, 0, std::nullopt);
  no_sequence.add(5, 5, std::nullopt);
  EXPECT_EQ(no_sequence.sequence_gaps(), 0u);
}

TEST(RunLookup, ReadsRunJsonAndNamesAMissingOrBadOne) {
  teleop::test::TempDir dir;
  std::filesystem::create_directories(dir.path() / "r1");
  std::ofstream(dir.path() / "r1" / "run.json")
      << R"({"run_id": "r1", "domain": 42, "partition": "r1", "launcher_pid": 0, "scenario": "s", "time_mode": "lockstep"})";
  const auto r = read_run(dir.path(), "r1");
  EXPECT_EQ(r.domain, 42);
  EXPECT_EQ(r.partition, "r1");
  EXPECT_EQ(r.time_mode, "lockstep");
  EXPECT_FALSE(r.finished);
  EXPECT_FALSE(r.launcher_alive);
  ASSERT_EQ(local_runs(dir.path()).size(), 1u);
  try {
    read_run(dir.path(), "nope");
    FAIL() << "a missing run was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nope/run.json: cannot open"), std::string::npos) << e.what();
  }
  std::filesystem::create_directories(dir.path() / "bad");
  std::ofstream(dir.path() / "bad" / "run.json") << R"({"run_id": "bad"})";
  EXPECT_THROW(read_run(dir.path(), "bad"), std::runtime_error);
}

}  // namespace
}  // namespace teleop::cli
