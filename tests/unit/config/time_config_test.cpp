// The scenario's time: block and the lockstep checks (docs/time.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "base_scenario.hpp"
#include "config/lockstep_graph.hpp"
#include "config/scenario.hpp"

namespace teleop::config {
namespace {

using test_data::edited;
using test_data::kBase;

const std::string kAnalysis = "\nanalysis:\n  settle_s: 3\n";
std::string with_time(const std::string& block, const std::string& base = kBase) {
  return edited(kAnalysis, kAnalysis + "\ntime:\n" + block, base);
}
/// kBase with phases: plant 0, controller 0.3 ms, station 0.6 ms (the seeds' order).
std::string staggered(const std::string& base = kBase) {
  auto t = edited("    robot: master\n    rate_hz: 1000\n", "    robot: master\n    rate_hz: 1000\n    phase_s: 0.0006\n", base);
  return edited("    kind: controller\n    robot: slave\n    rate_hz: 1000\n",
                "    kind: controller\n    robot: slave\n    rate_hz: 1000\n    phase_s: 0.0003\n", t);
}

using TimeConfigTest = test_data::ScenarioFileTest;

TEST_F(TimeConfigTest, RealtimeByDefaultAndTheDefaultsOfTheBlock) {
  const auto s = load_scenario(write(kBase));
  EXPECT_EQ(s.time.mode, TimeMode::realtime);
  EXPECT_FALSE(s.time.paced);
  EXPECT_DOUBLE_EQ(s.time.max_lead_s, TimeConfig{}.max_lead_s);
  // Real time keeps the link's own QoS and no latency where none is given.
  EXPECT_EQ(s.service("plant").plant().command_in.qos_profile.reliability, dds::Reliability::best_effort);
  EXPECT_FALSE(s.service("plant").plant().command_in.latency.has_value());
}

TEST_F(TimeConfigTest, LockstepMakesEveryEndpointReliableKeepAllAndEveryReaderHoldSamples) {
  const auto s = load_scenario(write(with_time("  mode: lockstep\n  paced: true\n  max_lead_s: 0.05\n", staggered())));
  EXPECT_EQ(s.time.mode, TimeMode::lockstep);
  EXPECT_TRUE(s.time.paced);
  EXPECT_DOUBLE_EQ(s.time.max_lead_s, 0.05);
  for (const auto& svc : s.services) {
    EXPECT_EQ(svc.publish_qos_profile.reliability, dds::Reliability::reliable) << svc.name;
    EXPECT_EQ(svc.publish_qos_profile.history_kind, dds::HistoryKind::keep_all) << svc.name;
  }
  const auto& command = s.service("plant").plant().command_in;
  EXPECT_EQ(command.qos_profile.reliability, dds::Reliability::reliable);
  ASSERT_TRUE(command.latency.has_value()) << "a lockstep reader holds samples until their time";
  EXPECT_TRUE(command.latency->is_pass_through());
  EXPECT_FALSE(command.latency->preserve_order) << "a release must not depend on arrival order";
  EXPECT_EQ(s.qos_profile("probe").reliability, dds::Reliability::reliable);
}

TEST_F(TimeConfigTest, TheTimeModeArgumentOverridesTheScenario) {
  const auto file = write(with_time("  mode: lockstep\n", staggered()));
  EXPECT_EQ(load_scenario(file, TimeMode::realtime).time.mode, TimeMode::realtime);
  EXPECT_EQ(load_scenario(write(staggered()), TimeMode::lockstep).time.mode, TimeMode::lockstep);
}

TEST_F(TimeConfigTest, BadValuesNameTheField) {
  expect_error(with_time("  mode: sometimes\n"), "time.mode", "known", "sometimes");
  expect_error(with_time("  paced: yes\n"), "time.paced", "true or false", "yes");
  expect_error(with_time("  max_lead_s: 0\n"), "time.max_lead_s", "(0, 10]", "0");
  expect_error(with_time("  stall_timeout_s: -1\n"), "time.stall_timeout_s", "(0, 3600]", "-1");
  expect_error(with_time("  tempo: 2\n"), "time.tempo", "unknown", "");
}

TEST_F(TimeConfigTest, ASameInstantCycleIsRefusedNamingItsLinks) {
  // Default phases: controller and plant tick on the same instants and read each other undelayed.
  try {
    load_scenario(write(with_time("  mode: lockstep\n")));
    ADD_FAILURE() << "expected a deadlock refusal";
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(": time.mode: lockstep would deadlock"), std::string::npos) << msg;
    EXPECT_NE(msg.find("services.plant.command (controller -> plant on 'slave/servo_jf')"), std::string::npos) << msg;
    EXPECT_NE(msg.find("services.controller.state (plant -> controller on 'slave/measured_js')"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(got 'lockstep')"), std::string::npos) << msg;
  }
  // The same phases in real time: nothing to refuse.
  EXPECT_NO_THROW(load_scenario(write(kBase)));
}

TEST_F(TimeConfigTest, ADelayOrAPhaseBreaksTheCycle) {
  // A delay on the command link: the plant's tick looks back 1 ms.
  const auto delayed = edited("      topic: slave/servo_jf\n      qos: control\n",
                              "      topic: slave/servo_jf\n      qos: control\n      latency: {delay_s: 0.001}\n");
  EXPECT_NO_THROW(load_scenario(write(with_time("  mode: lockstep\n", delayed))));
  // A jitter that can reach zero gives no lookahead.
  const auto jittery = edited("      topic: slave/servo_jf\n      qos: control\n",
                              "      topic: slave/servo_jf\n      qos: control\n"
                              "      latency: {delay_s: 0.001, jitter: {type: uniform, s: 0.001}}\n");
  EXPECT_THROW(load_scenario(write(with_time("  mode: lockstep\n", jittery))), ScenarioError);
  EXPECT_NO_THROW(load_scenario(write(with_time("  mode: lockstep\n", staggered()))));
}

TEST(LockstepGraph, LinksOfAnEstimatorAndAPredictor) {
  teleop::test::TempDir dir;
  const auto text = with_time("  mode: lockstep\n", edited(kAnalysis,
      "\n  delay_estimator:\n    kind: delay_estimator\n    rate_hz: 100\n    phase_s: 0.0002\n    links:\n"
      "      cmd: {service: plant, topic: slave/servo_jf}\n" + kAnalysis, staggered()));
  const auto s = load_scenario(dir.write("scenario.yaml", text));
  const auto inputs = lockstep_inputs(s);
  auto has = [&](const std::string& writer, const std::string& reader, const std::string& topic) {
    return std::any_of(inputs.begin(), inputs.end(), [&](const LockstepInput& in) {
      return in.writer == writer && in.reader == reader && in.topic == topic && in.min_delay_ns == 0;
    });
  };
  EXPECT_TRUE(has("controller", "plant", "slave/servo_jf"));
  EXPECT_TRUE(has("plant", "controller", "slave/measured_js"));
  EXPECT_TRUE(has("station", "controller", "master/measured_cp"));
  EXPECT_TRUE(has("delay_estimator", "plant", kProbeTopic));
  EXPECT_TRUE(has("plant", "delay_estimator", kReplyTopic));
  EXPECT_EQ(inputs.size(), 5u);
  // The estimator on the plant's phase: probe and reply would wait on one instant.
  const auto same_phase = edited("    phase_s: 0.0002\n", "", text);
  EXPECT_THROW(load_scenario(dir.write("same.yaml", same_phase)), ScenarioError);
}

}  // namespace
}  // namespace teleop::config
