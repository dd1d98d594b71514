// teleop_controller: PD+G on a remote robot. See controller_core.hpp for what it does.
#include "controller/controller_node.hpp"

int main(int argc, char** argv) {
  return teleop::runtime::service_main(
      argc, argv, teleop::config::ServiceKind::controller,
      "Controller: PD+G (literal or tracking form) on a remote robot; maps a task-space reference into the "
      "robot's joints with its inverse kinematics and publishes joint effort commands.",
      [](teleop::runtime::ServiceContext& ctx) { return std::make_unique<teleop::controller::ControllerNode>(ctx); });
}
