#include "planar_arm_rk4.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "planar_arm.hpp"

namespace lab {

using teleop::JointVector;
using teleop::robots::DeviceFault;

namespace {

void check_model(const teleop::robots::RobotModel& model) {
  if (model.name() != PlanarArmModel::kName || model.dof() != kPlanarArmDof)
    throw std::invalid_argument("simulated device " + std::string(kPlanarArmRk4Name) +
                                ": simulates the planar_arm model only (got '" + std::string(model.name()) + "' with " +
                                std::to_string(model.dof()) + " joints)");
}

void check_friction(const teleop::robots::JointFriction& f) {
  const auto ok = [](const JointVector& v) { return v.size() == 0 || v.size() == kPlanarArmDof; };
  if (!ok(f.viscous) || !ok(f.coulomb))
    throw std::invalid_argument(std::string(kPlanarArmRk4Name) + ": friction coefficients must have size 0 or 2");
  if (f.coulomb.size() != 0 && !(f.coulomb_smoothing_velocity > 0.0))
    throw std::invalid_argument(std::string(kPlanarArmRk4Name) + ": coulomb_smoothing_velocity must be > 0 rad/s");
}

}  // namespace

PlanarArmRk4Device::PlanarArmRk4Device(const teleop::robots::RobotModel& model,
                                       const teleop::robots::JointFriction& friction, bool end_stops)
    : model_(model),
      friction_(friction),
      end_stops_(end_stops),
      state_{JointVector::Zero(kPlanarArmDof), JointVector::Zero(kPlanarArmDof)} {
  check_model(model_);
  check_friction(friction_);
  state_.q = state_.q.cwiseMax(model_.limits().q_min).cwiseMin(model_.limits().q_max);
}

void PlanarArmRk4Device::set_state(const JointVector& q, const JointVector& dq) {
  if (q.size() != kPlanarArmDof || dq.size() != kPlanarArmDof || !q.allFinite() || !dq.allFinite())
    throw std::invalid_argument(std::string(kPlanarArmRk4Name) + "::set_state: q and dq must be 2 finite numbers each");
  state_.q = q;
  state_.dq = dq;
}

DeviceFault PlanarArmRk4Device::step(const JointVector& tau, double dt_s, int substeps) {
  // The messages are built only when thrown: the normal path does not allocate.
  if (tau.size() != kPlanarArmDof || !tau.allFinite())
    throw std::invalid_argument(std::string(kPlanarArmRk4Name) + "::step: tau must be 2 finite numbers");
  if (!(dt_s > 0.0) || substeps < 1)
    throw std::invalid_argument(std::string(kPlanarArmRk4Name) + "::step: need dt_s > 0 and substeps >= 1");
  const auto acceleration = [this, &tau](const JointVector& q, const JointVector& dq) {
    return model_.forward_dynamics(q, dq, tau - friction_.torque(dq));
  };
  const double h = dt_s / substeps;
  for (int i = 0; i < substeps; ++i) {
    state_ = teleop::robots::rk4_step(state_, h, acceleration);
    if (end_stops_) apply_end_stops();
  }
  time_s_ += dt_s;
  return DeviceFault::none;
}

void PlanarArmRk4Device::apply_end_stops() {
  const auto& lim = model_.limits();
  for (int i = 0; i < kPlanarArmDof; ++i) {
    // A perfectly inelastic stop: back onto the face, the velocity into the stop removed.
    if (state_.q(i) < lim.q_min(i)) {
      state_.q(i) = lim.q_min(i);
      state_.dq(i) = std::max(state_.dq(i), 0.0);
      ++end_stop_hits_;
    } else if (state_.q(i) > lim.q_max(i)) {
      state_.q(i) = lim.q_max(i);
      state_.dq(i) = std::min(state_.dq(i), 0.0);
      ++end_stop_hits_;
    }
  }
}

teleop::robots::SimulatedDeviceEntry planar_arm_rk4_entry() {
  return {.name = std::string(kPlanarArmRk4Name),
          .summary = "the planar arm: RK4 on its rigid-body dynamics with joint friction, inelastic end stops at its "
                     "joint box (examples/lab_plugin)",
          .make = [](const teleop::robots::RobotModel& model, const teleop::robots::JointFriction& friction,
                     const teleop::robots::SimulatedDeviceOptions&) -> std::unique_ptr<teleop::robots::SimulatedDevice> {
            return std::make_unique<PlanarArmRk4Device>(model, friction);
          }};
}

}  // namespace lab
