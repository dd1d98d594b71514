// The plugin's entry (common/plugin/plugin.hpp): the one exported function the framework's loader
// looks up in liblab_plugin.so when a scenario names it under `plugins:`. It registers the lab's
// components in the framework's registries exactly as the built-ins register, the plugin's origin
// naming them in every refusal (a name already taken names both origins).
#include "plugin/plugin.hpp"

#include "control/laws/law_registry.hpp"
#include "filtered_pd.hpp"
#include "planar_arm.hpp"
#include "planar_arm_rk4.hpp"
#include "robots/model_registry.hpp"

namespace {

// The device first: the model's entry names it (a plant looks it up when it builds the device).
void register_lab(const teleop::plugin::Origin& origin) {
  teleop::robots::simulated_device_registry().add(lab::planar_arm_rk4_entry(), origin.name);
  teleop::robots::robot_model_registry().add(lab::planar_arm_entry(), origin.name);
  teleop::control::law_registry().add(lab::filtered_pd_entry(), origin.name);
}

}  // namespace

TELEOP_PLUGIN("lab_plugin", register_lab)
