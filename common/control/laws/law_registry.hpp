#pragma once
/// The registry of control laws (docs/extending.md, "Control laws"), keyed by the law's scenario
/// name (`control.law`). One entry per law brings everything the framework needs of it: whether a
/// station's local loop may run it, the keys of its `control` section (the scenario schema: --schema,
/// --check and the docs drift test see them), the parser of that section (run at load, against the
/// robot the law commands), the builder of the law at a service's start-up, and the run-folder
/// columns it adds to the controller's CSV. The built-in laws register exactly as a lab's law does:
/// each law file has one registration function that add()s its entries (law_registry.cpp calls them
/// when the registry is first reached), and a lab adds its own with control::law_registry().add().
///
/// The floors, bottom up (no library includes or links one above it):
///   teleop_config_base  the scenario's types (config/scenario.hpp), the section reader
///                       (config/fields.hpp) and the schema nodes (config/schema_node.hpp)
///   teleop_control      the control building blocks (ControlLaw, PD+G, state feedback, predictor)
///   teleop_laws         this registry and the built-in laws (common/control/laws/), each law's
///                       section parser and schema beside its builder
///   teleop_config       the loader (load_scenario) and the scenario's schema tree: it reads each
///                       `control` section through this registry
/// So the loader sits above the components it reads, instead of config and control knowing each
/// other; a registry's accessor fills its built-ins on first use, before any section is read.
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include "config/scenario.hpp"
#include "config/schema_node.hpp"
#include "control/control_law.hpp"
#include "core/registry.hpp"
#include "runfolder/schema.hpp"

namespace teleop::config {
class Fields;
}

namespace teleop::control {

/// What a law's section is read against.
struct LawSectionContext {
  const config::RobotConfig& robot;  ///< the robot the law runs on (a controller's, or a station's master)
  int dof;                           ///< its joint count
  /// The period of the service that runs it [s] (1 / rate_hz): bounds that depend on it (a filter's
  /// cut-off below the Nyquist frequency) are checked at load, so `--check` reports them.
  double sample_time_s;
};

/// What a law is built from at a service's start-up.
struct LawBuildContext {
  const robots::RobotModel& model;         ///< the service's model of its robot (outlives the law)
  const config::LawSettings& settings;     ///< what the entry's parse() returned for this section
  double sample_time_s;                    ///< the service's period [s]
  /// "<file>: services.<name>.control" for errors raised while designing.
  std::string where;
};

struct LawEntry {
  std::string_view name;            ///< scenario name (static storage: a literal)
  bool runs_in_station = false;     ///< a task-space station's local loop may run it
  bool supports_predictor = false;  ///< the controller's Krstic predictor may run with it (built around PD+G)
  /// Its output is commanded joint rates [rad/s], not torques [N m]: it runs only on a robot whose
  /// simulated device is velocity-driven (robots::SimulatedDeviceEntry::commanded_by_joint_rates), and
  /// every other law only on a torque-driven one; the loader refuses a mismatch.
  bool commands_joint_rates = false;
  /// The keys of the law's section besides `law` (the scenario schema adds the condition
  /// `law: <name>` to each); parse() may read no other key of it.
  std::vector<config::schema::Node> (*schema)() = nullptr;
  /// Reads the law's section (its `law` key already read; the caller rejects unknown keys after it).
  /// Errors name file, field and value (config::Fields::fail and the typed readers).
  std::function<std::shared_ptr<const config::LawSettings>(config::Fields&, const LawSectionContext&)> parse = {};
  /// Builds the law from its settings; throws config::ScenarioError naming ctx.where when a design
  /// fails. The built law's compute() must not allocate.
  std::function<std::unique_ptr<ControlLaw>(const LawBuildContext&)> build = {};
  /// The columns the law adds to the controller's CSV (its ControlLaw::csv_columns(), declared here
  /// once for the run-folder schema); empty: none.
  std::span<const runfolder::ColumnSpec> columns = {};
};

/// The one registry of control laws: the built-ins (registered on first use, in documentation
/// order), then whatever a lab adds.
core::Registry<LawEntry>& law_registry();

/// The settings of `ctx` as the law's own type `S` (what its parse() made); a builder handed
/// another law's settings is a programming error (std::logic_error).
template <class S>
const S& settings_of(const LawBuildContext& ctx) {
  const auto* s = dynamic_cast<const S*>(&ctx.settings);
  if (s == nullptr)
    throw std::logic_error(ctx.where + ": the law was handed settings of type " + typeid(ctx.settings).name() +
                           ", not its own");
  return *s;
}

/// Builds the law a loaded `control` section names, for `model` at period `sample_time_s` [s].
/// `where` ("<file>: services.<name>.control") prefixes design errors.
std::unique_ptr<ControlLaw> build_law(const config::ControlLawConfig& law, const robots::RobotModel& model,
                                      double sample_time_s, std::string where);

/// The laws that add controller columns, with their columns (for the run-folder schema's JSON and docs).
std::vector<runfolder::LawColumns> law_columns();
/// The columns `law` adds to the controller's CSV (empty for a law that adds none or is unknown).
std::span<const runfolder::ColumnSpec> law_columns(std::string_view law);

}  // namespace teleop::control
