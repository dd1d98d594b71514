// The real plant process receives corrupt and valid effort commands over DDS from this test:
// corrupt samples are dropped and counted per reason and never applied, over-limit torque is
// saturated, and the plant enters its safe stop when commands stop and leaves it when they return.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "dds/env.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic.hpp"
#include "dds/writer.hpp"
#include "process.hpp"
#include "runfolder/schema.hpp"
#include "runtime/clock.hpp"
#include "runtime/messages.hpp"

namespace teleop::itest {
namespace {

using namespace std::chrono_literals;

TEST(PlantOverDds, RejectsCorruptCommandsSaturatesAndEntersAndLeavesSafeStop) {
  const auto dir = fresh_dir("plant-bad-input");
  const int domain = 100 + getpid() % 100;
  const std::string partition = "plant-bad-input-" + std::to_string(getpid());
  dds::use_default_config_if_unset();

  const std::string command = executable("teleop_plant") + " --scenario " +
                              source_path("tests/integration/scenarios/plant_bad_input.yaml") +
                              " --name plant --autostart --domain " + std::to_string(domain) + " --partition " +
                              partition + " --log-dir " + dir.string() + " 2>" + (dir / "plant.err").string();
  FILE* plant = popen(command.c_str(), "r");
  ASSERT_NE(plant, nullptr);

  dds::Participant participant(static_cast<uint32_t>(domain), partition);
  // The test stands in for the scenario's controller: its writer announces that service of the
  // plant's run (by default the scenario's name), or the plant would reject its commands as foreign.
  participant.set_writer_identity({"plant_bad_input", "controller", "itest", static_cast<int64_t>(getpid())});
  dds::Topic<teleop_msg_JointEffortCommand> topic(participant, "slave/servo_jf");
  dds::Writer<teleop_msg_JointEffortCommand> writer(participant, topic, dds::qos_profile("telemetry"));

  char line[256];
  ASSERT_NE(fgets(line, sizeof line, plant), nullptr) << "plant printed nothing";
  ASSERT_EQ(std::string(line), "READY plant\n");
  std::this_thread::sleep_for(300ms);  // the loop starts 100 ms after READY; let it sit in safe stop

  uint64_t seq = 0;
  auto send = [&](const char* robot, int joints, double e0, double e1) {
    teleop_msg_JointEffortCommand c{};
    runtime::set_robot_id(c.robot_id, robot);
    c.sequence_number = ++seq;
    c.source_time_ns = runtime::wall_time_ns();
    c.joint_count = static_cast<uint8_t>(joints);
    c.effort[0] = e0;
    c.effort[1] = e1;
    writer.write(c);
    std::this_thread::sleep_for(1ms);
  };
  const double nan = std::nan(""), inf = INFINITY;
  for (int i = 0; i < 40; ++i) send("slave", 3, nan, 0.0);
  for (int i = 0; i < 40; ++i) send("slave", 3, 0.0, inf);
  for (int i = 0; i < 40; ++i) send("slave", 2, 0.0, 0.0);
  for (int i = 0; i < 40; ++i) send("other", 3, 0.0, 0.0);
  const uint64_t last_bad = seq;
  for (int i = 0; i < 400; ++i) send("slave", 3, 0.5, 0.0);  // 0.5 N m > tau_max: saturated
  std::this_thread::sleep_for(300ms);                          // > command_timeout_s: safe stop
  for (int i = 0; i < 300; ++i) send("slave", 3, 0.0, 0.0);

  while (fgets(line, sizeof line, plant) != nullptr) {
  }
  const int status = pclose(plant);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "plant exit status " << status;

  const auto report = read_json(dir / "plant.loop.json");
  const auto& reasons = report["rejected_by_reason"]["slave/servo_jf"];
  EXPECT_EQ(reasons["non_finite"], 80) << report.dump(2);
  EXPECT_EQ(reasons["joint_count"], 40) << report.dump(2);
  EXPECT_EQ(reasons["wrong_robot"], 40) << report.dump(2);
  // A valid command the loaded host held back for longer than the watchdog is rejected as too old.
  EXPECT_EQ(report["rejected"]["slave/servo_jf"], 160 + reasons["too_old"].get<int>());
  EXPECT_EQ(report["received"]["slave/servo_jf"], 860);
  EXPECT_GE(report["safe_stop_entries"].get<int>(), 2) << "timeout after each command burst";

  const auto csv_file = read_csv(dir / "plant.csv");
  const auto& rows = csv_file.rows;
  ASSERT_GT(rows.size(), 1000u);
  auto col = [&](const std::string& name) { return csv_file.col(name); };
  namespace csv_col = runfolder::csv;
  const auto mode = col(csv_col::mode), cmd_seq = col(csv_col::cmd_seq), tau0 = col(csv_col::joint(csv_col::tau, 0));
  std::vector<int> modes;  // the mode sequence with repeats removed
  int saturated_rows = 0;
  for (const auto& row : rows) {
    for (const auto& cell : row) ASSERT_EQ(cell.find("nan"), std::string::npos) << "NaN reached the plant's state";
    const int m = std::stoi(row[mode]);
    if (modes.empty() || modes.back() != m) modes.push_back(m);
    const auto applied = std::stoull(row[cmd_seq]);
    EXPECT_TRUE(applied == 0 || applied > last_bad) << "a corrupt command (seq " << applied << ") was applied";
    if (m == 0 && applied <= last_bad + 400 && applied > last_bad) {
      EXPECT_DOUBLE_EQ(std::stod(row[tau0]), 0.4) << "torque not saturated to tau_max";
      ++saturated_rows;
    }
  }
  EXPECT_GT(saturated_rows, 300);
  // safe stop -> following -> safe stop (commands stopped) -> following -> safe stop (end)
  EXPECT_EQ(modes, (std::vector<int>{1, 0, 1, 0, 1}));
}

}  // namespace
}  // namespace teleop::itest
