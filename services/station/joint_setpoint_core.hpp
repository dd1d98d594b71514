#pragma once
/// The joint-space station without DDS (`reference.space: joint`): no master device, only the
/// setpoint (qd, dqd) of the joints of the robot it commands, sampled once per tick.
#include <memory>

#include "control/joint_reference.hpp"

namespace teleop::station {

class JointSetpointCore {
 public:
  /// @param reference  the joint trajectory of the commanded robot (not null)
  explicit JointSetpointCore(std::unique_ptr<control::JointReferenceGenerator> reference);

  /// Samples the setpoint at run time `t_s` [s]. Unlike a simulated device, a setpoint has no
  /// state to integrate: the periods elapsed since the previous tick do not matter.
  void step(double t_s) { setpoint_ = reference_->sample(t_s); }

  /// The setpoint of the last step() (before the first: the one at t = 0) [rad].
  const JointVector& qd() const { return setpoint_.q; }
  /// Its velocity [rad/s].
  const JointVector& dqd() const { return setpoint_.dq; }
  int dof() const { return reference_->dof(); }

 private:
  std::unique_ptr<control::JointReferenceGenerator> reference_;
  control::JointTarget setpoint_;
};

}  // namespace teleop::station
