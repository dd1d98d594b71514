// ControllerCore: PD+G (literal and tracking), state feedback with integral action and computed
// torque recomputed here from the model, reference mapping target = offset + scale * p through the
// slave's IK or joint-space references, stale/invalid inputs, saturation, and closed loops around
// the simulated robot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>

#include <Eigen/LU>

#include "control/laws/builtin_laws.hpp"
#include "control/state_feedback_design.hpp"
#include "control/step_experiment.hpp"
#include "controller/controller_core.hpp"
#include "poisonable_model.hpp"
#include "robots/robot_model.hpp"
#include "robots/simulated_robot.hpp"

// Heap allocations of this test binary (tests/unit/common/alloc_counter.cpp replaces operator new).
long operator_new_calls();

namespace teleop::controller {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

JointVector vec3(double a, double b, double c) {
  JointVector v(3);
  v << a, b, c;
  return v;
}

teleop_msg_JointState state_msg(const JointVector& q, const JointVector& dq, uint64_t seq, const char* robot = "slave") {
  teleop_msg_JointState m{};
  runtime::set_robot_id(m.robot_id, robot);
  m.sequence_number = seq;
  m.source_time_ns = 1'000'000'000LL + static_cast<int64_t>(seq);
  m.joint_count = 3;
  runtime::to_array(q, m.position);
  runtime::to_array(dq, m.velocity);
  return m;
}

teleop_msg_TaskState task_msg(const Vector3& p, const Vector3& v, uint64_t seq) {
  teleop_msg_TaskState m{};
  runtime::set_robot_id(m.robot_id, "master");
  m.sequence_number = seq;
  m.source_time_ns = 2'000'000'000LL + static_cast<int64_t>(seq);
  for (int i = 0; i < 3; ++i) {
    m.position[i] = p(i);
    m.velocity[i] = v(i);
  }
  return m;
}

/// Each count of a RejectionCounters, in its declaration order.
void expect_counts(const runtime::RejectionCounters& got, const runtime::RejectionCounters& want) {
  EXPECT_EQ(got.accepted, want.accepted);
  EXPECT_EQ(got.wrong_robot, want.wrong_robot);
  EXPECT_EQ(got.joint_count, want.joint_count);
  EXPECT_EQ(got.non_finite, want.non_finite);
  EXPECT_EQ(got.out_of_range, want.out_of_range);
  EXPECT_EQ(got.too_old, want.too_old);
}

class ControllerCoreTest : public ::testing::Test {
 protected:
  ControllerCoreTest() : model_(robots::make_robot_model("phantom_omni")) {}

  /// seed002_exp2.yaml's controller gains.
  static control::PdGains seed_gains() { return {vec3(1.5, 1.5, 1.5), vec3(0.04, 0.04, 0.04)}; }

  ControllerSettings settings(control::PdForm form, const control::PdGains& gains = seed_gains()) const {
    ControllerSettings s;
    s.robot_id = "slave";
    s.law = control::laws::make_pd_gravity_law(*model_, form, gains);
    s.state_max_age_s = 0.05;
    s.reference_max_age_s = 0.05;
    return s;
  }

  /// qd = IK(target) and dqd = J(qd)^-1 v, computed independently of task_to_joint.
  void joint_target(const Vector3& p, const Vector3& v, JointVector& qd, JointVector& dqd) const {
    auto ik = model_->inverse_kinematics(p);
    ASSERT_TRUE(ik.has_value());
    qd = *ik;
    const Eigen::Matrix3d j = model_->jacobian(qd);
    dqd = j.fullPivLu().solve(v);
  }

  std::unique_ptr<robots::RobotModel> model_;
  // Measured state and a target posture inside the Omni's joint box.
  const JointVector q_ = vec3(0.05, 0.1, 0.1);
  const JointVector dq_ = vec3(0.2, -0.1, 0.05);
  const JointVector q_target_ = vec3(0.1, 0.15, 0.05);
  const JointVector dq_target_ = vec3(0.1, -0.1, 0.2);
};

TEST_F(ControllerCoreTest, NoCommandBeforeStateAndReference) {
  ControllerCore only_state(*model_, settings(control::PdForm::tracking));
  EXPECT_FALSE(only_state.step(0.0).has_value());
  only_state.offer_state(state_msg(q_, dq_, 1), 0.0);
  EXPECT_FALSE(only_state.step(0.0).has_value());

  ControllerCore only_reference(*model_, settings(control::PdForm::tracking));
  only_reference.offer_reference(task_msg(model_->forward_kinematics(q_target_), Vector3::Zero(), 1), 0.0);
  EXPECT_FALSE(only_reference.step(0.0).has_value());
  only_reference.offer_state(state_msg(q_, dq_, 1), 0.0);
  EXPECT_TRUE(only_reference.step(0.0).has_value());
}

TEST_F(ControllerCoreTest, LiteralLaw) {
  ControllerCore core(*model_, settings(control::PdForm::literal));
  const Vector3 p = model_->forward_kinematics(q_target_);
  const Vector3 v = model_->jacobian(q_target_) * dq_target_;
  ASSERT_EQ(core.offer_state(state_msg(q_, dq_, 7), 0.0), runtime::Rejection::none);
  ASSERT_EQ(core.offer_reference(task_msg(p, v, 9), 0.0), runtime::Rejection::none);
  const auto c = core.step(0.001);
  ASSERT_TRUE(c.has_value());

  JointVector qd, dqd;
  joint_target(p, v, qd, dqd);
  JointVector expected = JointVector::Zero(3);
  const JointVector g = model_->gravity(q_);
  for (int i = 0; i < 3; ++i) expected(i) = 1.5 * (qd(i) - q_(i)) - 0.04 * dq_(i) + g(i);
  for (int i = 0; i < 3; ++i) ASSERT_LT(std::abs(expected(i)), model_->limits().tau_max(i)) << "test needs no saturation";

  EXPECT_NEAR((c->tau - expected).norm(), 0.0, 1e-12) << c->tau.transpose() << " vs " << expected.transpose();
  EXPECT_NEAR((c->qd - q_target_).norm(), 0.0, 1e-9);  // IK inverts FK
  EXPECT_NEAR((c->dqd - dqd).norm(), 0.0, 1e-9);
  EXPECT_EQ(c->target.position, p);
  EXPECT_EQ(c->state_sequence, 7u);
  EXPECT_EQ(c->state_source_time_ns, 1'000'000'007LL);
  EXPECT_EQ(c->reference_sequence, 9u);
  EXPECT_EQ(c->reference_source_time_ns, 2'000'000'009LL);
  EXPECT_EQ(core.saturated_commands(), 0);
}

TEST_F(ControllerCoreTest, TrackingLaw) {
  ControllerCore core(*model_, settings(control::PdForm::tracking));
  const Vector3 p = model_->forward_kinematics(q_target_);
  const Vector3 v = model_->jacobian(q_target_) * dq_target_;
  core.offer_state(state_msg(q_, dq_, 1), 0.0);
  core.offer_reference(task_msg(p, v, 1), 0.0);
  const auto c = core.step(0.0);
  ASSERT_TRUE(c.has_value());

  JointVector qd, dqd;
  joint_target(p, v, qd, dqd);
  EXPECT_NEAR((dqd - dq_target_).norm(), 0.0, 1e-9);
  const JointVector g = model_->gravity(q_);
  JointVector expected(3);
  for (int i = 0; i < 3; ++i) expected(i) = 1.5 * (qd(i) - q_(i)) + 0.04 * (dqd(i) - dq_(i)) + g(i);
  EXPECT_NEAR((c->tau - expected).norm(), 0.0, 1e-12) << c->tau.transpose() << " vs " << expected.transpose();
  EXPECT_NEAR((c->dqd - dqd).norm(), 0.0, 1e-9);
}

TEST_F(ControllerCoreTest, ReferenceMappedWithOffsetAndScale) {
  auto s = settings(control::PdForm::tracking);
  s.reference_offset_m = Vector3(0.01, -0.01, 0.02);
  s.reference_scale = 0.5;
  ControllerCore core(*model_, s);
  // A master reference whose mapped target is the Omni's tip at q_target_.
  const Vector3 slave_p = model_->forward_kinematics(q_target_);
  const Vector3 slave_v = model_->jacobian(q_target_) * dq_target_;
  const Vector3 master_p = (slave_p - s.reference_offset_m) / 0.5;
  const Vector3 master_v = slave_v / 0.5;
  core.offer_state(state_msg(q_, dq_, 1), 0.0);
  core.offer_reference(task_msg(master_p, master_v, 1), 0.0);
  const auto c = core.step(0.0);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR((c->target.position - (s.reference_offset_m + 0.5 * master_p)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((c->target.velocity - 0.5 * master_v).norm(), 0.0, 1e-15);
  JointVector qd, dqd;
  joint_target(s.reference_offset_m + 0.5 * master_p, 0.5 * master_v, qd, dqd);
  EXPECT_NEAR((c->qd - qd).norm(), 0.0, 1e-12);
  EXPECT_NEAR((c->qd - q_target_).norm(), 0.0, 1e-9);
  EXPECT_NEAR((c->dqd - dqd).norm(), 0.0, 1e-9);
}

TEST_F(ControllerCoreTest, HomeOffsetMapsMasterOriginToInitialPosture) {
  // offset_m: home = FK(initial q); a reference at the master's origin is then the slave's home.
  const JointVector home = vec3(0.0, 0.1, 0.0);
  auto s = settings(control::PdForm::tracking);
  s.reference_offset_m = model_->forward_kinematics(home);
  ControllerCore core(*model_, s);
  core.offer_state(state_msg(home, JointVector::Zero(3), 1), 0.0);
  core.offer_reference(task_msg(Vector3::Zero(), Vector3::Zero(), 1), 0.0);
  const auto c = core.step(0.0);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR((c->qd - home).norm(), 0.0, 1e-9);
  // At the target at rest: only gravity compensation.
  EXPECT_NEAR((c->tau - model_->gravity(home)).norm(), 0.0, 1e-9);
}

TEST_F(ControllerCoreTest, StaleStateStopsCommanding) {
  ControllerCore core(*model_, settings(control::PdForm::tracking));
  core.offer_reference(task_msg(model_->forward_kinematics(q_target_), Vector3::Zero(), 1), 1.0);
  core.offer_state(state_msg(q_, dq_, 1), 1.0);
  EXPECT_TRUE(core.step(1.04).has_value());
  core.offer_reference(task_msg(model_->forward_kinematics(q_target_), Vector3::Zero(), 2), 1.06);
  EXPECT_FALSE(core.step(1.06).has_value());  // older than state_max_age_s = 50 ms
  // An invalid state does not refresh it.
  EXPECT_EQ(core.offer_state(state_msg(vec3(kNaN, 0, 0), dq_, 2), 1.06), runtime::Rejection::non_finite);
  EXPECT_FALSE(core.step(1.06).has_value());
  // A fresh valid state resumes.
  core.offer_state(state_msg(q_, dq_, 3), 1.06);
  const auto c = core.step(1.07);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->state_sequence, 3u);
}

/// A SampleTime at controller time `now_s` of a sample sent `age_s` before it (an arbitrary epoch).
runtime::SampleTime sent_before(double now_s, double age_s) {
  const int64_t now_ns = 1'700'000'000'000'000'000LL + std::llround(now_s * 1e9);
  return {now_ns, now_ns - std::llround(age_s * 1e9)};
}

TEST_F(ControllerCoreTest, StatesAndReferencesOlderByTheirStampThanTheirMaxAgeAreRejectedAndDoNotRefresh) {
  ControllerCore core(*model_, settings(control::PdForm::tracking));  // both max ages 50 ms
  const Vector3 p = model_->forward_kinematics(q_target_);
  core.offer_reference(task_msg(p, Vector3::Zero(), 1), 1.0, sent_before(1.0, 0.001));
  core.offer_state(state_msg(q_, dq_, 1), 1.0, sent_before(1.0, 0.001));
  ASSERT_TRUE(core.step(1.0).has_value());
  // At t = 1.06 the state is stale; a sample released now but sent 60 ms ago is no fresher.
  EXPECT_EQ(core.offer_state(state_msg(q_, dq_, 2), 1.06, sent_before(1.06, 0.060)), runtime::Rejection::too_old);
  EXPECT_EQ(core.offer_reference(task_msg(p, Vector3::Zero(), 2), 1.06, sent_before(1.06, 0.051)),
            runtime::Rejection::too_old);
  EXPECT_FALSE(core.step(1.06).has_value());
  EXPECT_TRUE(core.reference_watch().stale());
  // One within its max age is taken.
  EXPECT_EQ(core.offer_state(state_msg(q_, dq_, 3), 1.07, sent_before(1.07, 0.050)), runtime::Rejection::none);
  EXPECT_EQ(core.offer_reference(task_msg(p, Vector3::Zero(), 3), 1.07, sent_before(1.07, 0.002)), runtime::Rejection::none);
  const auto c = core.step(1.07);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->state_sequence, 3u);
  EXPECT_EQ(c->reference_sequence, 3u);
  expect_counts(core.state_counters(), {2, 0, 0, 0, 0, 1});
  expect_counts(core.reference_counters(), {2, 0, 0, 0, 0, 1});
}

TEST_F(ControllerCoreTest, ClockUncertaintyWidensTheInputsAgeLimits) {
  ControllerSettings st = settings(control::PdForm::tracking);
  st.clock_uncertainty_s = 0.01;
  ControllerCore core(*model_, st);
  EXPECT_EQ(core.offer_state(state_msg(q_, dq_, 1), 0.0, sent_before(0.0, 0.059)), runtime::Rejection::none);
  EXPECT_EQ(core.offer_state(state_msg(q_, dq_, 2), 0.0, sent_before(0.0, 0.061)), runtime::Rejection::too_old);
  EXPECT_EQ(core.offer_reference(task_msg(model_->forward_kinematics(q_target_), Vector3::Zero(), 1), 0.0,
                                 sent_before(0.0, 0.061)),
            runtime::Rejection::too_old);
  st.clock_uncertainty_s = -0.001;
  EXPECT_THROW(ControllerCore(*model_, st), std::invalid_argument);
}

TEST_F(ControllerCoreTest, StaleReferenceHoldsTheSlaveWhereItWasAndRampsBackWhenItReturns) {
  ControllerSettings st = settings(control::PdForm::tracking);
  st.resume_ramp_s = 0.2;
  ControllerCore core(*model_, st);
  const Vector3 target = model_->forward_kinematics(q_target_);
  core.offer_reference(task_msg(target, Vector3::Zero(), 1), 0.0);
  core.offer_state(state_msg(q_, dq_, 1), 0.0);
  const auto live = core.step(0.0);
  ASSERT_TRUE(live.has_value());
  EXPECT_NEAR((live->qd - q_target_).norm(), 0.0, 1e-9);
  EXPECT_FALSE(core.holding());

  // The reference stops (its station stalled); the state keeps coming.
  double t = 0;
  for (; t < 0.05 - 1e-9; t += 0.001) {
    core.offer_state(state_msg(q_, dq_, 2), t);
    ASSERT_TRUE(core.step(t).has_value());
    EXPECT_FALSE(core.holding()) << "t = " << t << ": within max age 50 ms";
  }
  const JointVector hold_q = vec3(0.06, 0.11, 0.09);  // where the slave is when the hold begins
  core.offer_state(state_msg(hold_q, dq_, 3), 0.051);
  const auto held = core.step(0.051);
  ASSERT_TRUE(held.has_value());
  EXPECT_TRUE(core.holding());
  EXPECT_EQ(held->qd, hold_q) << "holds the slave where it was, not where the stale reference points";
  EXPECT_EQ(held->dqd, JointVector::Zero(3));
  EXPECT_NEAR((held->target.position - model_->forward_kinematics(hold_q)).norm(), 0.0, 1e-12);
  EXPECT_EQ(core.take_reference_change(), std::optional<bool>(false));
  // Later states move the slave; the hold position stays.
  core.offer_state(state_msg(q_, dq_, 4), 0.5);
  EXPECT_EQ(core.step(0.5)->qd, hold_q);
  EXPECT_EQ(core.hold_entries(), 1);

  // Fresh again at 1 s: the target starts at the slave's position and reaches the live one after the ramp.
  core.offer_reference(task_msg(target, Vector3::Zero(), 5), 1.0);
  core.offer_state(state_msg(q_, dq_, 5), 1.0);
  const auto resumed = core.step(1.0);
  ASSERT_TRUE(resumed.has_value());
  EXPECT_FALSE(core.holding());
  EXPECT_EQ(core.take_reference_change(), std::optional<bool>(true));
  EXPECT_NEAR((resumed->qd - q_).norm(), 0.0, 1e-12) << "the ramp starts where the slave is";
  core.offer_reference(task_msg(target, Vector3::Zero(), 6), 1.1);
  core.offer_state(state_msg(q_, dq_, 6), 1.1);
  const auto mid = core.step(1.1);
  EXPECT_NEAR((mid->qd - (q_ + 0.5 * (q_target_ - q_))).norm(), 0.0, 1e-9) << "half way at half the ramp";
  EXPECT_GT(mid->dqd.norm(), 0.0);
  core.offer_reference(task_msg(target, Vector3::Zero(), 7), 1.2);
  core.offer_state(state_msg(q_, dq_, 7), 1.2);
  EXPECT_NEAR((core.step(1.2)->qd - q_target_).norm(), 0.0, 1e-9) << "the live target after the ramp";
  EXPECT_EQ(core.reference_watch().episodes(), 1);
  EXPECT_NEAR(core.reference_watch().stale_s(), 1.0 - 0.05, 1e-9);
  EXPECT_GT(core.hold_ticks(), 0);
}

TEST_F(ControllerCoreTest, RejectedStatesDoNotChangeTheCommand) {
  ControllerCore core(*model_, settings(control::PdForm::tracking));
  core.offer_reference(task_msg(model_->forward_kinematics(q_target_), Vector3::Zero(), 1), 0.0);
  core.offer_state(state_msg(q_, dq_, 1), 0.0);
  const auto before = core.step(0.01);
  ASSERT_TRUE(before.has_value());

  const JointVector other_q = vec3(-0.2, 0.3, -0.1);
  EXPECT_EQ(core.offer_state(state_msg(vec3(kNaN, 0.1, 0.1), dq_, 2), 0.01), runtime::Rejection::non_finite);
  EXPECT_EQ(core.offer_state(state_msg(other_q, vec3(0, std::numeric_limits<double>::infinity(), 0), 3), 0.01),
            runtime::Rejection::non_finite);
  EXPECT_EQ(core.offer_state(state_msg(other_q, dq_, 4, "master"), 0.01), runtime::Rejection::wrong_robot);
  auto short_state = state_msg(other_q, dq_, 5);
  short_state.joint_count = 2;
  EXPECT_EQ(core.offer_state(short_state, 0.01), runtime::Rejection::joint_count);
  EXPECT_EQ(core.offer_state(state_msg(vec3(10.0, 0, 0), dq_, 6), 0.01), runtime::Rejection::out_of_range);

  const auto after = core.step(0.01);
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->tau, before->tau);
  EXPECT_EQ(after->state_sequence, 1u);
  expect_counts(core.state_counters(), {1, 1, 1, 2, 1});
}

TEST_F(ControllerCoreTest, RejectedAndUnreachableReferences) {
  ControllerCore core(*model_, settings(control::PdForm::tracking));
  const Vector3 v = model_->jacobian(q_target_) * dq_target_;
  core.offer_reference(task_msg(model_->forward_kinematics(q_target_), v, 1), 0.0);
  core.offer_state(state_msg(q_, dq_, 1), 0.0);
  const auto before = core.step(0.0);
  ASSERT_TRUE(before.has_value());

  EXPECT_EQ(core.offer_reference(task_msg(Vector3(kNaN, 0, 0), Vector3::Zero(), 2), 0.0), runtime::Rejection::non_finite);
  const auto after_nan = core.step(0.0);
  ASSERT_TRUE(after_nan.has_value());
  EXPECT_EQ(after_nan->tau, before->tau);
  EXPECT_EQ(after_nan->reference_sequence, 1u);
  EXPECT_EQ(core.reference_counters().non_finite, 1);

  // Out of the Omni's workspace: the last joint target is held, at rest.
  EXPECT_EQ(core.offer_reference(task_msg(Vector3(1.0, 1.0, 1.0), Vector3::Zero(), 3), 0.0), runtime::Rejection::none);
  EXPECT_EQ(core.unreachable_references(), 1);
  const auto held = core.step(0.0);
  ASSERT_TRUE(held.has_value());
  EXPECT_EQ(held->qd, before->qd);
  EXPECT_EQ(held->dqd, JointVector::Zero(3));
}

TEST_F(ControllerCoreTest, LargeErrorIsSaturated) {
  ControllerCore core(*model_, settings(control::PdForm::literal, {vec3(100.0, 100.0, 100.0), seed_gains().kd}));
  // Target far from the state on every joint, in both directions.
  const JointVector target = vec3(0.3, -0.2, 0.3);
  const JointVector q = vec3(-0.3, 0.3, -0.3);
  core.offer_reference(task_msg(model_->forward_kinematics(target), Vector3::Zero(), 1), 0.0);
  core.offer_state(state_msg(q, JointVector::Zero(3), 1), 0.0);
  const auto c = core.step(0.0);
  ASSERT_TRUE(c.has_value());
  const auto& tau_max = model_->limits().tau_max;
  EXPECT_EQ(c->tau(0), tau_max(0));
  EXPECT_EQ(c->tau(1), -tau_max(1));
  EXPECT_EQ(c->tau(2), tau_max(2));
  EXPECT_EQ(core.saturated_commands(), 1);
}

TEST_F(ControllerCoreTest, GainsOfWrongSizeThrow) {
  EXPECT_THROW(control::laws::make_pd_gravity_law(*model_, control::PdForm::tracking,
                                                  {seed_gains().kp, JointVector::Constant(2, 0.01)}),
               std::invalid_argument);
}

// ------------------------------------------------------------------------------ predictor

class ControllerPredictorTest : public ControllerCoreTest {
 protected:
  ControllerSettings predictive(double horizon_s) const {
    ControllerSettings s = settings(control::PdForm::tracking);
    control::PredictorConfig p;
    p.sample_time_s = 1e-3;
    p.horizon_s = horizon_s;
    p.max_horizon_s = 1.0;
    p.mode = control::PredictorMode::forward_integration;
    s.predictor = p;
    return s;
  }
  /// A core fed one state and a reachable reference.
  void feed(ControllerCore& core, int64_t state_stamp_ns) const {
    auto m = state_msg(q_, dq_, 1);
    m.source_time_ns = state_stamp_ns;
    ASSERT_EQ(core.offer_state(m, 0.0), runtime::Rejection::none);
    ASSERT_EQ(core.offer_reference(task_msg(model_->forward_kinematics(q_target_), Vector3::Zero(), 1), 0.0),
              runtime::Rejection::none);
  }
};

TEST_F(ControllerPredictorTest, PdGravityActsOnTheStatePredictedOverHorizonAndAge) {
  ControllerCore core(*model_, predictive(0.05));
  const int64_t stamp = 5'000'000'000LL;
  feed(core, stamp);
  // The state is 10 ms old on the controller's clock: the window is 50 + 10 samples.
  const auto c = core.step(0.0, stamp + 10'000'000);
  ASSERT_TRUE(c.has_value());
  EXPECT_DOUBLE_EQ(c->horizon_s, 0.060);
  // What PD+G acted on is the model's own forward integration of the held input G(q) from (q, dq).
  control::KrsticPredictor reference(*model_, predictive(0.05).predictor.value());
  reference.reset(model_->gravity(q_));
  const auto rho = reference.predict({q_, dq_}, 0.010);
  EXPECT_LT((c->q_used - rho.q).norm(), 1e-12);
  EXPECT_GT((c->q_used - q_).norm(), 1e-3);  // 60 ms of motion at dq: the prediction moved
  const JointVector tau = control::pd_gravity(control::PdForm::tracking, seed_gains(), rho.q, rho.dq,
                                              c->qd, c->dqd, model_->gravity(rho.q));
  EXPECT_LT((c->tau - model_->saturate(tau)).norm(), 1e-12);
}

TEST_F(ControllerPredictorTest, ANonFinitePredictionIsRecoveredAndCommandsContinue) {
  // The predictor's model blows up (NaN dynamics) for three ticks; the law's model does not.
  test::PoisonableOmni poisonable;
  ControllerSettings s = predictive(0.05);
  s.predictor->mode = control::PredictorMode::forward_amortized;
  ControllerCore core(poisonable, s);
  const int n = 50;
  int commands = 0;
  for (int k = 0; k < 4 * n; ++k) {
    const double now = k * 1e-3;
    ASSERT_EQ(core.offer_state(state_msg(q_, dq_, static_cast<uint64_t>(k + 1)), now), runtime::Rejection::none);
    ASSERT_EQ(core.offer_reference(task_msg(model_->forward_kinematics(q_target_), Vector3::Zero(),
                                            static_cast<uint64_t>(k + 1)), now),
              runtime::Rejection::none);
    poisonable.poisoned = k >= 60 && k < 63;
    const auto c = core.step(now);
    poisonable.poisoned = false;
    if (c) {
      ++commands;
      EXPECT_TRUE(c->tau.allFinite() && c->q_used.allFinite()) << k;
    }
  }
  EXPECT_EQ(commands, 4 * n);  // a command every tick: none was lost to the blown-up model
  EXPECT_EQ(core.predictor()->recoveries(), 1);
  EXPECT_EQ(core.undefined_model_ticks(), 0);
}

TEST_F(ControllerPredictorTest, EstimatesMoveTheHorizonBeyondTheHysteresisAndCorrectTheClockOffset) {
  ControllerCore core(*model_, predictive(0.05));
  const int64_t stamp = 5'000'000'000LL;
  feed(core, stamp);
  core.set_delay_estimate(0.0505, 0.0);  // within the 1 ms hysteresis: unchanged
  EXPECT_EQ(core.horizon_changes(), 0);
  core.set_delay_estimate(0.2, 0.0);
  EXPECT_EQ(core.horizon_changes(), 1);
  EXPECT_DOUBLE_EQ(core.predictor()->horizon_s(), 0.2);
  core.set_delay_estimate(5.0, 0.0);     // clamped to max_horizon_s
  EXPECT_DOUBLE_EQ(core.predictor()->horizon_s(), 1.0);
  core.set_delay_estimate(kNaN, 0.0);    // ignored
  EXPECT_DOUBLE_EQ(core.predictor()->horizon_s(), 1.0);
  core.set_delay_estimate(0.2, 0.030);   // the state's writer runs 30 ms ahead of this clock
  // Stamped 30 ms "in the future" on the plant's clock: with the offset the age is 0, not -30 ms.
  const auto c = core.step(0.0, stamp - 30'000'000);
  ASSERT_TRUE(c.has_value());
  EXPECT_DOUBLE_EQ(c->horizon_s, 0.2);
  const auto later = core.step(0.0, stamp - 30'000'000 + 20'000'000);  // 20 ms later: age 20 ms
  ASSERT_TRUE(later.has_value());
  EXPECT_DOUBLE_EQ(later->horizon_s, 0.22);
}

TEST_F(ControllerPredictorTest, CorrectionPullsTheBiasedPredictionBackToTheMeasuredState) {
  // A "plant" that stays where it is while the model predicts it moves (as a plant with wrong
  // masses would): the filtered prediction error x_k - rho_{k-w} brings PD+G's state back to x.
  ControllerSettings s = predictive(0.01);
  s.correction_time_constant_s = 0.005;
  ControllerCore corrected(*model_, s);
  ControllerCore plain(*model_, predictive(0.01));
  std::optional<Command> c_corr, c_plain;
  for (int k = 0; k < 400; ++k) {
    for (auto* core : {&corrected, &plain}) {
      auto m = state_msg(q_, dq_, static_cast<uint64_t>(k + 1));
      ASSERT_EQ(core->offer_state(m, 0.0), runtime::Rejection::none);
      if (k == 0) {
        ASSERT_EQ(core->offer_reference(task_msg(model_->forward_kinematics(q_target_), Vector3::Zero(), 1), 0.0),
                  runtime::Rejection::none);
      }
    }
    c_corr = corrected.step(0.0);
    c_plain = plain.step(0.0);
    ASSERT_TRUE(c_corr && c_plain);
  }
  const double plain_gap = (c_plain->q_used - q_).norm();
  const double corrected_gap = (c_corr->q_used - q_).norm();
  EXPECT_GT(plain_gap, 1e-3);                 // the open-loop prediction runs away from x
  EXPECT_LT(corrected_gap, 0.05 * plain_gap);  // the correction has removed the bias
}

TEST_F(ControllerPredictorTest, WithoutPredictorTheMeasuredStateIsUsed) {
  ControllerCore core(*model_, settings(control::PdForm::tracking));
  feed(core, 1);
  const auto c = core.step(0.0, 1'000'000'000);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->q_used, q_);
  EXPECT_EQ(c->horizon_s, 0.0);
  EXPECT_EQ(core.predictor(), nullptr);
}

// ------------------------------------------------------------------------------ model-based laws

/// A joint-space reference message for robot `robot` (the controlled one by default).
teleop_msg_JointState joint_ref_msg(const JointVector& qd, const JointVector& dqd, uint64_t seq,
                                    const char* robot = "slave") {
  auto m = state_msg(qd, dqd, seq, robot);
  m.source_time_ns = 3'000'000'000LL + static_cast<int64_t>(seq);
  return m;
}

class ControllerLawTest : public ControllerCoreTest {
 protected:
  static constexpr double kTs = 1e-3;

  /// State feedback designed on the model's linearisation at q0 (critically damped blocks, ts).
  ControllerSettings state_feedback(const robots::RobotModel& model, const JointVector& q0, double ts,
                                    control::PoleSetKind kind = control::PoleSetKind::critically_damped) const {
    control::StateFeedbackDesignSpec spec;
    spec.poles = {kind, ts, 0.3, 0.05};
    spec.q0 = q0;
    design_ = control::design_state_feedback(model, spec, kTs);
    ControllerSettings s;
    s.robot_id = "slave";
    s.law = control::laws::make_state_feedback_law(
        control::feedback_config(design_, kTs, Eigen::VectorXd(model.limits().tau_max)));
    return s;
  }

  /// Computed torque on `model`, critically damped for ts.
  ControllerSettings computed_torque(const robots::RobotModel& model, double ts) const {
    ControllerSettings s;
    s.robot_id = "slave";
    s.law = control::laws::make_computed_torque_law(model, control::critically_damped_gains(model.dof(), ts));
    return s;
  }

  /// Closes the loop of `core` around a frictionless simulation of `model` from rest at q_start with a
  /// constant joint reference qd, for duration_s at kTs; returns the sampled positions (t = 0 first).
  /// Counts heap allocations of the controller's per-tick calls into allocs.
  std::vector<Eigen::VectorXd> closed_loop(ControllerCore& core, const robots::RobotModel& model,
                                           const JointVector& q_start, const JointVector& qd, double duration_s,
                                           std::vector<double>& t, long& allocs) const {
    robots::SimulatedRobot sim(model, robots::JointFriction{});
    sim.set_state(q_start, JointVector::Zero(model.dof()));
    std::vector<Eigen::VectorXd> q{Eigen::VectorXd(sim.q())};
    t = {0.0};
    const auto steps = static_cast<int>(std::llround(duration_s / kTs));
    auto ref = joint_ref_msg(qd, JointVector::Zero(model.dof()), 1);
    ref.joint_count = static_cast<uint8_t>(model.dof());
    allocs = 0;
    for (int k = 0; k < steps; ++k) {
      auto m = state_msg(sim.q(), sim.dq(), static_cast<uint64_t>(k + 1));
      m.joint_count = static_cast<uint8_t>(model.dof());
      const long before = operator_new_calls();
      const auto state_verdict = core.offer_state(m, k * kTs);
      const auto ref_verdict = core.offer_joint_reference(ref, k * kTs);  // the station publishes every tick
      const auto c = core.step(k * kTs);
      allocs += operator_new_calls() - before;
      EXPECT_EQ(state_verdict, runtime::Rejection::none);
      EXPECT_EQ(ref_verdict, runtime::Rejection::none);
      if (!c) {
        ADD_FAILURE() << "no command at tick " << k;
        break;
      }
      sim.step(c->tau, kTs);
      t.push_back((k + 1) * kTs);
      q.emplace_back(sim.q());
    }
    return q;
  }

  mutable control::StateFeedbackDesign design_;
};

TEST_F(ControllerLawTest, StateFeedbackTorqueAndIntegrator) {
  const JointVector q0 = vec3(0.0, 0.1, 0.05);
  ControllerCore core(*model_, state_feedback(*model_, q0, 2.5));
  const Eigen::MatrixXd& K = design_.K;
  const JointVector tau0 = model_->gravity(q0);
  const JointVector qd = vec3(0.05, 0.15, 0.0);
  ASSERT_EQ(core.offer_joint_reference(joint_ref_msg(qd, vec3(0.1, 0.0, 0.0), 4), 0.0), runtime::Rejection::none);

  // Two ticks from two states: tau_k = tau0 - Kq (q_k - q0) - Kdq dq_k - Kxi xi_k, xi_{k+1} = xi_k + Ts (qd - q_k).
  const JointVector qs[2] = {vec3(0.01, 0.12, 0.04), vec3(0.02, 0.125, 0.035)};
  const JointVector dqs[2] = {vec3(0.1, 0.05, -0.1), vec3(0.08, 0.04, -0.05)};
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(3);
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(core.offer_state(state_msg(qs[k], dqs[k], static_cast<uint64_t>(k + 1)), k * kTs),
              runtime::Rejection::none);
    const auto c = core.step(k * kTs);
    ASSERT_TRUE(c.has_value());
    const Eigen::VectorXd q = qs[k], dq = dqs[k];
    const Eigen::VectorXd expected = Eigen::VectorXd(tau0) - K.leftCols(3) * (q - Eigen::VectorXd(q0)) -
                                     K.middleCols(3, 3) * dq - K.rightCols(3) * xi;
    ASSERT_LT(expected.cwiseAbs().maxCoeff(), 0.4) << "test needs no saturation";
    EXPECT_LT((Eigen::VectorXd(c->tau) - expected).norm(), 1e-12)
        << c->tau.transpose() << " vs " << expected.transpose();
    xi += kTs * (Eigen::VectorXd(qd) - q);
    ASSERT_EQ(c->xi.size(), 3);
    EXPECT_LT((Eigen::VectorXd(c->xi) - xi).norm(), 1e-15);
    EXPECT_EQ(c->qd, qd);
    EXPECT_EQ(c->dqd, vec3(0.1, 0.0, 0.0));  // logged, not used by this law
    EXPECT_EQ(c->reference_sequence, 4u);
    EXPECT_EQ(c->reference_source_time_ns, 3'000'000'004LL);
  }
  ASSERT_NE(core.state_feedback(), nullptr);
  EXPECT_EQ(core.saturated_commands(), 0);
}

TEST_F(ControllerLawTest, StateFeedbackFromATaskSpaceReference) {
  // The law takes qd = IK(target) as well: the integrator sees qd - q.
  ControllerCore core(*model_, state_feedback(*model_, vec3(0, 0, 0), 2.5));
  core.offer_reference(task_msg(model_->forward_kinematics(q_target_), Vector3::Zero(), 1), 0.0);
  core.offer_state(state_msg(q_, dq_, 1), 0.0);
  ASSERT_TRUE(core.step(0.0).has_value());
  const auto c = core.step(0.0);
  ASSERT_TRUE(c.has_value());
  EXPECT_LT((c->qd - q_target_).norm(), 1e-9);
  EXPECT_LT((c->xi - 2 * kTs * (c->qd - q_)).norm(), 1e-15);
}

TEST_F(ControllerLawTest, StateFeedbackSaturationIsCounted) {
  ControllerCore core(*model_, state_feedback(*model_, vec3(0, 0, 0), 0.3));
  core.offer_joint_reference(joint_ref_msg(vec3(0.8, 0.4, 0.4), JointVector::Zero(3), 1), 0.0);
  core.offer_state(state_msg(vec3(-0.8, -0.2, -0.4), vec3(0, 0, 0), 1), 0.0);
  const auto c = core.step(0.0);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->tau.cwiseAbs().maxCoeff(), 0.4);  // the Omni's limit
  EXPECT_EQ(core.saturated_commands(), 1);
}

TEST_F(ControllerLawTest, ComputedTorqueIsTheInverseDynamicsOfThePdAcceleration) {
  const auto s = computed_torque(*model_, 0.5);
  const auto gains = control::critically_damped_gains(3, 0.5);
  for (bool joint_space : {true, false}) {
    SCOPED_TRACE(joint_space ? "joint-space reference" : "task-space reference");
    ControllerCore core(*model_, s);
    JointVector qd = q_target_, dqd = dq_target_;
    if (joint_space) {
      core.offer_joint_reference(joint_ref_msg(qd, dqd, 1), 0.0);
    } else {
      const Vector3 p = model_->forward_kinematics(q_target_), v = model_->jacobian(q_target_) * dq_target_;
      core.offer_reference(task_msg(p, v, 1), 0.0);
      joint_target(p, v, qd, dqd);
    }
    core.offer_state(state_msg(q_, dq_, 1), 0.0);
    const auto c = core.step(0.0);
    ASSERT_TRUE(c.has_value());
    // ddqd = 0: tau = M (Kp e + Kd de) + C dq + G, from the model's own matrices.
    const JointVector a = gains.kp.cwiseProduct(qd - q_) + gains.kd.cwiseProduct(dqd - dq_);
    const JointVector expected =
        model_->mass_matrix(q_) * a + model_->coriolis_matrix(q_, dq_) * dq_ + model_->gravity(q_);
    ASSERT_LT(expected.cwiseAbs().maxCoeff(), 0.4) << "test needs no saturation";
    EXPECT_LT((c->tau - expected).norm(), 1e-12) << c->tau.transpose() << " vs " << expected.transpose();
    EXPECT_EQ(c->xi.size(), 0);
  }
}

TEST_F(ControllerLawTest, ComputedTorqueSendsNothingWhereTheModelIsUndefined) {
  // The 4B-SPM does not assemble at (0.95, 0.95, -0.95) (inside its box plus the state margin): its
  // M and C are NaN there, so the law has no torque and no command may leave the controller.
  const auto spm = robots::make_robot_model("spm4b");
  ControllerCore core(*spm, computed_torque(*spm, 1.0));
  core.offer_joint_reference(joint_ref_msg(vec3(0.1, 0.1, -0.1), JointVector::Zero(3), 1), 0.0);
  ASSERT_EQ(core.offer_state(state_msg(vec3(0.95, 0.95, -0.95), JointVector::Zero(3), 1), 0.0), runtime::Rejection::none);
  EXPECT_FALSE(core.step(0.0).has_value());
  EXPECT_EQ(core.undefined_model_ticks(), 1);
  // Back in the assembled set it commands again.
  core.offer_state(state_msg(vec3(0.05, 0.05, -0.05), JointVector::Zero(3), 2), 0.001);
  const auto c = core.step(0.001);
  ASSERT_TRUE(c.has_value());
  EXPECT_TRUE(c->tau.allFinite());
  EXPECT_EQ(core.undefined_model_ticks(), 1);
}

TEST_F(ControllerLawTest, ComputedTorqueSettlesAStepInTs) {
  // Exact model, no friction, no saturation: each joint's error is e0 (1 + w t) e^(-w t), which enters
  // the 5 % band at exactly ts. What moves it is the 1 kHz zero-order hold: the torque is held over a
  // period while G(q) and C(q, dq) dq change (the Premium's third joint, with the stiffest gravity,
  // settles 2 % early).
  const double ts = 0.5;
  for (const char* name : {"phantom_omni", "phantom_premium"}) {
    SCOPED_TRACE(name);
    const auto model = robots::make_robot_model(name);
    ControllerCore core(*model, computed_torque(*model, ts));
    const JointVector q_start = vec3(0.0, 0.1, 0.0), qd = vec3(0.1, 0.2, -0.1);
    std::vector<double> t;
    long allocs = 0;
    const auto q = closed_loop(core, *model, q_start, qd, 3 * ts, t, allocs);
    const control::StepMetrics m = control::step_metrics(t, q, q_start, qd);
    std::printf("%s computed torque ts = %.2f s: settling %.4f %.4f %.4f s, overshoot %.2g, %ld allocations\n", name,
                ts, m.settling_time_s[0], m.settling_time_s[1], m.settling_time_s[2],
                *std::max_element(m.overshoot.begin(), m.overshoot.end()), allocs);
    ASSERT_TRUE(m.stable) << m.outcome;
    for (double t_s : m.settling_time_s) EXPECT_NEAR(t_s, ts, 0.03 * ts);
    EXPECT_EQ(core.saturated_commands(), 0);
    EXPECT_EQ(allocs, 0);
  }
}

TEST_F(ControllerLawTest, StateFeedbackClosedLoopOnTheOmniSettlesAsPredicted) {
  // Designed at the start posture; a step of 0.05 rad per joint. The prediction is the decoupled
  // linear block, settling_time(block poles). Three things separate the nonlinear loop from it: G(q)
  // and H(q) change over the step (the design holds at q0 only), the MIMO design couples the joints'
  // responses (its eigenvalues are the blocks', its r -> q transfer is not exactly diagonal), and the
  // 1 kHz zero-order hold. For a step this small they stay below 1 % (printed); the bound is 3 %, as
  // for the 4B-SPM's small steps (docs/state_space.md). Large steps leave the linear region: there
  // the prediction is no bound at all.
  const JointVector q_start = vec3(0.0, 0.1, 0.05), qd = q_start + vec3(0.05, 0.05, 0.05);
  for (auto kind : {control::PoleSetKind::critically_damped, control::PoleSetKind::exact_settling}) {
    ControllerCore core(*model_, state_feedback(*model_, q_start, 1.0, kind));
    std::vector<double> t;
    long allocs = 0;
    const auto q = closed_loop(core, *model_, q_start, qd, 4.0, t, allocs);
    const control::StepMetrics m = control::step_metrics(t, q, q_start, qd);
    const double predicted = *design_.predicted_settling_time_s;
    std::printf("Omni state feedback (%s): predicted %.4f s, settling %.4f %.4f %.4f s, overshoot %.3f %.3f %.3f, "
                "%ld allocations\n",
                describe(control::PoleSetSpec{kind, 1.0, 0.3, 0.05}).c_str(), predicted, m.settling_time_s[0],
                m.settling_time_s[1], m.settling_time_s[2], m.overshoot[0], m.overshoot[1], m.overshoot[2], allocs);
    ASSERT_TRUE(m.stable) << m.outcome;
    for (double t_s : m.settling_time_s) EXPECT_NEAR(t_s, predicted, 0.03 * predicted);
    EXPECT_LT(m.steady_state_error_rad[0] + m.steady_state_error_rad[1] + m.steady_state_error_rad[2], 1e-3);
    EXPECT_EQ(core.saturated_commands(), 0);
    EXPECT_EQ(allocs, 0);
  }
}

TEST_F(ControllerLawTest, PdGravityLoopDoesNotAllocateEither) {
  ControllerCore core(*model_, settings(control::PdForm::tracking));
  std::vector<double> t;
  long allocs = 0;
  closed_loop(core, *model_, vec3(0, 0, 0), vec3(0.05, 0.05, 0.05), 0.2, t, allocs);
  EXPECT_EQ(allocs, 0);
}

TEST_F(ControllerLawTest, JointReferencesAreValidatedLikeStates) {
  ControllerCore core(*model_, computed_torque(*model_, 0.5));
  core.offer_joint_reference(joint_ref_msg(q_target_, dq_target_, 1), 0.0);
  core.offer_state(state_msg(q_, dq_, 1), 0.0);
  const auto before = core.step(0.0);
  ASSERT_TRUE(before.has_value());
  // Its task target is FK(qd), J(qd) dqd, for the log and the analysis.
  EXPECT_LT((before->target.position - model_->forward_kinematics(q_target_)).norm(), 1e-15);
  EXPECT_LT((before->target.velocity - model_->jacobian(q_target_) * dq_target_).norm(), 1e-15);

  EXPECT_EQ(core.offer_joint_reference(joint_ref_msg(vec3(kNaN, 0.1, 0.1), dq_target_, 2), 0.0),
            runtime::Rejection::non_finite);
  EXPECT_EQ(core.offer_joint_reference(joint_ref_msg(q_target_, vec3(0, kNaN, 0), 3), 0.0), runtime::Rejection::non_finite);
  EXPECT_EQ(core.offer_joint_reference(joint_ref_msg(q_target_, dq_target_, 4, "master"), 0.0),
            runtime::Rejection::wrong_robot);
  auto short_ref = joint_ref_msg(q_target_, dq_target_, 5);
  short_ref.joint_count = 2;
  EXPECT_EQ(core.offer_joint_reference(short_ref, 0.0), runtime::Rejection::joint_count);
  // Beyond the joint box plus the 0.5 rad margin of states.
  EXPECT_EQ(core.offer_joint_reference(joint_ref_msg(vec3(0.0, 1.1, 0.0), dq_target_, 6), 0.0),
            runtime::Rejection::out_of_range);
  // Older by its stamp than reference_max_age_s.
  EXPECT_EQ(core.offer_joint_reference(joint_ref_msg(q_target_, dq_target_, 8), 0.0, sent_before(0.0, 1.0)),
            runtime::Rejection::too_old);
  EXPECT_EQ(core.offer_joint_reference(joint_ref_msg(vec3(0.0, 0.9, 0.0), dq_target_, 7), 0.0), runtime::Rejection::none);

  expect_counts(core.reference_counters(), {2, 1, 1, 2, 1, 1});
  EXPECT_EQ(core.reference_counters().rejected(), 6);
  const auto after = core.step(0.0);
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->reference_sequence, 7u);  // the rejected ones never became the target
  EXPECT_EQ(after->qd, vec3(0.0, 0.9, 0.0));
}

TEST_F(ControllerLawTest, InconsistentSettingsThrow) {
  ControllerSettings no_law;
  no_law.robot_id = "slave";
  EXPECT_THROW(ControllerCore(*model_, no_law), std::invalid_argument);
  EXPECT_THROW(control::laws::make_computed_torque_law(*model_, control::critically_damped_gains(2, 0.5)),
               std::invalid_argument);
  auto predicted = computed_torque(*model_, 0.5);
  predicted.predictor = control::PredictorConfig{};
  EXPECT_THROW(ControllerCore(*model_, predicted), std::invalid_argument);
}

}  // namespace
}  // namespace teleop::controller

namespace teleop::controller {
namespace {

teleop_msg_OperatorConsole console_msg(bool present, bool clutch, double scale = 1.0, const char* robot = "master") {
  teleop_msg_OperatorConsole m{};
  runtime::set_robot_id(m.robot_id, robot);
  m.operator_present = present;
  m.clutch = clutch;
  m.force_feedback_scale = scale;
  return m;
}

// The console (docs/bilateral.md, "Console"): the slave is held while the operator is away, clutched
// or the console is stale; a clutch release re-indexes by the master's motion while clutched.
TEST_F(ControllerCoreTest, TheConsoleHoldsTheSlaveAndAClutchReleaseReindexes) {
  auto s = settings(control::PdForm::tracking);
  s.console_robot_id = "master";
  s.console_max_age_s = 0.02;
  s.resume_ramp_s = 0;
  ControllerCore core(*model_, s);
  const Vector3 p0 = model_->forward_kinematics(q_target_);
  core.offer_state(state_msg(q_, dq_, 1), 0.0);
  core.offer_reference(task_msg(p0, Vector3::Zero(), 1), 0.0);
  auto c = core.step(0.0);
  ASSERT_TRUE(c);
  EXPECT_TRUE(core.console_holding()) << "no console yet: the operator has not confirmed";
  EXPECT_EQ(c->qd, q_);

  ASSERT_EQ(core.offer_console(console_msg(true, false), 0.001), runtime::Rejection::none);
  core.offer_state(state_msg(q_, dq_, 2), 0.001);
  c = core.step(0.001);
  EXPECT_FALSE(core.console_holding());
  EXPECT_LT((c->target.position - p0).norm(), 1e-12) << "following the master";

  // Clutch: the master moves 1 cm in x, the slave's target does not; on release it continues from p0.
  core.offer_console(console_msg(true, true), 0.002);
  const Vector3 p1 = p0 + Vector3(0.01, 0, 0);
  core.offer_reference(task_msg(p1, Vector3::Zero(), 2), 0.003);
  core.offer_state(state_msg(q_, dq_, 3), 0.003);
  c = core.step(0.003);
  EXPECT_TRUE(core.console_holding());
  core.offer_console(console_msg(true, false), 0.004);
  core.offer_state(state_msg(q_, dq_, 4), 0.004);
  c = core.step(0.004);
  EXPECT_FALSE(core.console_holding());
  EXPECT_EQ(core.clutch_reindexes(), 1);
  EXPECT_LT((core.clutch_offset_m() - Vector3(-0.01, 0, 0)).norm(), 1e-12);
  EXPECT_LT((c->target.position - p0).norm(), 1e-12) << "the release moved the slave's target";

  // A console of another robot, or with a NaN scale, is refused; a stale console holds the slave.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(core.offer_console(console_msg(true, false, 1.0, "slave"), 0.005), runtime::Rejection::wrong_robot);
  EXPECT_EQ(core.offer_console(console_msg(true, false, nan), 0.005), runtime::Rejection::non_finite);
  core.offer_state(state_msg(q_, dq_, 5), 0.03);
  core.offer_reference(task_msg(p1, Vector3::Zero(), 3), 0.03);
  c = core.step(0.03);
  EXPECT_TRUE(core.console_holding()) << "26 ms without a console, max age 20 ms";
  EXPECT_EQ(core.console_hold_entries(), 3);
  // Operator away: held again until present.
  core.offer_console(console_msg(false, false), 0.031);
  core.offer_state(state_msg(q_, dq_, 6), 0.031);
  core.step(0.031);
  EXPECT_TRUE(core.console_holding());
}

}  // namespace
}  // namespace teleop::controller
