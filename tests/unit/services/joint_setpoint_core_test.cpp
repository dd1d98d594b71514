// JointSetpointCore: the joint-space station (reference.space: joint) samples its generator once
// per tick, from the setpoint at t = 0 on; built from a scenario as the station node builds it.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "config/scenario.hpp"
#include "control/joint_reference.hpp"
#include "robots/robot_model.hpp"
#include "station/joint_setpoint_core.hpp"
#include "temp_dir.hpp"  // tests/unit/common
#include "control/inputs/input_registry.hpp"

namespace teleop::station {
namespace {

JointVector joints(double a, double b, double c) {
  JointVector v(3);
  v << a, b, c;
  return v;
}

TEST(JointSetpointCore, BeforeTheFirstStepItHoldsTheSetpointAtZero) {
  JointSetpointCore core(std::make_unique<control::StepJointReference>(joints(0, 0, 0), joints(0.1, 0.1, -0.1), 0.0));
  EXPECT_EQ(core.dof(), 3);
  EXPECT_EQ(core.qd(), joints(0.1, 0.1, -0.1));
  EXPECT_EQ(core.dqd(), JointVector::Zero(3));
}

TEST(JointSetpointCore, FollowsARampTickByTick) {
  const JointVector a = joints(0, 0.1, 0), b = joints(0.2, -0.1, 0.1);
  JointSetpointCore core(std::make_unique<control::RampJointReference>(a, b, 1.0, 2.0));
  const double dt = 1e-3;
  for (int k = 0; k <= 4000; ++k) {
    const double t = k * dt;
    core.step(t);
    const double s = std::clamp((t - 1.0) / 2.0, 0.0, 1.0);
    const JointVector dq = t >= 1.0 && t < 3.0 ? JointVector((b - a) / 2.0) : JointVector::Zero(3);
    ASSERT_LT((core.qd() - (a + s * (b - a))).norm(), 1e-12) << t;
    ASSERT_LT((core.dqd() - dq).norm(), 1e-12) << t;
  }
  EXPECT_EQ(core.qd(), b);
}

TEST(JointSetpointCore, RefusesAMissingGenerator) {
  EXPECT_THROW(JointSetpointCore(nullptr), std::invalid_argument);
}

TEST(JointSetpointCore, StepOfAScenarioAsTheNodeBuildsIt) {
  teleop::test::TempDir dir;
  const auto file = dir.write("joint_station.yaml", R"(scenario: joint_station
duration_s: 3
robots:
  arm:
    model: phantom_omni
    initial_q: [0.05, 0, 0]
services:
  station:
    kind: station
    robot: arm
    reference: {space: joint, type: step, target: [0.1, 0.1, -0.1], time_s: 1.0}
)");
  const auto scenario = config::load_scenario(file);
  const auto& cfg = scenario.service("station");
  ASSERT_TRUE(cfg.station().joint_reference.has_value());
  const auto model = robots::make_robot_model(scenario.robot(cfg.robot).model);
  JointSetpointCore core(control::build_joint_input(*cfg.station().joint_reference, *model));
  core.step(0.999);
  EXPECT_EQ(core.qd(), joints(0.05, 0, 0));  // start defaults to the robot's initial_q
  core.step(1.0);
  EXPECT_EQ(core.qd(), joints(0.1, 0.1, -0.1));
  EXPECT_EQ(core.dqd(), JointVector::Zero(3));
}

}  // namespace
}  // namespace teleop::station
