#include "control/task_to_joint.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>

namespace teleop::control {

std::optional<JointTarget> task_to_joint(const robots::RobotModel& model, const TaskTarget& target) {
  auto q = model.inverse_kinematics(target.position);
  if (!q) return std::nullopt;
  JointTarget out{*q, JointVector::Zero(model.dof())};
  const TaskJacobian j = model.jacobian(*q);
  const Eigen::JacobiSVD<TaskJacobian> svd(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  if (sv.size() > 0 && sv(sv.size() - 1) > 1e-6 * sv(0)) out.dq = svd.solve(target.velocity);
  return out;
}

}  // namespace teleop::control
