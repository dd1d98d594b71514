// Replay of a recorded run, over real DDS between real processes:
//  * A station with `replay:` (docs/recording.md#replay) publishes the recorded master of a lockstep
//    seed002_exp2 run to a new controller and plant: in lockstep they give the original run's slave
//    figures exactly, and every row of the plant's CSV is the original's.
//  * `teleop replay` publishes a recording again at 4x its pace into a partition of its own, where
//    teleop_record takes it: each replayed sample has the original's values, restamped to its replay.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "process.hpp"

namespace teleop::itest {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// seed002_exp2 for `duration_s` seconds, with `station` as its station section (or the original's).
std::string exp2_yaml(double duration_s, const std::string& extra_top, const std::string& station = "") {
  std::string yaml = read_text(source_path("deploy/scenarios/seed002_exp2.yaml"));
  yaml = extra_top + with_duration(yaml, duration_s);
  if (!station.empty()) {
    const auto from = yaml.find("  station:\n");
    const auto to = yaml.find("  controller:\n");
    EXPECT_TRUE(from != std::string::npos && to != std::string::npos);
    yaml.replace(from, to - from, station);
  }
  return yaml;
}

/// The rows of `service`'s CSV of `run` with every run-clock column (`t_ns`, `*_t_ns`) made relative
/// to the run's start: equal for two lockstep runs that computed the same.
std::vector<std::vector<std::string>> rows_from_start(const itest::Run& run, const std::string& service) {
  const auto csv = read_csv(run.dir / (service + ".csv"));
  const int64_t start = run.summary["loops"][service]["start_time_ns"].get<int64_t>();
  auto rows = csv.rows;
  for (std::size_t c = 0; c < csv.header.size(); ++c) {
    const auto& name = csv.header[c];
    if (name != "t_ns" && !name.ends_with("_t_ns")) continue;
    for (auto& r : rows)
      if (r[c] != "0") r[c] = std::to_string(std::stoll(r[c]) - start);
  }
  return rows;
}

TEST(Replay, AStationReplayingARecordedMasterGivesTheOriginalSlaveFiguresInLockstep) {
  const fs::path dir = fresh_dir("replay_station");
  std::ofstream(dir / "original.yaml") << exp2_yaml(5, "record: true\n");
  const itest::Run original = launch((dir / "original.yaml").string(), "replay_original");
  ASSERT_EQ(original.launcher.exit_code, 0) << original.launcher.output;
  const fs::path recording = original.dir / "traffic.mcap";
  ASSERT_TRUE(fs::exists(recording));

  const std::string station = "  station:\n    kind: station\n    robot: master\n    rate_hz: 1000\n    phase_s: 0.0006\n"
                              "    replay:\n      file: " + recording.string() + "\n\n";
  std::ofstream(dir / "replayed.yaml") << exp2_yaml(5, "", station);
  const itest::Run replayed = launch((dir / "replayed.yaml").string(), "replay_replayed");
  ASSERT_EQ(replayed.launcher.exit_code, 0) << replayed.launcher.output;
  ASSERT_EQ(replayed.summary["run"]["status"], "completed") << replayed.summary["run"].dump(2);

  // The slave's figures and every plant row are the original's, bit for bit (lockstep).
  EXPECT_EQ(replayed.summary["tracking"]["slave"], original.summary["tracking"]["slave"]);
  EXPECT_FALSE(original.summary["tracking"]["slave"].is_null()) << original.summary["tracking"].dump();
  const auto plant = rows_from_start(original, "plant");
  ASSERT_EQ(plant.size(), rows_from_start(replayed, "plant").size());
  for (const char* service : {"plant", "controller", "station"})
    EXPECT_TRUE(rows_from_start(original, service) == rows_from_start(replayed, service))
        << "a row of " << service << ".csv differs from the original run's";

  // The station played every recorded sample once.
  const auto& report = replayed.summary["loops"]["station"]["replay"];
  ASSERT_TRUE(report.is_object()) << replayed.summary["loops"]["station"].dump(2);
  for (const char* topic : {"master/measured_js", "master/measured_cp", "master/setpoint_cp"}) {
    EXPECT_EQ(report["topics"][topic]["played"], report["topics"][topic]["recorded"]) << topic;
    EXPECT_EQ(report["topics"][topic]["recorded"].get<std::size_t>(), plant.size()) << topic;
  }
  std::cout << "original: " << original.summary["tracking"]["slave"].dump() << "\nreplayed: "
            << replayed.summary["tracking"]["slave"].dump() << std::endl;
}

TEST(Replay, TeleopReplayPublishesARecordingAgainRestampedAtItsPace) {
  const fs::path reader_dir = source_path("tests/integration/mcap_reader");
  ASSERT_TRUE(fs::exists(reader_dir / "node_modules" / "@mcap" / "core")) << "run deploy/setup (npm ci in " << reader_dir << ")";
  const fs::path dir = fresh_dir("teleop_replay");
  std::ofstream(dir / "original.yaml") << exp2_yaml(4, "record: true\n");
  const itest::Run original = launch((dir / "original.yaml").string(), "teleop_replay_original");
  ASSERT_EQ(original.launcher.exit_code, 0) << original.launcher.output;

  const int domain = 233 - 1 - static_cast<int>(::getpid() % 16);
  const std::string partition = "replay-" + std::to_string(::getpid());
  const fs::path again = dir / "again.mcap";
  Background recorder(executable("teleop_record") + " --domain " + std::to_string(domain) + " --partition " + partition +
                          " --out " + again.string(),
                      dir / "recorder.log");
  ASSERT_TRUE(recorder.wait_for("recorder: recording domain", std::chrono::seconds(10))) << recorder.log();
  const auto replay = run_command(executable("teleop") + " replay " + (original.dir / "traffic.mcap").string() +
                                  " --domain " + std::to_string(domain) + " --partition " + partition +
                                  " --topics master/measured_cp slave/servo_jf --speed 4 --wait-readers 10");
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  ASSERT_EQ(recorder.stop(SIGINT), 0) << recorder.log();
  const auto at = replay.output.rfind("replay: summary ");
  ASSERT_NE(at, std::string::npos) << replay.output;
  const auto summary = nlohmann::json::parse(replay.output.substr(at + 16, replay.output.find('\n', at) - at - 16));
  const auto station = read_csv(original.dir / "station.csv");
  EXPECT_EQ(summary["written"]["master/measured_cp"].get<std::size_t>(), station.rows.size());
  EXPECT_EQ(summary["written"]["slave/servo_jf"].get<std::size_t>(), read_csv(original.dir / "controller.csv").rows.size());
  EXPECT_FALSE(summary["written"].contains("run_control")) << "the run's machinery is never replayed";
  // (Its pace is host-clock timing: printed, never asserted. The order is checked below.)
  std::cout << "teleop replay: " << summary["recorded_s"] << " s recorded replayed in " << summary["wall_s"]
            << " s at speed 4" << std::endl;

  // What the recorder took is the original master, sample for sample, stamped when replayed.
  const auto read = run_command("node " + (reader_dir / "read_mcap.mjs").string() + " " + again.string() +
                                " --topic master/measured_cp 2>" + (dir / "reader.err").string());
  ASSERT_EQ(read.exit_code, 0) << read.output;
  const auto mcap = nlohmann::json::parse(read.output);
  const auto& cp = mcap["messages"]["master/measured_cp"];
  ASSERT_EQ(cp.size(), station.rows.size());
  const int64_t recorded_start = std::stoll(station.rows.front().at(station.col("t_ns")));
  std::size_t mismatched = 0;
  int64_t previous = 0;
  for (const auto& m : cp) {
    const std::size_t row = std::stoull(m["message"]["sequence_number"].get<std::string>()) - 1;
    ASSERT_LT(row, station.rows.size());
    const char* cols[] = {"tip_x", "tip_y", "tip_z"};
    for (int k = 0; k < 3; ++k)
      if (std::abs(m["message"]["position"][k].get<double>() - station.number(row, cols[k])) >
          1e-9 * std::abs(station.number(row, cols[k])) + 1e-15)
        ++mismatched;
    const int64_t stamp = std::stoll(m["message"]["source_time_ns"].get<std::string>());
    EXPECT_EQ(m["publish_time"].get<std::string>(), std::to_string(stamp));
    EXPECT_GT(stamp, recorded_start) << "not restamped";
    EXPECT_GE(stamp, previous);
    previous = stamp;
  }
  EXPECT_EQ(mismatched, 0U);
}

}  // namespace
}  // namespace teleop::itest
