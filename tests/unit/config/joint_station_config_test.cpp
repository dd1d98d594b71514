// A joint-space station (`reference.space: joint`, docs/scenario.md): each key parsed with its
// default, and every bad value rejected with "<file>: <field.path>: <problem> (got '<value>')".
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "config/scenario.hpp"
#include "base_scenario.hpp"
#include "control/inputs/builtin_inputs.hpp"
#include "control/inputs/input_registry.hpp"

namespace teleop::config {
namespace {

using test_data::edited;
using test_data::kBase;

/// The joint station added to kBase: it commands the slave (simulated by the plant) in joint space.
const std::string kJointStation = R"(  joint_station:
    kind: station
    robot: slave
    reference:
      space: joint
      type: step
      start: [0, 0, 0]
      target: [0.1, 0.1, -0.1]
      time_s: 1.0

)";

/// kBase with kJointStation, then `from` replaced by `to` (once; both empty: no edit).
std::string joint(const std::string& from = "", const std::string& to = "") {
  const std::string text = edited("analysis:\n", kJointStation + "analysis:\n");
  return from.empty() ? text : edited(from, to, text);
}

using JointStationConfigTest = test_data::ScenarioFileTest;

// ------------------------------------------------------------------------------- valid files

TEST_F(JointStationConfigTest, StepIsParsedAndTheStationCommandsTheRobotWithoutSimulatingIt) {
  // The plant simulates the slave; the joint station beside it is no second simulator.
  const Scenario s = load_scenario(write(joint()));
  const auto& svc = s.service("joint_station");
  EXPECT_EQ(svc.kind(), ServiceKind::station);
  EXPECT_EQ(svc.robot, "slave");
  EXPECT_FALSE(svc.simulates_robot());
  EXPECT_TRUE(s.service("station").simulates_robot());
  EXPECT_TRUE(s.service("plant").simulates_robot());
  const auto& st = svc.station();
  ASSERT_TRUE(st.joint_reference.has_value());
  EXPECT_FALSE(st.reference.has_value());
  EXPECT_FALSE(st.local_control.has_value());
  EXPECT_EQ(st.joint_reference->type, "step");
  const auto& r = control::settings_of<control::inputs::JointStepSettings>(*st.joint_reference);
  EXPECT_EQ(r.start_rad, (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(r.target_rad, (std::vector<double>{0.1, 0.1, -0.1}));
  EXPECT_DOUBLE_EQ(r.time_s, 1.0);
  EXPECT_EQ(st.setpoint_js_topic, "slave/setpoint_js");  // default "<robot>/setpoint_js"
  // It writes neither measured state nor a task setpoint.
  EXPECT_TRUE(st.measured_js_topic.empty());
  EXPECT_TRUE(st.measured_cp_topic.empty());
  EXPECT_TRUE(st.setpoint_cp_topic.empty());
  // The task-space station is unchanged.
  EXPECT_FALSE(s.service("station").station().joint_reference.has_value());
  EXPECT_TRUE(s.service("station").station().setpoint_js_topic.empty());
}

TEST_F(JointStationConfigTest, StartDefaultsToTheInitialPostureAndTimeToZero) {
  auto text = joint("      start: [0, 0, 0]\n", "");
  text = edited("      time_s: 1.0\n", "", text);
  text = edited("    model: phantom_omni\n    initial_q: [0, 0, 0]", "    model: phantom_omni\n    initial_q: [0.2, 0.1, -0.1]",
                text);
  const Scenario s = load_scenario(write(text));
  const auto& r = control::settings_of<control::inputs::JointStepSettings>(
      *s.service("joint_station").station().joint_reference);
  EXPECT_EQ(r.start_rad, (std::vector<double>{0.2, 0.1, -0.1}));
  EXPECT_DOUBLE_EQ(r.time_s, 0.0);
}

TEST_F(JointStationConfigTest, RampWithDurationAndAnExplicitTopic) {
  auto text = joint("      type: step\n", "      type: ramp\n      duration_s: 2.5\n");
  text = edited("      time_s: 1.0\n", "      time_s: 0.5\n    setpoint_js_topic: arm/qd\n", text);
  const Scenario s = load_scenario(write(text));
  const auto& st = s.service("joint_station").station();
  EXPECT_EQ(st.joint_reference->type, "ramp");
  const auto& r = control::settings_of<control::inputs::JointStepSettings>(*st.joint_reference);
  EXPECT_DOUBLE_EQ(r.time_s, 0.5);
  EXPECT_DOUBLE_EQ(r.duration_s, 2.5);
  EXPECT_EQ(st.setpoint_js_topic, "arm/qd");
}

TEST_F(JointStationConfigTest, CsvFileRelativeToTheScenario) {
  dir_.write("q.csv", "t_s,q0,q1,q2\n0,0,0,0\n");
  const auto text = joint("      type: step\n      start: [0, 0, 0]\n      target: [0.1, 0.1, -0.1]\n      time_s: 1.0\n",
                          "      type: csv\n      file: q.csv\n");
  const Scenario s = load_scenario(write(text));
  const auto& r = *s.service("joint_station").station().joint_reference;
  EXPECT_EQ(r.type, "csv");
  EXPECT_EQ(control::settings_of<control::inputs::CsvSettings>(r).file, dir_.path() / "q.csv");
  EXPECT_EQ(r.files, (std::vector<std::filesystem::path>{dir_.path() / "q.csv"}));
}

TEST_F(JointStationConfigTest, ExplicitTaskSpaceIsTheDefault) {
  const auto text = edited("    reference:\n      type: circle\n", "    reference:\n      space: task\n      type: circle\n");
  const Scenario s = load_scenario(write(text));
  const auto& svc = s.service("station");
  const auto& st = svc.station();
  ASSERT_TRUE(st.reference.has_value());
  EXPECT_EQ(st.reference->type, "circle");
  EXPECT_FALSE(st.joint_reference.has_value());
  EXPECT_TRUE(svc.simulates_robot());
}

// ------------------------------------------------------------------------------- bad inputs

TEST_F(JointStationConfigTest, ControlBlockIsRefused) {
  expect_error(joint("      time_s: 1.0\n", "      time_s: 1.0\n    control: {law: pd_gravity_tracking, kp: [1, 1, 1], kd: [0, 0, 0]}\n"),
               "services.joint_station.control", "a joint-space station (reference.space: joint) simulates no device", "");
}

TEST_F(JointStationConfigTest, MeasuredAndTaskTopicsAreRefused) {
  for (const char* key : {"measured_js_topic", "measured_cp_topic", "setpoint_cp_topic"})
    expect_error(joint("      time_s: 1.0\n", std::string("      time_s: 1.0\n    ") + key + ": slave/x\n"),
                 std::string("services.joint_station.") + key, "simulates no device", "slave/x");
}

TEST_F(JointStationConfigTest, SetpointJsTopicOfATaskStationIsRefused) {
  expect_error(edited("    robot: master\n    rate_hz: 1000\n", "    robot: master\n    rate_hz: 1000\n    setpoint_js_topic: m/qd\n"),
               "services.station.setpoint_js_topic", "only a joint-space station", "m/qd");
}

TEST_F(JointStationConfigTest, UnknownSpace) {
  expect_error(joint("      space: joint\n", "      space: cartesian\n"), "services.joint_station.reference.space",
               "unknown reference space (known: task, joint)", "cartesian");
}

TEST_F(JointStationConfigTest, UnknownJointReferenceType) {
  expect_error(joint("      type: step\n", "      type: sine\n"), "services.joint_station.reference.type",
               "unknown joint reference type (known: step, ramp, csv, lemniscate, line)", "sine");
  // The task-space types are no joint-space types.
  expect_error(joint("      type: step\n", "      type: circle\n"), "services.joint_station.reference.type",
               "unknown joint reference type", "circle");
}

TEST_F(JointStationConfigTest, StartOrTargetOfTheWrongSize) {
  expect_error(joint("      start: [0, 0, 0]\n", "      start: [0, 0]\n"), "services.joint_station.reference.start",
               "must have one entry per joint (3)", "[0, 0]");
  expect_error(joint("      target: [0.1, 0.1, -0.1]\n", "      target: [0.1, 0.1, -0.1, 0]\n"),
               "services.joint_station.reference.target", "must have one entry per joint (3)", "[0.1, 0.1, -0.1, 0]");
}

TEST_F(JointStationConfigTest, ValuesOutsideTheJointLimitsNameTheIndex) {
  expect_error(joint("      target: [0.1, 0.1, -0.1]\n", "      target: [0.1, 0.6, -0.1]\n"),
               "services.joint_station.reference.target[1]", "outside the phantom_omni joint limits [-0.3, 0.5] rad",
               "0.6");
  expect_error(joint("      start: [0, 0, 0]\n", "      start: [0, 0, -1]\n"), "services.joint_station.reference.start[2]",
               "outside the phantom_omni joint limits", "-1");
}

TEST_F(JointStationConfigTest, NonFiniteOrNonNumericValues) {
  expect_error(joint("      target: [0.1, 0.1, -0.1]\n", "      target: [.nan, 0.1, -0.1]\n"),
               "services.joint_station.reference.target[0]", "must be finite", ".nan");
  expect_error(joint("      start: [0, 0, 0]\n", "      start: [0, zero, 0]\n"), "services.joint_station.reference.start[1]",
               "must be a number", "zero");
}

TEST_F(JointStationConfigTest, TargetIsRequired) {
  expect_error(joint("      target: [0.1, 0.1, -0.1]\n", ""), "services.joint_station.reference.target", "is required", "");
}

TEST_F(JointStationConfigTest, NegativeTime) {
  expect_error(joint("      time_s: 1.0\n", "      time_s: -0.5\n"), "services.joint_station.reference.time_s",
               "must be in [0, 86400] s", "-0.5");
}

TEST_F(JointStationConfigTest, RampDurationRequiredAndPositive) {
  expect_error(joint("      type: step\n", "      type: ramp\n"), "services.joint_station.reference.duration_s", "is required",
               "");
  expect_error(joint("      type: step\n", "      type: ramp\n      duration_s: 0\n"),
               "services.joint_station.reference.duration_s", "must be in (0, 86400] s", "0");
  expect_error(joint("      type: step\n", "      type: ramp\n      duration_s: -1\n"),
               "services.joint_station.reference.duration_s", "must be in (0, 86400] s", "-1");
}

TEST_F(JointStationConfigTest, KeysOfAnotherTypeAreUnknown) {
  // A step has no duration; a CSV no start.
  expect_error(joint("      type: step\n", "      type: step\n      duration_s: 2\n"),
               "services.joint_station.reference.duration_s", "unknown key", "duration_s");
  dir_.write("q.csv", "t_s,q0,q1,q2\n0,0,0,0\n");
  expect_error(joint("      type: step\n", "      type: csv\n      file: q.csv\n"), "services.joint_station.reference.start",
               "unknown key", "start");
  // Task-space keys stay task-space keys.
  expect_error(joint("      type: step\n", "      type: step\n      target_m: [0, 0, 0]\n"),
               "services.joint_station.reference.target_m", "unknown key", "target_m");
}

TEST_F(JointStationConfigTest, CsvFileMissing) {
  const auto text = joint("      type: step\n      start: [0, 0, 0]\n      target: [0.1, 0.1, -0.1]\n      time_s: 1.0\n",
                          "      type: csv\n      file: missing.csv\n");
  expect_error(text, "services.joint_station.reference.file", "file does not exist", (dir_.path() / "missing.csv").string());
}

TEST_F(JointStationConfigTest, TwoWritersOfOneSetpointTopic) {
  std::string second = kJointStation;
  second.replace(0, std::string("  joint_station:").size(), "  joint_station2:");
  expect_error(edited("analysis:\n", kJointStation + second + "analysis:\n"), "services.joint_station2.setpoint_js_topic",
               "already written by service 'joint_station'", "slave/setpoint_js");
}

}  // namespace
}  // namespace teleop::config
