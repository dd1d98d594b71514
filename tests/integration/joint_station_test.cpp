// A joint-space station (reference.space: joint) as a real process: run by the launcher, it
// logs the joint step tick by tick and the run analysis copes with a station without a device;
// run on its own, its setpoint_js samples, read over DDS by this test, are the logged setpoints
// with the documented stamps.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

#include "dds/env.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "process.hpp"
#include "runfolder/schema.hpp"
#include "runtime/messages.hpp"

namespace teleop::itest {
namespace {

using namespace std::chrono_literals;

const std::string kScenario = "tests/integration/scenarios/joint_station_step.yaml";
const double kStart[3] = {0.05, 0, 0};  // the robot's initial_q
const double kTarget[3] = {0.1, 0.1, -0.1};
constexpr double kStepTimeS = 1.0;
constexpr int64_t kPeriodNs = 1'000'000;
constexpr int64_t kClockOffsetNs = 250'000'000;

/// One row of the station's CSV.
struct Row {
  int64_t t_ns = 0, tick = 0;
  double qd[3] = {}, dqd[3] = {};
};

/// The rows of `<dir>/station.csv`, whose header must be the schema's joint_station columns for 3 joints
/// (t_ns, tick, qd0..2, dqd0..2: no master columns); cells read by column name.
std::vector<Row> read_log(const std::filesystem::path& file) {
  namespace csv_col = runfolder::csv;
  std::string expected;
  for (const auto& c : runfolder::columns("joint_station", 3)) expected += (expected.empty() ? "" : ",") + c.name;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, expected);
  std::map<std::string, std::size_t> at;
  {
    std::istringstream cells(line);
    std::size_t k = 0;
    for (std::string c; std::getline(cells, c, ',');) at[c] = k++;
  }
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::vector<std::string> c;
    for (std::string cell; std::getline(cells, cell, ',');) c.push_back(cell);
    if (c.size() != at.size()) continue;
    Row r;
    r.t_ns = std::stoll(c[at.at(csv_col::t_ns)]);
    r.tick = std::stoll(c[at.at(csv_col::tick)]);
    for (int i = 0; i < 3; ++i) {
      r.qd[i] = std::stod(c[at.at(csv_col::joint(csv_col::qd, i))]);
      r.dqd[i] = std::stod(c[at.at(csv_col::joint(csv_col::dqd, i))]);
    }
    rows.push_back(r);
  }
  return rows;
}

/// Every row is the step at its tick's nominal time (exactly: the values are copied, not computed).
void expect_step(const std::vector<Row>& rows) {
  // A real-time run: how many of the 2001 deadlines ran depends on the host's load, so only that
  // both sides of the step ran is required; every row's value is checked exactly.
  ASSERT_GT(rows.size(), 2u);
  int before = 0, after = 0;
  for (const auto& r : rows) {
    // The tick's nominal time as the loop computes it (Tick::time_s, phase 0).
    const bool stepped = static_cast<double>(r.tick * kPeriodNs) * 1e-9 >= kStepTimeS;
    (stepped ? after : before)++;
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(r.qd[i], stepped ? kTarget[i] : kStart[i]) << "tick " << r.tick << " joint " << i;
      ASSERT_EQ(r.dqd[i], 0.0) << "tick " << r.tick;
    }
  }
  EXPECT_GT(before, 0);
  EXPECT_GT(after, 0);
}

TEST(JointStation, LauncherRunLogsTheStepAndTheAnalysisSkipsTheDevicelessStation) {
  const auto dir = fresh_dir("joint-station-launch") / "run";
  const auto run = run_command(executable("teleop_launch") + " " + source_path(kScenario) + " --no-progress --run-dir " +
                               dir.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto summary = read_json(dir / "summary.json");
  EXPECT_EQ(summary["run"]["status"], "completed") << summary["run"].dump(2);
  EXPECT_TRUE(summary["errors"].empty()) << summary["errors"].dump(2);
  // The robot is only commanded: no tip to track, said so instead of failing.
  const auto& arm = summary["tracking"]["arm"];
  EXPECT_TRUE(arm["rms_mm"].is_null()) << arm.dump();
  EXPECT_NE(arm["error"].get<std::string>().find("joint-space station"), std::string::npos) << arm.dump();
  const auto rows = read_log(dir / "station.csv");
  expect_step(rows);
  EXPECT_EQ(summary["samples"]["station"]["csv_rows"], rows.size());
  const auto loop = read_json(dir / "station.loop.json");
  EXPECT_EQ(loop["setpoints_published"], rows.size());
}

TEST(JointStation, SetpointJsOverDdsIsTheLoggedStepWithBothStamps) {
  const auto dir = fresh_dir("joint-station-dds");
  const int domain = 100 + getpid() % 100;
  const std::string partition = "joint-station-" + std::to_string(getpid());
  dds::use_default_config_if_unset();
  // The reader exists before the station does, so discovery has the 100 ms between READY and the
  // loop's start to match it.
  dds::Participant participant(static_cast<uint32_t>(domain), partition);
  dds::Topic<teleop_msg_JointState> topic(participant, "arm/setpoint_js");
  dds::Reader<teleop_msg_JointState> reader(participant, topic, dds::qos_profile("telemetry"));

  const std::string command = executable("teleop_station") + " --scenario " + source_path(kScenario) +
                              " --name station --autostart --domain " + std::to_string(domain) + " --partition " +
                              partition + " --log-dir " + dir.string() + " 2>" + (dir / "station.err").string();
  FILE* station = popen(command.c_str(), "r");
  ASSERT_NE(station, nullptr);
  char line[256];
  ASSERT_NE(fgets(line, sizeof line, station), nullptr) << "station printed nothing";
  ASSERT_EQ(std::string(line), "READY station\n");

  struct Received {
    teleop_msg_JointState sample;
    int64_t dds_source_ns;
  };
  std::map<uint64_t, Received> received;  // by sequence number
  const auto deadline = std::chrono::steady_clock::now() + 6s;
  auto idle_since = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < deadline) {
    reader.wait_for_data(100ms);
    const auto n = reader.take_each([&](const teleop_msg_JointState& s, const dds::SampleMeta& m) {
      received[s.sequence_number] = {s, m.source_timestamp_ns};
    });
    if (n > 0) idle_since = std::chrono::steady_clock::now();
    // The run lasts 2 s: once samples came and stopped for 0.5 s, the station is done.
    if (!received.empty() && std::chrono::steady_clock::now() - idle_since > 500ms) break;
  }
  while (fgets(line, sizeof line, station) != nullptr) {
  }
  const int status = pclose(station);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "station exit status " << status;

  const auto rows = read_log(dir / "station.csv");
  expect_step(rows);
  std::cout << "setpoint_js: " << received.size() << " samples received of " << rows.size() << " ticks" << std::endl;
  // Sample k (sequence numbers from 1, one per tick) is row k - 1; a few early ones may precede
  // the match.
  ASSERT_GT(received.size(), rows.size() - 200) << "samples lost on a reliable link";
  EXPECT_EQ(received.rbegin()->first, rows.size()) << "the last sample is the last tick's";
  for (const auto& [seq, r] : received) {
    ASSERT_GE(seq, 1u);
    ASSERT_LE(seq, rows.size());
    const Row& row = rows[seq - 1];
    const auto& s = r.sample;
    ASSERT_TRUE(runtime::same_robot(s.robot_id, "arm")) << s.robot_id;
    ASSERT_EQ(s.joint_count, 3);
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(s.position[i], row.qd[i]) << "seq " << seq;
      ASSERT_EQ(s.velocity[i], row.dqd[i]) << "seq " << seq;
      ASSERT_EQ(s.effort[i], 0.0);
    }
    for (int i = 3; i < 7; ++i) ASSERT_EQ(s.position[i], 0.0);
    // Message stamp: the application clock (wall + clock_offset_s); DDS source stamp: the wall clock.
    ASSERT_EQ(s.source_time_ns, row.t_ns + kClockOffsetNs) << "seq " << seq;
    ASSERT_EQ(r.dds_source_ns, row.t_ns) << "seq " << seq;
  }
  // The step itself arrived.
  EXPECT_EQ(received.rbegin()->second.sample.position[1], kTarget[1]);
}

}  // namespace
}  // namespace teleop::itest
