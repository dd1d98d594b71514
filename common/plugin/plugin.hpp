#pragma once
/// What a plugin is (docs/extending.md, "Plugins"): a shared library a scenario names under
/// `plugins:`, loaded by the launcher, the host agents and every service before they read the
/// sections that use it. It exports one C function, `teleop_plugin_v1`, returning a PluginEntryV1:
/// who it is, the framework version and message types it was built against, and the function that
/// registers its components in the framework's registries (control::law_registry(),
/// robots::robot_model_registry(), robots::simulated_device_registry(), ...), exactly as the
/// built-in components register. Write it with TELEOP_PLUGIN:
///
///     void register_lab(const teleop::plugin::Origin& origin) {
///       teleop::control::law_registry().add(filtered_pd_entry(), origin.name);
///     }
///     TELEOP_PLUGIN("lab_plugin", register_lab)
///
/// The loader (plugin/loader.hpp) refuses a plugin whose entry is missing, whose ABI, version
/// (major.minor) or IDL hash differ from the framework's, or whose registration throws (a name
/// already taken is refused by the registry naming both origins).
#include <cstdint>
#include <string>

#include "teleop_version.hpp"

namespace teleop::plugin {

/// The entry's layout version: PluginEntryV1's fields, in this order. A new layout gets a new
/// entry function (teleop_plugin_v2), so an old plugin is still recognised and refused by name.
inline constexpr std::uint32_t kAbi = 1;

/// Who registers: handed to the plugin's registration function, passed on to Registry::add as the
/// entries' origin so that a duplicate name names both plugins.
struct Origin {
  std::string name;  ///< "plugin '<name>' (<file>)"
  std::string file;  ///< the shared library's path as loaded
};

/// What teleop_plugin_v1() returns: static storage in the plugin (the plugin is never unloaded).
struct PluginEntryV1 {
  std::uint32_t abi;              ///< kAbi of the headers it was compiled with
  const char* name;               ///< the plugin's name, e.g. "lab_plugin"
  const char* framework_version;  ///< teleop::kVersion it was built against, "major.minor.patch"
  const char* idl_sha256;         ///< teleop::kIdlSha256 of the message types it was built against
  /// Registers the plugin's components; may throw (the load is then refused with its message).
  void (*register_components)(const Origin& origin);
};

/// The entry function's name (its C symbol).
inline constexpr const char* kEntrySymbol = "teleop_plugin_v1";

}  // namespace teleop::plugin

/// Defines the plugin's entry function: `name` a string literal, `register_fn` a
/// `void(const teleop::plugin::Origin&)`.
#define TELEOP_PLUGIN(name, register_fn)                                                              \
  extern "C" __attribute__((visibility("default"))) const ::teleop::plugin::PluginEntryV1*           \
  teleop_plugin_v1() {                                                                              \
    static const ::teleop::plugin::PluginEntryV1 entry{::teleop::plugin::kAbi, name,                 \
                                                       ::teleop::kVersion.data(),                  \
                                                       ::teleop::kIdlSha256.data(), register_fn};  \
    return &entry;                                                                                  \
  }
