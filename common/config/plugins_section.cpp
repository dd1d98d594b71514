// The `plugins:` key: the shared libraries a scenario's components come from (docs/extending.md).
#include <string>
#include <vector>

#include "config/fields.hpp"
#include "config/sections.hpp"
#include "plugin/loader.hpp"

namespace teleop::config {

schema::Node plugins_node() {
  return {.key = "plugins", .type = schema::Type::strings, .default_note = "none",
          .meaning = "shared libraries whose components (laws, robots, devices, ...) the scenario uses, "
                     "loaded first: a relative path starts from the scenario's folder (docs/extending.md)",
          .path = "plugins"};
}

std::vector<PluginRef> load_plugins(const YAML::Node& root, const std::filesystem::path& scenario_file,
                                    PluginPolicy policy) {
  if (!root.IsMap()) return {};  // the loader's own reader says what is wrong with the file
  // Read before the schema tree is built, against a mapping that declares `plugins` alone; the
  // whole tree's reader consumes the key again and rejects the file's unknown keys.
  static const schema::Node top{.key = "", .type = schema::Type::mapping, .children = {plugins_node()}};
  const std::string file = scenario_file.string();  // Fields keeps a reference to it
  Fields f(root, "", file, top);
  const auto written = f.strings("plugins");
  if (!written.empty() && policy == PluginPolicy::refuse)
    f.fail("plugins", "are not loaded here (this reader loads no library)", written.front());
  std::vector<PluginRef> plugins;
  for (std::size_t i = 0; i < written.size(); ++i) {
    const std::string field = "plugins[" + std::to_string(i) + "]";
    if (written[i].empty()) f.fail(field, "must name a shared library", written[i]);
    std::filesystem::path library = written[i];
    if (library.is_relative()) library = std::filesystem::absolute(scenario_file).parent_path() / library;
    try {
      const auto& loaded = plugin::load_plugin(library.lexically_normal());
      plugins.push_back({written[i], loaded.file, loaded.name});
    } catch (const plugin::PluginError& e) {
      f.fail(field, e.what(), written[i]);
    }
  }
  return plugins;
}

}  // namespace teleop::config
