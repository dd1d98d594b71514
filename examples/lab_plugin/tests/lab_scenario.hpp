#pragma once
// What the tests of the law and of the plugin share: the components registered once through the
// plugin's own entry (as the framework's loader calls it), and lab_arm.yaml as the stock loader
// reads it, without its `plugins:` line: the tests link the components themselves, and loading
// liblab_plugin.so as well would register every name a second time (refused). The run of the real
// file through the stock services is the framework's install.Package test.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "config/scenario.hpp"
#include "plugin/plugin.hpp"

/// The plugin's entry, defined by TELEOP_PLUGIN in plugin.cpp (linked into the tests as well).
extern "C" const teleop::plugin::PluginEntryV1* teleop_plugin_v1();

namespace lab::test {

/// The origin the tests register the components under.
inline const teleop::plugin::Origin kOrigin{"plugin 'lab_plugin' (linked into lab_plugin_tests)", "lab_plugin_tests"};

/// Registers the plugin's components once per process, before any scenario is read.
inline void register_lab_once() {
  static const bool registered = (teleop_plugin_v1()->register_components(kOrigin), true);
  (void)registered;
}

/// The configured scenario's text (LAB_ARM_YAML: the example's build folder).
inline std::string lab_arm_file_text() {
  std::ifstream in(LAB_ARM_YAML);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// lab_arm.yaml without its `plugins:` line.
inline std::string lab_arm_text() {
  std::string text = lab_arm_file_text();
  const auto at = text.find("\nplugins:");
  if (at == std::string::npos) {
    ADD_FAILURE() << LAB_ARM_YAML << " has no plugins: line";
    return text;
  }
  return text.erase(at + 1, text.find('\n', at + 1) - at);
}

/// `text` with the one occurrence of `from` replaced by `to` (a missing or repeated `from` fails the test).
inline std::string edited(const std::string& from, const std::string& to, std::string text = lab_arm_text()) {
  const auto at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos) {
    ADD_FAILURE() << "test setup: '" << from << "' must occur exactly once in the scenario";
    return text;
  }
  return text.replace(at, from.size(), to);
}

/// `text` read by the stock loader, as if it were the file LAB_ARM_YAML.
inline teleop::config::Scenario load(const std::string& text) {
  register_lab_once();
  return teleop::config::load_scenario_text(text, LAB_ARM_YAML);
}

/// The ScenarioError's message of loading `text`, or "" (and a failure) if it loads.
inline std::string load_error(const std::string& text) {
  try {
    (void)load(text);
  } catch (const teleop::config::ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "the scenario was accepted";
  return "";
}

}  // namespace lab::test
