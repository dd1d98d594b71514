#pragma once
/// A model whose masses are a factor off another's: the model error of a simulated device.
///
/// Scaling every mass (and so every inertia) of a rigid serial chain by s scales H, C and the
/// gravity part of G and U by s exactly; kinematics and limits are unchanged. The robots of this
/// project have no modelled springs, so G and U scale as a whole. A plant built with s != 1 is
/// "the real robot" that its controllers, which keep the nominal model, do not know exactly.
#include <memory>
#include <stdexcept>
#include <string>

#include "robots/robot_model.hpp"

namespace teleop::robots {

class ScaledMassModel final : public RobotModel {
 public:
  /// @param mass_scale  s > 0 [-]; @throws std::invalid_argument otherwise.
  ScaledMassModel(std::unique_ptr<RobotModel> nominal, double mass_scale)
      : nominal_(std::move(nominal)), s_(mass_scale) {
    if (!nominal_) throw std::invalid_argument("ScaledMassModel: no nominal model");
    if (!(s_ > 0)) throw std::invalid_argument("ScaledMassModel: mass_scale must be > 0, got " + std::to_string(s_));
  }
  std::string_view name() const override { return nominal_->name(); }
  int dof() const override { return nominal_->dof(); }
  Vector3 forward_kinematics(const JointVector& q) const override { return nominal_->forward_kinematics(q); }
  TaskJacobian jacobian(const JointVector& q) const override { return nominal_->jacobian(q); }
  std::optional<JointVector> inverse_kinematics(const Vector3& x) const override {
    return nominal_->inverse_kinematics(x);
  }
  JointMatrix mass_matrix(const JointVector& q) const override { return s_ * nominal_->mass_matrix(q); }
  JointMatrix coriolis_matrix(const JointVector& q, const JointVector& dq) const override {
    return s_ * nominal_->coriolis_matrix(q, dq);
  }
  JointVector gravity(const JointVector& q) const override { return s_ * nominal_->gravity(q); }
  /// (s H)^-1 (tau - s C dq - s G) = H^-1 (tau / s - C dq - G): the nominal model's own evaluation.
  JointVector forward_dynamics(const JointVector& q, const JointVector& dq, const JointVector& tau) const override {
    return nominal_->forward_dynamics(q, dq, tau / s_);
  }
  JointVector inverse_dynamics(const JointVector& q, const JointVector& dq, const JointVector& ddq) const override {
    return s_ * nominal_->inverse_dynamics(q, dq, ddq);
  }
  double potential_energy(const JointVector& q) const override { return s_ * nominal_->potential_energy(q); }
  const JointLimits& limits() const override { return nominal_->limits(); }

  double mass_scale() const { return s_; }

 private:
  std::unique_ptr<RobotModel> nominal_;
  double s_;
};

/// `model` itself if mass_scale == 1, else wrapped in a ScaledMassModel.
inline std::unique_ptr<RobotModel> with_mass_scale(std::unique_ptr<RobotModel> model, double mass_scale) {
  if (mass_scale == 1.0) return model;
  return std::make_unique<ScaledMassModel>(std::move(model), mass_scale);
}

}  // namespace teleop::robots
