#pragma once
/// The DDS-free part of a controller's start-up: its robot model, its law designed for the loop
/// period (a state feedback design, LQR, pole placement; a design that fails is a configuration
/// error) and its core, all from the scenario. ControllerNode builds itself on it, and
/// `teleop_launch --check` runs it for every controller, so whatever passes --check starts.
#include <memory>

#include <nlohmann/json.hpp>

#include "config/scenario.hpp"
#include "controller/controller_core.hpp"
#include "robots/robot_model.hpp"

namespace teleop::controller {

struct ControllerSetup {
  std::unique_ptr<robots::RobotModel> model;  ///< the slave's model
  std::unique_ptr<ControllerCore> core;       ///< refers to *model
  nlohmann::json design;                      ///< what the law was designed as (law's report())
};

/// Builds controller `cfg` of `scenario`; `clock_uncertainty_s` [s] widens its inputs' age limits
/// (--clock-uncertainty; 0 in --check, where no clock was measured). Throws config::ScenarioError
/// or std::invalid_argument naming the file and field when its configuration cannot run.
ControllerSetup make_controller_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg,
                                      double clock_uncertainty_s = 0);

}  // namespace teleop::controller
