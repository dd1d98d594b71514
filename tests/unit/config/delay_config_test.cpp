// Scenario fields of the delay work (docs/scenario.md): delay_estimator services and their links,
// the controller's predictor block, latency steps, clock offsets and the simulated mass error.
#include <gtest/gtest.h>

#include <sstream>

#include <fstream>

#include <filesystem>
#include <string>

#include "config/scenario.hpp"
#include "control/predictor.hpp"
#include "base_scenario.hpp"
#include "test_paths.hpp"

namespace teleop::config {
namespace {

using test_data::edited;
using test_data::kBase;

const std::string kAnalysis = "\nanalysis:\n  settle_s: 3\n";

/// kBase with a delay_estimator service (indented body `links`) appended to the services.
std::string with_estimator(const std::string& links, const std::string& base = kBase) {
  return edited(kAnalysis,
                "\n  delay_estimator:\n    kind: delay_estimator\n    rate_hz: 100\n    links:\n" + links + kAnalysis,
                base);
}

const std::string kCommandLink = "      cmd: {service: plant, topic: slave/servo_jf}\n";

/// kBase with a predictor block in the controller.
std::string with_predictor(const std::string& block, const std::string& base = kBase) {
  return edited("      topic: slave/measured_js\n      qos: control\n",
                "      topic: slave/measured_js\n      qos: control\n    predictor:\n" + block, base);
}

using DelayConfigTest = test_data::ScenarioFileTest;

TEST_F(DelayConfigTest, EstimatorLinksTakeTheProbedReadersLatency) {
  const auto text = edited("      topic: slave/servo_jf\n      qos: control\n",
                           "      topic: slave/servo_jf\n      qos: control\n      latency: {delay_s: 0.5}\n",
                           with_estimator(kCommandLink +
                                          "      state:\n        service: controller\n        topic: slave/measured_js\n"
                                          "        return: {service: plant, topic: slave/servo_jf}\n"));
  const Scenario s = load_scenario(write(text));
  const auto& e = s.service("delay_estimator");
  EXPECT_EQ(e.kind(), ServiceKind::delay_estimator);
  EXPECT_TRUE(e.robot.empty());
  EXPECT_EQ(e.publish_qos, "telemetry");
  const auto& est = e.delay_estimator();
  EXPECT_DOUBLE_EQ(est.window_s, 0.5);
  EXPECT_EQ(est.clock_probe_every, 10);
  ASSERT_EQ(est.links.size(), 2u);
  const auto& cmd = est.links[0];
  EXPECT_EQ(cmd.name, "cmd");
  EXPECT_EQ(cmd.responder, "plant");
  ASSERT_TRUE(cmd.forward_latency.has_value());
  EXPECT_DOUBLE_EQ(cmd.forward_latency->delay_s, 0.5);
  const auto& state = est.links[1];
  EXPECT_FALSE(state.forward_latency.has_value());
  ASSERT_TRUE(state.return_latency.has_value());
  EXPECT_DOUBLE_EQ(state.return_latency->delay_s, 0.5);
}

TEST_F(DelayConfigTest, EstimatorLinkErrorsNameTheField) {
  expect_error(with_estimator("      cmd: {service: nobody, topic: slave/servo_jf}\n"),
               "services.delay_estimator.links.cmd.service", "names no service", "nobody");
  expect_error(with_estimator("      cmd: {service: plant, topic: master/measured_cp}\n"),
               "services.delay_estimator.links.cmd.topic", "reads no such topic", "master/measured_cp");
  expect_error(with_estimator("      cmd: {service: plant, topic: slave/servo_jf, rate: 3}\n"),
               "services.delay_estimator.links.cmd.rate", "unknown key", "rate");
  expect_error(with_estimator(""), "services.delay_estimator.links", "must be a mapping", "");
  expect_error(edited("    kind: delay_estimator\n", "    kind: delay_estimator\n    robot: slave\n",
                      with_estimator(kCommandLink)),
               "services.delay_estimator.robot", "commands no robot", "slave");
  expect_error(edited("    rate_hz: 100\n    links:\n", "    rate_hz: 100\n    window_s: 0\n    links:\n",
                      with_estimator(kCommandLink)),
               "services.delay_estimator.window_s", "must be in (0, 60]", "0");
}

TEST_F(DelayConfigTest, PredictorBlockParsesAndChecksItsEstimator) {
  const std::string block =
      "      mode: incremental_trapezoid\n      horizon_s: 0.05\n"
      "      horizon_from: {estimator: delay_estimator, link: cmd, statistic: p50}\n      use_state_age: false\n";
  const Scenario s = load_scenario(write(with_predictor(block, with_estimator(kCommandLink))));
  const auto& p = s.service("controller").controller().predictor;
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->mode, "incremental_trapezoid");
  EXPECT_DOUBLE_EQ(p->horizon_s, 0.05);
  EXPECT_DOUBLE_EQ(p->max_horizon_s, 1.0);
  EXPECT_EQ(p->horizon_estimator, "delay_estimator");
  EXPECT_EQ(p->horizon_link, "cmd");
  EXPECT_EQ(p->horizon_statistic, PredictorSettings::Statistic::p50);
  EXPECT_FALSE(p->use_state_age);
  EXPECT_DOUBLE_EQ(p->actuation_delay_s, 0.001);  // one period of the 1 kHz plant of the slave
  // Absent: the predictor's own default, so the scenario and control::PredictorConfig agree.
  EXPECT_EQ(p->amortized_steps_per_tick, teleop::control::PredictorConfig{}.amortized_steps_per_tick);
  const Scenario twenty = load_scenario(write(with_predictor("      horizon_s: 0.5\n      amortized_steps_per_tick: 20\n")));
  EXPECT_EQ(twenty.service("controller").controller().predictor->amortized_steps_per_tick, 20);
  expect_error(with_predictor("      horizon_s: 0.5\n      amortized_steps_per_tick: 1\n"),
               "services.controller.predictor.amortized_steps_per_tick", "an integer in [2, 100]", "1");
  expect_error(with_predictor("      horizon_s: 0.5\n      amortized_steps_per_tick: 2.5\n"),
               "services.controller.predictor.amortized_steps_per_tick", "a whole number in [2, 100]", "2.5");

  expect_error(with_predictor("      horizon_s: 0.5\n      horizon_from: {estimator: plant, link: cmd}\n",
                              with_estimator(kCommandLink)),
               "services.controller.predictor.horizon_from.estimator", "names no delay_estimator", "plant");
  expect_error(with_predictor("      horizon_s: 0.5\n      horizon_from: {estimator: delay_estimator, link: x}\n",
                              with_estimator(kCommandLink)),
               "services.controller.predictor.horizon_from.link", "probes no such link", "x");
  expect_error(with_predictor("      mode: rectangle\n      horizon_s: 0.5\n"), "services.controller.predictor.mode",
               "unknown predictor mode", "rectangle");
  expect_error(with_predictor("      horizon_s: 2\n      max_horizon_s: 1\n"),
               "services.controller.predictor.max_horizon_s", "must be in [horizon_s, 10]", "1");
  expect_error(with_predictor("      mode: forward_integration\n"), "services.controller.predictor.horizon_s",
               "is required", "");
}

TEST_F(DelayConfigTest, LatencyStepsClockOffsetAndMassScale) {
  auto text = edited("      topic: slave/servo_jf\n      qos: control\n",
                     "      topic: slave/servo_jf\n      qos: control\n      latency:\n        delay_s: 0.05\n"
                     "        steps: [{at_s: 4, delay_s: 0.2}, {at_s: 6, delay_s: 0.1}]\n");
  text = edited("    command_timeout_s: 0.05\n", "    command_timeout_s: 0.05\n    clock_offset_s: 0.03\n", text);
  text = edited("    model: phantom_omni\n", "    model: phantom_omni\n    mass_scale: 1.05\n", text);
  const Scenario s = load_scenario(write(text));
  const auto& l = *s.service("plant").plant().command_in.latency;
  ASSERT_EQ(l.delay_steps.size(), 2u);
  EXPECT_DOUBLE_EQ(l.delay_at(3.9), 0.05);
  EXPECT_DOUBLE_EQ(l.delay_at(4.0), 0.2);
  EXPECT_DOUBLE_EQ(l.delay_at(7.0), 0.1);
  EXPECT_DOUBLE_EQ(s.service("plant").clock_offset_s, 0.03);
  EXPECT_DOUBLE_EQ(s.robot("slave").mass_scale, 1.05);
  EXPECT_DOUBLE_EQ(s.robot("master").mass_scale, 1.0);

  expect_error(edited("        steps: [{at_s: 4, delay_s: 0.2}, {at_s: 6, delay_s: 0.1}]\n",
                      "        steps: [{at_s: 4, delay_s: 0.2}, {at_s: 3, delay_s: 0.1}]\n", text),
               "services.plant.command.latency.steps[1].at_s", "later than the previous step", "3");
  expect_error(edited("        steps: [{at_s: 4, delay_s: 0.2}, {at_s: 6, delay_s: 0.1}]\n",
                      "        steps: [{at_s: 4, delay_s: -0.2}]\n", text),
               "services.plant.command.latency.steps[0].delay_s", "must be in [0, 10] s", "-0.2");
  expect_error(edited("    clock_offset_s: 0.03\n", "    clock_offset_s: 11\n", text), "services.plant.clock_offset_s",
               "must be in [-10, 10]", "11");
  expect_error(edited("    mass_scale: 1.05\n", "    mass_scale: 0\n", text), "robots.slave.mass_scale",
               "must be in (0, 10]", "0");
}

TEST_F(DelayConfigTest, MassScaleIsRefusedForARobotWhoseDeviceCannotScaleItsMasses) {
  // The spm4b's device (spm4b_closed_chain) says why it refuses; the loader gives its reason.
  std::ifstream in(teleop::test_paths::source_dir() / "deploy/scenarios/seed000_exp1.yaml");
  std::stringstream seed;
  seed << in.rdbuf();
  const auto text = edited("    model: spm4b\n", "    model: spm4b\n    mass_scale: 1.2\n", seed.str());
  expect_error(text, "robots.spm.mass_scale",
               "is not supported for the spm4b (its simulator has the seed's unit point masses)", "1.2");
}

}  // namespace
}  // namespace teleop::config
