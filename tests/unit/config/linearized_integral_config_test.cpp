// `law: linearized_integral` (seed 002 Appendix A): its section is read by its own registry entry
// (control/laws/linearized_integral_law.cpp) through the shared field reader; the rank condition
// A.14 is computed at load.
#include <gtest/gtest.h>

#include "base_scenario.hpp"
#include "config/scenario.hpp"
#include "control/laws/linearized_integral.hpp"
#include "control/state_space.hpp"

namespace teleop::config {
namespace {

using test_data::edited;
using LinearizedIntegralConfigTest = test_data::ScenarioFileTest;
using control::laws::GravityHandling;
using control::laws::LinearizedIntegralSettings;

const std::string kControllerLaw =
    "      law: pd_gravity_tracking\n      kp: [1.5, 1.5, 1.5]\n      kd: [0.04, 0.04, 0.04]\n";

TEST_F(LinearizedIntegralConfigTest, SectionParsedByItsRegistryEntry) {
  const Scenario s = load_scenario(write(edited(
      kControllerLaw, "      law: linearized_integral\n      gravity: operating_point\n      settling_time_s: 0.5\n"
                      "      operating_point: [0.1, 0.2, 0.3]\n")));
  const auto& law = s.service("controller").controller().control;
  EXPECT_EQ(law.name, "linearized_integral");
  const auto* settings = dynamic_cast<const LinearizedIntegralSettings*>(law.settings.get());
  ASSERT_NE(settings, nullptr);
  EXPECT_EQ(settings->gravity, GravityHandling::operating_point);
  EXPECT_EQ(settings->design.design, control::DesignMethod::pole_placement);
  EXPECT_DOUBLE_EQ(settings->design.settling_time_s, 0.5);
  EXPECT_EQ(settings->design.operating_point, (std::vector<double>{0.1, 0.2, 0.3}));
  EXPECT_EQ(settings->rank_a14, 9);  // n + p = 6 + 3 for the 3-joint Omni
}

TEST_F(LinearizedIntegralConfigTest, BadKeysNameTheirField) {
  expect_error(edited(kControllerLaw, "      law: linearized_integral\n      gravity: ignore\n      settling_time_s: 0.5\n"),
               "services.controller.control.gravity", "unknown gravity handling (known: feedforward, operating_point)",
               "ignore");
  expect_error(edited(kControllerLaw, "      law: linearized_integral\n      settling_time_s: 0.5\n      kp: [1, 1, 1]\n"),
               "services.controller.control.kp", "unknown key", "kp");
  expect_error(edited(kControllerLaw, "      law: linearized_integral\n"), "services.controller.control.settling_time_s",
               "is required", "");
}

TEST(RankConditionA14, FullForAControllablePlantWithPositionOutputsAndDeficientWithoutInputs) {
  // Double integrator per joint (2 joints): x = [q; dq], u = ddq, y = q.
  const int dof = 2;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4), B = Eigen::MatrixXd::Zero(4, 2);
  A.topRightCorner(2, 2).setIdentity();
  B.bottomRows(2).setIdentity();
  const Eigen::MatrixXd C = control::position_selector(dof);
  EXPECT_EQ(control::laws::rank_condition_a14(A, B, C), 6);
  // An actuator that does nothing (a zero column of B): rank n + p - 1, the integral control's
  // augmented plant is not controllable.
  B(3, 1) = 0;
  EXPECT_EQ(control::laws::rank_condition_a14(A, B, C), 5);
  EXPECT_THROW(control::laws::rank_condition_a14(A, B.leftCols(1), C), std::invalid_argument);
}

}  // namespace
}  // namespace teleop::config
