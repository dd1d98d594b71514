// Message checks: every rejection reason of check_joint_state / check_effort_command /
// check_task_state / check_wrench / check_joint_effort / check_console, the counters, and the IDL array conversions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "runtime/messages.hpp"

namespace teleop::runtime {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

JointBounds bounds3() {
  JointBounds b;
  b.q_min = JointVector::Constant(3, -1.0);
  b.q_max = JointVector::Constant(3, 1.0);
  b.max_abs_velocity_rad_s = 10.0;
  b.max_abs_effort_nm = 2.0;
  return b;
}

teleop_msg_JointState good_state() {
  teleop_msg_JointState m{};
  set_robot_id(m.robot_id, "slave");
  m.joint_count = 3;
  for (int i = 0; i < 3; ++i) {
    m.position[i] = 0.1 * i;
    m.velocity[i] = -0.5 * i;
    m.effort[i] = 0.2;
  }
  return m;
}

teleop_msg_JointEffortCommand good_command() {
  teleop_msg_JointEffortCommand m{};
  set_robot_id(m.robot_id, "slave");
  m.joint_count = 3;
  for (int i = 0; i < 3; ++i) m.effort[i] = 0.1 * (i + 1);
  return m;
}

teleop_msg_TaskState good_task() {
  teleop_msg_TaskState m{};
  set_robot_id(m.robot_id, "master");
  for (int i = 0; i < 3; ++i) {
    m.position[i] = 0.05 * i;
    m.velocity[i] = 0.01;
  }
  return m;
}

// ------------------------------------------------------------------------------- joint state

TEST(CheckJointState, AcceptsGoodState) {
  EXPECT_EQ(check_joint_state(good_state(), "slave", 3, bounds3()), Rejection::none);
}

TEST(CheckJointState, WrongRobot) {
  auto m = good_state();
  EXPECT_EQ(check_joint_state(m, "master", 3, bounds3()), Rejection::wrong_robot);
  // Prefixes in either direction are other robots, not the same one.
  EXPECT_EQ(check_joint_state(m, "slav", 3, bounds3()), Rejection::wrong_robot);
  EXPECT_EQ(check_joint_state(m, "slave2", 3, bounds3()), Rejection::wrong_robot);
  EXPECT_EQ(check_joint_state(m, "", 3, bounds3()), Rejection::wrong_robot);
}

TEST(CheckJointState, JointCount) {
  auto m = good_state();
  m.joint_count = 2;
  EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::joint_count);
  m.joint_count = 7;
  EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::joint_count);
  m.joint_count = 0;
  EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::joint_count);
}

TEST(CheckJointState, NonFiniteInAnyField) {
  for (double bad : {kNaN, kInf, -kInf}) {
    for (int field = 0; field < 3; ++field) {
      for (int joint = 0; joint < 3; ++joint) {
        auto m = good_state();
        double* arrays[] = {m.position, m.velocity, m.effort};
        arrays[field][joint] = bad;
        EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::non_finite)
            << "field " << field << " joint " << joint << " value " << bad;
      }
    }
  }
}

TEST(CheckJointState, UnusedTailIsIgnored) {
  auto m = good_state();
  m.position[5] = kNaN;  // index >= joint_count
  m.velocity[3] = 1e9;
  EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::none);
}

TEST(CheckJointState, OutOfRange) {
  auto m = good_state();
  m.position[1] = 1.01;
  EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::out_of_range);
  m = good_state();
  m.position[2] = -1.01;
  EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::out_of_range);
  m = good_state();
  m.velocity[0] = -10.5;
  EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::out_of_range);
  m = good_state();
  m.effort[2] = 2.5;
  EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::out_of_range);
  // The bounds themselves are inside.
  m = good_state();
  m.position[0] = 1.0;
  m.velocity[1] = 10.0;
  m.effort[2] = -2.0;
  EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::none);
}

TEST(CheckJointState, RobotCheckedBeforeContent) {
  auto m = good_state();
  m.joint_count = 2;
  m.position[0] = kNaN;
  EXPECT_EQ(check_joint_state(m, "master", 3, bounds3()), Rejection::wrong_robot);
  EXPECT_EQ(check_joint_state(m, "slave", 3, bounds3()), Rejection::joint_count);
}

// ------------------------------------------------------------------------------- effort command

TEST(CheckEffortCommand, EachReason) {
  EXPECT_EQ(check_effort_command(good_command(), "slave", 3, 1.0), Rejection::none);
  EXPECT_EQ(check_effort_command(good_command(), "master", 3, 1.0), Rejection::wrong_robot);
  auto m = good_command();
  m.joint_count = 4;
  EXPECT_EQ(check_effort_command(m, "slave", 3, 1.0), Rejection::joint_count);
  m = good_command();
  m.effort[1] = kNaN;
  EXPECT_EQ(check_effort_command(m, "slave", 3, 1.0), Rejection::non_finite);
  m = good_command();
  m.effort[2] = -kInf;
  EXPECT_EQ(check_effort_command(m, "slave", 3, 1.0), Rejection::non_finite);
  m = good_command();
  m.effort[0] = -1.5;
  EXPECT_EQ(check_effort_command(m, "slave", 3, 1.0), Rejection::out_of_range);
  m = good_command();
  m.effort[6] = kNaN;  // unused tail
  EXPECT_EQ(check_effort_command(m, "slave", 3, 1.0), Rejection::none);
}

// ------------------------------------------------------------------------------- task state

TEST(CheckTaskState, EachReason) {
  EXPECT_EQ(check_task_state(good_task()), Rejection::none);
  auto m = good_task();
  m.position[0] = kNaN;
  EXPECT_EQ(check_task_state(m), Rejection::non_finite);
  m = good_task();
  m.velocity[2] = kInf;
  EXPECT_EQ(check_task_state(m), Rejection::non_finite);
  m = good_task();
  m.position[1] = 10.5;
  EXPECT_EQ(check_task_state(m), Rejection::out_of_range);
  m = good_task();
  m.velocity[0] = -101.0;
  EXPECT_EQ(check_task_state(m), Rejection::out_of_range);
  m = good_task();
  m.position[2] = 0.6;
  EXPECT_EQ(check_task_state(m, 0.5, 100.0), Rejection::out_of_range);
  EXPECT_EQ(check_task_state(m, 1.0, 100.0), Rejection::none);
}

// ------------------------------------------------------------------------------- counters

TEST(RejectionCounters, CountEachReason) {
  RejectionCounters c;
  const Rejection seq[] = {Rejection::none,        Rejection::none,         Rejection::none,
                           Rejection::wrong_robot, Rejection::joint_count,  Rejection::joint_count,
                           Rejection::non_finite,  Rejection::non_finite,   Rejection::non_finite,
                           Rejection::out_of_range, Rejection::too_old,     Rejection::too_old};
  for (auto r : seq) c.count(r);
  EXPECT_EQ(c.accepted, 3);
  EXPECT_EQ(c.wrong_robot, 1);
  EXPECT_EQ(c.joint_count, 2);
  EXPECT_EQ(c.non_finite, 3);
  EXPECT_EQ(c.out_of_range, 1);
  EXPECT_EQ(c.too_old, 2);
  EXPECT_EQ(c.rejected(), 9);
}

TEST(AgeLimit, TooOldBeyondTheLimitPlusTheClockUncertaintyInWholeNanoseconds) {
  const int64_t now = 1'700'000'000'123'456'789LL;
  const AgeLimit limit{0.03, 0.0005};
  EXPECT_EQ(limit.limit_ns(), 30'500'000);
  EXPECT_EQ(limit.check({now, now - 30'500'000}), Rejection::none);
  EXPECT_EQ(limit.check({now, now - 30'500'001}), Rejection::too_old);
  EXPECT_EQ(limit.check({now, now + 5'000'000}), Rejection::none) << "stamped after the tick: not old";
  EXPECT_EQ(limit.check({}), Rejection::none) << "no SampleTime: age 0";
  EXPECT_DOUBLE_EQ((SampleTime{now, now - 2'000'000}.age_s()), 0.002);
}

TEST(RejectionCounters, CountsWhatTheChecksReturn) {
  RejectionCounters c;
  auto m = good_command();
  c.count(check_effort_command(m, "slave", 3, 1.0));
  m.effort[0] = kNaN;
  c.count(check_effort_command(m, "slave", 3, 1.0));
  c.count(check_effort_command(good_command(), "other", 3, 1.0));
  EXPECT_EQ(c.accepted, 1);
  EXPECT_EQ(c.non_finite, 1);
  EXPECT_EQ(c.wrong_robot, 1);
  EXPECT_EQ(c.rejected(), 2);
}

TEST(Rejection, Names) {
  EXPECT_STREQ(to_string(Rejection::none), "accepted");
  EXPECT_STREQ(to_string(Rejection::wrong_robot), "wrong_robot");
  EXPECT_STREQ(to_string(Rejection::joint_count), "joint_count");
  EXPECT_STREQ(to_string(Rejection::non_finite), "non_finite");
  EXPECT_STREQ(to_string(Rejection::out_of_range), "out_of_range");
  EXPECT_STREQ(to_string(Rejection::too_old), "too_old");
}

// ------------------------------------------------------------------------------- conversions

TEST(MessageConversions, RobotIdIsTruncatedAndTerminated) {
  char id[32];
  std::memset(id, 'x', sizeof id);
  set_robot_id(id, "slave");
  EXPECT_STREQ(id, "slave");
  EXPECT_TRUE(same_robot(id, "slave"));
  const std::string longer(40, 'a');
  set_robot_id(id, longer);
  EXPECT_EQ(std::strlen(id), 31u);
  EXPECT_TRUE(same_robot(id, std::string(31, 'a')));
}

TEST(MessageConversions, ArraysRoundTripAndZeroFillTail) {
  double a[7];
  for (double& x : a) x = 99.0;
  JointVector v(3);
  v << 1.0, -2.0, 3.5;
  to_array(v, a);
  for (int i = 3; i < 7; ++i) EXPECT_EQ(a[i], 0.0);
  const JointVector back = to_vector(a, 3);
  EXPECT_EQ(back, v);
}

// ------------------------------------------------------------------------------- force types

teleop_msg_Wrench good_wrench() {
  teleop_msg_Wrench m{};
  set_robot_id(m.robot_id, "slave");
  fill_wrench(m, 1, 10, Vector3(1.0, -2.0, 3.0));
  return m;
}

TEST(CheckWrench, AcceptsAGoodWrenchAndReadsItsForceBack) {
  const auto m = good_wrench();
  EXPECT_EQ(check_wrench(m, "slave"), Rejection::none);
  EXPECT_EQ(force_of(m), Vector3(1.0, -2.0, 3.0));
  EXPECT_EQ(m.torque[0], 0.0);
}

TEST(CheckWrench, RejectsEachBadField) {
  EXPECT_EQ(check_wrench(good_wrench(), "master"), Rejection::wrong_robot);
  for (int i = 0; i < 3; ++i) {
    for (double bad : {kNaN, kInf, -kInf}) {
      auto f = good_wrench();
      f.force[i] = bad;
      EXPECT_EQ(check_wrench(f, "slave"), Rejection::non_finite) << "force " << i;
      auto t = good_wrench();
      t.torque[i] = bad;
      EXPECT_EQ(check_wrench(t, "slave"), Rejection::non_finite) << "torque " << i;
    }
    auto big = good_wrench();
    big.force[i] = -(kImplausibleForceN + 1);
    EXPECT_EQ(check_wrench(big, "slave"), Rejection::out_of_range);
    auto limit = good_wrench();
    limit.force[i] = 4.0;
    EXPECT_EQ(check_wrench(limit, "slave", 3.5), Rejection::out_of_range) << "a caller's tighter limit";
    auto torque = good_wrench();
    torque.torque[i] = kImplausibleTorqueNm * 2;
    EXPECT_EQ(check_wrench(torque, "slave"), Rejection::out_of_range);
  }
}

TEST(CheckJointEffort, RejectsEachBadField) {
  teleop_msg_JointEffort m{};
  set_robot_id(m.robot_id, "slave");
  m.joint_count = 3;
  for (int i = 0; i < 3; ++i) m.effort[i] = 0.5;
  EXPECT_EQ(check_joint_effort(m, "slave", 3, 2.0), Rejection::none);
  EXPECT_EQ(check_joint_effort(m, "other", 3, 2.0), Rejection::wrong_robot);
  EXPECT_EQ(check_joint_effort(m, "slave", 2, 2.0), Rejection::joint_count);
  auto nan = m;
  nan.effort[2] = kNaN;
  EXPECT_EQ(check_joint_effort(nan, "slave", 3, 2.0), Rejection::non_finite);
  auto big = m;
  big.effort[1] = -2.5;
  EXPECT_EQ(check_joint_effort(big, "slave", 3, 2.0), Rejection::out_of_range);
  auto tail = m;
  tail.effort[5] = kNaN;  // beyond joint_count: ignored
  EXPECT_EQ(check_joint_effort(tail, "slave", 3, 2.0), Rejection::none);
}

TEST(CheckConsole, TheScaleMustBeAFiniteFactorInZeroOne) {
  teleop_msg_OperatorConsole m{};
  set_robot_id(m.robot_id, "master");
  m.operator_present = true;
  for (double ok : {0.0, 0.5, 1.0}) {
    m.force_feedback_scale = ok;
    EXPECT_EQ(check_console(m, "master"), Rejection::none) << ok;
  }
  EXPECT_EQ(check_console(m, "slave"), Rejection::wrong_robot);
  for (double bad : {kNaN, kInf}) {
    m.force_feedback_scale = bad;
    EXPECT_EQ(check_console(m, "master"), Rejection::non_finite) << bad;
  }
  for (double bad : {-0.01, 1.01}) {
    m.force_feedback_scale = bad;
    EXPECT_EQ(check_console(m, "master"), Rejection::out_of_range) << bad;
  }
}

TEST(CheckChannelPort, EnergiesAreFiniteNonNegativeAndPlausibleAndSoAreTheWaves) {
  teleop_msg_ChannelPort m{};
  set_robot_id(m.robot_id, "slave");
  m.energy_in_j = 0.5;
  m.energy_out_j = 0.25;
  EXPECT_EQ(check_channel_port(m, "slave"), Rejection::none);
  EXPECT_EQ(check_channel_port(m, "master"), Rejection::wrong_robot);
  for (double bad : {kNaN, kInf}) {
    auto in = m, out = m, wave = m;
    in.energy_in_j = bad;
    out.energy_out_j = bad;
    wave.wave[1] = bad;
    EXPECT_EQ(check_channel_port(in, "slave"), Rejection::non_finite) << bad;
    EXPECT_EQ(check_channel_port(out, "slave"), Rejection::non_finite) << bad;
    EXPECT_EQ(check_channel_port(wave, "slave"), Rejection::non_finite) << bad;
  }
  for (double bad : {-1e-9, kImplausibleEnergyJ * 1.01}) {
    auto in = m, out = m;
    in.energy_in_j = bad;
    out.energy_out_j = bad;
    EXPECT_EQ(check_channel_port(in, "slave"), Rejection::out_of_range) << bad;
    EXPECT_EQ(check_channel_port(out, "slave"), Rejection::out_of_range) << bad;
  }
  auto wave = m;
  wave.wave[2] = -kImplausibleWave * 1.01;
  EXPECT_EQ(check_channel_port(wave, "slave"), Rejection::out_of_range);
}

}  // namespace
}  // namespace teleop::runtime
