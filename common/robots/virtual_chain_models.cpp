#include "robots/virtual_chain_models.hpp"

#include <cmath>

#include "robots/model_registry.hpp"

namespace teleop::robots::virtual_chain {
namespace {

namespace rrr = parallel::three_rrr;
namespace d4 = parallel::delta4;

JointLimits chain_limits() {
  return {JointVector::Constant(3, -kJointBoxRad), JointVector::Constant(3, kJointBoxRad),
          JointVector::Constant(3, kRateLimitRadS)};
}

Eigen::Vector3d angles_of(const JointVector& q) { return {q(0), q(1), q(2)}; }

JointVector joints_of(const Eigen::Vector3d& v) { return JointVector(v); }

}  // namespace

// ---- three_rrr -----------------------------------------------------------------------------------

ThreeRrrModel::ThreeRrrModel(const ThreeRrrSetup& setup)
    : setup_(setup), chain_(rrr::chain(setup.mechanism, rrr::kVirtual)), limits_(chain_limits()) {}

Vector3 ThreeRrrModel::forward_kinematics(const JointVector& q) const {
  check_size(q, "q");
  const rrr::Pose pose = rrr::chain_forward(chain_, angles_of(q));
  return {pose(0), pose(1), 0.0};
}

TaskJacobian ThreeRrrModel::jacobian(const JointVector& q) const {
  check_size(q, "q");
  TaskJacobian j = TaskJacobian::Zero(3, 3);
  j.topRows<2>() = rrr::chain_jacobian(chain_, angles_of(q)).topRows<2>();
  return j;
}

std::optional<JointVector> ThreeRrrModel::inverse_kinematics(const Vector3& x) const {
  if (!x.allFinite() || std::abs(x.z()) > kOutOfPlanePosition) return std::nullopt;
  const auto theta = rrr::chain_inverse(chain_, rrr::Pose{x.x(), x.y(), 0.0}, setup_.branches[rrr::kVirtual]);
  if (!theta) return std::nullopt;
  return joints_of(*theta);
}

std::optional<JointVector> ThreeRrrModel::joint_rates(const JointVector& q, const Vector3& v) const {
  check_size(q, "q");
  if (!v.allFinite() || std::abs(v.z()) > kOutOfPlaneVelocity) return std::nullopt;
  if (!(std::abs(std::sin(q(1))) >= kChainSingularSin)) return std::nullopt;
  return joints_of(rrr::chain_rates(chain_, angles_of(q), rrr::Twist{v.x(), v.y(), 0.0}));
}

JointMatrix ThreeRrrModel::mass_matrix(const JointVector& q) const {
  check_size(q, "q");
  return JointMatrix::Identity(3, 3);
}

JointMatrix ThreeRrrModel::coriolis_matrix(const JointVector& q, const JointVector& dq) const {
  check_size(q, "q");
  check_size(dq, "dq");
  return JointMatrix::Zero(3, 3);
}

JointVector ThreeRrrModel::gravity(const JointVector& q) const {
  check_size(q, "q");
  return JointVector::Zero(3);
}

double ThreeRrrModel::potential_energy(const JointVector& q) const {
  check_size(q, "q");
  return 0.0;
}

// ---- delta4 --------------------------------------------------------------------------------------

Delta4Model::Delta4Model(const Delta4Setup& setup) : setup_(setup), limits_(chain_limits()) {}

Vector3 Delta4Model::forward_kinematics(const JointVector& q) const {
  check_size(q, "q");
  return d4::platform_pose_from_chain(setup_.chain, angles_of(q)).head<3>();
}

TaskJacobian Delta4Model::jacobian(const JointVector& q) const {
  check_size(q, "q");
  const Eigen::Matrix3d jc = d4::chain_jacobian(setup_.chain, angles_of(q));
  TaskJacobian j = TaskJacobian::Zero(3, 3);
  j.row(0) = jc.row(0);  // X
  j.row(2) = jc.row(1);  // Z
  return j;
}

std::optional<JointVector> Delta4Model::inverse_kinematics(const Vector3& x) const {
  const Eigen::Vector3d& base = setup_.chain.base_m;
  if (!x.allFinite() || std::abs(x.y() - base.y()) > kOutOfPlanePosition) return std::nullopt;
  d4::ChainAngles t;
  const d4::ChainPose pose{x.x() - base.x(), x.z() - base.z(), setup_.chain_theta_p_rad};
  if (!d4::chain_inverse(setup_.chain, pose, setup_.chain_elbow, t)) return std::nullopt;
  return joints_of(t);
}

std::optional<JointVector> Delta4Model::joint_rates(const JointVector& q, const Vector3& v) const {
  check_size(q, "q");
  if (!v.allFinite() || std::abs(v.y()) > kOutOfPlaneVelocity) return std::nullopt;
  const d4::ChainAngles t = angles_of(q);
  if (!(d4::chain_singularity_measure(t) >= kChainSingularSin)) return std::nullopt;
  return joints_of(d4::chain_inverse_velocity(setup_.chain, t, d4::ChainVelocity{v.x(), v.z(), 0.0}));
}

JointMatrix Delta4Model::mass_matrix(const JointVector& q) const {
  check_size(q, "q");
  return JointMatrix::Identity(3, 3);
}

JointMatrix Delta4Model::coriolis_matrix(const JointVector& q, const JointVector& dq) const {
  check_size(q, "q");
  check_size(dq, "dq");
  return JointMatrix::Zero(3, 3);
}

JointVector Delta4Model::gravity(const JointVector& q) const {
  check_size(q, "q");
  return JointVector::Zero(3);
}

double Delta4Model::potential_energy(const JointVector& q) const {
  check_size(q, "q");
  return 0.0;
}

// ---- registrations -------------------------------------------------------------------------------

RobotModelEntry three_rrr_model_entry() {
  return {.name = "three_rrr",
          .summary = "seed 003's planar 3RRR on its massless virtual (RRR)v chain's 3 joints, kinematic (commanded "
                     "by joint rates; docs/models.md section 7)",
          .make = [] { return std::unique_ptr<RobotModel>(std::make_unique<ThreeRrrModel>()); },
          .device = "three_rrr_kinematic"};  // no nominal_friction: the chain is massless and frictionless
}

RobotModelEntry delta4_model_entry() {
  return {.name = "delta4",
          .summary = "seed 003's Delta-4 (4-RUSR) on its massless (RRR)v chain's 3 joints in the X-Z plane, "
                     "kinematic (commanded by joint rates; docs/models.md section 8)",
          .make = [] { return std::unique_ptr<RobotModel>(std::make_unique<Delta4Model>()); },
          .device = "delta4_kinematic"};
}

}  // namespace teleop::robots::virtual_chain
