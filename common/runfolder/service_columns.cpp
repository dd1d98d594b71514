#include "runfolder/service_columns.hpp"

#include <string>

#include "control/laws/law_registry.hpp"
#include "robots/model_registry.hpp"

namespace teleop::runfolder {

const char* layout_kind(const config::Scenario& scenario, const config::ServiceConfig& service) {
  switch (service.kind()) {
    case config::ServiceKind::station: {
      const auto& st = service.station();
      return st.joint_reference ? "joint_station" : st.operator_model ? "operator_station" : "station";
    }
    case config::ServiceKind::plant: {
      if (service.plant().environment) return "contact_plant";
      const auto* device = robots::device_entry_of(scenario.robot(service.robot).model);
      return device != nullptr && device->commanded_by_joint_rates ? "chain_plant" : "plant";
    }
    case config::ServiceKind::controller: return service.controller().channel ? "bilateral_controller" : "controller";
    case config::ServiceKind::delay_estimator: return "delay_estimator";
  }
  return "station";
}

std::vector<Column> service_columns(const config::Scenario& scenario, const config::ServiceConfig& service) {
  if (service.kind() == config::ServiceKind::delay_estimator) {
    std::vector<std::string> links;
    for (const auto& l : service.delay_estimator().links) links.push_back(l.name);
    return columns(layout_kind(scenario, service), 0, {}, links);
  }
  // The loader sizes initial_q to the robot model's joints.
  const int joints = static_cast<int>(scenario.robot(service.robot).initial_q.size());
  if (service.kind() == config::ServiceKind::controller)
    return columns(layout_kind(scenario, service), joints, control::law_columns(service.controller().control.name));
  return columns(layout_kind(scenario, service), joints);
}

}  // namespace teleop::runfolder
