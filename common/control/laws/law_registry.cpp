#include "control/laws/law_registry.hpp"

namespace teleop::control {

namespace laws {
// One registration function per law file (control/laws/*.cpp), in documentation order.
void register_pd_gravity_laws(core::Registry<LawEntry>& registry);
void register_state_feedback_integral_law(core::Registry<LawEntry>& registry);
void register_computed_torque_law(core::Registry<LawEntry>& registry);
void register_linearized_integral_law(core::Registry<LawEntry>& registry);
void register_sliding_mode_law(core::Registry<LawEntry>& registry);
void register_kinematic_coupling_law(core::Registry<LawEntry>& registry);
}  // namespace laws

core::Registry<LawEntry>& law_registry() {
  static core::Registry<LawEntry> registry("control law");
  // The built-ins go in on first use, the way a lab's registration function adds its own.
  static const bool built_in = [] {
    laws::register_pd_gravity_laws(registry);
    laws::register_state_feedback_integral_law(registry);
    laws::register_computed_torque_law(registry);
    laws::register_linearized_integral_law(registry);
    laws::register_sliding_mode_law(registry);
    laws::register_kinematic_coupling_law(registry);
    return true;
  }();
  (void)built_in;
  return registry;
}

std::unique_ptr<ControlLaw> build_law(const config::ControlLawConfig& law, const robots::RobotModel& model,
                                      double sample_time_s, std::string where) {
  const LawEntry* entry = law_registry().find(law.name);
  if (entry == nullptr || !law.settings)  // the loader checked the name and parsed the section
    throw std::logic_error(where + ": control law '" + law.name + "' is not registered or was not read");
  return entry->build({model, *law.settings, sample_time_s, std::move(where)});
}

std::vector<runfolder::LawColumns> law_columns() {
  std::vector<runfolder::LawColumns> all;
  for (const auto* entry : law_registry().entries())
    if (!entry->columns.empty()) all.push_back({entry->name, entry->columns});
  return all;
}

std::span<const runfolder::ColumnSpec> law_columns(std::string_view law) {
  const LawEntry* entry = law_registry().find(law);
  return entry != nullptr ? entry->columns : std::span<const runfolder::ColumnSpec>{};
}

}  // namespace teleop::control
