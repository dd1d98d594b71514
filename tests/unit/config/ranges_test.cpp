// Every numeric key of the scenario schema has a bounded, documented range, and the loader applies
// it: the interval parser (schema::numeric_interval), the tree walked key by key, the JSON Schema's
// bounds, and the absurd values of issue 21 refused with the file, field and value.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "base_scenario.hpp"
#include "config/schema.hpp"

namespace teleop::config {
namespace {

using schema::Node;
using schema::Type;
using test_data::edited;
using test_data::kBase;
using test_data::ScenarioFileTest;

TEST(NumericInterval, ReadsTheFourKindsOfBrackets) {
  const auto closed = schema::numeric_interval("[1, 20000]");
  ASSERT_TRUE(closed);
  EXPECT_EQ(closed->lo, 1);
  EXPECT_EQ(closed->hi, 20000);
  EXPECT_TRUE(closed->contains(1));
  EXPECT_TRUE(closed->contains(20000));
  EXPECT_FALSE(closed->contains(20000.5));
  const auto open = schema::numeric_interval("(0, 1)");
  ASSERT_TRUE(open);
  EXPECT_FALSE(open->contains(0));
  EXPECT_FALSE(open->contains(1));
  EXPECT_TRUE(open->contains(0.5));
  const auto half = schema::numeric_interval("(0, 1e6]");
  ASSERT_TRUE(half);
  EXPECT_EQ(half->hi, 1e6);
  EXPECT_TRUE(half->contains(1e6));
  EXPECT_FALSE(half->contains(1e6 * (1 + 1e-15)));
  const auto negative = schema::numeric_interval("[-10, 10]");
  ASSERT_TRUE(negative);
  EXPECT_EQ(negative->lo, -10);
}

TEST(NumericInterval, ReadsPowersOfTwoAndTrailingWords) {
  const auto seed = schema::numeric_interval("[0, 2^53]");
  ASSERT_TRUE(seed);
  EXPECT_EQ(seed->hi, 9007199254740992.0);
  const auto steps = schema::numeric_interval("[0, 86400], increasing");
  ASSERT_TRUE(steps);
  EXPECT_EQ(steps->hi, 86400);
  EXPECT_TRUE(schema::numeric_interval("[0, 3600], or none (infinite)"));
}

TEST(NumericInterval, LeavesRangesInWordsToTheirReaders) {
  for (const char* words : {"inside the joint limits", "[0, 1/rate_hz)", "[horizon_s, 10]", "[0, duration_s)", "> 0",
                            ">= 0", "", "[1, 0]", "[0, 1] and more", "[0,1]"})
    EXPECT_FALSE(schema::numeric_interval(words)) << words;
}

/// Every node below `n`, depth first.
void each_node(const Node& n, const std::function<void(const Node&)>& fn) {
  fn(n);
  for (const auto& c : n.children) each_node(c, fn);
}

bool is_numeric(Type t) {
  return t == Type::number || t == Type::integer || t == Type::numbers || t == Type::per_joint || t == Type::matrix;
}

// The ranges in words: each is checked by hand where its key is read (the test that holds it).
const std::set<std::string> kRangesInWords = {
    "inside the joint limits",  // fields.cpp joint_positions (scenario_test, joint_station_config_test)
    "[0, 1/rate_hz)",           // scenario.cpp parse_service: phase_s (realtime_config_test)
    "[horizon_s, 10]",          // predictor_section.cpp: max_horizon_s (delay_config_test)
    "[0, duration_s)",          // scenario.cpp: analysis.settle_s (scenario_test)
    "[0, 0.5 rate_hz]",         // kinematic_coupling_law.cpp: gain_per_s (seed003_config_test)
};

TEST(ScenarioRanges, EveryNumericKeyHasABoundedRange) {
  int numeric = 0;
  each_node(schema::scenario(), [&](const Node& n) {
    if (!is_numeric(n.type)) return;
    ++numeric;
    if (kRangesInWords.count(n.range)) return;
    const auto in = schema::numeric_interval(n.range);
    ASSERT_TRUE(in) << n.path << ": its range '" << n.range
                    << "' is no bounded interval [a, b] (a key without a finite bound lets 1e308 through)";
    EXPECT_TRUE(std::isfinite(in->lo) && std::isfinite(in->hi)) << n.path;
    if (const auto* d = std::get_if<double>(&n.fallback)) EXPECT_TRUE(in->contains(*d)) << n.path << ": its default " << *d;
  });
  EXPECT_GT(numeric, 50);
}

TEST(ScenarioRanges, TheJsonSchemaCarriesTheBounds) {
  const auto s = schema::json_schema();
  const auto& service = s["properties"]["services"]["additionalProperties"]["properties"];
  EXPECT_EQ(service["rate_hz"]["minimum"], 1);
  EXPECT_EQ(service["rate_hz"]["maximum"], 20000);
  EXPECT_EQ(s["properties"]["duration_s"]["exclusiveMinimum"], 0);
}

class LoaderRanges : public ScenarioFileTest {};

TEST_F(LoaderRanges, RefusesTheAbsurdValuesOfIssue21) {
  // Each of these loaded and ran to "completed" before (issue 21, finding 7).
  expect_error(edited("      scale: 1.0", "      scale: 1e308"), "services.controller.reference.scale", "must be in (0, 100]",
               "1e+308");
  expect_error(edited("      scale: 1.0", "      scale: 2147483648"), "services.controller.reference.scale",
               "must be in (0, 100]", "2.14748e+09");
  expect_error(edited("      kp: [1.5, 1.5, 1.5]", "      kp: [1e19, 1.5, 1.5]"), "services.controller.control.kp[0]",
               "must be in (0, 10000] N m/rad", "1e+19");
}

TEST_F(LoaderRanges, AppliesTheRangeOfTheVariantThatApplies) {
  // kp is N m/rad for PD+G ((0, 10000]) and 1/s^2 for computed torque ((0, 1e6]): 5e4 is a fine
  // computed-torque gain and an absurd PD+G one.
  const std::string pd = edited("      kp: [1.5, 1.5, 1.5]", "      kp: [5e4, 1.5, 1.5]");
  expect_error(pd, "services.controller.control.kp[0]", "must be in (0, 10000]", "50000");
  const std::string ct = edited("      law: pd_gravity_tracking\n      kp: [1.5, 1.5, 1.5]",
                                "      law: computed_torque\n      kp: [5e4, 1.5, 1.5]");
  EXPECT_NO_THROW(load_scenario(write(ct)));
}

TEST_F(LoaderRanges, RefusesAHugeSettlingTimeOfADesign) {
  const std::string law = "      law: pd_gravity_tracking\n      kp: [1.5, 1.5, 1.5]\n      kd: [0.04, 0.04, 0.04]\n";
  const std::string designed = "      law: computed_torque\n      settling_time_s: 1e19\n";
  expect_error(edited(law, designed), "services.controller.control.settling_time_s", "must be in (0, 100] s", "1e+19");
}

}  // namespace
}  // namespace teleop::config
