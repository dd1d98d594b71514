#include "robots/model_registry.hpp"

#include <algorithm>
#include <stdexcept>

#include "robots/simulated_device.hpp"

namespace teleop::robots {

core::Registry<RobotModelEntry>& robot_model_registry() {
  static core::Registry<RobotModelEntry> registry("robot model");
  static const bool built_ins = [] {
    registry.add(phantom_premium::model_entry());
    registry.add(phantom_omni::model_entry());
    registry.add(spm4b::model_entry());
    registry.add(virtual_chain::three_rrr_model_entry());
    registry.add(virtual_chain::delta4_model_entry());
    return true;
  }();
  (void)built_ins;
  return registry;
}

core::Registry<SimulatedDeviceEntry>& simulated_device_registry() {
  static core::Registry<SimulatedDeviceEntry> registry("simulated device");
  static const bool built_ins = [] {
    registry.add(serial_rigid_body_entry());
    registry.add(spm4b::device_entry());
    registry.add(virtual_chain::three_rrr_device_entry());
    registry.add(virtual_chain::delta4_device_entry());
    return true;
  }();
  (void)built_ins;
  return registry;
}

const SimulatedDeviceEntry* device_entry_of(std::string_view model_name) {
  const auto* model = robot_model_registry().find(model_name);
  return model != nullptr ? simulated_device_registry().find(model->device) : nullptr;
}

std::vector<std::string> known_robot_models() {
  auto names = robot_model_registry().names();
  std::sort(names.begin(), names.end());
  return names;
}

std::unique_ptr<RobotModel> make_robot_model(std::string_view name) {
  const auto* entry = robot_model_registry().find(name);
  if (entry == nullptr) {
    std::string known;
    for (const auto& k : known_robot_models()) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument("unknown robot model '" + std::string(name) + "' (known: " + known + ")");
  }
  auto model = entry->make();
  if (model == nullptr || model->name() != name)
    throw std::logic_error("robot model '" + std::string(name) + "' (" + robot_model_registry().origin(name) +
                           "): its make() must build a model named '" + std::string(name) + "'");
  return model;
}

std::unique_ptr<SimulatedDevice> make_simulated_device(const RobotModel& model, const JointFriction& friction,
                                                       const SimulatedDeviceOptions& options) {
  const auto* entry = robot_model_registry().find(model.name());
  if (entry == nullptr)
    throw std::invalid_argument("make_simulated_device: robot model '" + std::string(model.name()) +
                                "' is not registered (robots/model_registry.hpp)");
  const auto* device = simulated_device_registry().find(entry->device);
  if (device == nullptr)
    throw std::invalid_argument("robot model '" + entry->name + "' (" + robot_model_registry().origin(entry->name) +
                                ") names simulated device '" + entry->device + "', which is not registered");
  if (options.constraint_projection && !device->offers_constraint_projection)
    throw std::invalid_argument("simulated device '" + device->name + "' (of robot model '" + entry->name +
                                "') offers no constraint projection option");
  return device->make(model, friction, options);
}

}  // namespace teleop::robots
