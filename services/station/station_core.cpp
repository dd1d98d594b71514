#include "station/station_core.hpp"

namespace teleop::station {

StationCore::StationCore(const robots::RobotModel& model, const robots::JointFriction& friction, const JointVector& q0,
                         control::PdForm form, control::PdGains gains,
                         std::unique_ptr<control::ReferenceGenerator> reference)
    : model_(model), robot_(model, friction), form_(form), gains_(std::move(gains)), generator_(std::move(reference)) {
  const int n = model.dof();
  robot_.set_state(q0, JointVector::Zero(n));
  // Until a reachable reference arrives, hold the initial posture.
  target_ = {q0, JointVector::Zero(n)};
  measured_q_ = q0;
  measured_dq_ = JointVector::Zero(n);
  tau_ = JointVector::Zero(n);
}

void StationCore::step(double t_s, int64_t steps, double dt_s) {
  measured_q_ = robot_.q();
  measured_dq_ = robot_.dq();
  measured_tip_ = robot_.tip_position();
  measured_tip_velocity_ = robot_.tip_velocity();
  reference_ = generator_->sample(t_s);
  if (auto target = control::task_to_joint(model_, reference_)) {
    target_ = *target;
  } else {
    ++unreachable_;
    target_.dq.setZero();
  }
  tau_ = model_.saturate(control::pd_gravity(form_, gains_, measured_q_, measured_dq_, target_.q, target_.dq,
                                             model_.gravity(measured_q_)));
  for (int64_t i = 0; i < steps; ++i) robot_.step(tau_, dt_s);
}

}  // namespace teleop::station
