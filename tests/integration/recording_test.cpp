// The traffic recorder on a real run, verified by a reader that is not ours: teleop_record, started
// before seed002_exp2 on the run's domain, follows the run's partition and records every topic; the
// npm packages @mcap/core and @foxglove/omgidl-serialization (tests/integration/mcap_reader, installed
// by deploy/setup) read the file back, and every count and every master/measured_cp position is
// checked against the services' CSVs. A second run without the recorder gives the same figures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <iostream>
#include <string>

#include "config/scenario.hpp"
#include "process.hpp"
#include "runfolder/disk_budget.hpp"

namespace teleop::itest {
namespace {

nlohmann::json last_json_line(const std::string& text, const std::string& prefix) {
  const auto at = text.rfind(prefix);
  if (at == std::string::npos) return nullptr;
  const auto end = text.find('\n', at);
  return nlohmann::json::parse(text.substr(at + prefix.size(), end == std::string::npos ? end : end - at - prefix.size()));
}

TEST(Recording, Seed002Exp2RecordedToMcapReadsBackWithTheNpmReaderSampleForSampleAgainstTheCsvs) {
  namespace fs = std::filesystem;
  const fs::path reader_dir = source_path("tests/integration/mcap_reader");
  ASSERT_TRUE(fs::exists(reader_dir / "node_modules" / "@mcap" / "core"))
      << "the npm reader is not installed: run deploy/setup (npm ci in " << reader_dir << ")";
  const int domain = 201 + static_cast<int>(::getpid() % 32);  // the launcher's default is 1 + pid % 200
  const fs::path dir = fresh_dir("recording");
  const fs::path file = dir / "traffic.mcap";
  Background recorder(executable("teleop_record") + " --domain " + std::to_string(domain) + " --out " + file.string(),
                      dir / "recorder.log");
  ASSERT_TRUE(recorder.wait_for("recorder: recording domain", std::chrono::seconds(10))) << recorder.log();
  const auto launcher = run_command(executable("teleop_launch") + " " + source_path("deploy/scenarios/seed002_exp2.yaml") +
                                    " --no-progress --domain " + std::to_string(domain) + " --run-dir " +
                                    (dir / "run").string());
  ASSERT_EQ(launcher.exit_code, 0) << launcher.output;
  EXPECT_EQ(recorder.stop(SIGINT), 0) << recorder.log();
  const auto rec = last_json_line(recorder.log(), "recorder: summary ");
  ASSERT_FALSE(rec.is_null()) << recorder.log();
  const auto summary = read_json(dir / "run" / "summary.json");
  EXPECT_EQ(rec["partition"], summary["run"]["partition"]);

  const auto read = run_command("node " + (reader_dir / "read_mcap.mjs").string() + " " + file.string() +
                                " --topic master/measured_cp 2>" + (dir / "reader.err").string());
  ASSERT_EQ(read.exit_code, 0) << read.output;
  const auto mcap = nlohmann::json::parse(read.output);
  ASSERT_TRUE(mcap["complete"].get<bool>()) << mcap.dump().substr(0, 2000);
  EXPECT_FALSE(mcap.contains("error")) << mcap["error"];
  EXPECT_EQ(mcap["statistics"]["message_count"], rec["messages"]);
  EXPECT_EQ(mcap["indexed_message_count"], rec["messages"]);

  // Per topic, the messages of its one writer against the CSV rows of the service that wrote it.
  const fs::path run = dir / "run";
  const auto station = read_csv(run / "station.csv");
  const auto plant = read_csv(run / "plant.csv");
  const auto controller = read_csv(run / "controller.csv");
  const std::map<std::string, std::size_t> expected = {
      {"master/measured_cp", station.rows.size()}, {"master/measured_js", station.rows.size()},
      {"master/setpoint_cp", station.rows.size()}, {"slave/measured_js", plant.rows.size()},
      {"slave/measured_cp", plant.rows.size()},    {"slave/servo_jf", controller.rows.size()}};
  std::map<std::string, std::size_t> counts, channels;
  for (const auto& c : mcap["channels"]) {
    counts[c["topic"]] += c["count"].get<std::size_t>();
    ++channels[c["topic"]];
    EXPECT_EQ(c["message_encoding"], "cdr");
    EXPECT_EQ(c["metadata"]["partition"], summary["run"]["partition"]);
    EXPECT_EQ(c["metadata"]["writer_guid"].get<std::string>().size(), 32U) << c.dump();
  }
  for (const auto& [topic, n] : expected) {
    EXPECT_EQ(channels[topic], 1U) << topic;
    EXPECT_EQ(counts[topic], n) << topic;
    EXPECT_EQ(rec["topics"][topic]["messages"], n) << topic;
  }
  // Every master/measured_cp sample's position is the station's tip in the row of its tick
  // (sequence_number = tick + 1); the CSV prints 10 significant digits.
  const auto& cp = mcap["messages"]["master/measured_cp"];
  ASSERT_EQ(cp.size(), station.rows.size());
  std::size_t mismatched = 0;
  for (const auto& m : cp) {
    const auto seq = std::stoull(m["message"]["sequence_number"].get<std::string>());
    const std::size_t row = seq - 1;
    ASSERT_LT(row, station.rows.size());
    ASSERT_EQ(station.number(row, "tick"), static_cast<double>(row));
    const char* cols[] = {"tip_x", "tip_y", "tip_z"};
    for (int k = 0; k < 3; ++k) {
      const double recorded = m["message"]["position"][k].get<double>();
      const double csv = station.number(row, cols[k]);
      if (std::abs(recorded - csv) > 1e-9 * std::abs(csv) + 1e-15) ++mismatched;
    }
    EXPECT_EQ(m["publish_time"].get<std::string>(), m["message"]["source_time_ns"].get<std::string>());
  }
  EXPECT_EQ(mismatched, 0U);

  // The recorder's cost, and the run's figures against a run without it (lockstep: equal).
  const auto bare = launch_seed("seed002_exp2");
  ASSERT_EQ(bare.launcher.exit_code, 0) << bare.launcher.output;
  EXPECT_EQ(control_figures(summary), control_figures(bare.summary));
  std::cout << "recorder: cpu " << rec["cpu_s"] << " s, max rss " << rec["max_rss_kib"] << " KiB, wall "
            << rec["wall_s"] << " s, file " << fs::file_size(file) << " bytes, " << rec["messages"] << " messages in "
            << rec["chunks"] << " chunks over " << rec["span_s"] << " s" << std::endl;
  for (const auto& [topic, t] : rec["topics"].items())
    std::cout << "  " << topic << ": " << t["messages"] << " messages, " << t["channels"] << " channels, "
              << t["bytes_per_s"] << " B/s" << std::endl;
  std::cout << "tracking with recorder: " << summary["tracking"].dump() << "\ntracking without: "
            << bare.summary["tracking"].dump() << std::endl;
}

}  // namespace
}  // namespace teleop::itest

namespace teleop::itest {
namespace {

// `record: true`: the launcher starts teleop_record before the services and stops it after them;
// traffic.mcap is in the run folder, the npm reader reads it whole, and each topic has the samples
// its writer's CSV logged.
TEST(Recording, RecordTrueInTheScenarioPutsTrafficMcapInTheRunFolder) {
  namespace fs = std::filesystem;
  const fs::path reader_dir = source_path("tests/integration/mcap_reader");
  ASSERT_TRUE(fs::exists(reader_dir / "node_modules" / "@mcap" / "core"))
      << "the npm reader is not installed: run deploy/setup (npm ci in " << reader_dir << ")";
  const fs::path dir = fresh_dir("record_true");
  std::ifstream in(source_path("deploy/scenarios/seed002_exp2.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const auto at = yaml.find("duration_s: 10\n");
  ASSERT_NE(at, std::string::npos);
  yaml.insert(at, "record: true\n");
  std::ofstream(dir / "exp2_recorded.yaml") << yaml;
  const itest::Run run = launch((dir / "exp2_recorded.yaml").string(), "record_true_run");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  const auto& recording = run.summary["run"]["recording"];
  ASSERT_TRUE(recording.is_object()) << run.summary["run"].dump(2);
  EXPECT_TRUE(recording["closed"].get<bool>()) << recording.dump();
  EXPECT_EQ(recording["file"], (run.dir / "traffic.mcap").string());
  const auto read = run_command("node " + (reader_dir / "read_mcap.mjs").string() + " " + (run.dir / "traffic.mcap").string() +
                                " --first 0 2>" + (dir / "reader.err").string());
  ASSERT_EQ(read.exit_code, 0) << read.output;
  const auto mcap = nlohmann::json::parse(read.output);
  EXPECT_TRUE(mcap["complete"].get<bool>());
  EXPECT_EQ(mcap["statistics"]["message_count"], recording["summary"]["messages"]);
  std::map<std::string, uint64_t> per_topic;
  for (const auto& c : mcap["channels"]) per_topic[c["topic"].get<std::string>()] += c["count"].get<uint64_t>();
  const auto rows = [&](const char* service) { return read_csv(run.dir / (std::string(service) + ".csv")).rows.size(); };
  EXPECT_EQ(per_topic["master/measured_cp"], rows("station"));
  EXPECT_EQ(per_topic["slave/measured_js"], rows("plant"));
  EXPECT_EQ(per_topic["slave/servo_jf"], rows("controller"));
  EXPECT_EQ(per_topic["run_control"], 1u);
  // The launcher's disk budget bounds the recording's files (runfolder/disk_budget.hpp).
  const auto scenario = config::load_scenario(dir / "exp2_recorded.yaml");
  std::vector<const config::ServiceConfig*> services;
  for (const auto& svc : scenario.services) services.push_back(&svc);
  const auto budget = runfolder::estimate_run_bytes(scenario, services, true);
  for (const char* name : {"traffic.mcap", "recorder.log", "run.json"}) {
    const auto it = std::find_if(budget.files.begin(), budget.files.end(), [&](const auto& f) { return f.file == name; });
    ASSERT_NE(it, budget.files.end()) << name;
    EXPECT_LE(fs::file_size(run.dir / name), it->bytes) << name << " (" << it->how << ")";
  }
}

}  // namespace
}  // namespace teleop::itest
