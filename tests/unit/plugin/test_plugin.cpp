// The plugins of the loader's tests, one source built as several shared libraries (CMakeLists.txt):
// TEST_PLUGIN_VARIANT selects what each one gets wrong, or nothing (good).
#include <memory>
#include <stdexcept>
#include <string>

#include "config/fields.hpp"
#include "control/laws/law_registry.hpp"
#include "plugin/plugin.hpp"

namespace {

/// The good plugin's law: tau = G(q) + k (qd - q).
class PluginSpring final : public teleop::control::ControlLaw {
 public:
  PluginSpring(const teleop::robots::RobotModel& model, double k) : model_(model), k_(k) {}
  std::string name() const override { return "plugin_spring"; }
  teleop::JointVector compute(const teleop::JointVector& q, const teleop::JointVector&, const teleop::JointVector& qd,
                              const teleop::JointVector&, bool&) override {
    return model_.gravity(q) + k_ * (qd - q);
  }
  void report(nlohmann::json&) const override {}

 private:
  const teleop::robots::RobotModel& model_;
  double k_;
};

struct SpringSettings : teleop::config::LawSettings {
  double k = 1.0;
};

teleop::control::LawEntry spring_entry(std::string_view name) {
  return {.name = name,
          .schema = [] {
            return std::vector<teleop::config::schema::Node>{
                {.key = "plugin_stiffness", .type = teleop::config::schema::Type::number, .required = true,
                 .unit = "N m/rad", .range = "(0, 100]", .meaning = "the test plugin's spring"}};
          },
          .parse = [](teleop::config::Fields& f, const teleop::control::LawSectionContext&) {
            auto s = std::make_shared<SpringSettings>();
            s->k = f.number("plugin_stiffness");
            return std::shared_ptr<const teleop::config::LawSettings>(s);
          },
          .build = [](const teleop::control::LawBuildContext& ctx) -> std::unique_ptr<teleop::control::ControlLaw> {
            return std::make_unique<PluginSpring>(ctx.model, teleop::control::settings_of<SpringSettings>(ctx).k);
          }};
}

#define VARIANT_IS(v) (TEST_PLUGIN_VARIANT == v)
#define GOOD 0
#define OTHER_VERSION 1
#define OTHER_IDL 2
#define NO_ENTRY 3
#define THROWS 4
#define TAKEN_LAW 5
#define UNDEFINED_SYMBOL 6
#define SAME_NAME 7

#if VARIANT_IS(UNDEFINED_SYMBOL)
void not_defined_anywhere();  // the linker leaves it for the dynamic loader, which refuses it
#endif

void register_components(const teleop::plugin::Origin& origin) {
#if VARIANT_IS(THROWS)
  throw std::runtime_error("the lab's calibration file is missing");
#elif VARIANT_IS(TAKEN_LAW)
  teleop::control::law_registry().add(spring_entry("pd_gravity_tracking"), origin.name);
#elif VARIANT_IS(UNDEFINED_SYMBOL)
  not_defined_anywhere();
#elif VARIANT_IS(SAME_NAME)
  teleop::control::law_registry().add(spring_entry("plugin_spring_again"), origin.name);
#else
  teleop::control::law_registry().add(spring_entry("plugin_spring"), origin.name);
#endif
}

}  // namespace

#if VARIANT_IS(OTHER_VERSION) || VARIANT_IS(OTHER_IDL)
extern "C" __attribute__((visibility("default"))) const teleop::plugin::PluginEntryV1* teleop_plugin_v1() {
  static const teleop::plugin::PluginEntryV1 entry{
      teleop::plugin::kAbi, TEST_PLUGIN_NAME, VARIANT_IS(OTHER_VERSION) ? "0.99.0" : teleop::kVersion.data(),
      VARIANT_IS(OTHER_IDL) ? "0123456789abcdef" : teleop::kIdlSha256.data(), register_components};
  return &entry;
}
#elif VARIANT_IS(NO_ENTRY)
extern "C" __attribute__((visibility("default"))) int not_a_teleop_plugin() { return 1; }
#else
TELEOP_PLUGIN(TEST_PLUGIN_NAME, register_components)
#endif
