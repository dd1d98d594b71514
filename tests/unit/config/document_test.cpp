// config::Scenario::document: the file's document as JSON, kept by the loader from its one parse
// (summary.json's `scenario` echo; the analysis reads no YAML).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "base_scenario.hpp"
#include "config/scenario.hpp"

namespace teleop::config {
namespace {

using test_data::edited;

TEST(ScenarioDocument, KeepsWhatTheFileWroteWithScalarsTyped) {
  const std::string text = edited("description: master follows the circle, slave follows the master's tip over DDS",
                                  "description: '007'");
  const Scenario s = load_scenario_text(text, "/nowhere/scenario.yaml");
  ASSERT_TRUE(s.document);
  const nlohmann::json& d = *s.document;
  EXPECT_EQ(d["scenario"], "seed002_exp2");
  EXPECT_EQ(d["description"], "007") << "quoted: stays a string";
  EXPECT_TRUE(d["duration_s"].is_number_integer());
  EXPECT_EQ(d["duration_s"], 10);
  EXPECT_EQ(d["robots"]["master"]["initial_q"], nlohmann::json::array({0, 0, 0}));
  EXPECT_DOUBLE_EQ(d["services"]["station"]["reference"]["radius_m"].get<double>(), 0.035);
  EXPECT_EQ(d["services"]["station"]["reference"]["plane"], "xz");
  EXPECT_EQ(d["analysis"]["settle_s"], 3);
  EXPECT_FALSE(d.contains("time")) << "the defaults the typed fields add are not the file's";
  EXPECT_FALSE(d["services"]["plant"].contains("phase_s"));
  EXPECT_EQ(s.time.mode, TimeMode::realtime);
}

TEST(ScenarioDocument, ScalarsThatReadAsBoolAreBool) {
  const std::string text = edited("    command_timeout_s: 0.05\n", "    command_timeout_s: 0.05\n    lock_memory: true\n");
  const Scenario s = load_scenario_text(text, "/nowhere/scenario.yaml");
  ASSERT_TRUE(s.document);
  EXPECT_EQ((*s.document)["services"]["plant"]["lock_memory"], true);
}

TEST(ScenarioDocument, AScenarioNotLoadedFromAFileHasNone) { EXPECT_FALSE(Scenario{}.document); }

}  // namespace
}  // namespace teleop::config
