// Seed 003's scenarios (deploy/scenarios/seed003_*.yaml) and the keys they brought: a law's output
// (torques or joint rates) against the robot's device, `kinematic_coupling`, the tip-path joint
// inputs `lemniscate` and `line`, `initial_tip_m`, `constraint_projection` and the rate-driven safe
// stop. Every refusal names file, field and value.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "base_scenario.hpp"
#include "config/scenario.hpp"
#include "control/inputs/input_registry.hpp"
#include "control/laws/law_registry.hpp"
#include "robots/robot_model.hpp"
#include "test_paths.hpp"

namespace teleop::config {
namespace {

using test_data::edited;

std::string shipped(const std::string& name) {
  std::ifstream in(teleop::test_paths::source_dir() / "deploy/scenarios" / (name + ".yaml"));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}
const std::string kLemniscate = shipped("seed003_3rrr_lemniscate");
const std::string kZLine = shipped("seed003_delta4_zline");

using Seed003ConfigTest = test_data::ScenarioFileTest;

TEST_F(Seed003ConfigTest, ShippedScenariosStartOnTheirPathsTip) {
  for (const auto& [text, tip] : {std::pair{kLemniscate, Vector3(0, 0, 0)}, std::pair{kZLine, Vector3(0, 0, -0.30)}}) {
    const auto s = load_scenario(write(text));
    const auto& robot = s.robots.begin()->second;
    const auto model = robots::make_robot_model(robot.model);
    const JointVector q0 = Eigen::Map<const Eigen::VectorXd>(robot.initial_q.data(), 3);
    EXPECT_LT((model->forward_kinematics(q0) - tip).norm(), 1e-12) << robot.model;  // initial_tip_m through the IK
    EXPECT_EQ(s.service("controller").controller().control.name, "kinematic_coupling");
  }
  EXPECT_FALSE(load_scenario(write(kLemniscate)).robots.at("rrr").constraint_projection);
  EXPECT_TRUE(load_scenario(write(kZLine)).robots.at("delta").constraint_projection);
}

TEST_F(Seed003ConfigTest, TheLemniscateIsTheTipsPathThroughTheChainsInverseAndRates) {
  const auto s = load_scenario(write(kLemniscate));
  const auto model = robots::make_robot_model("three_rrr");
  const auto reference = control::build_joint_input(*s.service("station").station().joint_reference, *model);
  const double a = 0.03, b = 0.015, w = 2 * std::numbers::pi / 10.0;
  for (double t : {0.0, 1.3, 2.5, 4.9, 7.7, 10.0}) {
    const auto target = reference->sample(t);
    const Vector3 p(a * std::sin(w * t), b * std::sin(2 * w * t), 0);
    const Vector3 v(a * w * std::cos(w * t), 2 * b * w * std::cos(2 * w * t), 0);
    EXPECT_LT((model->forward_kinematics(target.q) - p).norm(), 1e-12) << t;
    EXPECT_LT((model->jacobian(target.q) * target.dq - v).norm(), 1e-12) << t;
  }
}

TEST_F(Seed003ConfigTest, TheLineMovesAtItsVelocityForItsDurationThenHolds) {
  const auto s = load_scenario(write(kZLine));
  const auto model = robots::make_robot_model("delta4");
  const auto reference = control::build_joint_input(*s.service("station").station().joint_reference, *model);
  const auto mid = reference->sample(10.0);
  EXPECT_LT((model->forward_kinematics(mid.q) - Vector3(0, 0, -0.32)).norm(), 1e-12);
  EXPECT_LT((model->jacobian(mid.q) * mid.dq - Vector3(0, 0, -0.002)).norm(), 1e-12);
  const auto after = reference->sample(31.0);  // duration 30 s: held at -0.36 m, at rest
  EXPECT_LT((model->forward_kinematics(after.q) - Vector3(0, 0, -0.36)).norm(), 1e-12);
  EXPECT_EQ(after.dq.norm(), 0.0);
}

TEST_F(Seed003ConfigTest, ALawMustCommandWhatTheRobotsDeviceTakes) {
  expect_error(edited("      law: kinematic_coupling\n", "      law: pd_gravity_tracking\n", kLemniscate),
               "services.controller.control.law",
               "commands torques, but the three_rrr is driven by joint rates (laws for it: kinematic_coupling)",
               "pd_gravity_tracking");
  expect_error(edited("      law: pd_gravity_tracking\n      kp: [1.5, 1.5, 1.5]\n      kd: [0.04, 0.04, 0.04]\n",
                      "      law: kinematic_coupling\n"),
               "services.controller.control.law", "commands joint rates, but the phantom_omni is driven by torques",
               "kinematic_coupling");
}

TEST_F(Seed003ConfigTest, TheCouplingGainIsBoundedByTheControllersRate) {
  const std::string from = "      gain_per_s: 0  ";
  expect_error(edited(from, "      gain_per_s: 501", kLemniscate), "services.controller.control.gain_per_s",
               "must be in [0, 500] 1/s", "501");
  expect_error(edited(from, "      gain_per_s: -1", kLemniscate), "services.controller.control.gain_per_s",
               "must be in [0, 500]", "-1");
  EXPECT_NO_THROW(load_scenario(write(edited(from, "      gain_per_s: 500", kLemniscate))));
}

TEST_F(Seed003ConfigTest, TheCouplingLawIsTheReferencesRatesPlusAGainOnItsError) {
  const auto s = load_scenario(write(edited("      gain_per_s: 0  ", "      gain_per_s: 20", kLemniscate)));
  const auto model = robots::make_robot_model("three_rrr");
  const auto law = control::build_law(s.service("controller").controller().control, *model, 1e-3, "test");
  JointVector q(3), dq(3), qd(3), dqd(3);
  q << 0.1, 0.2, 0.3;
  dq << 9, 9, 9;  // the measured rates do not enter
  qd << 0.2, 0.1, 0.3;
  dqd << 1, -2, 0.5;
  bool clipped = false;
  const JointVector u = law->compute(q, dq, qd, dqd, clipped);
  EXPECT_TRUE(u.isApprox(dqd + 20 * (qd - q), 1e-15)) << u.transpose();
}

TEST_F(Seed003ConfigTest, APathThatLeavesTheReachIsRefusedAtLoad) {
  expect_error(edited("      half_width_m: 0.03\n", "      half_width_m: 0.4\n", kLemniscate),
               "services.station.reference.half_width_m", "leaves the reach of the three_rrr at t = ", "");
  // 30 s down at 10 mm/s goes 0.3 m below the start: past what the chain reaches on the Z axis.
  expect_error(edited("velocity_m_s: [0, 0, -0.002]", "velocity_m_s: [0, 0, -0.01]", kZLine),
               "services.station.reference.duration_s", "leaves the reach of the delta4 at t = ", "");
}

TEST_F(Seed003ConfigTest, InitialTipIsRefusedWithInitialQOrOutOfReach) {
  expect_error(edited("    initial_tip_m: [0, 0, 0] ", "    initial_q: [0, 0, 0]\n    initial_tip_m: [0, 0, 0] ", kLemniscate),
               "robots.rrr.initial_q", "not allowed with initial_tip_m", "");
  expect_error(edited("    initial_tip_m: [0, 0, 0] ", "    initial_tip_m: [0.5, 0, 0] ", kLemniscate),
               "robots.rrr.initial_tip_m", "out of the three_rrr's reach", "0.5, 0, 0");
}

TEST_F(Seed003ConfigTest, ConstraintProjectionOnlyWhereTheDeviceOffersIt) {
  expect_error(edited("    model: phantom_omni\n", "    model: phantom_omni\n    constraint_projection: true\n"),
               "robots.slave.constraint_projection", "is not offered by the phantom_omni's simulated device", "true");
}

TEST_F(Seed003ConfigTest, TheRateDrivenSafeStopHasNoDampingAndABoundedGain) {
  const std::string from = "    command_timeout_s: 0.03\n";
  expect_error(edited(from, from + "    safe_stop:\n      damping: [0.1, 0, 0]\n      stiffness: [10, 10, 10]\n", kLemniscate),
               "services.plant.safe_stop.damping", "must be 0 for the three_rrr, driven by joint rates", "0.1");
  expect_error(edited(from, from + "    safe_stop:\n      damping: [0, 0, 0]\n      stiffness: [600, 10, 10]\n", kLemniscate),
               "services.plant.safe_stop.stiffness", "at most 0.5 rate_hz = 500", "600");
}

}  // namespace
}  // namespace teleop::config
