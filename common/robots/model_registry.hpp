#pragma once
/// Robot models and the devices that simulate them, as two registries of the framework's extension
/// mechanism (core/registry.hpp; docs/extending.md). A scenario's `robots.<r>.model` names a
/// RobotModelEntry; a plant simulates that robot with the SimulatedDeviceEntry its model entry names
/// (make_simulated_device). The built-in models (phantom_premium, phantom_omni, spm4b, three_rrr,
/// delta4) and devices (serial_rigid_body, spm4b_closed_chain, three_rrr_kinematic,
/// delta4_kinematic) register exactly as a lab's would: one registration function per model or
/// device file, declared in model_registry.cpp.
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "core/registry.hpp"
#include "robots/friction.hpp"
#include "robots/robot_model.hpp"

namespace teleop::robots {

class SimulatedDevice;
struct SimulatedDeviceOptions;

/// A robot model a scenario can name.
struct RobotModelEntry {
  std::string name;     ///< the scenario's `model:` value, e.g. "phantom_omni"; RobotModel::name() of what make builds
  std::string summary;  ///< one line: what it models and where its parameters come from
  /// Builds the model with its nominal parameters. The model's name() must be `name`.
  std::function<std::unique_ptr<RobotModel>()> make;
  /// The SimulatedDeviceEntry a plant simulates this model with.
  std::string device = "serial_rigid_body";
  /// The joint friction a plant simulates when the scenario gives none (robots.<r>.friction), and the
  /// predictor's `friction: nominal`; empty: a frictionless mechanism.
  std::function<JointFriction()> nominal_friction = {};
};

/// A kind of plant physics: how a device driven by joint torques (or, for a kinematic device, joint
/// rates) is simulated.
struct SimulatedDeviceEntry {
  std::string name;     ///< e.g. "serial_rigid_body"
  std::string summary;  ///< one line: integrator, constraints, faults
  /// The device for `model` (which outlives it) with `friction` and `options`. Throws
  /// std::invalid_argument when it cannot simulate `model` or the friction's sizes are wrong.
  /// make_simulated_device() has checked `options` against offers_constraint_projection. Its step()
  /// must not allocate.
  std::function<std::unique_ptr<SimulatedDevice>(const RobotModel& model, const JointFriction& friction,
                                                 const SimulatedDeviceOptions& options)>
      make;
  /// The device honours SimulatedDeviceOptions::constraint_projection (projection onto the
  /// constraint manifold after each substep is a choice). False for a device without constraints,
  /// and for one that always projects (spm4b_closed_chain).
  bool offers_constraint_projection = false;
  /// The device's step() takes joint rates [rad/s], not torques: a velocity-driven (kinematic)
  /// device. Its model's limits().tau_max are then rate limits [rad/s].
  bool commanded_by_joint_rates = false;
  /// Why the device cannot simulate a model whose masses are scaled (robots.<r>.mass_scale, a
  /// robots::ScaledMassModel around the model), or empty when it can: the loader refuses mass_scale
  /// != 1 for a robot simulated by it, giving this reason.
  std::string refuses_mass_scale = {};
  /// Why the device cannot apply a tip force (SimulatedDevice::set_tip_load; a plant's
  /// `environment`, a station's `operator`), or empty when it can: the loader refuses such a section
  /// for a robot simulated by it, giving this reason.
  std::string refuses_tip_load = {};
};

/// The simulated device a plant runs model `model_name` on (its RobotModelEntry::device), or nullptr
/// for a model, or a device, that is not registered.
const SimulatedDeviceEntry* device_entry_of(std::string_view model_name);

/// Every robot model, the built-ins first (registered on first use).
core::Registry<RobotModelEntry>& robot_model_registry();
/// Every simulated device, the built-ins first (registered on first use).
core::Registry<SimulatedDeviceEntry>& simulated_device_registry();

// The built-in registrations, one per model or device file.
namespace phantom_premium {
RobotModelEntry model_entry();
}
namespace phantom_omni {
RobotModelEntry model_entry();
}
namespace spm4b {
RobotModelEntry model_entry();
SimulatedDeviceEntry device_entry();
}  // namespace spm4b
SimulatedDeviceEntry serial_rigid_body_entry();
/// Seed 003's mechanisms driven through their virtual chain (robots/virtual_chain_models.hpp,
/// robots/virtual_chain_devices.hpp).
namespace virtual_chain {
RobotModelEntry three_rrr_model_entry();
RobotModelEntry delta4_model_entry();
SimulatedDeviceEntry three_rrr_device_entry();
SimulatedDeviceEntry delta4_device_entry();
}  // namespace virtual_chain

}  // namespace teleop::robots
