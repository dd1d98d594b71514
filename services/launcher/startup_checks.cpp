#include "startup_checks.hpp"

#include <stdexcept>
#include <variant>

#include "controller/controller_setup.hpp"
#include "core/printable.hpp"
#include "delay_estimator/estimator_setup.hpp"
#include "plant/plant_setup.hpp"
#include "station/station_setup.hpp"

namespace teleop::launcher {
namespace {

/// What service `svc` builds at start-up, built and dropped; throws as the service would.
void build_startup_parts(const config::Scenario& scenario, const config::ServiceConfig& svc) {
  switch (svc.kind()) {
    case config::ServiceKind::controller: controller::make_controller_setup(scenario, svc); return;
    case config::ServiceKind::plant: plant::make_plant_setup(scenario, svc); return;
    case config::ServiceKind::station:
      if (svc.station().replay)
        station::make_replay_setup(scenario, svc);
      else if (svc.station().joint_reference)
        station::make_joint_reference_generator(scenario, svc);
      else if (svc.station().operator_model)
        station::make_operator_station_setup(scenario, svc);
      else
        station::make_station_setup(scenario, svc);
      return;
    case config::ServiceKind::delay_estimator: delay_estimator::make_estimator_settings(svc.delay_estimator()); return;
  }
}

}  // namespace

std::optional<std::string> check_service_startup(const config::Scenario& scenario) {
  for (const auto& svc : scenario.services) {
    try {
      build_startup_parts(scenario, svc);
    } catch (const config::ScenarioError& e) {
      return std::string(e.what());  // names the file and field already
    } catch (const std::invalid_argument& e) {
      return printable(scenario.file.string()) + ": services." + svc.name + ": " + printable(e.what(), 2000);
    }
  }
  return std::nullopt;
}

}  // namespace teleop::launcher
