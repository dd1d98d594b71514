// Scenario `latency:` blocks of links (docs/scenario.md): parsed into LinkConfig::latency, and every
// bad value rejected with "<file>: <field.path>: <problem> (got '<value>')".
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "config/scenario.hpp"
#include "base_scenario.hpp"

namespace teleop::config {
namespace {

using test_data::edited;
using test_data::kBase;
using Jitter = dds::LinkImpairment::Jitter;

/// kBase with `block` (indented for a link's body) after the plant's command link.
std::string with_command_latency(const std::string& block) {
  return edited("      topic: slave/servo_jf\n      qos: control\n",
                "      topic: slave/servo_jf\n      qos: control\n      latency:\n" + block);
}

using LatencyConfigTest = test_data::ScenarioFileTest;

TEST_F(LatencyConfigTest, AbsentMeansNoImpairment) {
  const Scenario s = load_scenario(write(kBase));
  EXPECT_FALSE(s.service("plant").plant().command_in.latency.has_value());
  EXPECT_FALSE(s.service("controller").controller().state_in.latency.has_value());
  EXPECT_FALSE(s.service("controller").controller().reference_in.latency.has_value());
}

TEST_F(LatencyConfigTest, FullBlockParses) {
  const Scenario s = load_scenario(write(with_command_latency(
      "        delay_s: 0.5\n"
      "        jitter: {type: normal, s: 0.002}\n"
      "        loss_probability: 0.01\n"
      "        seed: 1234\n"
      "        preserve_order: false\n")));
  const auto& l = s.service("plant").plant().command_in.latency;
  ASSERT_TRUE(l.has_value());
  EXPECT_DOUBLE_EQ(l->delay_s, 0.5);
  EXPECT_EQ(l->jitter, Jitter::normal);
  EXPECT_DOUBLE_EQ(l->jitter_s, 0.002);
  EXPECT_DOUBLE_EQ(l->loss_probability, 0.01);
  EXPECT_EQ(l->seed, 1234u);
  EXPECT_FALSE(l->preserve_order);
  EXPECT_EQ(s.service("plant").plant().command_in.topic, "slave/servo_jf");
}

TEST_F(LatencyConfigTest, DefaultsOfAnEmptyishBlock) {
  const Scenario s = load_scenario(write(with_command_latency("        delay_s: 0.01\n")));
  const auto& l = s.service("plant").plant().command_in.latency;
  ASSERT_TRUE(l.has_value());
  EXPECT_DOUBLE_EQ(l->delay_s, 0.01);
  EXPECT_EQ(l->jitter, Jitter::none);
  EXPECT_DOUBLE_EQ(l->jitter_s, 0.0);
  EXPECT_DOUBLE_EQ(l->loss_probability, 0.0);
  EXPECT_EQ(l->seed, 1u);
  EXPECT_TRUE(l->preserve_order);
}

TEST_F(LatencyConfigTest, ControllerStateAndReferenceLinks) {
  auto text = edited("      topic: slave/measured_js\n      qos: control\n",
                     "      topic: slave/measured_js\n      qos: control\n      latency: {delay_s: 0.005}\n");
  text = edited("      offset_m: home\n", "      offset_m: home\n      latency:\n        delay_s: 0.25\n"
                "        jitter: {type: uniform, s: 0.01}\n", text);
  const Scenario s = load_scenario(write(text));
  const auto& c = s.service("controller").controller();
  ASSERT_TRUE(c.state_in.latency && c.reference_in.latency);
  EXPECT_DOUBLE_EQ(c.state_in.latency->delay_s, 0.005);
  EXPECT_DOUBLE_EQ(c.reference_in.latency->delay_s, 0.25);
  EXPECT_EQ(c.reference_in.latency->jitter, Jitter::uniform);
  EXPECT_DOUBLE_EQ(c.reference_in.latency->jitter_s, 0.01);
}

TEST_F(LatencyConfigTest, UnknownKeysAreRejected) {
  expect_error(with_command_latency("        delay: 0.5\n"), "services.plant.command.latency.delay", "unknown key",
               "delay");
  expect_error(with_command_latency("        jitter: {type: normal, sd: 0.1}\n"),
               "services.plant.command.latency.jitter.sd", "unknown key", "sd");
}

TEST_F(LatencyConfigTest, BadValuesNameFieldAndValue) {
  expect_error(with_command_latency("        delay_s: -0.1\n"), "services.plant.command.latency.delay_s",
               "must be in [0, 10] s", "-0.1");
  expect_error(with_command_latency("        delay_s: soon\n"), "services.plant.command.latency.delay_s",
               "must be a number", "soon");
  expect_error(with_command_latency("        loss_probability: 1.5\n"),
               "services.plant.command.latency.loss_probability", "must be in [0, 1]", "1.5");
  expect_error(with_command_latency("        loss_probability: -0.01\n"),
               "services.plant.command.latency.loss_probability", "must be in [0, 1]", "-0.01");
  expect_error(with_command_latency("        jitter: {type: pareto, s: 0.1}\n"),
               "services.plant.command.latency.jitter.type", "unknown jitter type", "pareto");
  expect_error(with_command_latency("        jitter: {type: uniform, s: -0.001}\n"),
               "services.plant.command.latency.jitter.s", "must be in [0, 10] s", "-0.001");
  expect_error(with_command_latency("        seed: 1.5\n"), "services.plant.command.latency.seed", "integer", "1.5");
  expect_error(with_command_latency("        seed: -3\n"), "services.plant.command.latency.seed", "integer", "-3");
  expect_error(with_command_latency("        preserve_order: maybe\n"),
               "services.plant.command.latency.preserve_order", "must be true or false", "maybe");
  expect_error(edited("      topic: slave/servo_jf\n      qos: control\n",
                      "      topic: slave/servo_jf\n      qos: control\n      latency: 0.5\n"),
               "services.plant.command.latency", "must be a mapping", "0.5");
}

}  // namespace
}  // namespace teleop::config
