#include "robots/simulated_device.hpp"

#include "robots/model_registry.hpp"

#include <stdexcept>
#include <string>

#include "robots/simulated_robot.hpp"
#include "robots/spm4b_model.hpp"

namespace teleop::robots {

void SimulatedDevice::set_tip_load(const TipLoad* load) {
  if (load != nullptr)
    throw std::invalid_argument("simulated device of model '" + std::string(model().name()) + "' cannot apply a force at its tip");
}

const char* to_string(DeviceFault fault) {
  switch (fault) {
    case DeviceFault::none: return "none";
    case DeviceFault::type_ii_singularity: return "type_ii_singularity";
    case DeviceFault::loss_of_assembly: return "loss_of_assembly";
    case DeviceFault::workspace_boundary: return "workspace_boundary";
  }
  return "unknown";
}

namespace spm4b {

Spm4bDevice::Spm4bDevice(const Model& model, const JointFriction& friction)
    : model_(model), friction_(friction), sim_(std::make_unique<Spm4bSimulator>(model.parameters())) {
  const auto ok = [](const JointVector& v) { return v.size() == 0 || v.size() == kActive; };
  if (!ok(friction_.viscous) || !ok(friction_.coulomb))
    throw std::invalid_argument("Spm4bDevice: friction coefficients must have size 0 or 3");
  sync();
}

void Spm4bDevice::sync() {
  q_ = sim_->theta();
  dq_ = fault_ == DeviceFault::none ? JointVector(sim_->dtheta()) : JointVector(JointVector::Zero(kActive));
}

void Spm4bDevice::set_state(const JointVector& q, const JointVector& dq) {
  if (q.size() != kActive || dq.size() != kActive)
    throw std::invalid_argument("Spm4bDevice::set_state: q and dq must have size 3");
  const Parameters& p = model_.parameters();
  const Active theta(q(0), q(1), q(2));
  const auto x = continue_passive(p, Active::Zero(), reference_passive(p), theta);
  if (!x.converged)
    throw std::invalid_argument("Spm4bDevice::set_state: the 4B-SPM does not assemble at theta = (" +
                                std::to_string(q(0)) + ", " + std::to_string(q(1)) + ", " + std::to_string(q(2)) +
                                ") rad on the reference branch");
  // Throws if the posture is Type-II singular.
  sim_ = std::make_unique<Spm4bSimulator>(p, theta, Active(dq(0), dq(1), dq(2)), x.x);
  fault_ = DeviceFault::none;
  fault_time_s_.reset();
  sync();
}

DeviceFault Spm4bDevice::step(const JointVector& tau, double dt_s, int substeps) {
  if (tau.size() != kActive)
    throw std::invalid_argument("Spm4bDevice::step: tau has size " + std::to_string(tau.size()) + ", expected 3");
  if (!(dt_s > 0.0) || substeps < 1 || !tau.allFinite())
    throw std::invalid_argument("Spm4bDevice::step: need finite tau, dt_s > 0 and substeps >= 1");
  if (fault_ != DeviceFault::none) return fault_;
  const double h = dt_s / substeps;
  for (int i = 0; i < substeps; ++i) {
    const JointVector applied = tau - friction_.torque(JointVector(sim_->dtheta()));
    const StepStatus status = sim_->step(Active(applied(0), applied(1), applied(2)), h);
    if (status == StepStatus::kTypeIISingularity || status == StepStatus::kLossOfAssembly) {
      fault_ = status == StepStatus::kTypeIISingularity ? DeviceFault::type_ii_singularity
                                                        : DeviceFault::loss_of_assembly;
      // The simulator keeps the last assembled state on a loss of assembly, and the (flagged)
      // state at a singularity: either is where the device is held.
      fault_time_s_ = time_s_ + (i + 1) * h;
      break;
    }
  }
  time_s_ += dt_s;
  sync();
  return fault_;
}

// From the simulator's terms at its current posture: no trigonometry or LU per read.
Vector3 Spm4bDevice::tip_position() const { return platform_centre(sim_->posture_terms()); }

Vector3 Spm4bDevice::tip_velocity() const { return platform_centre_jacobian(sim_->posture_terms()) * dq_; }

const RobotModel& Spm4bDevice::model() const { return model_; }

}  // namespace spm4b

SimulatedDeviceEntry serial_rigid_body_entry() {
  return {.name = "serial_rigid_body",
          .summary = "a serial robot: RK4 on its rigid-body dynamics with joint friction, mechanical end stops at "
                     "its joint limits (outside them the serial models are not valid)",
          .make = [](const RobotModel& model, const JointFriction& friction,
                     const SimulatedDeviceOptions&) -> std::unique_ptr<SimulatedDevice> {
            auto robot = std::make_unique<SimulatedRobot>(model, friction);
            robot->set_end_stops(true);
            return robot;
          }};
}

namespace spm4b {
SimulatedDeviceEntry device_entry() {
  return {.name = "spm4b_closed_chain",
          .summary = "the 4B-SPM's closed chains: Runge-Kutta-Nystrom on the motor angles, passive angles by Newton projection, "
                     "Type-II singularity and loss of assembly latched as faults",
          .make = [](const RobotModel& model, const JointFriction& friction,
                     const SimulatedDeviceOptions&) -> std::unique_ptr<SimulatedDevice> {
            const auto* spm = dynamic_cast<const Model*>(&model);
            if (spm == nullptr)
              throw std::invalid_argument("simulated device spm4b_closed_chain: simulates the 4B-SPM model only (got '" +
                                          std::string(model.name()) + "')");
            return std::make_unique<Spm4bDevice>(*spm, friction);
          },
          // offers_constraint_projection stays false: this device always projects (Newton on the
          // passive angles at every stage and step), so there is no option to turn on.
          .refuses_mass_scale = "its simulator has the seed's unit point masses",
          .refuses_tip_load = "its closed-chain simulator takes motor torques only and exposes no Jacobian of the "
                              "platform's centre inside its integrator's stages (passive angles re-solved by Newton at each "
                              "stage), so a tip force J^T F cannot enter them"};
}
}  // namespace spm4b

}  // namespace teleop::robots
