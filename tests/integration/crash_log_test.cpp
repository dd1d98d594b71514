// Logs that survive a crash (issue 12): seed002_exp2 in real time, the plant SIGKILLed 2.55 s into
// the run by the test. Its CSV must end on a whole row near the kill, summary.json must mark its log
// truncated with its end time and give no tracking figures from the cut window, and no summary or
// loop.json may be empty.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <iostream>
#include <iterator>
#include <regex>
#include <thread>

#include "analysis/csv_table.hpp"
#include "process.hpp"
#include "runfolder/schema.hpp"

namespace teleop::itest {
namespace {

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string file_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(CrashLogs, KilledPlantLeavesWholeRowsUpToTheKillAndATruncatedSummary) {
  const auto dir = fresh_dir("plant-kill");
  const auto run_dir = dir / "run";
  Background launcher(executable("teleop_launch") + " " + source_path("deploy/scenarios/seed002_exp2.yaml") +
                          " --no-progress --time realtime --run-dir " + run_dir.string(),
                      dir / "launcher.log");
  ASSERT_TRUE(launcher.wait_for("RUN_START", std::chrono::seconds(60))) << launcher.log();
  std::smatch m;
  const std::string log = launcher.log();
  ASSERT_TRUE(std::regex_search(log, m, std::regex(R"(started plant \(pid (\d+)\))"))) << log;
  const pid_t plant = static_cast<pid_t>(std::stol(m[1]));
  ASSERT_TRUE(std::regex_search(log, m, std::regex(R"(from start_time_ns (\d+))"))) << log;
  const std::int64_t start_ns = std::stoll(m[1]);

  // 2.55 s into the 10 s run, on the run clock (CLOCK_REALTIME on one host): half way into a
  // 100 ms chunk of rows (with the former 1000-row chunks, 550 ms after the last hand-over).
  while (realtime_ns() < start_ns + 2'550'000'000) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const std::int64_t kill_ns = realtime_ns();
  ASSERT_EQ(::kill(plant, SIGKILL), 0);
  const auto code = launcher.wait_exit(std::chrono::seconds(60));
  ASSERT_TRUE(code) << launcher.log();
  EXPECT_EQ(*code, 1) << launcher.log();

  // plant.csv: every line a whole row, the last one with its newline, reaching close to the kill.
  const std::string csv = file_text(run_dir / "plant.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n') << "plant.csv ends inside a row: ..." << csv.substr(csv.size() - std::min<std::size_t>(csv.size(), 200));
  const auto table = analysis::CsvTable::read(run_dir / "plant.csv");
  EXPECT_FALSE(table.cut_last_line());
  EXPECT_EQ(table.skipped_rows(), 0u);
  ASSERT_GT(table.rows(), 0u);
  const std::int64_t last_ns = table.col_i64(runfolder::csv::t_ns).back();
  const double lost_s = static_cast<double>(kill_ns - last_ns) * 1e-9;
  std::cout << "plant killed at " << static_cast<double>(kill_ns - start_ns) * 1e-9 << " s; plant.csv: "
            << table.rows() << " whole rows, the last at " << static_cast<double>(last_ns - start_ns) * 1e-9
            << " s: " << lost_s * 1e3 << " ms before the kill (at most 100 ms of rows wait in the loop's chunk)"
            << std::endl;
  EXPECT_GE(lost_s, 0.0);
  // 100 ms of rows in the chunk being filled, plus a few periods; the writer thread (SCHED_OTHER)
  // may lag on a loaded host, hence the margin: the exact figure is printed above.
  EXPECT_LT(lost_s, 0.1 + 0.1) << "plant.csv lost more than the chunk being filled";

  // summary.json: whole, the plant's log truncated at its last row, tracking without figures.
  const std::string summary_text = file_text(run_dir / "summary.json");
  ASSERT_FALSE(summary_text.empty()) << "summary.json is empty";
  const auto s = nlohmann::json::parse(summary_text);
  EXPECT_EQ(s["run"]["status"].get<std::string>().rfind("failed: supervise: service 'plant'", 0), 0u) << s["run"].dump();
  const auto& plant_log = s["services"]["plant"]["log"];
  EXPECT_EQ(plant_log["truncated"], true) << plant_log.dump();
  EXPECT_EQ(plant_log["cut_last_line"], false) << plant_log.dump();
  EXPECT_EQ(plant_log["rows"], table.rows());
  EXPECT_NEAR(plant_log["ends_at_s"].get<double>(), static_cast<double>(last_ns - start_ns) * 1e-9, 1e-9);
  std::cout << "services: " << s["services"].dump() << std::endl;
  for (const char* robot : {"slave", "master"}) {
    const auto& t = s["tracking"][robot];
    EXPECT_TRUE(t["rms_mm"].is_null()) << robot << ": " << t.dump();
    EXPECT_EQ(t["window"]["truncated"], true) << robot << ": " << t.dump();
    EXPECT_NE(t["error"].get<std::string>().find("truncated: "), std::string::npos) << t.dump();
    std::cout << robot << " tracking: " << t.dump() << std::endl;
  }
  EXPECT_EQ(s["tracking"]["slave"]["window"]["truncated_by"], "plant");
  const std::string out = launcher.log();
  EXPECT_NE(out.find("slave        truncated: plant log ends at"), std::string::npos) << out;
  EXPECT_NE(out.find("log plant: truncated: ends at"), std::string::npos) << out;

  // Every loop.json there is whole (written atomically); the killed plant wrote none.
  EXPECT_FALSE(std::filesystem::exists(run_dir / "plant.loop.json"));
  int loops = 0;
  for (const auto& entry : std::filesystem::directory_iterator(run_dir)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "a temporary file remains: " << name;
    if (name.size() < 10 || name.compare(name.size() - 10, 10, ".loop.json") != 0) continue;
    ++loops;
    const std::string text = file_text(entry.path());
    ASSERT_FALSE(text.empty()) << name << " is empty";
    EXPECT_NO_THROW((void)nlohmann::json::parse(text)) << name;
  }
  EXPECT_EQ(loops, 2) << "station and controller stopped cleanly";
}

}  // namespace
}  // namespace teleop::itest
