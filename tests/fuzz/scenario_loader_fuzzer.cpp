// libFuzzer harness of the scenario loader (issue 12, item 6): any text, as the content of a
// scenario file, is loaded or refused with a ScenarioError; nothing else may come out of
// config::load_scenario_text (another exception, a crash, a sanitizer report, a hang or an
// allocation beyond libFuzzer's -rss_limit_mb all fail the run). deploy/fuzz builds and runs it.
#include <cstddef>
#include <cstdint>
#include <string>

#include "config/scenario.hpp"

namespace {
/// Where the input "is": the folder of the shipped example scenarios, so that a reference CSV named
/// relative to the scenario (figure_eight.csv) resolves as it does for the seeds.
const std::string kVirtualFile = std::string(TELEOP_SOURCE_DIR) + "/deploy/scenarios/examples/fuzz_input.yaml";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)teleop::config::load_scenario_text(text, kVirtualFile, std::nullopt, teleop::config::PluginPolicy::refuse);
  } catch (const teleop::config::ScenarioError&) {
    // A refusal is the expected outcome of almost every input.
  }
  return 0;
}
