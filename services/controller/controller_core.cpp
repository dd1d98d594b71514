#include "controller/controller_core.hpp"

#include <stdexcept>

namespace teleop::controller {

namespace {
/// Measured positions this far outside the joint box are corrupt samples, not states [rad].
constexpr double kStateMarginRad = 0.5;
}  // namespace

ControllerCore::ControllerCore(const robots::RobotModel& model, ControllerSettings settings)
    : model_(model), settings_(std::move(settings)) {
  const int n = model.dof();
  if (settings_.gains.kp.size() != n || settings_.gains.kd.size() != n)
    throw std::invalid_argument("ControllerCore: gains need one entry per joint");
  bounds_.q_min = model.limits().q_min.array() - kStateMarginRad;
  bounds_.q_max = model.limits().q_max.array() + kStateMarginRad;
  q_ = dq_ = JointVector::Zero(n);
}

runtime::Rejection ControllerCore::offer_state(const teleop_msg_JointState& state, double now_s) {
  const auto verdict = runtime::check_joint_state(state, settings_.robot_id, model_.dof(), bounds_);
  state_counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  q_ = runtime::to_vector(state.position, model_.dof());
  dq_ = runtime::to_vector(state.velocity, model_.dof());
  state_seq_ = state.sequence_number;
  state_stamp_ = state.source_time_ns;
  state_time_s_ = now_s;
  have_state_ = true;
  return verdict;
}

runtime::Rejection ControllerCore::offer_reference(const teleop_msg_TaskState& reference) {
  const auto verdict = runtime::check_task_state(reference);
  reference_counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  reference_.position = settings_.reference_offset_m + settings_.reference_scale * Vector3(reference.position);
  reference_.velocity = settings_.reference_scale * Vector3(reference.velocity);
  reference_seq_ = reference.sequence_number;
  reference_stamp_ = reference.source_time_ns;
  have_reference_ = true;
  if (auto target = control::task_to_joint(model_, reference_)) {
    joint_target_ = *target;
  } else {
    ++unreachable_;
    if (joint_target_) joint_target_->dq.setZero();
  }
  return verdict;
}

std::optional<Command> ControllerCore::step(double now_s) {
  if (!have_state_ || !have_reference_ || !joint_target_) return std::nullopt;
  if (now_s - state_time_s_ > settings_.state_timeout_s) return std::nullopt;
  Command c;
  c.qd = joint_target_->q;
  c.dqd = joint_target_->dq;
  c.target = reference_;
  const JointVector tau =
      control::pd_gravity(settings_.form, settings_.gains, q_, dq_, c.qd, c.dqd, model_.gravity(q_));
  c.tau = model_.saturate(tau);
  if (c.tau != tau) ++saturated_;
  c.state_sequence = state_seq_;
  c.state_source_time_ns = state_stamp_;
  c.reference_sequence = reference_seq_;
  c.reference_source_time_ns = reference_stamp_;
  return c;
}

}  // namespace teleop::controller
