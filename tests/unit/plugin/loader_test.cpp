// The plugin loader against real shared libraries (test_plugin.cpp): a good plugin's law reaches
// the registry, the schema and the scenario loader; each refusal names the file, the plugin and
// why; and teleop_launch (a real process) prints the plugin's schema and refuses a scenario naming a
// bad plugin before anything starts. Each test runs in its own process (gtest_discover_tests), so
// each starts with no plugin loaded.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "base_scenario.hpp"  // tests/unit/config
#include "config/schema.hpp"
#include "control/laws/law_registry.hpp"
#include "plugin/loader.hpp"
#include "process.hpp"  // tests/integration: run_command
#include "teleop_version.hpp"
#include "test_paths.hpp"

namespace teleop {
namespace {

namespace fs = std::filesystem;

fs::path plugin_file(const std::string& variant) {
  return test_paths::build_dir() / "lib" / "test_plugins" / (variant + ".so");
}

/// The message of the PluginError that loading `variant` throws ("" if it loads).
std::string refusal(const std::string& variant) {
  try {
    plugin::load_plugin(plugin_file(variant));
  } catch (const plugin::PluginError& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// The seed002_exp2 test scenario with the controller on the good plugin's law, naming `plugins`.
std::string scenario_with(const std::string& plugins) {
  return "plugins: " + plugins + "\n" +
         config::test_data::edited("      law: pd_gravity_tracking\n      kp: [1.5, 1.5, 1.5]\n      kd: [0.04, 0.04, 0.04]\n",
                                   "      law: plugin_spring\n      plugin_stiffness: 2.5\n");
}

/// `command`'s exit code and output (stdout and stderr).
itest::CommandResult run(const std::string& command) { return itest::run_command(command); }

std::string launch() { return (test_paths::bin_dir() / "teleop_launch").string(); }

TEST(PluginLoader, AGoodPluginsLawIsRegisteredWithItsOriginAndLoadedOnce) {
  ASSERT_EQ(control::law_registry().find("plugin_spring"), nullptr);
  const auto& loaded = plugin::load_plugin(plugin_file("good"));
  EXPECT_EQ(loaded.name, "test_plugin");
  EXPECT_EQ(loaded.file, fs::canonical(plugin_file("good")));
  ASSERT_NE(control::law_registry().find("plugin_spring"), nullptr);
  EXPECT_EQ(control::law_registry().origin("plugin_spring"),
            "plugin 'test_plugin' (" + fs::canonical(plugin_file("good")).string() + ")");
  EXPECT_EQ(&plugin::load_plugin(plugin_file("good")), &loaded) << "loaded twice";
  EXPECT_EQ(plugin::loaded_plugins().size(), 1u);
}

TEST(PluginLoader, EachRefusalNamesTheFileThePluginAndWhy) {
  const auto missing = refusal("no_such");
  EXPECT_TRUE(has(missing, "no_such.so: plugin file does not exist")) << missing;
  const auto version = refusal("other_version");
  EXPECT_TRUE(has(version, "other_version.so: plugin 'other_version_plugin': built against teleop 0.99.0, this is "
                           "teleop " + std::string(kVersion))) << version;
  const auto idl = refusal("other_idl");
  EXPECT_TRUE(has(idl, "other_idl.so: plugin 'other_idl_plugin': built from other message types (idl/teleop.idl "
                       "0123456789abcdef, this framework's " + std::string(kIdlSha256))) << idl;
  const auto no_entry = refusal("no_entry");
  EXPECT_TRUE(has(no_entry, "no_entry.so: is not a teleop plugin: it exports no teleop_plugin_v1")) << no_entry;
  const auto throws = refusal("throws");
  EXPECT_TRUE(has(throws, "throws.so: plugin 'throws_plugin': its registration failed: the lab's calibration file "
                          "is missing")) << throws;
  const auto taken = refusal("taken_law");
  EXPECT_TRUE(has(taken, "taken_law.so: plugin 'taken_law_plugin': its registration failed: control law "
                         "'pd_gravity_tracking' of plugin 'taken_law_plugin' (")) << taken;
  EXPECT_TRUE(has(taken, "the name is already registered by built-in")) << taken;
  const auto undefined = refusal("undefined_symbol");
  EXPECT_TRUE(has(undefined, "undefined_symbol.so: cannot load the plugin: ")) << undefined;
  EXPECT_TRUE(has(undefined, "undefined symbol")) << undefined;
  // None of them is recorded as loaded; the good one loads after them all, and a second file under its name is refused.
  EXPECT_TRUE(plugin::loaded_plugins().empty());
  plugin::load_plugin(plugin_file("good"));
  const auto same = refusal("same_name");
  EXPECT_TRUE(has(same, "same_name.so: plugin 'test_plugin': a plugin of that name is already loaded from " +
                            fs::canonical(plugin_file("good")).string())) << same;
}

TEST(PluginLoader, TheSchemaBuiltBeforeALoadGainsThePluginsSection) {
  const auto has_key = [] {
    const auto* services = config::schema::child(config::schema::scenario(), "services");
    for (const auto& c : services->children.front().children)
      if (c.key == "control")
        for (const auto& k : c.children)
          if (k.key == "plugin_stiffness") return true;
    return false;
  };
  const auto& before = config::schema::scenario();
  EXPECT_FALSE(has_key());
  plugin::load_plugin(plugin_file("good"));
  EXPECT_TRUE(has_key());
  EXPECT_NE(config::schema::child(before, "plugins"), nullptr) << "a tree built before stays valid";
}

TEST(PluginLoader, AScenarioLoadsItsPluginsBeforeItsSections) {
  const auto dir = plugin_file("good").parent_path();
  // Relative to the scenario's folder.
  const auto s = config::load_scenario_text(scenario_with("[good.so]"), dir / "scenario.yaml");
  ASSERT_EQ(s.plugins.size(), 1u);
  EXPECT_EQ(s.plugins[0].name, "test_plugin");
  EXPECT_EQ(s.plugins[0].written, "good.so");
  EXPECT_EQ(s.plugins[0].file, fs::canonical(plugin_file("good")));
  EXPECT_EQ(s.service("controller").controller().control.name, "plugin_spring");
  // A plugin the file names that cannot load: the field, then the loader's reason.
  try {
    config::load_scenario_text(scenario_with("[other_version.so]"), dir / "bad.yaml");
    FAIL() << "loaded";
  } catch (const config::ScenarioError& e) {
    EXPECT_TRUE(has(e.what(), "bad.yaml: plugins[0]: " + (dir / "other_version.so").string() +
                                  ": plugin 'other_version_plugin': built against teleop 0.99.0")) << e.what();
  }
  EXPECT_THROW(config::load_scenario_text(scenario_with("good.so"), dir / "x.yaml"), config::ScenarioError)
      << "not a list";
  EXPECT_THROW(config::load_scenario_text(scenario_with("[good.so]"), dir / "x.yaml", std::nullopt,
                                          config::PluginPolicy::refuse),
               config::ScenarioError);
}

TEST(PluginLoader, TeleopLaunchPrintsThePluginsSchemaAndRefusesABadPluginBeforeStarting) {
  const auto plain = run(launch() + " --schema");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_FALSE(has(plain.output, "plugin_stiffness"));
  const auto with = run(launch() + " --plugin " + plugin_file("good").string() + " --schema");
  ASSERT_EQ(with.exit_code, 0) << with.output;
  EXPECT_TRUE(has(with.output, "\"plugin_stiffness\"")) << "the plugin's key is not in the printed schema";
  const auto refused = run(launch() + " --plugin " + plugin_file("no_entry").string() + " --schema");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_TRUE(has(refused.output, "no_entry.so: is not a teleop plugin")) << refused.output;

  const auto dir = fs::temp_directory_path() / ("teleop-plugin-test-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const auto good = dir / "good.yaml";
  std::ofstream(good) << scenario_with("[" + plugin_file("good").string() + "]");
  const auto ok = run(launch() + " --check " + good.string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(has(ok.output, "scenario OK")) << ok.output;
  for (const std::string variant : {"other_version", "other_idl", "no_entry", "throws", "taken_law", "undefined_symbol"}) {
    const auto bad = dir / (variant + ".yaml");
    std::ofstream(bad) << scenario_with("[" + plugin_file(variant).string() + "]");
    const auto r = run(launch() + " --check " + bad.string());
    EXPECT_EQ(r.exit_code, 2) << variant << ": " << r.output;
    EXPECT_TRUE(has(r.output, bad.string() + ": plugins[0]: " + plugin_file(variant).string() + ": "))
        << variant << ": " << r.output;
    EXPECT_FALSE(has(r.output, "RUN_START")) << variant;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace teleop
