#include "plugin/loader.hpp"

#include <dlfcn.h>

#include <deque>
#include <mutex>
#include <string_view>

#include "plugin/plugin.hpp"

namespace teleop::plugin {
namespace {

std::mutex& loader_mutex() {
  static std::mutex m;
  return m;
}

/// Stable addresses: load_plugin returns references into it.
std::deque<LoadedPlugin>& registry() {
  static std::deque<LoadedPlugin> plugins;
  return plugins;
}

/// "major.minor" of "major.minor.patch".
std::string_view major_minor(std::string_view version) {
  const auto first = version.find('.');
  if (first == std::string_view::npos) return version;
  const auto second = version.find('.', first + 1);
  return version.substr(0, second);
}

/// A C string from a plugin's entry, "" for null.
std::string text(const char* s) { return s == nullptr ? std::string() : std::string(s); }

/// Checks what the entry says it was built against; throws naming `where`.
void check_entry(const PluginEntryV1& e, const std::string& where) {
  if (e.abi != kAbi)
    throw PluginError(where + ": its entry has layout " + std::to_string(e.abi) + ", this framework reads " +
                      std::to_string(kAbi) + ": rebuild it against this framework");
  const std::string version = text(e.framework_version);
  if (major_minor(version) != major_minor(kVersion))
    throw PluginError(where + ": built against teleop " + version + ", this is teleop " + std::string(kVersion) +
                      " (major.minor must match): rebuild it against this framework");
  if (text(e.idl_sha256) != kIdlSha256)
    throw PluginError(where + ": built from other message types (idl/teleop.idl " + text(e.idl_sha256) +
                      ", this framework's " + std::string(kIdlSha256) + "): rebuild it against this framework");
  if (e.register_components == nullptr) throw PluginError(where + ": its entry has no registration function");
}

}  // namespace

const LoadedPlugin& load_plugin(const std::filesystem::path& file) {
  std::lock_guard lock(loader_mutex());
  const std::string shown = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw PluginError(shown + ": plugin file does not exist (or is not a file)");
  const auto canonical = std::filesystem::canonical(file, ec);
  if (ec) throw PluginError(shown + ": cannot resolve the plugin's path: " + ec.message());
  for (const auto& p : registry())
    if (p.file == canonical) return p;

  // RTLD_NOW: an undefined symbol refuses the plugin here, not at its first call on a tick.
  // RTLD_LOCAL: its own symbols stay its own; the framework's come from the shared libraries the
  // process already has (same sonames), so its registrations reach the registries the services read.
  void* handle = dlopen(canonical.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) throw PluginError(shown + ": cannot load the plugin: " + text(dlerror()));
  using EntryFunction = const PluginEntryV1* (*)();
  dlerror();
  auto* entry_function = reinterpret_cast<EntryFunction>(dlsym(handle, kEntrySymbol));
  if (entry_function == nullptr)
    throw PluginError(shown + ": is not a teleop plugin: it exports no " + std::string(kEntrySymbol) +
                      " (define it with TELEOP_PLUGIN, plugin/plugin.hpp)");
  const PluginEntryV1* entry = entry_function();
  if (entry == nullptr) throw PluginError(shown + ": its " + std::string(kEntrySymbol) + "() returned no entry");
  const std::string name = text(entry->name);
  const std::string where = shown + ": plugin '" + name + "'";
  if (name.empty()) throw PluginError(shown + ": its entry has no name");
  check_entry(*entry, where);
  for (const auto& p : registry())
    if (p.name == name)
      throw PluginError(where + ": a plugin of that name is already loaded from " + p.file.string());

  const Origin origin{"plugin '" + name + "' (" + canonical.string() + ")", canonical.string()};
  try {
    entry->register_components(origin);
  } catch (const std::exception& e) {
    throw PluginError(where + ": its registration failed: " + e.what());
  } catch (...) {
    throw PluginError(where + ": its registration failed with an exception that is not a std::exception");
  }
  return registry().emplace_back(LoadedPlugin{name, canonical, text(entry->framework_version)});
}

std::vector<LoadedPlugin> loaded_plugins() {
  std::lock_guard lock(loader_mutex());
  return {registry().begin(), registry().end()};
}

}  // namespace teleop::plugin
