#include "station/station_setup.hpp"

#include <stdexcept>

#include "control/inputs/input_registry.hpp"
#include "control/laws/law_registry.hpp"
#include "robots/scaled_mass_model.hpp"
#include "runtime/robot_setup.hpp"

namespace teleop::station {

namespace {

/// What `build` makes of the station's input. A CSV's rows are checked only here (the loader checks
/// that the file exists), so what a builder throws is a configuration error of the reference file.
template <class Build>
auto build_input(const config::Scenario& scenario, const config::ServiceConfig& cfg, Build build) -> decltype(build()) {
  try {
    return build();
  } catch (const std::runtime_error& e) {
    throw config::ScenarioError(scenario.file.string() + ": services." + cfg.name + ".reference.file: " + e.what());
  }
}

}  // namespace

StationSetup make_station_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg) {
  const auto& robot = scenario.robot(cfg.robot);
  StationSetup setup;
  setup.model = robots::with_mass_scale(robots::make_robot_model(robot.model), robot.mass_scale);
  // The local loop is a registered law (the loader let only runs_in_station laws through).
  auto law = control::build_law(*cfg.station().local_control, *setup.model, 1.0 / cfg.rate_hz,
                                scenario.file.string() + ": services." + cfg.name + ".control");
  setup.core = std::make_unique<StationCore>(*setup.model, runtime::simulated_friction(robot),
                                             runtime::to_joint_vector(robot.initial_q), std::move(law),
                                             build_input(scenario, cfg, [&] {
                                               return control::build_task_input(*cfg.station().reference);
                                             }));
  return setup;
}

std::unique_ptr<control::JointReferenceGenerator> make_joint_reference_generator(const config::Scenario& scenario,
                                                                                 const config::ServiceConfig& cfg) {
  const auto model = robots::make_robot_model(scenario.robot(cfg.robot).model);
  return build_input(scenario, cfg, [&] { return control::build_joint_input(*cfg.station().joint_reference, *model); });
}

}  // namespace teleop::station
