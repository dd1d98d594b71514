// The ChannelPort links of a two-port passivity method (docs/bilateral.md, "Passivity"): derived by
// the loader from the links of the same direction, written by both ends, read by the lockstep, and
// refused with a predictor.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "config/scenario.hpp"
#include "test_paths.hpp"

namespace teleop::config {
namespace {

std::string press_text(const std::string& feedback_extra, const std::string& controller_extra = "",
                       const std::string& force_extra = "") {
  std::ifstream in(test_paths::source_dir() / "deploy/scenarios/bilateral/pf_press.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  auto put_after = [&](const std::string& anchor, const std::string& text) {
    const auto at = s.find(anchor);
    EXPECT_NE(at, std::string::npos) << anchor;
    s.insert(at + anchor.size(), text);
  };
  put_after("      force_scale: 1.0\n", feedback_extra);
  put_after("      topic: master/measured_cp\n", controller_extra);
  put_after("        topic: slave/measured_cf\n", force_extra);
  return s;
}

Scenario load(const std::string& text) { return load_scenario_text(text, "press.yaml"); }

TEST(ChannelLinks, TwoPortTdpaGivesBothEndsALinkOfTheirDirection) {
  const auto s = load(press_text("      passivity: two_port_tdpa\n", "      latency: {delay_s: 0.05}\n",
                                 "        latency: {delay_s: 0.2}\n"));
  const auto& fb = *s.service("station").station().feedback;
  EXPECT_EQ(fb.passivity, PassivityMethod::two_port_tdpa);
  ASSERT_TRUE(fb.channel);
  EXPECT_EQ(fb.channel->in.topic, "slave/channel");
  EXPECT_EQ(fb.channel->topic, "master/channel");
  EXPECT_EQ(fb.channel->in.writer, "controller");
  ASSERT_TRUE(fb.channel->in.latency);
  EXPECT_EQ(fb.channel->in.latency->delay_s, 0.2);  // slave -> master: the force link's
  const auto& c = s.service("controller").controller();
  ASSERT_TRUE(c.channel);
  EXPECT_EQ(c.passivity, PassivityMethod::two_port_tdpa);
  EXPECT_EQ(c.channel->in.topic, "master/channel");
  EXPECT_EQ(c.channel->topic, "slave/channel");
  EXPECT_EQ(c.channel->in.writer, "station");
  ASSERT_TRUE(c.channel->in.latency);
  EXPECT_EQ(c.channel->in.latency->delay_s, 0.05);  // master -> slave: the reference link's
  EXPECT_NE(s.service("controller").reader_link("master/channel"), nullptr);
  EXPECT_NE(s.service("station").reader_link("slave/channel"), nullptr);
}

TEST(ChannelLinks, NoneAndTheOnePortMethodHaveNone) {
  for (const char* method : {"none", "tdpa"}) {
    const auto s = load(press_text(std::string("      passivity: ") + method + "\n"));
    EXPECT_FALSE(s.service("station").station().feedback->channel) << method;
    EXPECT_FALSE(s.service("controller").controller().channel) << method;
  }
}

TEST(ChannelLinks, TheSlavePortRefusesAPredictor) {
  std::string text = press_text("      passivity: two_port_tdpa\n");
  text.insert(text.find("    reference:\n      topic: master/measured_cp"),
              "    predictor:\n      horizon_s: 0.1\n");
  try {
    load(text);
    FAIL() << "a predictor was accepted with two_port_tdpa";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("services.station.feedback.passivity"), std::string::npos) << what;
    EXPECT_NE(what.find("predictor"), std::string::npos) << what;
    EXPECT_NE(what.find("two_port_tdpa"), std::string::npos) << what;
  }
}

/// pf_press with its feedback law replaced by `law_block` (the lines under `feedback:`).
std::string with_feedback(const std::string& law_block) {
  std::string s = press_text("");
  const auto from = s.find("      law: position_force\n");
  const auto to = s.find("        qos: control\n", from) + std::string("        qos: control\n").size();
  return s.replace(from, to - from, law_block);
}

TEST(ChannelLinks, WaveVariablesGiveTheControllerTheSlaveHalfAndTheChannelBlockItsLink) {
  const auto s = load(with_feedback("      law: wave_variables\n      impedance_n_s_per_m: 2\n"
                                    "      channel:\n        latency: {delay_s: 0.1}\n"));
  const auto& fb = *s.service("station").station().feedback;
  EXPECT_TRUE(fb.slave_half);
  ASSERT_TRUE(fb.channel);
  EXPECT_EQ(fb.channel->in.topic, "slave/channel");
  ASSERT_TRUE(fb.channel->in.latency);
  EXPECT_EQ(fb.channel->in.latency->delay_s, 0.1);
  const auto& c = s.service("controller").controller();
  ASSERT_TRUE(c.slave_half);
  EXPECT_EQ(c.slave_half->type, "wave_variables");
  ASSERT_TRUE(c.channel);
  EXPECT_EQ(c.passivity, PassivityMethod::none);
}

TEST(ChannelLinks, WaveVariablesRefuseAPassivityMethodAScaleAndAnotherLawAndAChannelBlockIsRefusedWithoutAChannel) {
  const auto error_of = [](const std::string& text) -> std::string {
    try {
      load(text);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "";
  };
  auto e = error_of(with_feedback("      law: wave_variables\n      passivity: tdpa\n"));
  EXPECT_NE(e.find("services.station.feedback.passivity"), std::string::npos) << e;
  EXPECT_NE(e.find("got 'tdpa'"), std::string::npos) << e;
  std::string scaled = with_feedback("      law: wave_variables\n");
  scaled.replace(scaled.find("      scale: 1.0\n"), std::string("      scale: 1.0\n").size(), "      scale: 0.5\n");
  e = error_of(scaled);
  EXPECT_NE(e.find("services.controller.reference.scale"), std::string::npos) << e;
  EXPECT_NE(e.find("got '0.5'"), std::string::npos) << e;
  e = error_of(press_text("      channel:\n        qos: control\n"));
  EXPECT_NE(e.find("services.station.feedback.channel"), std::string::npos) << e;
  EXPECT_NE(e.find("exchanges no ChannelPort"), std::string::npos) << e;
  std::string other_law = with_feedback("      law: wave_variables\n");
  other_law.replace(other_law.find("      law: pd_gravity_tracking\n"), std::string("      law: pd_gravity_tracking\n").size(),
                    "      law: computed_torque\n");
  e = error_of(other_law);
  EXPECT_NE(e.find("services.controller.control.law"), std::string::npos) << e;
  EXPECT_NE(e.find("got 'computed_torque'"), std::string::npos) << e;
  e = error_of(with_feedback("      law: wave_variables\n      impedance_n_s_per_m: 0\n"));
  EXPECT_NE(e.find("impedance_n_s_per_m"), std::string::npos) << e;
}

}  // namespace
}  // namespace teleop::config
