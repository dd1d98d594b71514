// A lab's program built against the installed package (tests/install): the same include lines as in
// the tree, the models of teleop::robots and the inverse kinematics of teleop::control. The test
// builds this file twice, in the tree and against the installed package, and compares the outputs.
#include <cstdio>

#include "control/task_to_joint.hpp"
#include "robots/robot_model.hpp"
#include "teleop_version.hpp"

int main() {
  using namespace teleop;
  const auto model = robots::make_robot_model("phantom_omni");
  JointVector q(model->dof());
  q << 0.1, 0.3, -0.2;  // [rad], inside the Omni's limits (tests/unit/robots/phantom_omni_test.cpp)
  const JointVector gravity = model->gravity(q);
  control::TaskTarget tip;
  tip.position = model->forward_kinematics(q);
  const auto recovered = control::task_to_joint(*model, tip);
  if (!recovered) {
    std::fprintf(stderr, "omni_gravity: the tip of q = (0.1, 0.3, -0.2) is unreachable by IK\n");
    return 1;
  }
  std::printf("teleop %.*s\n", static_cast<int>(kVersion.size()), kVersion.data());
  std::printf("model %.*s dof %d\n", static_cast<int>(model->name().size()), model->name().data(), model->dof());
  std::printf("gravity_Nm");
  for (int i = 0; i < gravity.size(); ++i) std::printf(" %.17g", gravity(i));
  std::printf("\ntip_m %.17g %.17g %.17g\nik_q_rad", tip.position.x(), tip.position.y(), tip.position.z());
  for (int i = 0; i < recovered->q.size(); ++i) std::printf(" %.17g", recovered->q(i));
  std::printf("\n");
  return 0;
}
