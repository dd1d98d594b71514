#include "analysis/analyser.hpp"

#include <stdexcept>

#include "analysis/builtin_analysers.hpp"

namespace teleop::analysis {

bool declares(const AnalyserEntry& entry, std::string_view key) {
  for (const auto& k : entry.keys)
    if (k.path == key) return true;
  return false;
}

const AnalyserEntry& add_analyser(core::Registry<AnalyserEntry>& registry, AnalyserEntry entry, std::string origin) {
  const std::string what = registry.kind() + " '" + entry.name + "' of " + origin;
  if (!entry.analyse || !entry.write || !entry.print)
    throw std::invalid_argument(what + ": analyse, write and print must all be given");
  bool owns_a_key = false;
  for (const auto& k : entry.keys) {
    if (k.path.find('.') != std::string_view::npos) continue;  // a field of one of its keys
    owns_a_key = true;
    for (const AnalyserEntry* other : registry.entries())
      if (declares(*other, k.path))
        throw core::RegistryError(what + ": summary.json key '" + std::string(k.path) + "' is already written by " +
                                  registry.kind() + " '" + other->name + "' of " + registry.origin(other->name));
  }
  if (!owns_a_key) throw core::RegistryError(what + ": declares no summary.json key of its own (a path without '.')");
  return registry.add(std::move(entry), std::move(origin));
}

std::vector<runfolder::SummaryKeySpec> builtin_keys(std::string_view name) {
  const auto keys = runfolder::summary_keys(name);
  return {keys.begin(), keys.end()};
}

void add_builtin_analysers(core::Registry<AnalyserEntry>& registry) {
  for (auto make : {run_analyser, tracking_analyser, delay_analyser, tick_latency_analyser, log_extents_analyser,
                    step_response_analyser, loops_analyser, samples_analyser, foreign_writers_analyser,
                    host_load_analyser, bilateral_analyser, mechanism_analyser, errors_analyser})
    add_analyser(registry, make());
}

core::Registry<AnalyserEntry>& analyser_registry() {
  static core::Registry<AnalyserEntry> registry("analyser");
  static const bool with_builtins = (add_builtin_analysers(registry), true);  // once, on first use
  (void)with_builtins;
  return registry;
}

}  // namespace teleop::analysis
