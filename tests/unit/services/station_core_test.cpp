// StationCore: the master device's local PD+G loop follows the circle of seed 002 eq. 4.1 with the
// settings of deploy/scenarios/seed002_exp2.yaml, 10 s at 1 kHz of simulated time in-process
// (a test of the law, not of timing).
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>

#include "config/scenario.hpp"
#include "control/laws/builtin_laws.hpp"
#include "control/laws/law_registry.hpp"
#include "control/reference.hpp"
#include "robots/robot_model.hpp"
#include "runtime/robot_setup.hpp"
#include "station/station_core.hpp"
#include "control/inputs/input_registry.hpp"

namespace teleop::station {
namespace {

constexpr double kDt = 1e-3;

struct TrackingResult {
  double max_error_after_settle_m = 0;  ///< max |tip - reference| for t >= settle_s
  double rms_error_after_settle_m = 0;
  int64_t unreachable = 0;
  double max_abs_torque_nm = 0;
};

/// The station section of deploy/scenarios/seed002_exp2.yaml (read, never written).
const config::Scenario& seed() {
  static const config::Scenario s =
      config::load_scenario(teleop::test_paths::source_dir() / "deploy/scenarios/seed002_exp2.yaml");
  return s;
}

/// Runs the seed's station (its robot, friction, initial posture and reference, built as the
/// station node builds them) for duration_s at its rate with the law `make_law` builds for its model.
using LawMaker = std::function<std::unique_ptr<control::ControlLaw>(const robots::RobotModel&)>;
TrackingResult run_station(const LawMaker& make_law) {
  const auto& scenario = seed();
  const auto& cfg = scenario.service("station");
  const auto& robot = scenario.robot(cfg.robot);
  const auto model = robots::make_robot_model(robot.model);
  StationCore core(*model, runtime::simulated_friction(robot), runtime::to_joint_vector(robot.initial_q),
                   make_law(*model), control::build_task_input(*cfg.station().reference));
  const double dt = 1.0 / cfg.rate_hz;
  const auto ticks = static_cast<int>(std::lround(scenario.duration_s * cfg.rate_hz));
  TrackingResult r;
  double sum_sq = 0;
  int n = 0;
  for (int k = 0; k < ticks; ++k) {
    const double t = k * dt;
    core.step(t, 1, dt);
    // measured_*() and reference() both describe time t.
    r.max_abs_torque_nm = std::max(r.max_abs_torque_nm, core.torque().cwiseAbs().maxCoeff());
    if (t >= scenario.analysis.settle_s) {
      const double e = (core.measured_tip_position() - core.reference().position).norm();
      r.max_error_after_settle_m = std::max(r.max_error_after_settle_m, e);
      sum_sq += e * e;
      ++n;
    }
  }
  r.rms_error_after_settle_m = std::sqrt(sum_sq / n);
  r.unreachable = core.unreachable_references();
  return r;
}

/// The seed file's own station law and gains.
TrackingResult run_seed_defaults() {
  const auto& law = *seed().service("station").station().local_control;
  return run_station([&law](const robots::RobotModel& model) { return control::build_law(law, model, kDt, "seed"); });
}

/// Seed 002's printed law and Premium gains: Kp = 0.3, Kd = 0.001 on every joint.
TrackingResult run_seed_literal() {
  return run_station([](const robots::RobotModel& model) {
    return control::laws::make_pd_gravity_law(model, control::PdForm::literal,
                                              {JointVector::Constant(3, 0.3), JointVector::Constant(3, 0.001)});
  });
}

TEST(StationCore, SeedScenarioIsTheOneTheseTestsAssume) {
  const auto& s = seed();
  const auto& cfg = s.service("station");
  EXPECT_EQ(s.robot(cfg.robot).model, "phantom_premium");
  ASSERT_TRUE(cfg.station().reference.has_value());
  EXPECT_EQ(cfg.station().reference->type, "circle");
  EXPECT_DOUBLE_EQ(cfg.rate_hz, 1000.0);
  EXPECT_DOUBLE_EQ(s.duration_s, 10.0);
  EXPECT_DOUBLE_EQ(s.analysis.settle_s, 3.0);
  ASSERT_TRUE(cfg.station().local_control.has_value());
  EXPECT_EQ(cfg.station().local_control->name, "pd_gravity_tracking");
}

TEST(StationCore, FirstStepReportsTheInitialState) {
  const auto model = robots::make_robot_model("phantom_premium");
  JointVector q0(3);
  q0 << 0.1, 0.05, 0.1;
  StationCore core(*model, {}, q0,
                   control::laws::make_pd_gravity_law(*model, control::PdForm::tracking,
                                                      {JointVector::Constant(3, 1.0), JointVector::Constant(3, 0.02)}),
                   std::make_unique<control::CircleReference>(Vector3::Zero(), 0.035, 6.0, "xz"));
  core.step(0.0, 0, kDt);  // the first tick: nothing has elapsed yet
  EXPECT_EQ(core.measured_q(), q0);
  EXPECT_EQ(core.measured_dq(), JointVector::Zero(3));
  EXPECT_TRUE(core.measured_tip_position().isApprox(model->forward_kinematics(q0)));
  EXPECT_TRUE(core.reference().position.isApprox(Vector3(0.035, 0, 0)));
  core.step(kDt, 1, kDt);
  EXPECT_NE(core.measured_q(), q0);  // the torque of the first tick moved it
}

TEST(StationCore, TrackingLawFollowsTheCircleWithinOneMillimetre) {
  const auto r = run_seed_defaults();
  std::cout << "[ station ] seed002_exp2 defaults: max error after 3 s " << r.max_error_after_settle_m * 1e3
            << " mm, rms " << r.rms_error_after_settle_m * 1e3 << " mm, max |tau| " << r.max_abs_torque_nm << " N m\n";
  ::testing::Test::RecordProperty("tracking_max_error_mm", std::to_string(r.max_error_after_settle_m * 1e3));
  EXPECT_EQ(r.unreachable, 0);
  EXPECT_LT(r.max_error_after_settle_m, 1e-3);
}

TEST(StationCore, LiteralLawWithSeedGainsLagsMoreThanTrackingForm) {
  const auto literal = run_seed_literal();
  const auto tracking = run_seed_defaults();
  std::ostringstream line;
  line << "[ station ] max error after 3 s: literal (kp=0.3, kd=0.001) " << literal.max_error_after_settle_m * 1e3
       << " mm, seed002_exp2 defaults (tracking) " << tracking.max_error_after_settle_m * 1e3 << " mm; rms "
       << literal.rms_error_after_settle_m * 1e3 << " vs " << tracking.rms_error_after_settle_m * 1e3 << " mm";
  std::cout << line.str() << "\n";
  ::testing::Test::RecordProperty("literal_max_error_mm", std::to_string(literal.max_error_after_settle_m * 1e3));
  ::testing::Test::RecordProperty("tracking_max_error_mm", std::to_string(tracking.max_error_after_settle_m * 1e3));
  EXPECT_GT(literal.max_error_after_settle_m, tracking.max_error_after_settle_m);
  EXPECT_GT(literal.rms_error_after_settle_m, tracking.rms_error_after_settle_m);
}

}  // namespace
}  // namespace teleop::station
