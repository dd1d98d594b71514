#include "control/law_registry.hpp"

namespace teleop::control {

namespace laws {
// One registration per law file (control/laws/*.cpp).
LawEntry pd_gravity_literal_law();
LawEntry pd_gravity_tracking_law();
LawEntry state_feedback_integral_law();
LawEntry computed_torque_law();
LawEntry linearized_integral_law();
}  // namespace laws

const std::vector<LawEntry>& law_registry() {
  static const std::vector<LawEntry> registry = {
      laws::pd_gravity_literal_law(), laws::pd_gravity_tracking_law(), laws::state_feedback_integral_law(),
      laws::computed_torque_law(), laws::linearized_integral_law(),
  };
  return registry;
}

const LawEntry* find_law(std::string_view name) {
  for (const auto& entry : law_registry())
    if (entry.name == name) return &entry;
  return nullptr;
}

}  // namespace teleop::control
