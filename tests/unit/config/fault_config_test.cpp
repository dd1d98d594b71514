// The scenario keys of faults (docs/scenario.md): restart policies, the inputs' max age and the
// defaults derived from each link, the resume ramp.
#include <gtest/gtest.h>

#include "base_scenario.hpp"
#include "config/scenario.hpp"
#include "temp_dir.hpp"

namespace teleop::config {
namespace {

using test_data::edited;

class FaultConfigTest : public ::testing::Test {
 protected:
  Scenario load(const std::string& text) { return load_scenario(dir_.write("scenario.yaml", text)); }
  std::string error_of(const std::string& text) {
    try {
      load(text);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "";
  }
  test::TempDir dir_;
};

TEST_F(FaultConfigTest, MaxAgesAreDerivedFromTheWritersRateAndTheLinksJitterLossAndSteps) {
  const Scenario s = load(test_data::kBase);
  const auto& c = s.service("controller").controller();
  // 1 kHz writers, no impairment: max(20 ms, 5 periods) = 20 ms.
  EXPECT_DOUBLE_EQ(c.state_in.max_age_s, 0.02);
  EXPECT_DOUBLE_EQ(c.reference_in.max_age_s, 0.02);
  EXPECT_FALSE(c.reference_in.max_age_from_file);
  // The plant's command link is its watchdog.
  EXPECT_DOUBLE_EQ(s.service("plant").plant().command_in.max_age_s, s.service("plant").plant().command_timeout_s);

  LinkConfig link;
  EXPECT_DOUBLE_EQ(derive_max_age_s(link, 10.0), 0.5) << "5 periods of a 10 Hz writer";
  link.latency = dds::LinkImpairment{};
  link.latency->delay_s = 0.5;
  EXPECT_DOUBLE_EQ(derive_max_age_s(link, 1000.0), 0.02) << "a constant delay does not space arrivals";
  link.latency->jitter = dds::LinkImpairment::Jitter::uniform;
  link.latency->jitter_s = 0.01;
  EXPECT_DOUBLE_EQ(derive_max_age_s(link, 1000.0), 0.04);
  link.latency->jitter = dds::LinkImpairment::Jitter::none;
  link.latency->loss_probability = 0.5;  // 30 losses in a row have a chance of 2^-30 < 1e-9
  EXPECT_DOUBLE_EQ(derive_max_age_s(link, 1000.0), 0.03);
  link.latency->loss_probability = 0;
  link.latency->delay_steps = {{1.0, 0.6}, {2.0, 0.1}};
  EXPECT_NEAR(derive_max_age_s(link, 1000.0), 0.12, 1e-12) << "the step up by 100 ms holds arrivals back";
}

TEST_F(FaultConfigTest, AMaxAgeInTheFileWinsAndIsChecked) {
  const auto text = edited("      offset_m: home\n", "      offset_m: home\n      max_age_s: 0.25\n");
  EXPECT_DOUBLE_EQ(load(text).service("controller").controller().reference_in.max_age_s, 0.25);
  const auto state = edited("      topic: slave/measured_js\n", "      topic: slave/measured_js\n      max_age_s: 0\n");
  const auto e = error_of(state);
  EXPECT_NE(e.find("services.controller.state.max_age_s: must be in (0, 60] s (got '0')"), std::string::npos) << e;
  const auto plant = edited("      topic: slave/servo_jf\n", "      topic: slave/servo_jf\n      max_age_s: 0.1\n");
  EXPECT_NE(error_of(plant).find("services.plant.command.max_age_s: unknown key"), std::string::npos)
      << "the plant's command watchdog is command_timeout_s: " << error_of(plant);
}

TEST_F(FaultConfigTest, RestartPolicies) {
  const Scenario none = load(test_data::kBase);
  EXPECT_EQ(none.service("controller").restart.when, RestartPolicy::When::never);
  const auto text = edited("    kind: controller\n", "    kind: controller\n    restart: {policy: on-failure, limit: 2}\n");
  const Scenario s = load(text);
  EXPECT_EQ(s.service("controller").restart.when, RestartPolicy::When::on_failure);
  EXPECT_EQ(s.service("controller").restart.limit, 2);
  auto e = error_of(edited("    kind: controller\n", "    kind: controller\n    restart: {policy: always}\n"));
  EXPECT_NE(e.find("services.controller.restart.policy"), std::string::npos) << e;
  EXPECT_NE(e.find("always"), std::string::npos) << e;
  e = error_of(edited("    kind: controller\n", "    kind: controller\n    restart: {policy: on-failure, limit: 0}\n"));
  EXPECT_NE(e.find("services.controller.restart.limit: must be an integer in [1, 100] (got '0')"), std::string::npos) << e;
  // Lockstep cannot go on without a service.
  e = error_of(text + "time:\n  mode: lockstep\n");
  EXPECT_NE(e.find("services.controller.restart.policy: needs time.mode realtime"), std::string::npos) << e;
}

TEST_F(FaultConfigTest, ResumeRampAndCommandTimeoutBounds) {
  EXPECT_DOUBLE_EQ(load(test_data::kBase).service("controller").controller().resume_ramp_s, 0.5);
  auto e = error_of(edited("    kind: controller\n", "    kind: controller\n    resume_ramp_s: -1\n"));
  EXPECT_NE(e.find("services.controller.resume_ramp_s: must be in [0, 10] s (got '-1')"), std::string::npos) << e;
  e = error_of(edited("    command_timeout_s: 0.05\n", "    command_timeout_s: 2\n"));
  EXPECT_NE(e.find("services.plant.command_timeout_s: must be in (0, 1] s (got '2')"), std::string::npos) << e;
}

}  // namespace
}  // namespace teleop::config
