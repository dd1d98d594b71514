// RecordedMaster and load_recorded_master (a replaying station's master, services/station): MCAP
// files written here by McapWriter with samples serialized as Cyclone serializes them
// (dds::encode_serialized); what a station plays at each tick, and every refusal of a recording
// it cannot replay, named. And the scenario's `replay:` key, loaded and refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "config/scenario.hpp"
#include "dds/topic_traits.hpp"
#include "dds/topic_types.hpp"
#include "recording/mcap_writer.hpp"
#include "station/recorded_master.hpp"
#include "station/station_setup.hpp"
#include "temp_dir.hpp"
#include "test_paths.hpp"

namespace teleop::station {
namespace {

constexpr int64_t kT0 = 1'800'000'000'000'000'000LL;
constexpr int64_t kMs = 1'000'000;

config::StationConfig station_topics() {
  config::StationConfig st;
  st.measured_js_topic = "master/measured_js";
  st.measured_cp_topic = "master/measured_cp";
  st.setpoint_cp_topic = "master/setpoint_cp";
  return st;
}

teleop_msg_JointState joint_state(int k, int joints = 3) {
  teleop_msg_JointState s{};
  std::strncpy(s.robot_id, "master", sizeof s.robot_id - 1);
  s.sequence_number = static_cast<uint64_t>(k + 1);
  s.joint_count = static_cast<uint8_t>(joints);
  for (int i = 0; i < joints; ++i) {
    s.position[i] = 0.01 * k + 0.1 * i;  // inside every master's joint box
    s.velocity[i] = -0.01 * k;
    s.effort[i] = 0.5 + i;
  }
  return s;
}

teleop_msg_TaskState task_state(int k, double base) {
  teleop_msg_TaskState s{};
  std::strncpy(s.robot_id, "master", sizeof s.robot_id - 1);
  s.sequence_number = static_cast<uint64_t>(k + 1);
  for (int i = 0; i < 3; ++i) {
    s.position[i] = base + 0.001 * k + i;
    s.velocity[i] = base - i;
  }
  return s;
}

/// A recording of `ticks` ticks 1 ms apart of a station's three topics, each sample passed
/// through `edit` first (by topic and tick) and written by the writer `guid`.
struct RecordingFile {
  recording::McapWriter writer;
  uint16_t js_schema, cp_schema;
  explicit RecordingFile(const std::filesystem::path& file) : writer(file) {
    js_schema = writer.add_schema("teleop::msg::JointState", "omgidl", dds::idl_text());
    cp_schema = writer.add_schema("teleop::msg::TaskState", "omgidl", dds::idl_text());
  }
  uint16_t channel(const std::string& topic, const std::string& guid, uint16_t schema) {
    return writer.add_channel(schema, topic, "cdr", {{"writer_guid", guid}, {"partition", "p"}});
  }
  template <class T>
  void write(uint16_t channel, uint32_t seq, int64_t published, const T& sample) {
    const auto bytes = dds::encode_serialized(*dds::find_topic_type(dds::TopicTraits<T>::type_name), &sample);
    writer.write_message(channel, seq, static_cast<uint64_t>(published + 5), static_cast<uint64_t>(published), bytes);
  }
};

void write_station_recording(const std::filesystem::path& file, int ticks) {
  RecordingFile f(file);
  const auto js = f.channel("master/measured_js", "aa", f.js_schema);
  const auto cp = f.channel("master/measured_cp", "aa", f.cp_schema);
  const auto sp = f.channel("master/setpoint_cp", "aa", f.cp_schema);
  f.channel("slave/measured_js", "bb", f.js_schema);  // another writer's topic: ignored
  for (int k = 0; k < ticks; ++k) {
    const int64_t t = kT0 + k * kMs;
    f.write(js, static_cast<uint32_t>(k), t, joint_state(k));
    f.write(cp, static_cast<uint32_t>(k), t, task_state(k, 1.0));
    f.write(sp, static_cast<uint32_t>(k), t, task_state(k, 2.0));
  }
  f.writer.close();
}

/// The checks of a 3-joint master "master" with a joint box of +-10 rad.
MasterChecks master_checks() {
  MasterChecks c{"master", 3, {}};
  c.bounds.q_min = JointVector::Constant(3, -10.0);
  c.bounds.q_max = JointVector::Constant(3, 10.0);
  return c;
}

std::string load_error(const std::filesystem::path& file) {
  try {
    load_recorded_master(file, station_topics(), master_checks());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(RecordedMaster, PlaysEachSampleAtTheFirstTickAtOrAfterItsRecordedTimeThenHoldsTheLast) {
  test::TempDir dir;
  write_station_recording(dir.path() / "r.mcap", 10);
  RecordedMaster m(load_recorded_master(dir.path() / "r.mcap", station_topics(), master_checks()), 3);
  const int64_t start = 42 * kMs;  // the replaying run's first tick: the recording's first sample plays here
  m.advance(start);
  EXPECT_EQ(m.measured_q()(1), joint_state(0).position[1]);
  EXPECT_EQ(m.measured_tip_position()(0), task_state(0, 1.0).position[0]);
  EXPECT_EQ(m.reference().velocity(2), task_state(0, 2.0).velocity[2]);
  m.advance(start + kMs);
  EXPECT_EQ(m.measured_q()(0), joint_state(1).position[0]);
  EXPECT_EQ(m.torque()(2), joint_state(1).effort[2]);
  m.advance(start + 3 * kMs + kMs / 2);  // a tick between samples: the latest due (3), never a later one
  EXPECT_EQ(m.measured_dq()(0), joint_state(3).velocity[0]);
  EXPECT_EQ(m.reference().position(1), task_state(3, 2.0).position[1]);
  EXPECT_FALSE(m.ended());
  m.advance(start + 9 * kMs);
  EXPECT_TRUE(m.ended());
  m.advance(start + 20 * kMs);  // past the end: the last recorded state is held
  EXPECT_EQ(m.measured_q()(0), joint_state(9).position[0]);
  const auto r = m.report(station_topics());
  EXPECT_EQ(r["topics"]["master/measured_js"]["played"], 10);
  EXPECT_EQ(r["topics"]["master/setpoint_cp"]["recorded"], 10);
  EXPECT_EQ(r["ended_at_ns"], start + 9 * kMs);
  EXPECT_NEAR(r["recorded_s"].get<double>(), 9e-3, 1e-12);
}

TEST(RecordedMaster, RefusesARecordingItCannotReplayNamingFileTopicAndSample) {
  test::TempDir dir;
  // Not an MCAP file.
  const auto text = dir.write("not.mcap", "time,x\n0,1\n");
  EXPECT_NE(load_error(text).find(text.string()), std::string::npos) << load_error(text);
  // A topic of the station's missing: the topics held are listed.
  {
    RecordingFile f(dir.path() / "missing.mcap");
    const auto js = f.channel("master/measured_js", "aa", f.js_schema);
    f.write(js, 0, kT0, joint_state(0));
    f.writer.close();
  }
  const auto missing = load_error(dir.path() / "missing.mcap");
  EXPECT_NE(missing.find("holds no topic master/measured_cp (it holds: master/measured_js)"), std::string::npos) << missing;
  // Two writers of one topic.
  {
    RecordingFile f(dir.path() / "two.mcap");
    f.channel("master/measured_js", "aa", f.js_schema);
    f.channel("master/measured_js", "cc", f.js_schema);
    f.writer.close();
  }
  const auto two = load_error(dir.path() / "two.mcap");
  EXPECT_NE(two.find("more than one writer (aa, cc)"), std::string::npos) << two;
  // A topic of another type.
  {
    RecordingFile f(dir.path() / "type.mcap");
    f.channel("master/measured_js", "aa", f.cp_schema);
    f.writer.close();
  }
  EXPECT_NE(load_error(dir.path() / "type.mcap").find("holds teleop::msg::TaskState, not teleop::msg::JointState"),
            std::string::npos);
  // A sample with another joint count, one with a NaN, one that does not decode.
  const auto bad_sample = [&](const std::string& name, auto edit) {
    write_station_recording(dir.path() / "good.mcap", 3);
    RecordingFile f(dir.path() / name);
    const auto js = f.channel("master/measured_js", "aa", f.js_schema);
    f.channel("master/measured_cp", "aa", f.cp_schema);
    f.channel("master/setpoint_cp", "aa", f.cp_schema);
    edit(f, js);
    f.writer.close();
    return load_error(dir.path() / name);
  };
  const auto joints = bad_sample("joints.mcap", [](RecordingFile& f, uint16_t js) { f.write(js, 7, kT0, joint_state(0, 6)); });
  EXPECT_NE(joints.find("topic master/measured_js, recorded sample 7 has 6 joints, the master 3"), std::string::npos) << joints;
  const auto nan = bad_sample("nan.mcap", [](RecordingFile& f, uint16_t js) {
    auto s = joint_state(0);
    s.velocity[1] = std::numeric_limits<double>::quiet_NaN();
    f.write(js, 2, kT0, s);
  });
  EXPECT_NE(nan.find("recorded sample 2 holds a non-finite value"), std::string::npos) << nan;
  const auto range = bad_sample("range.mcap", [](RecordingFile& f, uint16_t js) {
    auto s = joint_state(0);
    s.position[0] = 100.0;  // outside the +-10 rad box
    f.write(js, 3, kT0, s);
  });
  EXPECT_NE(range.find("recorded sample 3 holds a value outside the master's joint box"), std::string::npos) << range;
  const auto robot = bad_sample("robot.mcap", [](RecordingFile& f, uint16_t js) {
    auto s = joint_state(0);
    std::strncpy(s.robot_id, "other", sizeof s.robot_id - 1);
    f.write(js, 5, kT0, s);
  });
  EXPECT_NE(robot.find("recorded sample 5 is of another robot than the station's"), std::string::npos) << robot;
  const auto garbage = bad_sample("garbage.mcap", [](RecordingFile& f, uint16_t js) {
    const std::byte junk[] = {std::byte{0}, std::byte{9}, std::byte{0}, std::byte{0}, std::byte{0xff}};
    f.writer.write_message(js, 4, kT0, kT0, junk);
  });
  EXPECT_NE(garbage.find("recorded sample 4 does not decode"), std::string::npos) << garbage;
}

TEST(ReplayKey, AReplayingStationLoadsAndItsRecordingIsCheckedAtStartUp) {
  test::TempDir dir;
  write_station_recording(dir.path() / "r.mcap", 5);
  std::string yaml =
      "scenario: replay\nduration_s: 1\nrobots:\n  master: {model: phantom_premium}\n"
      "services:\n  station:\n    kind: station\n    robot: master\n    replay: {file: r.mcap}\n";
  const auto s = config::load_scenario_text(yaml, dir.path() / "replay.yaml");
  const auto& st = s.service("station").station();
  ASSERT_TRUE(st.replay.has_value());
  EXPECT_EQ(st.replay->file, dir.path() / "r.mcap");
  EXPECT_EQ(st.files(), std::vector<std::filesystem::path>{dir.path() / "r.mcap"});
  EXPECT_FALSE(st.reference.has_value());
  const auto setup = make_replay_setup(s, s.service("station"));
  ASSERT_NE(setup.replay, nullptr);
}

TEST(ReplayKey, RefusesAReferenceBesideItAndAFileThatIsNotThere) {
  test::TempDir dir;
  write_station_recording(dir.path() / "r.mcap", 2);
  const auto error_of = [&](const std::string& station) {
    const std::string yaml = "scenario: replay\nduration_s: 1\nrobots:\n  master: {model: phantom_premium}\n"
                             "services:\n  station:\n    kind: station\n    robot: master\n" + station;
    try {
      config::load_scenario_text(yaml, dir.path() / "replay.yaml");
    } catch (const config::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const auto both = error_of("    replay: {file: r.mcap}\n    reference: {type: circle, radius_m: 0.01, period_s: 1}\n");
  EXPECT_NE(both.find("services.station.reference"), std::string::npos) << both;
  EXPECT_NE(both.find("a replaying station's master is the recording"), std::string::npos) << both;
  const auto none = error_of("    replay: {file: nowhere.mcap}\n");
  EXPECT_NE(none.find("services.station.replay.file"), std::string::npos) << none;
  EXPECT_NE(none.find("nowhere.mcap"), std::string::npos) << none;
  EXPECT_NE(error_of("    replay: {}\n").find("services.station.replay.file"), std::string::npos);
}

}  // namespace
}  // namespace teleop::station
