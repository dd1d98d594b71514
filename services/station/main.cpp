// teleop_station: the operator side. See station_core.hpp for what it does.
#include "station/station_node.hpp"

int main(int argc, char** argv) {
  return teleop::runtime::service_main(
      argc, argv, teleop::config::ServiceKind::station,
      "Operator station: a reference generator (circle, step, CSV replay) and the simulated master device with "
      "its local PD+G loop; publishes the master's joint and tip state and the reference.",
      [](teleop::runtime::ServiceContext& ctx) { return std::make_unique<teleop::station::StationNode>(ctx); });
}
