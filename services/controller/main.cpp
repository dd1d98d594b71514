// teleop_controller: a joint-space law on a remote robot. See controller_core.hpp for what it does.
#include "controller/controller_node.hpp"

int main(int argc, char** argv) {
  return teleop::runtime::service_main(
      argc, argv, teleop::config::ServiceKind::controller,
      "Controller: PD+G (literal or tracking form), state feedback with integral action (designed at start-up) or "
      "computed torque on a remote robot; takes a joint-space reference, or maps a task-space one into the robot's "
      "joints with its inverse kinematics, and publishes joint effort commands.",
      [](teleop::runtime::ServiceContext& ctx) { return std::make_unique<teleop::controller::ControllerNode>(ctx); });
}
