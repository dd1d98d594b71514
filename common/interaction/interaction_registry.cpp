// The interaction registries (environments, operator models, bilateral architectures), their
// built-ins registered on first use, and the builders a service calls with a loaded section.
//
// The keys every bilateral architecture has (`passivity`) are the registry's: BilateralRegistry::add
// appends them to each entry's schema and reads them after the entry's own keys, so that a lab's
// architecture gets them without declaring them, and no entry can declare them differently. (A
// helper every entry's schema and parser would call was the alternative; an entry that forgot it
// would have no `passivity` key, and the loader, which reads each entry's schema and parse as they
// are, could not tell.)
#include "interaction/interaction_registry.hpp"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "config/fields.hpp"
#include "interaction/tdpa.hpp"
#include "interaction/two_port_tdpa.hpp"

namespace teleop::interaction {

namespace builtin {
// One registration function per component file, in documentation order.
void register_wall(core::Registry<EnvironmentEntry>& registry);
void register_free_space(core::Registry<EnvironmentEntry>& registry);
void register_hand(core::Registry<OperatorEntry>& registry);
void register_bilateral_ports(BilateralRegistry& registry);
void register_wave_variables(BilateralRegistry& registry);
}  // namespace builtin

core::Registry<EnvironmentEntry>& environment_registry() {
  static core::Registry<EnvironmentEntry> registry("environment");
  static const bool built_in = (builtin::register_wall(registry), builtin::register_free_space(registry), true);
  (void)built_in;
  return registry;
}

core::Registry<OperatorEntry>& operator_registry() {
  static core::Registry<OperatorEntry> registry("operator model");
  static const bool built_in = (builtin::register_hand(registry), true);
  (void)built_in;
  return registry;
}

BilateralRegistry& bilateral_registry() {
  static BilateralRegistry registry("bilateral architecture");
  static const bool built_in =
      (builtin::register_bilateral_ports(registry), builtin::register_wave_variables(registry), true);
  (void)built_in;
  return registry;
}

namespace {
/// The entry `component` names in `registry`; the loader checked the name and parsed the section,
/// so a missing one is a programming error.
template <class Entry>
const Entry& loaded_entry(const core::Registry<Entry>& registry, const config::ComponentConfig& component) {
  const auto* entry = registry.find(component.type);
  if (entry == nullptr || !component.settings)
    throw std::logic_error(registry.kind() + " '" + component.type + "' is not registered or was not read");
  return *entry;
}
}  // namespace

std::unique_ptr<Environment> build_environment(const config::ComponentConfig& environment, const BuildContext& ctx) {
  return loaded_entry(environment_registry(), environment).build(*environment.settings, ctx);
}

std::unique_ptr<OperatorModel> build_operator(const config::ComponentConfig& operator_model, const BuildContext& ctx) {
  return loaded_entry(operator_registry(), operator_model).build(*operator_model.settings, ctx);
}

std::vector<config::schema::Node> bilateral_common_schema() {
  using config::schema::Node;
  using config::schema::Type;
  return {{.key = "passivity", .type = Type::enumeration, .fallback = config::schema::name(PassivityMethod::none),
           .meaning = "how the channel is kept passive: none; tdpa, a passivity observer and a variable damper on "
                      "the master's velocity (Hannaford & Ryu 2002); two_port_tdpa, one at each port, each giving out "
                      "no more than the other took in (Ryu, Artigas & Preusche 2010; the slave's controller runs its "
                      "half); docs/bilateral.md, \"Passivity\"",
           .names = config::schema::names_of<PassivityMethod>()}};
}

const BilateralEntry& BilateralRegistry::add(BilateralEntry entry, std::string origin) {
  if (!entry.common_keys_added) {
    const auto common = bilateral_common_schema();
    auto own_schema = std::move(entry.schema);
    if (own_schema)
      for (const auto& node : own_schema())
        for (const auto& c : common)
          if (node.key == c.key)
            throw core::RegistryError(kind() + " '" + std::string(entry.name) + "' of " + origin +
                                      ": its schema declares '" + c.key +
                                      "', a key the registry gives every architecture");
    entry.schema = [own_schema, common] {
      auto nodes = own_schema ? own_schema() : std::vector<config::schema::Node>{};
      nodes.insert(nodes.end(), common.begin(), common.end());
      return nodes;
    };
    if (entry.parse)
      entry.parse = [own_parse = std::move(entry.parse)](config::Fields& f, const SectionContext& ctx)
          -> std::shared_ptr<const config::ComponentSettings> {
        auto s = std::make_shared<BilateralSettings>();
        s->law = own_parse(f, ctx);
        s->passivity = config::enum_field<PassivityMethod>(f, "passivity", "passivity method", s->passivity);
        return s;
      };
    entry.common_keys_added = true;
  }
  return core::Registry<BilateralEntry>::add(std::move(entry), std::move(origin));
}

std::unique_ptr<MasterPort> build_master_port(const config::ComponentConfig& feedback, const BuildContext& ctx) {
  auto port = loaded_entry(bilateral_registry(), feedback).build(*feedback.settings, ctx);
  const auto* common = dynamic_cast<const BilateralSettings*>(feedback.settings.get());
  if (common == nullptr) return port;
  switch (common->passivity) {
    case PassivityMethod::tdpa: return std::make_unique<TdpaPort>(std::move(port), tdpa_alpha_limit(ctx));
    case PassivityMethod::two_port_tdpa:
      return std::make_unique<TwoPortTdpaMaster>(std::move(port), tdpa_alpha_limit(ctx));
    case PassivityMethod::none: break;
  }
  return port;
}

}  // namespace teleop::interaction

namespace teleop::interaction {

std::unique_ptr<SlaveHalf> build_slave_half(const config::ComponentConfig& feedback, const BuildContext& ctx) {
  const auto& entry = loaded_entry(bilateral_registry(), feedback);
  return entry.build_slave ? entry.build_slave(*feedback.settings, ctx) : nullptr;
}

}  // namespace teleop::interaction
