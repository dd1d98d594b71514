// The plugin as the framework will load it: its entry (who it is, what it was built against), the
// built liblab_plugin.so exporting that entry, the components registered under the plugin's origin,
// a second registration refused, and lab_arm.yaml naming the plugin beside it and loading with the
// stock loader (its `plugins:` line aside, which the loader does not read yet).
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "config/schema.hpp"
#include "control/laws/law_registry.hpp"
#include "core/registry.hpp"
#include "lab_scenario.hpp"
#include "planar_arm.hpp"
#include "planar_arm_rk4.hpp"
#include "robots/model_registry.hpp"
#include "robots/simulated_device.hpp"
#include "teleop_version.hpp"
#include "control/inputs/builtin_inputs.hpp"
#include "control/inputs/input_registry.hpp"

namespace lab {
namespace {

namespace fs = std::filesystem;
using teleop::plugin::PluginEntryV1;

// As the loader will: register before anything reads a scenario or builds the schema.
const bool kRegistered = (test::register_lab_once(), true);

void expect_entry_of_this_build(const PluginEntryV1& entry) {
  EXPECT_EQ(entry.abi, teleop::plugin::kAbi);
  EXPECT_STREQ(entry.name, "lab_plugin");
  EXPECT_EQ(std::string(entry.framework_version), std::string(teleop::kVersion));
  EXPECT_EQ(std::string(entry.idl_sha256), std::string(teleop::kIdlSha256));
  EXPECT_NE(entry.register_components, nullptr);
}

TEST(Plugin, TheEntryNamesThePluginAndTheFrameworkItWasBuiltAgainst) {
  ASSERT_NE(teleop_plugin_v1(), nullptr);
  expect_entry_of_this_build(*teleop_plugin_v1());
  EXPECT_EQ(teleop_plugin_v1(), teleop_plugin_v1());  // static storage: the loader may keep it
}

TEST(Plugin, TheBuiltModuleExportsTheEntryTheLoaderLooksUp) {
  // Only looked at, not registered: with the framework's static libraries the module holds its own
  // copy of the registries, so its registration would not reach this process's.
  void* module = dlopen(LAB_PLUGIN_FILE, RTLD_NOW | RTLD_LOCAL);
  ASSERT_NE(module, nullptr) << dlerror();
  using EntryFunction = const PluginEntryV1* (*)();
  const auto entry = reinterpret_cast<EntryFunction>(dlsym(module, teleop::plugin::kEntrySymbol));
  ASSERT_NE(entry, nullptr) << dlerror();
  ASSERT_NE(entry(), nullptr);
  expect_entry_of_this_build(*entry());
  // Never unloaded (plugin.hpp): the entry's storage stays valid.
}

TEST(Plugin, RegistersTheModelTheDeviceAndTheLawUnderItsOrigin) {
  ASSERT_TRUE(kRegistered);
  EXPECT_EQ(teleop::robots::robot_model_registry().origin("planar_arm"), test::kOrigin.name);
  EXPECT_EQ(teleop::robots::simulated_device_registry().origin("planar_arm_rk4"), test::kOrigin.name);
  EXPECT_EQ(teleop::control::law_registry().origin("filtered_pd"), test::kOrigin.name);
  EXPECT_EQ(teleop::robots::robot_model_registry().find("planar_arm")->device, "planar_arm_rk4");
  // Built by name and simulated as a plant does it: through the registries.
  const auto model = teleop::robots::make_robot_model("planar_arm");
  EXPECT_NE(dynamic_cast<const PlanarArmModel*>(model.get()), nullptr);
  const auto device = teleop::robots::make_simulated_device(*model, nominal_friction());
  EXPECT_NE(dynamic_cast<const PlanarArmRk4Device*>(device.get()), nullptr);
  // --schema lists the law's keys and the model.
  const std::string schema = teleop::config::schema::json_schema().dump();
  EXPECT_NE(schema.find("velocity_cutoff_hz"), std::string::npos);
  EXPECT_NE(schema.find("planar_arm"), std::string::npos);
}

TEST(Plugin, ASecondRegistrationIsRefusedNamingBothOrigins) {
  ASSERT_TRUE(kRegistered);
  const teleop::plugin::Origin again{"plugin 'lab_plugin' (/elsewhere/liblab_plugin.so)", "/elsewhere/liblab_plugin.so"};
  try {
    teleop_plugin_v1()->register_components(again);
    ADD_FAILURE() << "the components were registered twice";
  } catch (const teleop::core::RegistryError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("simulated device 'planar_arm_rk4' of " + again.name), std::string::npos) << what;
    EXPECT_NE(what.find("already registered by " + test::kOrigin.name), std::string::npos) << what;
  }
}

TEST(Plugin, TheScenarioNamesThePluginBesideIt) {
  const std::string text = test::lab_arm_file_text();
  EXPECT_NE(text.find("\nplugins: [liblab_plugin.so]\n"), std::string::npos) << text.substr(0, 2000);
  // Relative to the scenario's folder: the build folder, where the module is.
  EXPECT_TRUE(fs::equivalent(fs::path(LAB_ARM_YAML).parent_path() / "liblab_plugin.so", LAB_PLUGIN_FILE));
}

TEST(Plugin, TheScenarioLoadsWithTheStockLoaderOnceTheComponentsAreRegistered) {
  const auto s = test::load(test::lab_arm_text());
  EXPECT_EQ(s.name, "lab_arm");
  EXPECT_EQ(s.robot("arm").model, "planar_arm");
  EXPECT_TRUE(s.robot("arm").friction_given);
  EXPECT_EQ(s.time.mode, teleop::config::TimeMode::lockstep);
  EXPECT_EQ(s.analysis.settle_s, 1.5);
  EXPECT_LT(s.analysis.settle_s, s.duration_s);
  const auto& step = s.service("station").station().joint_reference;
  ASSERT_TRUE(step.has_value());
  EXPECT_EQ(step->type, "step");
  EXPECT_EQ(teleop::control::settings_of<teleop::control::inputs::JointStepSettings>(*step).target_rad,
            (std::vector<double>{-0.55, 1.45}));
  EXPECT_EQ(s.service("controller").controller().control.name, "filtered_pd");
}

}  // namespace
}  // namespace lab
