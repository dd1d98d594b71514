// teleop_plant: the simulated slave device. See plant_core.hpp for what it does.
#include "plant/plant_node.hpp"

int main(int argc, char** argv) {
  return teleop::runtime::service_main(
      argc, argv, teleop::config::ServiceKind::plant,
      "Simulated robot (plant): integrates the robot at the loop rate, applies the newest valid joint effort "
      "command, publishes its joint and tip state, and holds a safe stop when commands stop.",
      [](teleop::runtime::ServiceContext& ctx) { return std::make_unique<teleop::plant::PlantNode>(ctx); });
}
