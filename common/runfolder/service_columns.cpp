#include "runfolder/service_columns.hpp"

#include <string>

#include "control/laws/law_registry.hpp"

namespace teleop::runfolder {

const char* layout_kind(const config::ServiceConfig& service) {
  switch (service.kind()) {
    case config::ServiceKind::station: {
      const auto& st = service.station();
      return st.joint_reference ? "joint_station" : st.operator_model ? "operator_station" : "station";
    }
    case config::ServiceKind::plant: return service.plant().environment ? "contact_plant" : "plant";
    case config::ServiceKind::controller: return service.controller().channel ? "bilateral_controller" : "controller";
    case config::ServiceKind::delay_estimator: return "delay_estimator";
  }
  return "station";
}

std::vector<Column> service_columns(const config::Scenario& scenario, const config::ServiceConfig& service) {
  if (service.kind() == config::ServiceKind::delay_estimator) {
    std::vector<std::string> links;
    for (const auto& l : service.delay_estimator().links) links.push_back(l.name);
    return columns(layout_kind(service), 0, {}, links);
  }
  // The loader sizes initial_q to the robot model's joints.
  const int joints = static_cast<int>(scenario.robot(service.robot).initial_q.size());
  if (service.kind() == config::ServiceKind::controller)
    return columns(layout_kind(service), joints, control::law_columns(service.controller().control.name));
  return columns(layout_kind(service), joints);
}

}  // namespace teleop::runfolder
