// PlantCore: follows the newest valid command, drops invalid ones without effect, saturates to
// tau_max, and falls back to a gravity-compensated damped safe stop when commands stop coming.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plant/plant_core.hpp"
#include "robots/robot_model.hpp"

namespace teleop::plant {
namespace {

constexpr double kDt = 1e-3;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

JointVector vec3(double a, double b, double c) {
  JointVector v(3);
  v << a, b, c;
  return v;
}

teleop_msg_JointEffortCommand command(const JointVector& tau, uint64_t seq, const char* robot = "slave") {
  teleop_msg_JointEffortCommand c{};
  runtime::set_robot_id(c.robot_id, robot);
  c.sequence_number = seq;
  c.state_sequence_number = seq + 1000;
  c.joint_count = static_cast<uint8_t>(tau.size());
  runtime::to_array(tau, c.effort);
  return c;
}

class PlantCoreTest : public ::testing::Test {
 protected:
  PlantCoreTest() : model_(robots::make_robot_model("phantom_omni")) {}

  PlantSettings settings() const {
    PlantSettings s;
    s.robot_id = "slave";
    s.command_timeout_s = 0.05;
    s.safe_stop_damping = JointVector::Constant(3, 0.01);  // the plant node's default
    s.safe_stop_stiffness = JointVector::Zero(3);
    return s;
  }
  /// A plant at q0 without friction (so that only the law under test moves it).
  std::unique_ptr<PlantCore> make(const JointVector& q0) const {
    return std::make_unique<PlantCore>(*model_, robots::JointFriction{}, q0, settings());
  }

  const JointVector q0_ = vec3(0.1, 0.2, 0.1);
  std::unique_ptr<robots::RobotModel> model_;
};

TEST_F(PlantCoreTest, StartsAtRestInSafeStop) {
  auto p = make(q0_);
  EXPECT_EQ(p->mode(), Mode::safe_stop);
  EXPECT_EQ(p->q(), q0_);
  EXPECT_EQ(p->dq(), JointVector::Zero(3));
  EXPECT_EQ(p->command_sequence(), 0u);
  p->step(0.0, 1, kDt);
  EXPECT_EQ(p->mode(), Mode::safe_stop);
  EXPECT_FALSE(p->take_mode_change().has_value());  // it was in safe stop all along
  // The safe stop compensates gravity at q0.
  EXPECT_TRUE(p->applied_torque().isApprox(model_->gravity(q0_), 1e-12));
}

TEST_F(PlantCoreTest, RejectsBadSettings) {
  auto s = settings();
  s.safe_stop_damping = JointVector::Zero(2);
  EXPECT_THROW(PlantCore(*model_, {}, q0_, s), std::invalid_argument);
  s = settings();
  s.command_timeout_s = 0.0;
  EXPECT_THROW(PlantCore(*model_, {}, q0_, s), std::invalid_argument);
}

TEST_F(PlantCoreTest, ValidCommandIsFollowedAndApplied) {
  auto commanded = make(q0_);
  auto held = make(q0_);  // stays in the gravity-compensated safe stop
  const JointVector push = vec3(0.02, 0.0, 0.0);
  for (int k = 0; k < 100; ++k) {
    const double t = k * kDt;
    const JointVector tau = model_->gravity(commanded->q()) + push;
    EXPECT_EQ(commanded->offer_command(command(tau, k + 1), t), runtime::Rejection::none);
    commanded->step(t, 1, kDt);
    held->step(t, 1, kDt);
    EXPECT_EQ(commanded->applied_torque(), tau) << "tick " << k;  // below tau_max: applied unchanged
    if (k == 0) {
      EXPECT_EQ(commanded->mode(), Mode::following);
      EXPECT_EQ(commanded->take_mode_change(), Mode::following);
    }
  }
  EXPECT_FALSE(commanded->take_mode_change().has_value());  // reported once
  EXPECT_EQ(commanded->command_sequence(), 100u);
  EXPECT_EQ(commanded->command_state_sequence(), 1100u);
  EXPECT_EQ(commanded->command_counters().accepted, 100);
  EXPECT_EQ(commanded->safe_stop_entries(), 0);
  // Joint 0 turned in the commanded (positive) direction; the held plant did not move.
  EXPECT_GT(commanded->q()(0) - held->q()(0), 1e-3);
  EXPECT_GT(commanded->dq()(0), 0.0);
  EXPECT_NEAR((held->q() - q0_).norm(), 0.0, 1e-9);
}

/// Two plants get the same valid commands; `bad` additionally gets `invalid` at ticks 10..19,
/// offered after the valid one (so it would replace it if accepted).
void expect_rejected_without_effect(const robots::RobotModel& model, const PlantSettings& s, const JointVector& q0,
                                    const teleop_msg_JointEffortCommand& invalid, runtime::Rejection reason) {
  PlantCore good(model, {}, q0, s), bad(model, {}, q0, s);
  const JointVector tau = model.gravity(q0) + vec3(0.01, -0.01, 0.01);
  for (int k = 0; k < 30; ++k) {
    const double t = k * kDt;
    good.offer_command(command(tau, k + 1), t);
    bad.offer_command(command(tau, k + 1), t);
    if (k >= 10 && k < 20) {
      EXPECT_EQ(bad.offer_command(invalid, t), reason);
    }
    good.step(t, 1, kDt);
    bad.step(t, 1, kDt);
  }
  EXPECT_EQ(bad.q(), good.q());
  EXPECT_EQ(bad.dq(), good.dq());
  EXPECT_EQ(bad.applied_torque(), good.applied_torque());
  EXPECT_EQ(bad.command_sequence(), good.command_sequence());
  EXPECT_EQ(bad.mode(), Mode::following);
  const auto& c = bad.command_counters();
  EXPECT_EQ(c.accepted, 30);
  EXPECT_EQ(c.rejected(), 10);
  const int64_t by_reason = reason == runtime::Rejection::non_finite     ? c.non_finite
                            : reason == runtime::Rejection::joint_count  ? c.joint_count
                            : reason == runtime::Rejection::wrong_robot  ? c.wrong_robot
                            : reason == runtime::Rejection::out_of_range ? c.out_of_range
                            : reason == runtime::Rejection::too_old      ? c.too_old
                                                                         : -1;
  EXPECT_EQ(by_reason, 10);
}

TEST_F(PlantCoreTest, NaNCommandRejected) {
  auto c = command(vec3(kNaN, -0.3, -0.3), 5000);
  expect_rejected_without_effect(*model_, settings(), q0_, c, runtime::Rejection::non_finite);
}

TEST_F(PlantCoreTest, InfCommandRejected) {
  auto c = command(vec3(-0.3, -0.3, kInf), 5000);
  expect_rejected_without_effect(*model_, settings(), q0_, c, runtime::Rejection::non_finite);
}

TEST_F(PlantCoreTest, WrongJointCountRejected) {
  auto c = command(vec3(-0.3, -0.3, -0.3), 5000);
  c.joint_count = 2;
  expect_rejected_without_effect(*model_, settings(), q0_, c, runtime::Rejection::joint_count);
}

TEST_F(PlantCoreTest, OtherRobotRejected) {
  auto c = command(vec3(-0.3, -0.3, -0.3), 5000, "master");
  expect_rejected_without_effect(*model_, settings(), q0_, c, runtime::Rejection::wrong_robot);
}

TEST_F(PlantCoreTest, ImplausibleEffortRejectedNotSaturated) {
  auto c = command(vec3(150.0, 0.0, 0.0), 5000);
  expect_rejected_without_effect(*model_, settings(), q0_, c, runtime::Rejection::out_of_range);
}

TEST_F(PlantCoreTest, InvalidFirstCommandKeepsSafeStop) {
  auto p = make(q0_);
  EXPECT_EQ(p->offer_command(command(vec3(kNaN, 0, 0), 1), 0.0), runtime::Rejection::non_finite);
  p->step(0.0, 1, kDt);
  EXPECT_EQ(p->mode(), Mode::safe_stop);
  EXPECT_FALSE(p->take_mode_change().has_value());
  EXPECT_EQ(p->command_sequence(), 0u);
}

TEST_F(PlantCoreTest, TorqueAboveLimitIsSaturated) {
  auto p = make(q0_);
  const JointVector& tau_max = model_->limits().tau_max;
  p->offer_command(command(vec3(5.0, -5.0, 0.1), 1), 0.0);
  p->step(0.0, 0, kDt);
  EXPECT_EQ(p->applied_torque()(0), tau_max(0));
  EXPECT_EQ(p->applied_torque()(1), -tau_max(1));
  EXPECT_EQ(p->applied_torque()(2), 0.1);
  EXPECT_EQ(p->saturated_steps(), 1);
  p->step(kDt * 3, 3, kDt);            // the saturated torque stays applied: counted per tick
  EXPECT_EQ(p->saturated_steps(), 2);
  p->offer_command(command(vec3(0.1, 0.1, 0.1), 2), kDt * 3);
  p->step(kDt * 4, 1, kDt);
  EXPECT_EQ(p->saturated_steps(), 2);  // an in-range command is not counted
}

TEST_F(PlantCoreTest, TimeoutEntersSafeStopOnce) {
  auto p = make(q0_);
  p->offer_command(command(model_->gravity(q0_), 1), 0.0);
  std::vector<std::pair<int, Mode>> changes;
  for (int k = 0; k < 200; ++k) {
    p->step(k * kDt, 1, kDt);
    if (auto m = p->take_mode_change()) changes.emplace_back(k, *m);
    if (k == 40) {
      EXPECT_EQ(p->mode(), Mode::following) << "40 ms after the command: within the timeout";
    }
  }
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0], std::make_pair(0, Mode::following));
  EXPECT_EQ(changes[1].second, Mode::safe_stop);
  // 50 ms timeout at 1 kHz: the first tick more than 50 ms after the command.
  EXPECT_GE(changes[1].first, 50);
  EXPECT_LE(changes[1].first, 52);
  EXPECT_EQ(p->mode(), Mode::safe_stop);
  EXPECT_EQ(p->safe_stop_entries(), 1);
}

/// Run-clock time of plant tick k [ns]: an arbitrary epoch, 1 kHz.
int64_t tick_ns(int k) { return 1'700'000'000'000'000'000LL + k * 1'000'000LL; }

TEST_F(PlantCoreTest, CommandOlderByItsStampThanTheTimeoutIsRejectedAndCountedNeverApplied) {
  auto p = make(q0_);  // command_timeout_s 50 ms
  const JointVector tau = model_->gravity(q0_) + vec3(0.01, 0, 0);
  // Sent 51 ms before the tick: older than the watchdog, whatever its arrival.
  EXPECT_EQ(p->offer_command(command(tau, 1), 0.0, {tick_ns(0), tick_ns(0) - 51'000'000}), runtime::Rejection::too_old);
  p->step(0.0, 1, kDt, tick_ns(0));
  EXPECT_EQ(p->mode(), Mode::safe_stop);
  EXPECT_EQ(p->command_sequence(), 0u);
  EXPECT_EQ(p->command_counters().too_old, 1);
  EXPECT_EQ(p->command_counters().rejected(), 1);
  // Exactly at the limit it is accepted (ages are compared in whole ns).
  EXPECT_EQ(p->offer_command(command(tau, 2), kDt, {tick_ns(1), tick_ns(1) - 50'000'000}), runtime::Rejection::none);
}

TEST_F(PlantCoreTest, TooOldCommandsAmongValidOnesHaveNoEffect) {
  // The valid commands carry no SampleTime (age 0); the old one is 1 s old by its stamp.
  auto c = command(model_->gravity(q0_) + vec3(-0.3, 0.3, -0.3), 5000);
  PlantCore good(*model_, {}, q0_, settings()), bad(*model_, {}, q0_, settings());
  const JointVector tau = model_->gravity(q0_) + vec3(0.01, -0.01, 0.01);
  for (int k = 0; k < 30; ++k) {
    const double t = k * kDt;
    good.offer_command(command(tau, k + 1), t, {tick_ns(k), tick_ns(k)});
    bad.offer_command(command(tau, k + 1), t, {tick_ns(k), tick_ns(k)});
    if (k >= 10 && k < 20) {
      EXPECT_EQ(bad.offer_command(c, t, {tick_ns(k), tick_ns(k) - 1'000'000'000}), runtime::Rejection::too_old);
    }
    good.step(t, 1, kDt, tick_ns(k));
    bad.step(t, 1, kDt, tick_ns(k));
  }
  EXPECT_EQ(bad.q(), good.q());
  EXPECT_EQ(bad.applied_torque(), good.applied_torque());
  EXPECT_EQ(bad.command_counters().too_old, 10);
  EXPECT_EQ(bad.command_counters().accepted, 30);
}

TEST_F(PlantCoreTest, AHeldCommandIsNotFollowedPastItsLimitByItsStamp) {
  auto p = make(q0_);  // command_timeout_s 50 ms
  // Arrives 40 ms old: accepted, but followed only until 50 ms after its stamp, not 50 ms after its arrival.
  ASSERT_EQ(p->offer_command(command(model_->gravity(q0_), 1), 0.0, {tick_ns(0), tick_ns(0) - 40'000'000}),
            runtime::Rejection::none);
  int last_following = -1;
  for (int k = 0; k < 60; ++k) {
    p->step(k * kDt, 1, kDt, tick_ns(k));
    if (p->mode() == Mode::following) last_following = k;
  }
  EXPECT_EQ(last_following, 10);  // 40 ms + 10 ms = the limit; tick 11 is 51 ms after the stamp
  EXPECT_EQ(p->mode(), Mode::safe_stop);
  EXPECT_EQ(p->safe_stop_entries(), 1);
}

TEST_F(PlantCoreTest, ClockUncertaintyWidensTheAgeLimit) {
  auto s = settings();
  s.clock_uncertainty_s = 0.002;
  PlantCore p(*model_, {}, q0_, s);
  EXPECT_EQ(p.offer_command(command(model_->gravity(q0_), 1), 0.0, {tick_ns(0), tick_ns(0) - 51'000'000}),
            runtime::Rejection::none);
  EXPECT_EQ(p.offer_command(command(model_->gravity(q0_), 2), 0.0, {tick_ns(0), tick_ns(0) - 52'000'001}),
            runtime::Rejection::too_old);
  s.clock_uncertainty_s = -1e-3;
  EXPECT_THROW(PlantCore(*model_, {}, q0_, s), std::invalid_argument);
}

TEST_F(PlantCoreTest, SafeStopDampsMotionAndHoldsAgainstGravity) {
  auto p = make(q0_);
  // Move the arm for 0.2 s (mostly joint 0: ~0.3 rad/s), then stop commanding.
  double t = 0;
  int k = 0;
  for (; k < 200; ++k, t = k * kDt) {
    p->offer_command(command(model_->gravity(p->q()) + vec3(0.005, 0.002, -0.002), k + 1), t);
    p->step(t, 1, kDt);
  }
  ASSERT_EQ(p->mode(), Mode::following);
  while (p->mode() == Mode::following) {
    p->step(t, 1, kDt);
    t = ++k * kDt;
  }
  EXPECT_EQ(p->safe_stop_entries(), 1);
  const double speed_at_stop = p->dq().norm();
  ASSERT_GT(speed_at_stop, 0.05);
  // Damping 0.01 N m s/rad on inertias of ~3e-3 kg m^2: time constants of ~0.3 s.
  for (int i = 0; i < 500; ++i, t = ++k * kDt) p->step(t, 1, kDt);
  EXPECT_LT(p->dq().norm(), 0.5 * speed_at_stop);
  for (int i = 0; i < 2500; ++i, t = ++k * kDt) p->step(t, 1, kDt);
  EXPECT_LT(p->dq().norm(), 0.01 * speed_at_stop);
  // Gravity compensated: over the next 2 s the robot stays where it came to rest.
  const JointVector q_rest = p->q();
  for (int i = 0; i < 2000; ++i, t = ++k * kDt) p->step(t, 1, kDt);
  EXPECT_LT((p->q() - q_rest).norm(), 1e-3);
  EXPECT_EQ(p->mode(), Mode::safe_stop);
  EXPECT_EQ(p->safe_stop_entries(), 1);
}

TEST_F(PlantCoreTest, UncompensatedRobotWouldFall) {
  // Control for the hold test above: with zero torque the same robot swings away from q0.
  ASSERT_GT(model_->gravity(q0_).norm(), 1e-3);
  auto p = make(q0_);
  double max_deviation = 0;
  for (int k = 0; k < 500; ++k) {
    p->offer_command(command(JointVector::Zero(3), k + 1), k * kDt);
    p->step(k * kDt, 1, kDt);
    max_deviation = std::max(max_deviation, (p->q() - q0_).norm());
  }
  EXPECT_GT(max_deviation, 0.05);
  auto held = make(q0_);
  for (int k = 0; k < 2000; ++k) held->step(k * kDt, 1, kDt);
  EXPECT_LT((held->q() - q0_).norm(), 1e-6);
}

TEST_F(PlantCoreTest, NewValidCommandLeavesSafeStop) {
  auto p = make(q0_);
  p->offer_command(command(model_->gravity(q0_), 1), 0.0);
  int k = 0;
  for (; k < 100; ++k) p->step(k * kDt, 1, kDt);
  ASSERT_EQ(p->mode(), Mode::safe_stop);
  ASSERT_EQ(p->safe_stop_entries(), 1);
  while (p->take_mode_change()) {
  }
  const JointVector tau = model_->gravity(p->q()) + vec3(0.01, 0, 0);
  EXPECT_EQ(p->offer_command(command(tau, 2), k * kDt), runtime::Rejection::none);
  p->step(k * kDt, 1, kDt);
  EXPECT_EQ(p->mode(), Mode::following);
  EXPECT_EQ(p->take_mode_change(), Mode::following);
  EXPECT_EQ(p->applied_torque(), tau);
  EXPECT_EQ(p->command_sequence(), 2u);
  EXPECT_EQ(p->safe_stop_entries(), 1);
}

TEST_F(PlantCoreTest, NewestOfSeveralCommandsInOneTickIsApplied) {
  auto p = make(q0_);
  const JointVector first = vec3(0.01, 0.01, 0.01), second = vec3(-0.02, 0.0, 0.02);
  p->offer_command(command(first, 1), 0.0);
  p->offer_command(command(second, 2), 0.0);
  p->step(0.0, 1, kDt);
  EXPECT_EQ(p->applied_torque(), second);
  EXPECT_EQ(p->command_sequence(), 2u);
}

TEST_F(PlantCoreTest, MissedPeriodsAreIntegrated) {
  // step(t, 3, dt) after an overrun equals three single periods, following or in safe stop.
  auto once = make(q0_), thrice = make(q0_);
  const JointVector tau = model_->gravity(q0_) + vec3(0.01, 0.005, -0.005);
  once->offer_command(command(tau, 1), 0.0);
  thrice->offer_command(command(tau, 1), 0.0);
  once->step(0.0, 0, kDt);
  thrice->step(0.0, 0, kDt);
  once->step(3 * kDt, 3, kDt);
  for (int k = 1; k <= 3; ++k) thrice->step(k * kDt, 1, kDt);
  EXPECT_EQ(once->mode(), Mode::following);
  EXPECT_GT((once->q() - q0_).norm(), 0.0);
  EXPECT_NEAR((once->q() - thrice->q()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((once->dq() - thrice->dq()).norm(), 0.0, 1e-15);
  // Both time out at 60 ms while moving; the damped safe stop is recomputed every period.
  for (int k = 4; k <= 60; ++k) {
    once->step(k * kDt, 1, kDt);
    thrice->step(k * kDt, 1, kDt);
  }
  ASSERT_EQ(once->mode(), Mode::safe_stop);
  ASSERT_GT(once->dq().norm(), 0.0);
  once->step(0.063, 3, kDt);
  for (int k = 61; k <= 63; ++k) thrice->step(k * kDt, 1, kDt);
  EXPECT_NEAR((once->q() - thrice->q()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((once->dq() - thrice->dq()).norm(), 0.0, 1e-15);
}

TEST_F(PlantCoreTest, SafeStopStiffnessPullsBackToStopPosture) {
  auto s = settings();
  s.safe_stop_stiffness = JointVector::Constant(3, 0.5);
  s.safe_stop_damping = JointVector::Constant(3, 0.02);
  PlantCore p(*model_, {}, q0_, s);
  double t = 0;
  int k = 0;
  for (; k < 100; ++k, t = k * kDt) {
    p.offer_command(command(model_->gravity(p.q()) + vec3(0.03, 0, 0), k + 1), t);
    p.step(t, 1, kDt);
  }
  while (p.mode() == Mode::following) {
    p.step(t, 1, kDt);
    t = ++k * kDt;
  }
  const JointVector q_at_stop = p.q();  // the stop holds the posture of the tick that entered it
  ASSERT_GT(p.dq()(0), 0.05);  // still moving away when the stop began
  for (int i = 0; i < 3000; ++i, t = ++k * kDt) p.step(t, 1, kDt);
  EXPECT_NEAR((p.q() - q_at_stop).norm(), 0.0, 1e-3);  // pulled back, not just stopped
  EXPECT_LT(p.dq().norm(), 1e-3);
}

// ------------------------------------------------------------------ the 4B-SPM: faults latch

PlantSettings spm4b_settings() {
  PlantSettings s;
  s.robot_id = "spm";
  s.safe_stop_damping = JointVector::Constant(3, 0.01);
  s.safe_stop_stiffness = JointVector::Zero(3);
  return s;
}

TEST(PlantCoreSpm4b, FollowsCommandsUntilTheSingularityThenLatchesAFaultWithMotorsOff) {
  const auto model = robots::make_robot_model("spm4b");
  const PlantSettings s = spm4b_settings();
  PlantCore plant(*model, {}, JointVector::Zero(3), s);
  const JointVector push = vec3(0.5, 0.5, -0.5);  // drives the mechanism into its Type-II singularity
  double t = 0;
  int k = 0;
  for (; k < 5000 && plant.mode() != Mode::fault; ++k) {
    t += kDt;
    ASSERT_EQ(plant.offer_command(command(push, static_cast<uint64_t>(k + 1), "spm"), t), runtime::Rejection::none);
    plant.step(t, 1, kDt);
    if (k == 10) {
      EXPECT_EQ(plant.mode(), Mode::following);
      EXPECT_EQ(plant.applied_torque(), push);
    }
  }
  ASSERT_EQ(plant.mode(), Mode::fault) << "q = " << plant.q().transpose();
  EXPECT_EQ(plant.device().fault(), robots::DeviceFault::type_ii_singularity);
  (void)plant.take_mode_change();
  EXPECT_TRUE(plant.applied_torque().isZero(0.0));
  EXPECT_TRUE(plant.dq().isZero(0.0));
  // Latched: later commands are counted, never applied; the device does not move.
  const JointVector held = plant.q();
  for (int i = 0; i < 100; ++i) {
    t += kDt;
    plant.offer_command(command(-push, static_cast<uint64_t>(k + 10 + i), "spm"), t);
    plant.step(t, 1, kDt);
  }
  EXPECT_EQ(plant.mode(), Mode::fault);
  EXPECT_FALSE(plant.take_mode_change().has_value());
  EXPECT_EQ(plant.q(), held);
  EXPECT_TRUE(plant.applied_torque().isZero(0.0));
  EXPECT_EQ(plant.commands_ignored_in_fault(), 100);
  EXPECT_STREQ(to_string(plant.mode()), "fault");
}

TEST(PlantCoreSpm4b, StartPostureThatDoesNotAssembleIsRefused) {
  const auto model = robots::make_robot_model("spm4b");
  const PlantSettings s = spm4b_settings();
  EXPECT_THROW(PlantCore(*model, {}, vec3(0.95, 0.95, -0.95), s), std::invalid_argument);
}

}  // namespace
}  // namespace teleop::plant
