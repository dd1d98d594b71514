#pragma once
/// Loads plugins (plugin/plugin.hpp): dlopen, the entry function, the version and message-type
/// checks, then the plugin's registrations. Below the scenario loader (teleop_config reads a
/// scenario's `plugins:` through load_plugin before any section), above the registries it fills.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace teleop::plugin {

/// A plugin refused at load. what(): "<file>: plugin '<name>': <why>" (the name once it is known).
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A plugin this process has loaded.
struct LoadedPlugin {
  std::string name;            ///< PluginEntryV1::name
  std::filesystem::path file;  ///< canonical path of the shared library
  std::string version;         ///< the framework version it was built against
};

/// Loads the plugin at `file` (an existing shared library; relative paths are the caller's to
/// resolve) and runs its registrations, once per process: a file already loaded (same canonical
/// path) is not loaded again and its LoadedPlugin is returned. Thread-safe.
/// @throws PluginError naming the file (and the plugin once its entry is read) when the file is
///         missing or not a loadable shared library (an undefined symbol included: RTLD_NOW), has no
///         `teleop_plugin_v1`, was built for another entry layout, framework major.minor or IDL
///         (kIdlSha256), its name is taken by another loaded plugin, or its registration throws
///         (a component name already taken included). A refused plugin stays mapped but is not
///         recorded; what it registered before throwing stays registered (the process is expected
///         to stop: nothing has started).
const LoadedPlugin& load_plugin(const std::filesystem::path& file);

/// Every plugin loaded so far, in load order.
std::vector<LoadedPlugin> loaded_plugins();

}  // namespace teleop::plugin
