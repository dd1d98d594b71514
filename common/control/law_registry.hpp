#pragma once
/// The registry of control laws, keyed by the law's scenario name (`control.law`). Each entry says
/// how to read the law's own config section (checked against the controlled robot at load), which
/// keys that section has (the scenario schema, config/schema.hpp), and how to build the law at a
/// controller's start-up. Adding a law: its source file in control/laws/, its section parser, schema
/// and builder there, and one line in law_registry.cpp.
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "config/scenario.hpp"
#include "config/schema.hpp"
#include "control/control_law.hpp"

namespace teleop::config {
class Fields;
}

namespace teleop::control {

/// What a law is built from at start-up.
struct LawBuildContext {
  const robots::RobotModel& model;      ///< the controller's model of its robot (outlives the law)
  const config::ControlLawConfig& law;  ///< the service's `control` section
  double sample_time_s;                 ///< the controller's period [s]
  /// "<file>: services.<name>.control" for errors raised while designing.
  std::string where;
};

struct LawEntry {
  std::string_view name;     ///< scenario name
  bool runs_in_station;      ///< a station's local loop may run it (PD+G only)
  /// Reads the law's section (its `law` key already read; the caller rejects unknown keys) for the
  /// robot the controller commands. nullptr: the section is one of config::ControlLawConfig's own
  /// (the built-in laws, parsed by the scenario loader).
  std::function<std::shared_ptr<const config::LawSettings>(config::Fields&, const config::RobotConfig&)> parse;
  /// The keys of the law's section besides `law` (the scenario schema adds the condition
  /// `law: <name>` to each); the reader may read no other key of it.
  std::vector<config::schema::Node> (*schema)();
  /// Builds the law; throws config::ScenarioError naming ctx.where when a design fails.
  std::function<std::unique_ptr<ControlLaw>(const LawBuildContext&)> build;
};

/// Every registered law, in documentation order.
const std::vector<LawEntry>& law_registry();
/// The entry named `name`, or nullptr.
const LawEntry* find_law(std::string_view name);

}  // namespace teleop::control
