// Per-link QoS overrides in scenario files (docs/topics.md, "Per-link overrides"): a link's `qos:` or a
// service's `publish_qos:` as a mapping {profile, single policies}; bad values name their field, and
// an override that would keep a reader from matching its writer is refused at load, naming both
// services and the policy (the rule: dds::qos_incompatibility).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "base_scenario.hpp"
#include "config/scenario.hpp"

namespace teleop::config {
namespace {

using test_data::edited;
using test_data::kBase;
using QosConfigTest = test_data::ScenarioFileTest;

const std::string kPlantQos = "      topic: slave/servo_jf\n      qos: control\n";

/// kBase with the plant's command link QoS written as `qos_text` (lines under `qos:`, 8 spaces).
std::string with_command_qos(const std::string& qos_text) {
  return edited(kPlantQos, "      topic: slave/servo_jf\n      qos:\n" + qos_text);
}

TEST_F(QosConfigTest, OverridesOfAProfileAreParsedAndResolved) {
  const Scenario s = load_scenario(write(with_command_qos(
      "        profile: control\n        history: {kind: keep_last, depth: 4}\n        deadline_s: none\n"
      "        liveliness: {kind: automatic, lease_s: none}\n        latency_budget_s: 0.001\n")));
  const LinkConfig& link = s.service("plant").plant().command_in;
  EXPECT_EQ(link.qos, "control");
  EXPECT_EQ(link.qos_profile.name, "control");
  EXPECT_EQ(link.qos_profile.reliability, dds::Reliability::best_effort);  // the profile's, not overridden
  EXPECT_EQ(link.qos_profile.history_kind, dds::HistoryKind::keep_last);
  EXPECT_EQ(link.qos_profile.history_depth, 4);
  EXPECT_FALSE(link.qos_profile.deadline_s.has_value());  // "none": no deadline requested
  EXPECT_FALSE(link.qos_profile.liveliness_lease_s.has_value());
  EXPECT_DOUBLE_EQ(link.qos_profile.latency_budget_s, 0.001);
  // A plain name still works and resolves to the registry's profile.
  EXPECT_EQ(s.service("controller").controller().state_in.qos_profile.deadline_s,
            dds::qos_profile("control").deadline_s);
}

TEST_F(QosConfigTest, PublishQosOverrideKeepAllAndAStricterDeadlineOfferIsAccepted) {
  // The writer offers a 5 ms deadline and a 2.5 s lease; the readers request 10 ms and an infinite
  // lease ("control"): the offer is enough.
  const Scenario s = load_scenario(write(edited(
      "    kind: controller\n",
      "    kind: controller\n    publish_qos: {profile: control, history: keep_all, deadline_s: 0.005,\n"
      "                  liveliness: {lease_s: 2.5}}\n")));
  const auto& p = s.service("controller").publish_qos_profile;
  EXPECT_EQ(p.history_kind, dds::HistoryKind::keep_all);
  ASSERT_TRUE(p.deadline_s.has_value());
  EXPECT_DOUBLE_EQ(*p.deadline_s, 0.005);
  ASSERT_TRUE(p.liveliness_lease_s.has_value());
  EXPECT_DOUBLE_EQ(*p.liveliness_lease_s, 2.5);
}

TEST_F(QosConfigTest, BadPolicyValuesNameTheirField) {
  expect_error(with_command_qos("        profile: control\n        reliability: sometimes\n"),
               "services.plant.command.qos.reliability", "unknown reliability (known: best_effort, reliable)",
               "sometimes");
  expect_error(with_command_qos("        profile: control\n        history: {kind: keep_last, depth: 0}\n"),
               "services.plant.command.qos.history.depth", "must be an integer in [1, 10000]", "0");
  expect_error(with_command_qos("        profile: control\n        deadline_s: -1\n"),
               "services.plant.command.qos.deadline_s", "must be in [0, 3600] s", "-1");
  expect_error(with_command_qos("        profile: fastest\n"), "services.plant.command.qos.profile",
               "unknown QoS profile", "fastest");
  expect_error(with_command_qos("        reliability: reliable\n"), "services.plant.command.qos.profile", "is required",
               "");
  expect_error(with_command_qos("        profile: control\n        durabilty: volatile\n"),
               "services.plant.command.qos.durabilty", "unknown key", "durabilty");
}

/// Loading `text` fails naming the plant's command link, the controller's publish_qos and `policy`.
void expect_incompatible(const std::filesystem::path& file, const std::string& policy) {
  try {
    load_scenario(file);
    ADD_FAILURE() << "an incompatible " << policy << " override was accepted";
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(": services.plant.command.qos: "), std::string::npos) << msg;
    EXPECT_NE(msg.find("services.controller.publish_qos"), std::string::npos) << msg;
    EXPECT_NE(msg.find(policy), std::string::npos) << msg;
  }
}

TEST_F(QosConfigTest, ReliableReaderOfABestEffortWriterIsRefusedNamingBothServicesAndThePolicy) {
  expect_incompatible(write(with_command_qos("        profile: control\n        reliability: reliable\n")),
                      "reliability");
}

TEST_F(QosConfigTest, DeadlineRequestShorterThanTheOfferIsRefused) {
  // The writer ("control") offers 10 ms; a 5 ms request cannot be met.
  expect_incompatible(write(with_command_qos("        profile: control\n        deadline_s: 0.005\n")), "deadline");
}

}  // namespace
}  // namespace teleop::config
