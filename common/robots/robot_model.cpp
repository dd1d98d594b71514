#include "robots/robot_model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>


namespace teleop::robots {

JointVector RobotModel::forward_dynamics(const JointVector& q, const JointVector& dq,
                                         const JointVector& tau) const {
  check_size(tau, "tau");
  const JointMatrix H = mass_matrix(q);
  const JointVector rhs = tau - coriolis_matrix(q, dq) * dq - gravity(q);
  // LDLT on fixed-capacity storage: no heap, robust for SPD H without forming H^-1.
  const Eigen::LDLT<JointMatrix> ldlt(H);
  return ldlt.solve(rhs);
}

JointVector RobotModel::inverse_dynamics(const JointVector& q, const JointVector& dq,
                                         const JointVector& ddq) const {
  check_size(ddq, "ddq");
  return mass_matrix(q) * ddq + coriolis_matrix(q, dq) * dq + gravity(q);
}

std::optional<JointVector> RobotModel::joint_rates(const JointVector& q, const Vector3& v) const {
  check_size(q, "q");
  if (dof() != 3) return std::nullopt;
  const Eigen::Matrix3d J = jacobian(q);
  const Eigen::PartialPivLU<Eigen::Matrix3d> lu(J);
  if (!(std::abs(lu.determinant()) >= kJointRatesDetTolerance)) return std::nullopt;  // also NaN
  return JointVector(lu.solve(v));
}

double RobotModel::kinetic_energy(const JointVector& q, const JointVector& dq) const {
  check_size(dq, "dq");
  return 0.5 * dq.dot(mass_matrix(q) * dq);
}

double RobotModel::total_energy(const JointVector& q, const JointVector& dq) const {
  return kinetic_energy(q, dq) + potential_energy(q);
}

JointVector RobotModel::saturate(const JointVector& tau) const {
  check_size(tau, "tau");
  const JointVector& t_max = limits().tau_max;
  return tau.cwiseMax(-t_max).cwiseMin(t_max);
}

bool RobotModel::within_limits(const JointVector& q) const {
  check_size(q, "q");
  const JointLimits& l = limits();
  return (q.array() >= l.q_min.array()).all() && (q.array() <= l.q_max.array()).all();
}

void RobotModel::check_size(const JointVector& v, const char* what) const {
  if (v.size() != dof()) {
    throw std::invalid_argument(std::string(name()) + ": " + what + " has size " +
                                std::to_string(v.size()) + ", expected " + std::to_string(dof()));
  }
}

}  // namespace teleop::robots
