// The wave-variable architecture (interaction/wave_ports.cpp) through the bilateral registry: its
// master port renders sqrt(2b) v_m - b xdot_m and sends u_m, its slave half solves the algebraic loop
// with the controller's affine tip force, and both ends keep the wave identity F . xdot = (u^2 - v^2) / 2.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "interaction/builtin_interaction.hpp"
#include "interaction/interaction_registry.hpp"
#include "interaction/wave_variables.hpp"
#include "robots/robot_model.hpp"

namespace teleop::interaction {
namespace {

config::ComponentConfig wave_law(double b) {
  auto law = std::make_shared<WaveVariablesSettings>();
  law->impedance_n_s_per_m = b;
  auto s = std::make_shared<BilateralSettings>();
  s->law = law;
  return {"wave_variables", s};
}

struct Built {
  std::unique_ptr<robots::RobotModel> model = robots::make_robot_model("phantom_omni");
  JointVector q0 = JointVector::Zero(3);
  BuildContext ctx{*model, q0, 1e-3, "test"};
};

TEST(WaveVariablesArchitecture, HasBothHalvesInTheRegistry) {
  const auto* entry = bilateral_registry().find("wave_variables");
  ASSERT_NE(entry, nullptr);
  EXPECT_TRUE(static_cast<bool>(entry->build_slave));
  EXPECT_FALSE(entry->needs_slave_state);
  EXPECT_FALSE(entry->needs_slave_force);
  Built b;
  EXPECT_NE(build_slave_half(wave_law(2.0), b.ctx), nullptr);
  // position_force has none: the stock controller follows the master's tip.
  auto pf = std::make_shared<BilateralSettings>();
  pf->law = std::make_shared<PositionForceSettings>();
  EXPECT_EQ(build_slave_half({"position_force", pf}, b.ctx), nullptr);
}

TEST(WaveVariablesArchitecture, TheMasterRendersMinusItsForceOnTheChannelAndSendsU) {
  Built b;
  auto port = build_master_port(wave_law(2.0), b.ctx);
  RemoteSlave remote;
  const Vector3 v_m(0.1, -0.05, 0.02);
  // Without a wave: a damper of b.
  EXPECT_TRUE(port->force(Vector3::Zero(), v_m, remote, 1e-3).isApprox(-2.0 * v_m, 1e-15));
  remote.have_wave = true;
  remote.wave = Vector3(0.3, 0.0, -0.2);
  const Vector3 f = port->force(Vector3::Zero(), v_m, remote, 1e-3);
  EXPECT_TRUE(f.isApprox(std::sqrt(4.0) * remote.wave - 2.0 * v_m, 1e-14));
  // The power into the channel, -f . v_m, is what the waves carry: (|u|^2 - |v|^2) / 2.
  EXPECT_NEAR(-f.dot(v_m), wave::power_w(port->outgoing_wave(), remote.wave), 1e-14);
}

TEST(WaveVariablesArchitecture, TheSlaveHalfSolvesItsLoopWithTheAffineForce) {
  Built b;
  auto half = build_slave_half(wave_law(2.0), b.ctx);
  half->start(Vector3(0.0, 0.1, -0.05));
  EXPECT_TRUE(half->started());
  const Vector3 u(0.4, -0.1, 0.2), f0(0.05, 0.0, -0.1);
  Eigen::Matrix3d d;
  d << 3.0, 0.2, 0.0, 0.2, 2.0, 0.1, 0.0, 0.1, 4.0;
  half->step(u, f0, d, 1e-3);
  const Vector3 xdot = half->target_velocity();
  const Vector3 force = f0 + d * xdot;
  // xdot = (sqrt(2b) u - F) / b with F the force at that very velocity.
  EXPECT_TRUE(xdot.isApprox((std::sqrt(4.0) * u - force) / 2.0, 1e-12));
  EXPECT_TRUE(half->target_position().isApprox(Vector3(0.0, 0.1, -0.05) + xdot * 1e-3, 1e-15));
  // Power out of the channel at the slave, F . xdot, is what the waves carry: (|u|^2 - |v|^2) / 2.
  EXPECT_NEAR(force.dot(xdot), wave::power_w(u, half->outgoing_wave()), 1e-12);
  nlohmann::json j;
  half->report(j);
  EXPECT_EQ(j["law"], "wave_variables");
  EXPECT_NEAR(j["wave_port_energy_j"].get<double>(), force.dot(xdot) * 1e-3, 1e-15);
}

}  // namespace
}  // namespace teleop::interaction
