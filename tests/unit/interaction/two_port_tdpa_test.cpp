// The two-port TDPA (interaction/two_port_tdpa.hpp): each port's flows kept apart, the master's
// outflow held within the slave's reported inflow by a limited damper and a fading gain, the slave's
// by a damper that removes at most the effort's own component along the motion, and the budget that
// never goes back.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <nlohmann/json.hpp>

#include "interaction/two_port_tdpa.hpp"

namespace teleop::interaction {
namespace {

constexpr double kDt = 1e-3;

/// A law that gives energy: F = c v (c > 0).
class ActiveLaw final : public MasterPort {
 public:
  explicit ActiveLaw(double c) : c_(c) {}
  Vector3 force(const Vector3&, const Vector3& v, const RemoteSlave&, double) override { return c_ * v; }
  void report(nlohmann::json& out) const override { out["law"] = "active"; }

 private:
  double c_;
};

TEST(PortEnergyFlow, KeepsTheInflowAndTheOutflowApart) {
  PortEnergyFlow f;
  f.add(2.0, 0.5);
  f.add(-3.0, 0.5);
  f.add(0.0, 1.0);
  EXPECT_DOUBLE_EQ(f.out_j, 1.0);
  EXPECT_DOUBLE_EQ(f.in_j, 1.5);
  EXPECT_DOUBLE_EQ(f.net_out_j(), -0.5);
}

TEST(BudgetDamper, IsTheSmallestDamperThatKeepsThePredictionWithinTheBudget) {
  // out 1 J, budget 1.0005 J, 1 W predicted over 1 ms: 0.5 mJ too much, dissipated by alpha v^2 dt.
  const double a = budget_damper(1.0, 1.0, 0.25, 1.0005, kDt, 0.0);
  EXPECT_NEAR(1.0 + (1.0 - a * 0.25) * kDt, 1.0005, 1e-15);
  EXPECT_EQ(budget_damper(1.0, 1.0, 0.25, 1.01, kDt, 0.0), 0.0);   // within the budget
  EXPECT_EQ(budget_damper(1.0, -1.0, 0.25, 0.0, kDt, 0.0), 0.0);   // an inflow needs no damper
  EXPECT_EQ(budget_damper(1.0, 1.0, 1e-10, 0.0, kDt, 1e-8), 0.0);  // below the velocity threshold
}

TEST(TwoPortTdpaMaster, PassesTheLawWhileTheSlaveReportsEnoughInflow) {
  TwoPortTdpaMaster port(std::make_unique<ActiveLaw>(2.0), 5.0);
  RemoteSlave remote;
  remote.channel_in_j = 100.0;
  const Vector3 v(0.1, 0.0, 0.05);
  for (int k = 0; k < 100; ++k) {
    const Vector3 f = port.force(Vector3::Zero(), v, remote, kDt);
    EXPECT_EQ(f, 2.0 * v);
    port.observe(f.dot(v), kDt);
  }
  EXPECT_NEAR(port.flow().out_j, 100 * 2.0 * v.squaredNorm() * kDt, 1e-15);
  EXPECT_EQ(port.flow().in_j, 0.0);
}

TEST(TwoPortTdpaMaster, HoldsTheOutflowWithinTheBudgetAndFadesWhatTheDamperCannotHold) {
  // 20 N s/m of active law against a 5 N s/m damper limit: the damper alone cannot hold it.
  TwoPortTdpaMaster port(std::make_unique<ActiveLaw>(20.0), 5.0);
  RemoteSlave remote;
  remote.channel_in_j = 1e-3;
  const Vector3 v(0.0, 0.0, 0.1);
  double previous_norm = 20.0 * 0.1;
  for (int k = 0; k < 200; ++k) {
    const Vector3 f = port.force(Vector3::Zero(), v, remote, kDt);
    // The gain fades, never jumps: the force changes by at most the law's force / 20 per period.
    EXPECT_LE(std::abs(f.norm() - previous_norm), 20.0 * 0.1 * kDt / 0.02 + 5.0 * 0.1 + 1e-12) << k;
    previous_norm = f.norm();
    port.observe(f.dot(v), kDt);
  }
  nlohmann::json j;
  port.report(j);
  // Beyond the budget by at most what the fade let through: the law's 0.2 W fading over 20 ms.
  EXPECT_LE(port.flow().out_j, 1e-3 + 0.5 * 0.2 * 0.02);
  EXPECT_GT(port.flow().out_j, 0.9e-3);
  EXPECT_EQ(j["passivity"]["gain"], 0.0);
  EXPECT_GT(j["passivity"]["short_periods"].get<int>(), 0);
  EXPECT_EQ(j["passivity"]["method"], "two_port_tdpa");
  EXPECT_EQ(j["law"], "active");
  // More inflow reported: the force fades back in.
  remote.channel_in_j = 1.0;
  for (int k = 0; k < 40; ++k) port.observe(port.force(Vector3::Zero(), v, remote, kDt).dot(v), kDt);
  EXPECT_EQ(port.force(Vector3::Zero(), v, remote, kDt), 20.0 * v);
}

TEST(TwoPortTdpaMaster, ABudgetNeverGoesBack) {
  TwoPortTdpaMaster port(std::make_unique<ActiveLaw>(1.0), 5.0);
  RemoteSlave remote;
  remote.channel_in_j = 0.5;
  port.force(Vector3::Zero(), Vector3::Zero(), remote, kDt);
  remote.channel_in_j = 0.1;
  port.force(Vector3::Zero(), Vector3::Zero(), remote, kDt);
  nlohmann::json j;
  port.report(j);
  EXPECT_EQ(j["passivity"]["budget_j"], 0.5);
}

TEST(TwoPortTdpaSlave, RemovesTheEffortAlongTheMotionWhenItHasNoBudget) {
  TwoPortTdpaSlave slave;
  JointVector dq(3), gravity(3), tau(3);
  dq << 0.2, -0.1, 0.05;
  gravity << 0.0, 0.3, 0.1;
  tau << 0.5, 0.2, 0.1;  // (tau - G) . dq = 0.1 + 0.01 + 0 = 0.11 W out
  for (int k = 0; k < 10; ++k) {
    const JointVector limited = slave.limit(tau, gravity, dq, 0.0, kDt);
    EXPECT_NEAR((limited - gravity).dot(dq), 0.0, 1e-15) << k;
    // Across the motion the effort is left alone.
    const JointVector across = tau - gravity - (tau - gravity).dot(dq) / dq.squaredNorm() * dq;
    EXPECT_NEAR((limited - gravity - across).norm(), 0.0, 1e-15);
    slave.observe(limited - gravity, dq, kDt);
  }
  EXPECT_NEAR(slave.flow().out_j, 0.0, 1e-15);
  EXPECT_GT(slave.alpha(), 0.0);
}

TEST(TwoPortTdpaSlave, SpendsItsBudgetAndNoMore) {
  TwoPortTdpaSlave slave;
  JointVector dq(2), gravity(2), tau(2);
  dq << 0.1, 0.1;
  gravity << 0.0, 0.0;
  tau << 1.0, 1.0;  // 0.2 W out
  const double budget = 0.2 * kDt * 5.5;  // five and a half periods' worth
  for (int k = 0; k < 20; ++k) slave.observe(slave.limit(tau, gravity, dq, budget, kDt) - gravity, dq, kDt);
  EXPECT_NEAR(slave.flow().out_j, budget, 1e-15);
  nlohmann::json j;
  slave.report(j);
  EXPECT_EQ(j["budget_j"], budget);
  EXPECT_GT(j["acting_periods"].get<int>(), 0);
}

}  // namespace
}  // namespace teleop::interaction
