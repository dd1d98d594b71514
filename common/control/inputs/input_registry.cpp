#include "control/inputs/input_registry.hpp"

#include <system_error>

#include "config/fields.hpp"

namespace teleop::control {

namespace inputs {
// One registration function per input file, in documentation order.
void register_task_inputs(core::Registry<TaskInputEntry>& registry);
void register_joint_inputs(core::Registry<JointInputEntry>& registry);
void register_tip_path_inputs(core::Registry<JointInputEntry>& registry);
}  // namespace inputs

core::Registry<TaskInputEntry>& task_input_registry() {
  static core::Registry<TaskInputEntry> registry("task-space station input");
  static const bool built_in = (inputs::register_task_inputs(registry), true);
  (void)built_in;
  return registry;
}

core::Registry<JointInputEntry>& joint_input_registry() {
  static core::Registry<JointInputEntry> registry("joint-space station input");
  static const bool built_in = (inputs::register_joint_inputs(registry), inputs::register_tip_path_inputs(registry), true);
  (void)built_in;
  return registry;
}

std::unique_ptr<ReferenceGenerator> build_task_input(const config::InputConfig& input) {
  const auto* entry = task_input_registry().find(input.type);
  if (entry == nullptr || !input.settings)  // the loader checked the name and parsed the section
    throw std::logic_error("task-space station input '" + input.type + "' is not registered or was not read");
  return entry->build(*input.settings);
}

std::unique_ptr<JointReferenceGenerator> build_joint_input(const config::InputConfig& input,
                                                           const robots::RobotModel& model) {
  const auto* entry = joint_input_registry().find(input.type);
  if (entry == nullptr || !input.settings)
    throw std::logic_error("joint-space station input '" + input.type + "' is not registered or was not read");
  return entry->build(*input.settings, model);
}

std::filesystem::path input_file(config::Fields& f, const std::string& key, const InputSectionContext& ctx) {
  std::filesystem::path file = f.string(key);
  if (file.is_relative()) file = ctx.scenario_dir / file;
  std::error_code ec;  // is_regular_file() without it throws on a name too long for the file system
  config::require(std::filesystem::is_regular_file(file, ec), f, key, "file does not exist (or is no regular file)",
                  file.string());
  const auto bytes = std::filesystem::file_size(file, ec);
  config::require(!ec && bytes <= config::kMaxReferenceCsvBytes, f, key,
                  "is larger than " + std::to_string(config::kMaxReferenceCsvBytes) + " bytes (the station reads it whole)",
                  ec ? file.string() : std::to_string(bytes) + " bytes");
  ctx.files.push_back(file);
  return file;
}

}  // namespace teleop::control
