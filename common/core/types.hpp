#pragma once
/// Fixed-capacity linear-algebra types shared by models, control laws and services.
///
/// Robots have at most kMaxJoints joints (the IDL's MAX_JOINTS). Vectors and matrices are Eigen
/// types with dynamic size but fixed maximum capacity, so they live on the stack and the 1 kHz loops
/// never allocate.
#include <Eigen/Core>

namespace teleop {

/// Largest joint count any message or model supports (matches idl/teleop.idl MAX_JOINTS).
inline constexpr int kMaxJoints = 7;

/// Joint-space vector (q [rad], dq [rad/s], tau [N m], ...), size = robot's dof.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJoints, 1>;
/// Joint-space square matrix (H(q) [kg m^2], C(q, dq) [kg m^2/s], gains, ...).
using JointMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxJoints, kMaxJoints>;
/// Task-space 3-vector (tip position [m] or velocity [m/s]).
using Vector3 = Eigen::Vector3d;
/// Positional Jacobian d(tip)/dq, 3 x dof [m/rad].
using TaskJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxJoints>;

}  // namespace teleop
