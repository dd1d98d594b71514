// A second DDS vendor beside a real run (docs/topics.md#interop): tests/integration/fastdds_peer,
// readers of eProsima Fast DDS 2.9 (Debian's) whose types fastddsgen generated from idl/teleop.idl
// and idl/ros2.idl, beside seed002_exp2 runs, over UDP on loopback.
//  * On our own topics, the two vendors discover each other and Fast DDS matches the plant's
//    writer, but Cyclone's writer refuses the reader: our @appendable types travel as XCDR2 only,
//    and Fast DDS 2.x reads XCDR1. The plant names the refused match and its policy, in its log as
//    it happens and in its loop.json, instead of a silent zero.
//  * In the ROS 2 mode (`ros2: true`), Fast DDS reads rt/slave/measured_js and rt/slave/servo_jf as
//    sensor_msgs/JointState and rt/master/measured_cp as geometry_msgs/PoseStamped: every sample it
//    took has the plant's, the controller's and the station's logged values at its stamp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "process.hpp"

namespace teleop::itest {
namespace {

/// The peer's summary line ({"topic", ..., "lost_after_first", ...}) in `log`.
nlohmann::json summary_in(const std::string& log) {
  const auto at = log.find("{\"topic\"");
  return at == std::string::npos ? nlohmann::json() : nlohmann::json::parse(log.substr(at, log.find('\n', at) - at));
}

TEST(Interop, AFastDdsReaderRefusedForItsDataRepresentationIsNamedByThePlant) {
  const auto dir = fresh_dir("interop_fastdds");
  const int domain = 160 + static_cast<int>(::getpid() % 40);
  Background peer(executable("fastdds_peer") + " --domain " + std::to_string(domain) +
                      " --partition 'seed002_exp2-*' --read slave/measured_js --type JointState --seconds 60",
                  dir / "peer.log");
  const auto launcher = run_command(executable("teleop_launch") + " " + source_path("deploy/scenarios/seed002_exp2.yaml") +
                                    " --no-progress --domain " + std::to_string(domain) + " --run-dir " +
                                    (dir / "run").string());
  ASSERT_EQ(launcher.exit_code, 0) << launcher.output;
  ASSERT_EQ(peer.stop(SIGINT), 0) << peer.log();
  const auto seen = summary_in(peer.log());
  ASSERT_FALSE(seen.is_null()) << peer.log();
  EXPECT_GE(seen["matched"].get<int>(), 1) << "Fast DDS did not even discover the plant's writer: " << seen.dump();
  EXPECT_EQ(seen["samples"].get<int>(), 0) << "Fast DDS now reads our XCDR2 samples: update docs/topics.md#interop";

  const auto loop = read_json(dir / "run" / "plant.loop.json");
  ASSERT_TRUE(loop.contains("refused_matches")) << loop.dump(2).substr(0, 2000);
  bool named = false;
  for (const auto& line : loop["refused_matches"])
    named = named || line.get<std::string>().find("writer 'slave/measured_js' refused a reader: incompatible data "
                                                  "representation") != std::string::npos;
  EXPECT_TRUE(named) << loop["refused_matches"].dump(2);
  const auto log = run_command("cat " + (dir / "run" / "plant.log").string()).output;
  EXPECT_NE(log.find("dds: writer 'slave/measured_js' refused a reader: incompatible data representation"),
            std::string::npos)
      << log.substr(0, 3000);
  std::cout << "fastdds_peer: " << seen.dump() << "\nplant.loop.json refused_matches: " << loop["refused_matches"].dump()
            << std::endl;
}

/// The peer's {"sample": ...} lines in `log`.
std::vector<nlohmann::json> samples_in(const std::string& log) {
  std::vector<nlohmann::json> out;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("{\"sample\":", 0) == 0) out.push_back(nlohmann::json::parse(line)["sample"]);
  return out;
}

/// Row index of `csv` by its t_ns column.
std::map<int64_t, std::size_t> rows_by_stamp(const CsvFile& csv) {
  std::map<int64_t, std::size_t> rows;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) rows[std::stoll(csv.rows[r][csv.col("t_ns")])] = r;
  return rows;
}

/// What a reliable reader of a mirror must show, whatever the host's load: its samples in the writer's
/// order, and every row it missed between its first and its last sample reported lost by DDS
/// (SAMPLE_LOST: the mirror keeps one second and never blocks the loop, so a peer starved longer than
/// that loses the oldest, and is told). Rows before the first (discovery) and after the last (the
/// writer left, after lingering, before a starved peer caught up) are printed, not asserted.
void expect_every_miss_reported(const std::vector<nlohmann::json>& samples, const std::map<int64_t, std::size_t>& rows,
                                const nlohmann::json& summary, const std::string& what) {
  ASSERT_GE(samples.size(), 100U) << what << ": " << summary.dump();
  std::size_t missed = 0, previous = rows.at(samples.front()["stamp_ns"].get<int64_t>());
  for (std::size_t k = 1; k < samples.size(); ++k) {
    const std::size_t row = rows.at(samples[k]["stamp_ns"].get<int64_t>());
    ASSERT_GT(row, previous) << what << ": sample " << k << " out of the writer's order";
    missed += row - previous - 1;
    previous = row;
  }
  EXPECT_LE(static_cast<int64_t>(missed), summary["lost_after_first"].get<int64_t>())
      << what << ": rows missed between the first and the last sample that DDS never reported lost; " << summary.dump();
  std::cout << what << ": " << samples.size() << " samples from row " << rows.at(samples.front()["stamp_ns"].get<int64_t>())
            << " to row " << previous << " of " << rows.size() << ", " << missed << " missed between them, "
            << summary["lost_after_first"] << " reported lost after the first" << std::endl;
}

bool same(double peer, double csv) { return std::abs(peer - csv) <= 1e-9 * std::abs(csv) + 1e-15; }

TEST(Interop, FastDdsReadsTheRos2ModesStateAndCommandsAsRos2MessagesEveryFieldAsTheServicesLogged) {
  const auto dir = fresh_dir("interop_ros2");
  std::ifstream in(source_path("deploy/scenarios/seed002_exp2.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  yaml = "ros2: true\n" + with_duration(yaml, 3);
  yaml.replace(yaml.find("settle_s: 3"), 11, "settle_s: 1");
  yaml.erase(yaml.find("\ntime:\n") + 1);
  yaml += "time:\n  mode: lockstep\n  paced: true   # at the wall clock's pace, as a person would watch it\n";
  std::ofstream(dir / "exp2_ros2.yaml") << yaml;
  const int domain = 120 + static_cast<int>(::getpid() % 40);
  const auto peer = [&](const std::string& topic, const std::string& type) {
    // No partition: the default one, where ROS 2 nodes are (the mirrors are there, not in the run's).
    return executable("fastdds_peer") + " --domain " + std::to_string(domain) + " --read " + topic + " --type " + type +
           " --seconds 60 --all --reliable";
  };
  Background js_peer(peer("rt/slave/measured_js", "ros2_JointState"), dir / "js_peer.log");
  Background cp_peer(peer("rt/master/measured_cp", "ros2_PoseStamped"), dir / "cp_peer.log");
  Background jf_peer(peer("rt/slave/servo_jf", "ros2_JointState"), dir / "jf_peer.log");
  const auto launcher = run_command(executable("teleop_launch") + " " + (dir / "exp2_ros2.yaml").string() +
                                    " --no-progress --domain " + std::to_string(domain) + " --run-dir " +
                                    (dir / "run").string());
  ASSERT_EQ(launcher.exit_code, 0) << launcher.output;
  ASSERT_EQ(js_peer.stop(SIGINT), 0) << js_peer.log();
  ASSERT_EQ(cp_peer.stop(SIGINT), 0) << cp_peer.log();
  ASSERT_EQ(jf_peer.stop(SIGINT), 0) << jf_peer.log();

  // Each sample against the CSV row of its stamp: (peer field, index) -> CSV column.
  struct Check {
    const char* service;
    const Background* peer;
    std::vector<std::pair<std::string, std::string>> fields;  // e.g. {"position", "q"}: position[i] == q<i>
    std::size_t samples = 0, rows = 0, mismatched = 0;
  };
  std::vector<Check> checks = {
      {"plant", &js_peer, {{"position", "q"}, {"velocity", "dq"}, {"effort", "tau"}}},
      {"station", &cp_peer, {{"position", "tip_"}}},
      {"controller", &jf_peer, {{"effort", "tau"}}},
  };
  for (auto& c : checks) {
    const auto csv = read_csv(dir / "run" / (std::string(c.service) + ".csv"));
    const auto rows = rows_by_stamp(csv);
    const auto samples = samples_in(c.peer->log());
    for (const auto& s : samples) {
      const auto it = rows.find(s["stamp_ns"].get<int64_t>());
      ASSERT_NE(it, rows.end()) << "no " << c.service << ".csv row at the stamp of " << s.dump();
      for (const auto& [field, column] : c.fields)
        for (int i = 0; i < 3; ++i) {
          const std::string col = column == "tip_" ? column + "xyz"[i] : column + std::to_string(i);
          if (!same(s[field][i], csv.number(it->second, col))) ++c.mismatched;
        }
    }
    c.samples = samples.size();
    c.rows = csv.rows.size();
    EXPECT_EQ(c.mismatched, 0U) << c.service;
    expect_every_miss_reported(samples, rows, summary_in(c.peer->log()), c.service);
  }
  // What is not a logged value: names, frames, orientation, a command's empty position and velocity.
  const auto js = samples_in(js_peer.log()).front(), cp = samples_in(cp_peer.log()).front(),
             jf = samples_in(jf_peer.log()).front();
  EXPECT_EQ(js["name"], nlohmann::json({"slave_joint0", "slave_joint1", "slave_joint2"}));
  EXPECT_EQ(js["frame_id"], "slave_base");
  EXPECT_EQ(cp["frame_id"], "master_base");
  EXPECT_EQ(cp["orientation"], nlohmann::json({0.0, 0.0, 0.0, 1.0}));
  EXPECT_TRUE(jf["position"].empty() && jf["velocity"].empty()) << jf.dump();
  std::cout << "fastdds_peer read rt/slave/measured_js: " << checks[0].samples << " sensor_msgs/JointState of plant.csv's "
            << checks[0].rows << " rows; rt/master/measured_cp: " << checks[1].samples
            << " geometry_msgs/PoseStamped of station.csv's " << checks[1].rows << "; rt/slave/servo_jf: " << checks[2].samples
            << " sensor_msgs/JointState of controller.csv's " << checks[2].rows << "; every field equal" << std::endl;
}

}  // namespace
}  // namespace teleop::itest

namespace teleop::itest {
namespace {

// A ROS 2 controller outside the run drives the slave (`command_format: ros2`): the Fast DDS peer
// writes sensor_msgs/JointState efforts on rt/slave/servo_jf in the default partition, as a ROS 2
// node would, one in 100 with a NaN. The plant follows the valid ones (its applied torque is the
// commanded effort) and rejects and counts the NaN ones, which never reach the device.
TEST(Interop, AFastDdsControllerWritingRos2CommandsDrivesThePlantAndItsNanSamplesAreRejected) {
  const auto dir = fresh_dir("interop_ros2_commands");
  std::ofstream(dir / "ros2_commands.yaml")
      << "scenario: ros2_commands\nduration_s: 3\nrobots:\n  slave:\n    model: phantom_omni\n    initial_q: [0, 0, 0]\n"
         "services:\n  plant:\n    kind: plant\n    robot: slave\n    rate_hz: 1000\n    command_format: ros2\n"
         "time:\n  mode: realtime\n";
  const int domain = 80 + static_cast<int>(::getpid() % 40);
  const double effort[3] = {0.001, -0.0200869, 0.002};  // about the Omni's gravity at q = 0, and a little more
  Background controller(executable("fastdds_peer") + " --domain " + std::to_string(domain) +
                            " --write rt/slave/servo_jf --type ros2_JointState --effort 0.001,-0.0200869,0.002"
                            " --seconds 60 --nan-every 100",
                        dir / "controller.log");
  const auto launcher = run_command(executable("teleop_launch") + " " + (dir / "ros2_commands.yaml").string() +
                                    " --no-progress --domain " + std::to_string(domain) + " --run-dir " +
                                    (dir / "run").string());
  ASSERT_EQ(launcher.exit_code, 0) << launcher.output;
  ASSERT_EQ(controller.stop(SIGINT), 0) << controller.log();
  const auto wrote = summary_in(controller.log());
  ASSERT_FALSE(wrote.is_null()) << controller.log();
  EXPECT_EQ(wrote["matched"].get<int>(), 1) << wrote.dump();

  const auto loop = read_json(dir / "run" / "plant.loop.json");
  const std::string topic = "rt/slave/servo_jf";
  const auto received = loop["received"][topic].get<int64_t>(), rejected = loop["rejected"][topic].get<int64_t>();
  // How many arrive depends on discovery's time on the host: enough for NaN ones among them.
  EXPECT_GE(received, 100) << loop.dump(2).substr(0, 1500);
  EXPECT_GE(rejected, 1) << "the NaN commands were not rejected";
  EXPECT_EQ(loop["rejected_by_reason"][topic]["non_finite"].get<int64_t>(), rejected) << loop["rejected_by_reason"].dump();
  EXPECT_LE(rejected, received / 90 + 1);
  // Following: the applied torque is the ROS 2 controller's effort; never a NaN.
  const auto plant = read_csv(dir / "run" / "plant.csv");
  std::size_t following = 0, other_torque = 0, non_finite = 0;
  for (std::size_t r = 0; r < plant.rows.size(); ++r) {
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(plant.number(r, "tau" + std::to_string(i)))) ++non_finite;
    if (plant.number(r, "mode") != 0) continue;
    ++following;
    for (int i = 0; i < 3; ++i)
      if (std::abs(plant.number(r, "tau" + std::to_string(i)) - effort[i]) > 1e-12) ++other_torque;
  }
  EXPECT_GT(following, 0U);
  EXPECT_EQ(other_torque, 0U);
  EXPECT_EQ(non_finite, 0U);
  std::cout << "fastdds_peer wrote " << wrote["written"] << " sensor_msgs/JointState on " << topic << "; the plant received "
            << received << ", rejected " << rejected << " (non-finite), followed them for " << following << " of "
            << plant.rows.size() << " ticks" << std::endl;
}

}  // namespace
}  // namespace teleop::itest

namespace teleop::itest {
namespace {

// The ROS 2 mode's forces: bilateral/pf_press (the slave presses on a wall) for 4 s with `ros2: true`,
// paced lockstep; the Fast DDS peer reads rt/slave/measured_cf as geometry_msgs/WrenchStamped, each force
// equal to plant.csv's at its stamp, the wall's force among them.
TEST(Interop, FastDdsReadsTheRos2ModesContactForceAsWrenchStampedAsThePlantLogged) {
  const auto dir = fresh_dir("interop_ros2_wrench");
  std::ifstream in(source_path("deploy/scenarios/bilateral/pf_press.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  yaml = "ros2: true\n" + with_duration(yaml, 4);  // the slave is on the wall from about 0.6 s
  yaml.erase(yaml.find("\ntime:\n") + 1);
  yaml += "time:\n  mode: lockstep\n  paced: true\n";
  std::ofstream(dir / "pf_press_ros2.yaml") << yaml;
  const int domain = 40 + static_cast<int>(::getpid() % 40);
  Background peer(executable("fastdds_peer") + " --domain " + std::to_string(domain) +
                      " --read rt/slave/measured_cf --type ros2_WrenchStamped --seconds 60 --all --reliable",
                  dir / "peer.log");
  const auto launcher = run_command(executable("teleop_launch") + " " + (dir / "pf_press_ros2.yaml").string() +
                                    " --no-progress --domain " + std::to_string(domain) + " --run-dir " +
                                    (dir / "run").string());
  ASSERT_EQ(launcher.exit_code, 0) << launcher.output;
  ASSERT_EQ(peer.stop(SIGINT), 0) << peer.log();
  const auto plant = read_csv(dir / "run" / "plant.csv");
  const auto rows = rows_by_stamp(plant);
  const auto samples = samples_in(peer.log());
  std::size_t mismatched = 0, pressing = 0;
  for (const auto& s : samples) {
    const auto it = rows.find(s["stamp_ns"].get<int64_t>());
    ASSERT_NE(it, rows.end()) << "no plant.csv row at the stamp of " << s.dump();
    const char* cols[] = {"env_fx", "env_fy", "env_fz"};
    double norm = 0;
    for (int i = 0; i < 3; ++i) {
      const double f = plant.number(it->second, cols[i]);
      norm += f * f;
      if (!same(s["force"][i], f)) ++mismatched;
    }
    if (norm > 1e-6) ++pressing;
    EXPECT_EQ(s["torque"], nlohmann::json({0.0, 0.0, 0.0}));
  }
  EXPECT_EQ(samples.front()["frame_id"], "slave_base");
  EXPECT_EQ(mismatched, 0U);
  EXPECT_GT(pressing, 100U) << "the slave never pressed on the wall: the test compares zeros";
  expect_every_miss_reported(samples, rows, summary_in(peer.log()), "plant");
  std::cout << "fastdds_peer read rt/slave/measured_cf: " << samples.size() << " geometry_msgs/WrenchStamped of plant.csv's "
            << plant.rows.size() << " rows (" << pressing << " pressing on the wall); every force equal" << std::endl;
}

}  // namespace
}  // namespace teleop::itest
