#pragma once
// A model that blows up on demand (fault injection for the predictor's recovery tests).
#include <limits>
#include <memory>
#include <optional>
#include <string_view>

#include "robots/robot_model.hpp"

namespace teleop::test {

/// The Omni whose forward dynamics returns NaN while `poisoned` (a model that blew up).
class PoisonableOmni : public teleop::robots::RobotModel {
 public:
  std::string_view name() const override { return m_->name(); }
  int dof() const override { return m_->dof(); }
  Vector3 forward_kinematics(const JointVector& q) const override { return m_->forward_kinematics(q); }
  TaskJacobian jacobian(const JointVector& q) const override { return m_->jacobian(q); }
  std::optional<JointVector> inverse_kinematics(const Vector3& x) const override { return m_->inverse_kinematics(x); }
  JointMatrix mass_matrix(const JointVector& q) const override { return m_->mass_matrix(q); }
  JointMatrix coriolis_matrix(const JointVector& q, const JointVector& dq) const override {
    return m_->coriolis_matrix(q, dq);
  }
  JointVector gravity(const JointVector& q) const override { return m_->gravity(q); }
  double potential_energy(const JointVector& q) const override { return m_->potential_energy(q); }
  const teleop::robots::JointLimits& limits() const override { return m_->limits(); }
  JointVector forward_dynamics(const JointVector& q, const JointVector& dq, const JointVector& tau) const override {
    if (poisoned) return JointVector::Constant(dof(), std::numeric_limits<double>::quiet_NaN());
    return m_->forward_dynamics(q, dq, tau);
  }
  bool poisoned = false;

 private:
  std::unique_ptr<teleop::robots::RobotModel> m_ = teleop::robots::make_robot_model("phantom_omni");
};

}  // namespace teleop::test
