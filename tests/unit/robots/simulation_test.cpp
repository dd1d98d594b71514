// Integrators and SimulatedRobot: convergence order, energy conservation without friction,
// dissipation with friction, argument checks.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "robots/integrators.hpp"
#include "robots/phantom_omni.hpp"
#include "robots/phantom_premium.hpp"
#include "robots/simulated_robot.hpp"

namespace teleop::robots {
namespace {

JointVector vec3(double a, double b, double c) {
  JointVector v(3);
  v << a, b, c;
  return v;
}

// ---------------------------------------------------------------- integrators on x'' = -w^2 x

double oscillator_error(double dt, bool rk4) {
  constexpr double w = 2.0;
  const auto accel = [](const JointVector& q, const JointVector&) -> JointVector { return -w * w * q; };
  JointState x{JointVector::Constant(1, 1.0), JointVector::Zero(1)};
  const int n = static_cast<int>(std::lround(1.0 / dt));
  for (int i = 0; i < n; ++i) x = rk4 ? rk4_step(x, dt, accel) : semi_implicit_euler_step(x, dt, accel);
  return std::abs(x.q(0) - std::cos(w * 1.0));
}

TEST(Integrators, Rk4IsFourthOrder) {
  const double ratio = oscillator_error(0.01, true) / oscillator_error(0.005, true);
  EXPECT_GT(ratio, 14.0);
  EXPECT_LT(ratio, 18.0);
}

TEST(Integrators, SemiImplicitEulerIsFirstOrder) {
  const double ratio = oscillator_error(0.001, false) / oscillator_error(0.0005, false);
  EXPECT_GT(ratio, 1.8);
  EXPECT_LT(ratio, 2.2);
}

// ------------------------------------------------------------ energy conservation, no friction

struct EnergyRun {
  double max_relative_drift = 0.0;  // max_t |E(t) - E(0)| / max_t T(t)
  bool stayed_within_limits = true;
};

// Drift is normalised by the peak kinetic energy along the run: the energy actually exchanged,
// independent of the arbitrary zero of U.

/// Zero torque, no friction, RK4 at 1 kHz for 10 s through SimulatedRobot.
EnergyRun run_free(const RobotModel& m, const JointVector& q0, const JointVector& dq0) {
  SimulatedRobot sim(m);
  sim.set_state(q0, dq0);
  const double E0 = sim.energy();
  double max_error = 0.0, max_T = 0.0;
  EnergyRun r;
  const JointVector tau = JointVector::Zero(m.dof());
  for (int k = 0; k < 10000; ++k) {
    sim.step(tau, 1e-3);
    max_error = std::max(max_error, std::abs(sim.energy() - E0));
    max_T = std::max(max_T, m.kinetic_energy(sim.q(), sim.dq()));
    r.stayed_within_limits = r.stayed_within_limits && sim.within_limits();
  }
  r.max_relative_drift = max_error / max_T;
  return r;
}

// Stated bounds (docs/models.md), RK4 at 1 kHz over 10 s: free motion 1e-8 (measured <= 7.3e-10);
// with the seed's Kp as a joint spring inside the RK stages (stiffer, up to ~60 rad/s) 1e-5
// (measured 1.8e-6 Premium, 1.8e-8 Omni).
constexpr double kFreeDriftBound = 1e-8;
constexpr double kSpringDriftBound = 1e-5;

TEST(EnergyConservation, OmniUnderGravityZeroTorque) {
  // The Omni's printed potential has a stable equilibrium near q2 = 0.2, q3 = 0 inside the box.
  const phantom_omni::Model m;
  const JointVector states[][2] = {
      {vec3(0.0, 0.2, 0.0), vec3(0.05, 0.5, -0.6)},
      {vec3(-0.3, 0.15, 0.1), vec3(0.04, 0.2, 0.3)},
      {vec3(0.2, 0.25, -0.1), vec3(-0.04, -0.2, 0.3)},
  };
  for (const auto& s : states) {
    const EnergyRun r = run_free(m, s[0], s[1]);
    EXPECT_TRUE(r.stayed_within_limits) << "from q0 = " << s[0].transpose();
    EXPECT_LT(r.max_relative_drift, kFreeDriftBound) << "from q0 = " << s[0].transpose();
  }
}

TEST(EnergyConservation, PremiumWithoutGravityZeroTorque) {
  // With gravity the Premium has no equilibrium inside the box (it falls out within a second),
  // so the free run is done with g = 0; gravity is covered by the spring test below.
  phantom_premium::Parameters p;
  p.g = 0.0;
  const phantom_premium::Model m(p);
  const JointVector states[][2] = {
      {vec3(0.0, 0.1, 0.1), vec3(0.05, 0.02, -0.03)},
      {vec3(-0.5, 0.0, 0.3), vec3(0.06, 0.02, -0.03)},
      {vec3(0.4, 0.2, 0.1), vec3(-0.06, -0.02, 0.01)},
  };
  for (const auto& s : states) {
    const EnergyRun r = run_free(m, s[0], s[1]);
    EXPECT_TRUE(r.stayed_within_limits) << "from q0 = " << s[0].transpose();
    EXPECT_LT(r.max_relative_drift, kFreeDriftBound) << "from q0 = " << s[0].transpose();
  }
}

TEST(EnergyConservation, BothModelsUnderGravityWithConservativeJointSpring) {
  // tau = -K q is conservative (potential K |q|^2 / 2), so E = T + U + K |q|^2 / 2 is constant.
  // Integrated with rk4_step directly, so the torque is evaluated inside the RK stages.
  for (const auto& name : known_robot_models()) {
    const auto m = make_robot_model(name);
    const double K = name == "phantom_premium" ? 0.3 : 0.35;  // seed's Kp
    const auto accel = [&](const JointVector& q, const JointVector& dq) {
      return m->forward_dynamics(q, dq, -K * q);
    };
    const auto energy = [&](const JointState& x) { return m->total_energy(x.q, x.dq) + 0.5 * K * x.q.squaredNorm(); };
    JointState x{vec3(0.1, 0.05, -0.1), vec3(0.3, -0.2, 0.4)};
    const double E0 = energy(x);
    double max_error = 0.0, max_T = 0.0;
    for (int k = 0; k < 10000; ++k) {
      x = rk4_step(x, 1e-3, accel);
      max_error = std::max(max_error, std::abs(energy(x) - E0));
      max_T = std::max(max_T, m->kinetic_energy(x.q, x.dq));
      ASSERT_TRUE(m->within_limits(x.q)) << name << " left the box at step " << k;
    }
    EXPECT_LT(max_error / max_T, kSpringDriftBound) << name;
  }
}

// ---------------------------------------------------------------------- friction dissipates

void expect_energy_non_increasing(const RobotModel& m, const JointVector& q0, const JointVector& dq0) {
  SimulatedRobot sim(m, nominal_friction(m.name()));
  sim.set_state(q0, dq0);
  const double E0 = sim.energy(), T0 = m.kinetic_energy(q0, dq0);
  double previous = E0;
  for (int k = 0; k < 5000; ++k) {
    sim.step(JointVector::Zero(m.dof()), 1e-3);
    const double E = sim.energy();
    // Tolerance: RK4's own error, far below the dissipated energy per step.
    ASSERT_LE(E, previous + 1e-12 * T0) << m.name() << " at step " << k;
    previous = E;
  }
  EXPECT_LT(previous, E0 - 0.5 * T0) << m.name() << ": friction should remove most kinetic energy";
}

TEST(Friction, DissipatesEnergyOmni) {
  const phantom_omni::Model m;
  expect_energy_non_increasing(m, vec3(0.0, 0.2, 0.0), vec3(0.5, 0.5, -0.6));
}

TEST(Friction, DissipatesEnergyPremiumWithoutGravity) {
  phantom_premium::Parameters p;
  p.g = 0.0;
  const phantom_premium::Model m(p);
  expect_energy_non_increasing(m, vec3(0.0, 0.1, 0.1), vec3(0.5, 0.2, -0.3));
}

// ------------------------------------------------------------------------------ SimulatedRobot

TEST(SimulatedRobot, StartsAtRestAtHome) {
  const auto m = make_robot_model("phantom_omni");
  const SimulatedRobot sim(*m);
  EXPECT_EQ(sim.q(), JointVector::Zero(3));
  EXPECT_EQ(sim.dq(), JointVector::Zero(3));
  EXPECT_EQ(sim.time_s(), 0.0);
  EXPECT_LT((sim.tip_position() - m->forward_kinematics(JointVector::Zero(3))).norm(), 1e-15);
}

TEST(SimulatedRobot, TipVelocityIsJacobianTimesDq) {
  const auto m = make_robot_model("phantom_premium");
  SimulatedRobot sim(*m);
  const JointVector q = vec3(0.2, 0.1, -0.3), dq = vec3(0.4, -0.5, 0.6);
  sim.set_state(q, dq);
  EXPECT_LT((sim.tip_velocity() - m->jacobian(q) * dq).norm(), 1e-15);
  EXPECT_LT((sim.tip_position() - m->forward_kinematics(q)).norm(), 1e-15);
}

TEST(SimulatedRobot, GravityCompensationHoldsThePoseWithoutFriction) {
  const auto m = make_robot_model("phantom_premium");
  SimulatedRobot sim(*m);
  const JointVector q0 = vec3(0.3, 0.2, 0.1);
  sim.set_state(q0, JointVector::Zero(3));
  for (int k = 0; k < 1000; ++k) sim.step(m->gravity(sim.q()), 1e-3);
  EXPECT_LT((sim.q() - q0).norm(), 1e-9);
  EXPECT_NEAR(sim.time_s(), 1.0, 1e-9);
}

TEST(SimulatedRobot, SubstepsEqualRepeatedSmallSteps) {
  const auto m = make_robot_model("phantom_omni");
  SimulatedRobot a(*m, nominal_friction("phantom_omni")), b(*m, nominal_friction("phantom_omni"));
  const JointVector q0 = vec3(0.1, 0.2, -0.1), dq0 = vec3(0.3, -0.2, 0.1), tau = vec3(0.01, -0.02, 0.005);
  a.set_state(q0, dq0);
  b.set_state(q0, dq0);
  a.step(tau, 1e-3, 4);
  for (int i = 0; i < 4; ++i) b.step(tau, 2.5e-4);
  EXPECT_LT((a.q() - b.q()).norm(), 1e-15);
  EXPECT_LT((a.dq() - b.dq()).norm(), 1e-13);
}

TEST(SimulatedRobot, NothingIsClampedAndLeavingTheBoxIsReported) {
  // Premium without torque falls under gravity; the state is not clamped at the joint box.
  const auto m = make_robot_model("phantom_premium");
  SimulatedRobot sim(*m);
  ASSERT_TRUE(sim.within_limits());
  for (int k = 0; k < 2000 && sim.within_limits(); ++k) sim.step(JointVector::Zero(3), 1e-3);
  EXPECT_FALSE(sim.within_limits());
  EXPECT_FALSE(m->within_limits(sim.q()));
  // Torques above tau_max are applied as given (the driver or controller saturates).
  SimulatedRobot big(*m), sat(*m);
  const JointVector tau = vec3(5.0, 0.0, 0.0);
  big.step(tau, 1e-3);
  sat.step(m->saturate(tau), 1e-3);
  EXPECT_GT(std::abs(big.dq()(0)), 4.0 * std::abs(sat.dq()(0)));
}

TEST(SimulatedRobot, RejectsBadArguments) {
  const auto m = make_robot_model("phantom_omni");
  SimulatedRobot sim(*m);
  EXPECT_THROW(sim.step(JointVector::Zero(2), 1e-3), std::invalid_argument);
  EXPECT_THROW(sim.step(JointVector::Zero(3), 0.0), std::invalid_argument);
  EXPECT_THROW(sim.step(JointVector::Zero(3), 1e-3, 0), std::invalid_argument);
  EXPECT_THROW(sim.set_state(JointVector::Zero(3), JointVector::Zero(4)), std::invalid_argument);
  JointFriction bad;
  bad.viscous = JointVector::Constant(2, 1e-4);
  EXPECT_THROW(SimulatedRobot(*m, bad), std::invalid_argument);
  EXPECT_THROW(sim.set_friction(bad), std::invalid_argument);
}

}  // namespace
}  // namespace teleop::robots
