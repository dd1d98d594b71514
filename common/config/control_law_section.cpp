// The `control` section of stations and controllers: the law by its registry name, and the law's own
// keys read by its registry entry (control/laws/law_registry.hpp).
#include "config/fields.hpp"
#include "config/sections.hpp"
#include "control/laws/law_registry.hpp"
#include "robots/model_registry.hpp"

namespace teleop::config {

ControlLawConfig parse_law(Fields f, const RobotConfig& robot, int dof, double sample_time_s, bool station) {
  std::vector<std::string> names;  // the registry's order; a station runs the laws with runs_in_station only
  for (const auto* entry : control::law_registry().entries())
    if (!station || entry->runs_in_station) names.emplace_back(entry->name);
  ControlLawConfig law;
  law.name = names[choice(f, "law", names, station ? "control law of a station" : "control law")];
  // A law's output (torques or joint rates) must be what the robot's simulated device takes.
  const auto* device = robots::device_entry_of(robot.model);
  const bool device_takes_rates = device != nullptr && device->commanded_by_joint_rates;
  if (control::law_registry().find(law.name)->commands_joint_rates != device_takes_rates) {
    std::vector<std::string> fitting;
    for (const auto* entry : control::law_registry().entries())
      if (entry->commands_joint_rates == device_takes_rates && (!station || entry->runs_in_station))
        fitting.emplace_back(entry->name);
    f.fail(f.child_path("law"),
           std::string(device_takes_rates ? "commands torques, but the " + robot.model + " is driven by joint rates"
                                          : "commands joint rates, but the " + robot.model + " is driven by torques") +
               " (laws for it: " + (fitting.empty() ? std::string("none") : list(fitting)) + ")",
           law.name);
  }
  law.settings = control::law_registry().find(law.name)->parse(f, {robot, dof, sample_time_s});
  f.finish();
  return law;
}

}  // namespace teleop::config
