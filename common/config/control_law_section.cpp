// The `control` section of stations and controllers: the law by its registry name, and the law's own
// keys read by its registry entry (control/laws/law_registry.hpp).
#include "config/fields.hpp"
#include "config/sections.hpp"
#include "control/laws/law_registry.hpp"

namespace teleop::config {

ControlLawConfig parse_law(Fields f, const RobotConfig& robot, int dof, double sample_time_s, bool station) {
  std::vector<std::string> names;  // the registry's order; a station runs the laws with runs_in_station only
  for (const auto* entry : control::law_registry().entries())
    if (!station || entry->runs_in_station) names.emplace_back(entry->name);
  ControlLawConfig law;
  law.name = names[choice(f, "law", names, station ? "control law of a station" : "control law")];
  law.settings = control::law_registry().find(law.name)->parse(f, {robot, dof, sample_time_s});
  f.finish();
  return law;
}

}  // namespace teleop::config
