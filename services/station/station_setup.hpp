#pragma once
/// The DDS-free part of a station's start-up, from the scenario: the master's model and the
/// station core with its reference generator (task space), or the joint reference generator of a
/// joint-space station (its CSV read and checked here). The nodes build themselves on these, and
/// `teleop_launch --check` runs them for every station.
#include <memory>

#include "config/scenario.hpp"
#include "control/joint_reference.hpp"
#include "robots/robot_model.hpp"
#include "station/operator_station_core.hpp"
#include "station/recorded_master.hpp"
#include "station/station_core.hpp"

namespace teleop::station {

struct StationSetup {
  std::unique_ptr<robots::RobotModel> model;  ///< the master device's model (with its mass scale)
  std::unique_ptr<StationCore> core;          ///< refers to *model; null when replaying
  std::unique_ptr<RecordedMaster> replay;     ///< a replaying station's recorded master (`replay:`)
};

/// Builds task-space station `cfg` of `scenario`. Throws config::ScenarioError or
/// std::invalid_argument when its configuration cannot run.
StationSetup make_station_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg);

/// Builds replaying station `cfg` (it has `replay`): loads and checks its recording. Throws
/// config::ScenarioError naming the scenario, the key and what is wrong with the file.
StationSetup make_replay_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg);

/// The DDS-free part of a station with an `operator` (docs/bilateral.md).
struct OperatorStationSetup {
  std::unique_ptr<robots::RobotModel> model;  ///< the master device's model
  std::unique_ptr<OperatorStationCore> core;  ///< refers to *model
};
/// Builds station `cfg` (it has an `operator`) of `scenario`; `clock_uncertainty_s` widens the age
/// limits of its feedback links. Throws config::ScenarioError or std::invalid_argument.
OperatorStationSetup make_operator_station_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg,
                                                 double clock_uncertainty_s = 0);

/// The reference generator of joint-space station `cfg`. Throws config::ScenarioError naming the
/// reference file if its CSV cannot be used.
std::unique_ptr<control::JointReferenceGenerator> make_joint_reference_generator(const config::Scenario& scenario,
                                                                                 const config::ServiceConfig& cfg);

}  // namespace teleop::station
