#include "station/station_setup.hpp"

#include <stdexcept>

#include "control/inputs/input_registry.hpp"
#include "control/laws/law_registry.hpp"
#include "robots/scaled_mass_model.hpp"
#include "runtime/robot_setup.hpp"

namespace teleop::station {

namespace {

/// The task-space input's generator; a file's bad row is a configuration error of its field.
std::unique_ptr<control::ReferenceGenerator> build_task_input(const config::Scenario& scenario,
                                                              const config::ServiceConfig& cfg) {
  try {
    return control::build_task_input(*cfg.station().reference);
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
                                             build_task_input(scenario, cfg));
  return setup;
}

std::unique_ptr<control::JointReferenceGenerator> make_joint_reference_generator(const config::Scenario& scenario,
                                                                                 const config::ServiceConfig& cfg) {
  // A CSV's rows are checked only here (the scenario loader checks that the file exists): a bad row
  // is a configuration error of its field.
  try {
    return control::build_joint_input(*cfg.station().joint_reference,
                                      *robots::make_robot_model(scenario.robot(cfg.robot).model));
  } catch (const std::runtime_error& e) {
    throw config::ScenarioError(scenario.file.string() + ": services." + cfg.name + ".reference.file: " + e.what());
  }
}

}  // namespace teleop::station
