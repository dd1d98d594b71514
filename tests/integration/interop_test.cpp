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
  const auto at = peer.log().find("{\"topic\"");
  ASSERT_NE(at, std::string::npos) << peer.log();
  const auto seen = nlohmann::json::parse(peer.log().substr(at, peer.log().find('\n', at) - at));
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

bool same(double peer, double csv) { return std::abs(peer - csv) <= 1e-9 * std::abs(csv) + 1e-15; }

TEST(Interop, FastDdsReadsTheRos2ModesStateAndCommandsAsRos2MessagesEveryFieldAsTheServicesLogged) {
  const auto dir = fresh_dir("interop_ros2");
  std::ifstream in(source_path("deploy/scenarios/seed002_exp2.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  yaml.replace(yaml.find("duration_s: 10\n"), 15, "ros2: true\nduration_s: 3\n");
  yaml.replace(yaml.find("settle_s: 3"), 11, "settle_s: 1");
  yaml.erase(yaml.find("\ntime:\n") + 1);
  yaml += "time:\n  mode: lockstep\n  paced: true   # at the wall clock's pace, as a person would watch it\n";
  std::ofstream(dir / "exp2_ros2.yaml") << yaml;
  const int domain = 120 + static_cast<int>(::getpid() % 40);
  const auto peer = [&](const std::string& topic, const std::string& type, const std::string& log) {
    return executable("fastdds_peer") + " --domain " + std::to_string(domain) + " --partition 'seed002_exp2-*' --read " +
           topic + " --type " + type + " --seconds 60 --all --reliable";
  };
  Background js_peer(peer("rt/slave/measured_js", "ros2_JointState", "js"), dir / "js_peer.log");
  Background cp_peer(peer("rt/master/measured_cp", "ros2_PoseStamped", "cp"), dir / "cp_peer.log");
  Background jf_peer(peer("rt/slave/servo_jf", "ros2_JointState", "jf"), dir / "jf_peer.log");
  const auto launcher = run_command(executable("teleop_launch") + " " + (dir / "exp2_ros2.yaml").string() +
                                    " --no-progress --domain " + std::to_string(domain) + " --run-dir " +
                                    (dir / "run").string());
  ASSERT_EQ(launcher.exit_code, 0) << launcher.output;
  ASSERT_EQ(js_peer.stop(SIGINT), 0) << js_peer.log();
  ASSERT_EQ(cp_peer.stop(SIGINT), 0) << cp_peer.log();
  ASSERT_EQ(jf_peer.stop(SIGINT), 0) << jf_peer.log();

  // sensor_msgs/JointState on rt/slave/measured_js against plant.csv, by stamp.
  const auto plant = read_csv(dir / "run" / "plant.csv");
  const auto plant_rows = rows_by_stamp(plant);
  const auto js = samples_in(js_peer.log());
  std::size_t js_mismatched = 0;
  for (const auto& s : js) {
    const auto it = plant_rows.find(s["stamp_ns"].get<int64_t>());
    ASSERT_NE(it, plant_rows.end()) << "no plant.csv row at the stamp of " << s.dump();
    ASSERT_EQ(s["name"], nlohmann::json({"slave_joint0", "slave_joint1", "slave_joint2"}));
    EXPECT_EQ(s["frame_id"], "slave_base");
    for (int i = 0; i < 3; ++i) {
      const std::string j = std::to_string(i);
      if (!same(s["position"][i], plant.number(it->second, "q" + j)) ||
          !same(s["velocity"][i], plant.number(it->second, "dq" + j)) ||
          !same(s["effort"][i], plant.number(it->second, "tau" + j)))
        ++js_mismatched;
    }
  }
  EXPECT_EQ(js_mismatched, 0U);
  // geometry_msgs/PoseStamped on rt/master/measured_cp against station.csv's tip.
  const auto station = read_csv(dir / "run" / "station.csv");
  const auto station_rows = rows_by_stamp(station);
  const auto cp = samples_in(cp_peer.log());
  std::size_t cp_mismatched = 0;
  for (const auto& s : cp) {
    const auto it = station_rows.find(s["stamp_ns"].get<int64_t>());
    ASSERT_NE(it, station_rows.end()) << "no station.csv row at the stamp of " << s.dump();
    EXPECT_EQ(s["orientation"], nlohmann::json({0.0, 0.0, 0.0, 1.0}));
    for (int i = 0; i < 3; ++i)
      if (!same(s["position"][i], station.number(it->second, std::string("tip_") + "xyz"[i]))) ++cp_mismatched;
  }
  EXPECT_EQ(cp_mismatched, 0U);
  // The commands, sensor_msgs/JointState with efforts only (CRTK's servo_jf), against controller.csv.
  const auto controller = read_csv(dir / "run" / "controller.csv");
  const auto controller_rows = rows_by_stamp(controller);
  const auto jf = samples_in(jf_peer.log());
  std::size_t jf_mismatched = 0;
  for (const auto& s : jf) {
    const auto it = controller_rows.find(s["stamp_ns"].get<int64_t>());
    ASSERT_NE(it, controller_rows.end()) << "no controller.csv row at the stamp of " << s.dump();
    ASSERT_TRUE(s["position"].empty() && s["velocity"].empty()) << s.dump();
    for (int i = 0; i < 3; ++i)
      if (!same(s["effort"][i], controller.number(it->second, "tau" + std::to_string(i)))) ++jf_mismatched;
  }
  EXPECT_EQ(jf_mismatched, 0U);
  EXPECT_GE(jf.size(), controller.rows.size() * 9 / 10);
  // Reliable readers of a run at the wall clock's pace: nothing is lost on loopback but under a load
  // that starves the peer (the mirrors keep the last 100 samples and never block the 1 kHz loops).
  EXPECT_GE(js.size(), plant.rows.size() * 9 / 10) << js_peer.log().substr(js_peer.log().rfind('{'));
  EXPECT_GE(cp.size(), station.rows.size() * 9 / 10);
  std::cout << "fastdds_peer read rt/slave/measured_js: " << js.size() << " sensor_msgs/JointState of plant.csv's "
            << plant.rows.size() << " rows; rt/master/measured_cp: " << cp.size() << " geometry_msgs/PoseStamped of station.csv's "
            << station.rows.size() << "; rt/slave/servo_jf: " << jf.size() << " sensor_msgs/JointState of controller.csv's "
            << controller.rows.size() << "; every field equal" << std::endl;
}

}  // namespace
}  // namespace teleop::itest
