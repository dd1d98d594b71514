#pragma once
/// The DDS-free part of a plant's start-up: its robot model (with the scenario's mass scale), its
/// settings (the safe stop's gains derived from the model when not given) and its core, all from
/// the scenario. PlantNode builds itself on it, and `teleop_launch --check` runs it for every plant.
#include <memory>

#include "config/scenario.hpp"
#include "plant/plant_core.hpp"
#include "robots/robot_model.hpp"

namespace teleop::plant {

struct PlantSetup {
  std::unique_ptr<robots::RobotModel> model;  ///< the simulated robot's model
  std::unique_ptr<PlantCore> core;            ///< refers to *model
};

/// Builds plant `cfg` of `scenario`; `clock_uncertainty_s` [s] widens its commands' age limit
/// (--clock-uncertainty; 0 in --check, where no clock was measured). Throws config::ScenarioError
/// or std::invalid_argument when its configuration cannot run.
PlantSetup make_plant_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg,
                            double clock_uncertainty_s = 0);

}  // namespace teleop::plant
