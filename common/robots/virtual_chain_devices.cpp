#include "robots/virtual_chain_devices.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "robots/model_registry.hpp"

namespace teleop::robots::virtual_chain {
namespace {

namespace rrr = parallel::three_rrr;
namespace d4 = parallel::delta4;

/// The validation every device's step() does (robots/simulated_device.hpp).
void check_step(const char* who, const JointVector& u, double dt_s, int substeps) {
  if (u.size() != 3)
    throw std::invalid_argument(std::string(who) + "::step: u has size " + std::to_string(u.size()) + ", expected 3");
  if (!(dt_s > 0.0) || substeps < 1 || !u.allFinite())
    throw std::invalid_argument(std::string(who) + "::step: need finite joint rates u, dt_s > 0 and substeps >= 1");
}

void check_state(const char* who, const JointVector& q, const JointVector& dq) {
  if (q.size() != 3 || dq.size() != 3)
    throw std::invalid_argument(std::string(who) + "::set_state: q and dq must have size 3");
  if (!q.allFinite() || !dq.allFinite())
    throw std::invalid_argument(std::string(who) + "::set_state: q and dq must be finite");
}

std::string angles_text(const JointVector& q) {
  return "(" + std::to_string(q(0)) + ", " + std::to_string(q(1)) + ", " + std::to_string(q(2)) + ") rad";
}

Eigen::Vector3d vec3_of(const JointVector& q) { return {q(0), q(1), q(2)}; }

int branch_of(double theta_2) { return std::sin(theta_2) >= 0.0 ? 1 : -1; }

/// One RK4 step of x' = f(x) over h.
template <class State, class F>
State rk4(const State& x, double h, F&& f) {
  const State k1 = f(x);
  const State k2 = f(State(x + 0.5 * h * k1));
  const State k3 = f(State(x + 0.5 * h * k2));
  const State k4 = f(State(x + h * k3));
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// The fault a committed substep ends in: its singularity measure below the device's threshold
/// (workspace_boundary), or, without the projection, its loop residual above the tolerance
/// (loss_of_assembly); NaN measures count as faults.
DeviceFault measured_fault(double measure, double threshold, bool projection, double residual_m) {
  if (!(measure >= threshold)) return DeviceFault::workspace_boundary;
  if (!projection && !(residual_m <= kResidualTolerance_m)) return DeviceFault::loss_of_assembly;
  return DeviceFault::none;
}

void refuse_friction(const char* who, const JointFriction& friction) {
  const auto any = [](const JointVector& v) { return v.size() != 0 && !v.isZero(0.0); };
  if (any(friction.viscous) || any(friction.coulomb))
    throw std::invalid_argument(std::string("simulated device ") + who +
                                ": a kinematic device (commanded by joint rates) has no joint friction");
}

}  // namespace

// ---- three_rrr -----------------------------------------------------------------------------------

ThreeRrrDevice::ThreeRrrDevice(const ThreeRrrModel& model, const SimulatedDeviceOptions& options)
    : model_(model), options_(options), q_(JointVector::Zero(3)), dq_(JointVector::Zero(3)) {
  for (int k = 0; k < rrr::kChains; ++k) chains_[static_cast<size_t>(k)] = rrr::chain(model.setup().mechanism, k);
  const auto home = model.inverse_kinematics(Vector3::Zero());
  if (!home) throw std::invalid_argument("ThreeRrrDevice: the virtual chain does not reach the home posture P = O");
  set_state(*home, JointVector::Zero(3));
}

ThreeRrrDevice::Coordinates ThreeRrrDevice::derivative(const Coordinates& qm, const Eigen::Vector3d& u) const {
  Coordinates d;
  // The platform twist the chain imposes, in the base frame.
  const rrr::Twist eta = rrr::chain_jacobian(chains_[rrr::kVirtual], rrr::chain_block(qm, rrr::kVirtual)) * u;
  // S(q) eta: the pose rows are eta, each leg's rows J_k^-1 eta (null_space_basis's columns, by the
  // same inverted propagation), and the chain's own rows J_v^-1 J_v u = u (taken exactly).
  d.head<3>() = eta;
  for (int k = 0; k < rrr::kLegs; ++k)
    d.segment<3>(3 + 3 * k) = rrr::chain_rates(chains_[static_cast<size_t>(k)], rrr::chain_block(qm, k), eta);
  d.segment<3>(3 + 3 * rrr::kVirtual) = u;
  return d;
}

bool ThreeRrrDevice::project(Coordinates& qm) const {
  const rrr::Pose pose = rrr::chain_forward(chains_[rrr::kVirtual], rrr::chain_block(qm, rrr::kVirtual));
  for (int k = 0; k < rrr::kLegs; ++k) {
    const auto theta = rrr::chain_inverse(chains_[static_cast<size_t>(k)], pose, branch_of(qm(3 + 3 * k + 1)));
    if (!theta) return false;
    qm.segment<3>(3 + 3 * k) = *theta;
  }
  qm.head<3>() = pose;
  return true;
}

void ThreeRrrDevice::measure() {
  const rrr::Residual phi = rrr::loop_closure(model_.setup().mechanism, qm_);
  double legs = 0.0;
  for (int k = 0; k < rrr::kLegs; ++k) legs += phi.segment<2>(3 * k).squaredNorm();
  residual_ = std::sqrt(legs);
  platform_error_m_ = phi.segment<2>(3 * rrr::kVirtual).norm();
  measure_ = rrr::singularity_margin(model_.setup().mechanism, qm_);
}

void ThreeRrrDevice::set_state(const JointVector& q, const JointVector& dq) {
  check_state("ThreeRrrDevice", q, dq);
  const auto qm = rrr::assemble_from_chain(model_.setup().mechanism, vec3_of(q), model_.setup().branches);
  if (!qm)
    throw std::invalid_argument("ThreeRrrDevice::set_state: the 3RRR does not assemble to the pose of the chain at " +
                                angles_text(q) + " (a leg cannot reach it)");
  const double margin = rrr::singularity_margin(model_.setup().mechanism, *qm);
  if (!(margin > kSingularityThreshold))
    throw std::invalid_argument("ThreeRrrDevice::set_state: the chain at " + angles_text(q) +
                                " puts the 3RRR at singularity margin " + std::to_string(margin) +
                                ", at or below the fault threshold " + std::to_string(kSingularityThreshold));
  qm_ = *qm;
  q_ = q;
  dq_ = dq;
  fault_ = DeviceFault::none;
  fault_time_s_.reset();
  measure();
}

DeviceFault ThreeRrrDevice::step(const JointVector& u_in, double dt_s, int substeps) {
  check_step("ThreeRrrDevice", u_in, dt_s, substeps);
  if (fault_ != DeviceFault::none) return fault_;
  const Eigen::Vector3d u = vec3_of(u_in);
  const double h = dt_s / substeps, t0 = time_s_;
  const auto f = [&](const Coordinates& qm) { return derivative(qm, u); };
  for (int i = 0; i < substeps && fault_ == DeviceFault::none; ++i) {
    Coordinates next = rk4(qm_, h, f);
    DeviceFault found = DeviceFault::none;
    if (!next.allFinite()) {
      found = DeviceFault::loss_of_assembly;  // the state before the substep is kept
    } else if (options_.constraint_projection && !project(next)) {
      found = DeviceFault::workspace_boundary;  // a leg cannot reach the chain's pose: likewise
    } else {
      qm_ = next;
      measure();
      found = measured_fault(measure_, kSingularityThreshold, options_.constraint_projection, residual_);
    }
    if (found != DeviceFault::none) {
      fault_ = found;
      fault_time_s_ = t0 + (i + 1) * h;
    }
  }
  time_s_ = t0 + dt_s;
  q_ = rrr::chain_block(qm_, rrr::kVirtual);
  if (fault_ == DeviceFault::none)
    dq_ = u_in;
  else
    dq_.setZero();
  return fault_;
}

Vector3 ThreeRrrDevice::tip_velocity() const {
  const rrr::Twist eta = rrr::chain_jacobian(chains_[rrr::kVirtual], vec3_of(q_)) * vec3_of(dq_);
  return {eta(0), eta(1), 0.0};
}

std::optional<Vector3> ThreeRrrDevice::chain_tip_position() const {
  const rrr::Pose pose = rrr::chain_forward(chains_[rrr::kVirtual], vec3_of(q_));
  return Vector3(pose(0), pose(1), 0.0);
}

// ---- delta4 --------------------------------------------------------------------------------------

Delta4Device::Delta4Device(const Delta4Model& model, const SimulatedDeviceOptions& options)
    : model_(model), options_(options), q_(JointVector::Zero(3)), dq_(JointVector::Zero(3)) {
  const auto home = model.inverse_kinematics(Vector3(0.0, 0.0, -0.25));
  if (!home) throw std::invalid_argument("Delta4Device: the chain does not reach the home point (0, 0, -0.25) m");
  set_state(*home, JointVector::Zero(3));
}

Delta4Device::Coordinates Delta4Device::derivative(const Coordinates& qm, const d4::ChainAngles& t,
                                                   const Eigen::Vector3d& u) const {
  const d4::PlatformVelocity eta =
      d4::platform_velocity_from_chain(d4::chain_jacobian(model_.setup().chain, t) * u);
  return d4::null_space_basis(model_.setup().mechanism, qm) * eta;
}

bool Delta4Device::project(Coordinates& qm, const d4::ChainAngles& t) const {
  d4::Branch branch;
  for (int n = 0; n < d4::kLegs; ++n) branch[static_cast<size_t>(n)] = branch_of(qm(d4::kPlatform + 3 * n + 1));
  return d4::assemble(model_.setup().mechanism, d4::platform_pose_from_chain(model_.setup().chain, t), branch, qm);
}

void Delta4Device::measure() {
  const auto& p = model_.setup().mechanism;
  residual_ = d4::loop_closure(p, qm_).norm();
  platform_error_m_ = (qm_.head<3>() - d4::platform_pose_from_chain(model_.setup().chain, t_).head<3>()).norm();
  measure_ = std::min(d4::singularity_measure(p, qm_), d4::chain_singularity_measure(t_));
}

void Delta4Device::set_state(const JointVector& q, const JointVector& dq) {
  check_state("Delta4Device", q, dq);
  const d4::ChainAngles t = vec3_of(q);
  Coordinates qm;
  if (!d4::assemble(model_.setup().mechanism, d4::platform_pose_from_chain(model_.setup().chain, t), model_.setup().legs,
                    qm))
    throw std::invalid_argument("Delta4Device::set_state: the Delta-4 does not assemble at the tip of the chain at " +
                                angles_text(q) + " (a leg cannot reach it)");
  const double m = std::min(d4::singularity_measure(model_.setup().mechanism, qm), d4::chain_singularity_measure(t));
  if (!(m > kSingularityThreshold))
    throw std::invalid_argument("Delta4Device::set_state: the chain at " + angles_text(q) +
                                " puts the Delta-4 (or itself) at singularity measure " + std::to_string(m) +
                                ", at or below the fault threshold " + std::to_string(kSingularityThreshold));
  qm_ = qm;
  t_ = t;
  q_ = q;
  dq_ = dq;
  fault_ = DeviceFault::none;
  fault_time_s_.reset();
  measure();
}

DeviceFault Delta4Device::step(const JointVector& u_in, double dt_s, int substeps) {
  check_step("Delta4Device", u_in, dt_s, substeps);
  if (fault_ != DeviceFault::none) return fault_;
  const Eigen::Vector3d u = vec3_of(u_in);
  const double h = dt_s / substeps, t0 = time_s_;
  for (int i = 0; i < substeps && fault_ == DeviceFault::none; ++i) {
    // RK4 on (t, q_mech): t' = u is integrated exactly, so each stage's chain angles are explicit.
    const Coordinates k1 = derivative(qm_, t_, u);
    const Coordinates k2 = derivative(Coordinates(qm_ + 0.5 * h * k1), t_ + 0.5 * h * u, u);
    const Coordinates k3 = derivative(Coordinates(qm_ + 0.5 * h * k2), t_ + 0.5 * h * u, u);
    const Coordinates k4 = derivative(Coordinates(qm_ + h * k3), t_ + h * u, u);
    Coordinates next = qm_ + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const d4::ChainAngles t_next = t_ + h * u;
    DeviceFault found = DeviceFault::none;
    if (!next.allFinite()) {
      found = DeviceFault::loss_of_assembly;  // the state before the substep is kept
    } else if (options_.constraint_projection && !project(next, t_next)) {
      found = DeviceFault::workspace_boundary;  // a leg cannot reach the chain's pose: likewise
    } else {
      qm_ = next;
      t_ = t_next;
      measure();
      found = measured_fault(measure_, kSingularityThreshold, options_.constraint_projection, residual_);
    }
    if (found != DeviceFault::none) {
      fault_ = found;
      fault_time_s_ = t0 + (i + 1) * h;
    }
  }
  time_s_ = t0 + dt_s;
  q_ = t_;
  if (fault_ == DeviceFault::none)
    dq_ = u_in;
  else
    dq_.setZero();
  return fault_;
}

Vector3 Delta4Device::tip_velocity() const {
  return d4::platform_velocity_from_chain(d4::chain_jacobian(model_.setup().chain, t_) * vec3_of(dq_)).head<3>();
}

std::optional<Vector3> Delta4Device::chain_tip_position() const {
  return Vector3(d4::platform_pose_from_chain(model_.setup().chain, t_).head<3>());
}

// ---- registrations -------------------------------------------------------------------------------

namespace {
constexpr const char* kRefusesMassScale =
    "a kinematic device: its chain is massless and the mechanism an ideal velocity source, so there is no mass to "
    "scale";
constexpr const char* kRefusesTipLoad =
    "a kinematic device: commanded by joint rates, it has no force path from the tip to its joints";
}  // namespace

namespace {
/// The entry of a device class `Device` that simulates the model class `Model` only.
template <class Model, class Device>
SimulatedDeviceEntry kinematic_device_entry(const std::string& name, const std::string& model_name, std::string summary) {
  return {.name = name,
          .summary = std::move(summary),
          .make = [name, model_name](const RobotModel& model, const JointFriction& friction,
                                     const SimulatedDeviceOptions& options) -> std::unique_ptr<SimulatedDevice> {
            const auto* m = dynamic_cast<const Model*>(&model);
            if (m == nullptr)
              throw std::invalid_argument("simulated device " + name + ": simulates the " + model_name +
                                          " model only (got '" + std::string(model.name()) + "')");
            refuse_friction(name.c_str(), friction);
            return std::make_unique<Device>(*m, options);
          },
          .offers_constraint_projection = true,
          .commanded_by_joint_rates = true,
          .refuses_mass_scale = kRefusesMassScale,
          .refuses_tip_load = kRefusesTipLoad};
}
}  // namespace

SimulatedDeviceEntry three_rrr_device_entry() {
  return kinematic_device_entry<ThreeRrrModel, ThreeRrrDevice>(
      "three_rrr_kinematic", "three_rrr",
      "seed 003's 3RRR driven by its virtual chain's joint rates: RK4 on dq/dt = S(q) eta, optional projection onto "
      "the loop closure, workspace boundary and loss of assembly latched as faults");
}

SimulatedDeviceEntry delta4_device_entry() {
  return kinematic_device_entry<Delta4Model, Delta4Device>(
      "delta4_kinematic", "delta4",
      "seed 003's Delta-4 driven by its (RRR)v chain's joint rates: RK4 on dq/dt = S(q) eta, optional projection "
      "onto the loop closure, workspace boundary and loss of assembly latched as faults");
}

}  // namespace teleop::robots::virtual_chain
