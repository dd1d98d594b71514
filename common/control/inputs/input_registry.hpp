#pragma once
/// The registries of station inputs (docs/extending.md, "Station inputs"): the reference generators a
/// station runs, keyed by the scenario's `reference.type`. A task-space station (`reference.space:
/// task`, the default) runs a TaskInputEntry, whose generator gives the master device's tip target; a
/// joint-space station (`space: joint`) a JointInputEntry, whose generator gives the joint setpoint it
/// publishes. Each entry brings its keys of the `reference` section (the scenario schema: --schema,
/// --check and the docs drift test see them), their parser and the generator's builder. The
/// built-ins (task: circle, step, csv; joint: step, ramp, csv, lemniscate, line) register exactly as a lab's input does,
/// from their files (task_inputs.cpp, joint_inputs.cpp, tip_path_inputs.cpp); a plugin adds its own.
///
/// Floor: beside the laws (teleop_inputs above teleop_control and teleop_config_base, below the
/// loader, teleop_config, which reads every `reference` section through these registries).
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include "config/scenario.hpp"
#include "config/schema_node.hpp"
#include "control/joint_reference.hpp"
#include "control/reference.hpp"
#include "core/registry.hpp"

namespace teleop::config {
class Fields;
}

namespace teleop::control {

/// What an input's section is read against.
struct InputSectionContext {
  const config::RobotConfig& robot;          ///< the station's robot (joint inputs: the one it commands)
  int dof;                                   ///< its joint count
  std::filesystem::path scenario_dir;        ///< where relative file names start
  /// Files the input reads, resolved (input_file() adds them): sent to other hosts with the scenario.
  std::vector<std::filesystem::path>& files;
};

/// A task-space station input: the master device's tip reference p(t), v(t).
struct TaskInputEntry {
  std::string_view name;  ///< the scenario's `reference.type` (static storage: a literal)
  /// The keys of the input's `reference` section besides `space` and `type` (the schema adds the
  /// conditions `space: task` and `type: <name>`); parse() may read no other key of it.
  std::vector<config::schema::Node> (*schema)() = nullptr;
  /// Reads the section (`space` and `type` already read; the caller rejects unknown keys after it).
  std::function<std::shared_ptr<const config::InputSettings>(config::Fields&, const InputSectionContext&)> parse = {};
  /// The generator of those settings, at the station's start-up; its sample() must not allocate.
  /// Throws std::runtime_error (a file's bad row) naming what is wrong.
  std::function<std::unique_ptr<ReferenceGenerator>(const config::InputSettings&)> build = {};
};

/// A joint-space station input: the setpoint qd(t), dqd(t) of the commanded robot's joints.
struct JointInputEntry {
  std::string_view name;  ///< the scenario's `reference.type`
  std::vector<config::schema::Node> (*schema)() = nullptr;  ///< as TaskInputEntry's, with `space: joint`
  std::function<std::shared_ptr<const config::InputSettings>(config::Fields&, const InputSectionContext&)> parse = {};
  /// The generator for the joints of `model` (its size and limits); sample() must not allocate.
  std::function<std::unique_ptr<JointReferenceGenerator>(const config::InputSettings&, const robots::RobotModel& model)>
      build = {};
};

/// The task-space inputs: the built-ins (registered on first use), then a lab's.
core::Registry<TaskInputEntry>& task_input_registry();
/// The joint-space inputs: the built-ins (registered on first use), then a lab's.
core::Registry<JointInputEntry>& joint_input_registry();

/// The settings of `input` as the input's own type `S`; another input's settings are a programming
/// error (std::logic_error).
template <class S>
const S& settings_of(const config::InputConfig& input) {
  const auto* s = dynamic_cast<const S*>(input.settings.get());
  if (s == nullptr)
    throw std::logic_error("station input '" + input.type + "': its settings are not of type " + typeid(S).name());
  return *s;
}

/// The task-space generator a loaded `reference` section names.
std::unique_ptr<ReferenceGenerator> build_task_input(const config::InputConfig& input);
/// The joint-space generator a loaded `reference` section names, for the joints of `model`.
std::unique_ptr<JointReferenceGenerator> build_joint_input(const config::InputConfig& input,
                                                           const robots::RobotModel& model);

/// The file `key` of an input's section, resolved relative to the scenario's folder; it must exist
/// and be at most config::kMaxReferenceCsvBytes (the station reads it whole). Recorded in ctx.files.
std::filesystem::path input_file(config::Fields& f, const std::string& key, const InputSectionContext& ctx);

}  // namespace teleop::control
