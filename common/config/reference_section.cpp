// The `reference` section of a station: its input, read through the input registries
// (control/inputs/input_registry.hpp) by `space` and `type`.
#include <filesystem>
#include <string>
#include <vector>

#include "config/fields.hpp"
#include "config/sections.hpp"
#include "control/inputs/input_registry.hpp"

namespace teleop::config {

namespace {

/// Reads `type` among `registry`'s names (refused as an unknown `what`) and the chosen entry's own keys.
template <class Entry>
InputConfig parse_input(Fields& f, const core::Registry<Entry>& registry, const std::string& what,
                        const control::InputSectionContext& ctx) {
  InputConfig input;
  const auto names = registry.names();
  input.type = names[choice(f, "type", names, what)];
  input.settings = registry.find(input.type)->parse(f, ctx);
  f.finish();
  return input;
}

}  // namespace

InputConfig parse_reference(Fields f, bool joint_space, const RobotConfig& robot, int dof,
                            const std::filesystem::path& scenario_dir) {
  std::vector<std::filesystem::path> files;  // what the entry's parse() reads, through input_file()
  control::InputSectionContext ctx{robot, dof, scenario_dir, files};
  auto input = joint_space ? parse_input(f, control::joint_input_registry(), "joint reference type", ctx)
                           : parse_input(f, control::task_input_registry(), "reference type", ctx);
  input.files = std::move(files);
  return input;
}

}  // namespace teleop::config
