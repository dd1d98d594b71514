#pragma once
// The seed002_exp2 scenario without comments, shared by the config tests: every negative test
// edits one thing of it with edited().
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "config/scenario.hpp"
#include "temp_dir.hpp"  // tests/unit/common

namespace teleop::config::test_data {

inline const std::string kBase = R"(scenario: seed002_exp2
description: master follows the circle, slave follows the master's tip over DDS
duration_s: 10

robots:
  master:
    model: phantom_premium
    initial_q: [0, 0, 0]
  slave:
    model: phantom_omni
    initial_q: [0, 0, 0]

services:
  station:
    kind: station
    robot: master
    rate_hz: 1000
    reference:
      type: circle
      center_m: [0, 0, 0]
      radius_m: 0.035
      period_s: 6
      plane: xz
    control:
      law: pd_gravity_tracking
      kp: [1.0, 1.0, 1.0]
      kd: [0.02, 0.02, 0.02]

  controller:
    kind: controller
    robot: slave
    rate_hz: 1000
    control:
      law: pd_gravity_tracking
      kp: [1.5, 1.5, 1.5]
      kd: [0.04, 0.04, 0.04]
    reference:
      topic: master/measured_cp
      qos: control
      scale: 1.0
      offset_m: home
    state:
      topic: slave/measured_js
      qos: control

  plant:
    kind: plant
    robot: slave
    rate_hz: 1000
    command:
      topic: slave/servo_jf
      qos: control
    command_timeout_s: 0.05

analysis:
  settle_s: 3
)";

/// kBase with the one occurrence of `from` replaced by `to` (a missing or repeated `from` fails the test).
inline std::string edited(const std::string& from, const std::string& to, std::string text = kBase) {
  const auto at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos) {
    ADD_FAILURE() << "test setup: '" << from << "' must occur exactly once in the scenario text";
    return text;
  }
  return text.replace(at, from.size(), to);
}

/// Writes scenario texts to a temporary folder and checks load errors.
class ScenarioFileTest : public ::testing::Test {
 protected:
  std::filesystem::path write(const std::string& text) { return dir_.write("scenario.yaml", text); }

  /// Loading `text` throws a ScenarioError "<file>: ...<field>: ...<problem>... (got '<value>')".
  void expect_error(const std::string& text, const std::string& field, const std::string& problem,
                    const std::string& value) {
    const auto file = write(text);
    try {
      load_scenario(file);
      ADD_FAILURE() << "expected a ScenarioError for " << field;
    } catch (const ScenarioError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(std::filesystem::absolute(file).string() + ": ", 0), 0u) << msg;
      EXPECT_NE(msg.find(": " + field + ": "), std::string::npos) << msg;
      EXPECT_NE(msg.find(problem), std::string::npos) << msg;
      if (!value.empty()) {
        EXPECT_NE(msg.find("(got '" + value + "')"), std::string::npos) << msg;
      }
    }
  }

  teleop::test::TempDir dir_;
};

}  // namespace teleop::config::test_data
