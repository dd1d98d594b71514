// The real-time options of a service (docs/scenario.md: realtime_priority, lock_memory,
// cpu_affinity, log_writer_cpu_affinity) reach the real processes: each service's loop.json says
// what it got. Run as root (as CI does), SCHED_FIFO and mlockall are granted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "process.hpp"

namespace teleop::itest {
namespace {

TEST(RealtimeOptions, EachServiceRunsWithTheSchedulingMemoryLockAndCpusItAskedFor) {
  const auto run = launch(source_path("tests/integration/scenarios/realtime_options.yaml"), "realtime_options");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  const auto& loops = run.summary["loops"];
  const bool root = ::geteuid() == 0;
  const auto& station = loops["station"]["scheduling"];
  EXPECT_EQ(station["policy"], "other") << station.dump();
  EXPECT_EQ(station["memory_locked"], false) << station.dump();
  EXPECT_EQ(station["cpus"], nlohmann::json::array({0})) << station.dump();
  const auto& controller = loops["controller"]["scheduling"];
  EXPECT_EQ(controller["memory_locked"], false) << controller.dump();
  EXPECT_GE(controller["cpus"].size(), 1u) << controller.dump();
  const auto& plant = loops["plant"]["scheduling"];
  EXPECT_EQ(plant["log_writer_cpus"], nlohmann::json::array({0})) << plant.dump();
  if (root) {
    EXPECT_EQ(controller["policy"], "fifo") << controller.dump();
    EXPECT_EQ(controller["priority"], 30) << controller.dump();
    EXPECT_EQ(plant["policy"], "fifo") << plant.dump();
    EXPECT_EQ(plant["memory_locked"], true) << plant.dump();
    // The launcher outranks its FIFO services (process/realtime_priority.hpp), yet the station it
    // started, which asks for no priority, runs normally (checked above).
    EXPECT_NE(run.launcher.output.find("supervising at SCHED_FIFO 31, above the services' 30"), std::string::npos)
        << run.launcher.output;
  }
  // The pinned writer still wrote the plant's whole log.
  EXPECT_GT(run.summary["samples"]["plant"]["csv_rows"].get<int>(), 2500) << run.summary["samples"].dump();
}

TEST(RealtimeOptions, ACpuTheHostDoesNotHaveStopsTheRunNamingTheField) {
  std::ifstream in(source_path("tests/integration/scenarios/realtime_options.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string from = "    cpu_affinity: [0]", to = "    cpu_affinity: [1000]";
  ASSERT_NE(s.find(from), std::string::npos);
  s.replace(s.find(from), from.size(), to);
  const auto dir = fresh_dir("realtime_options_bad_cpu");
  const auto file = dir / "scenario.yaml";
  std::ofstream(file) << s;
  const auto run = launch(file.string(), "realtime_options_bad_cpu_run");
  EXPECT_NE(run.launcher.exit_code, 0) << run.launcher.output;
  EXPECT_NE(run.launcher.output.find("services.station.cpu_affinity: CPU 1000 does not exist on this host"),
            std::string::npos)
      << run.launcher.output;
}

}  // namespace
}  // namespace teleop::itest
