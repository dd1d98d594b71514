// Factory, limits helpers and argument checks of the RobotModel interface.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "robots/friction.hpp"
#include "robots/robot_model.hpp"

namespace teleop::robots {
namespace {

TEST(RobotModelFactory, BuildsEveryKnownModelUnderItsName) {
  const auto names = known_robot_models();
  ASSERT_EQ(names, (std::vector<std::string>{"delta4", "phantom_omni", "phantom_premium", "spm4b", "three_rrr"}));
  for (const auto& n : names) {
    const auto m = make_robot_model(n);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->name(), n);
    EXPECT_EQ(m->dof(), 3);
    EXPECT_EQ(m->limits().q_min.size(), 3);
    EXPECT_EQ(m->limits().q_max.size(), 3);
    EXPECT_EQ(m->limits().tau_max.size(), 3);
    EXPECT_TRUE((m->limits().q_min.array() < m->limits().q_max.array()).all());
    EXPECT_TRUE(m->within_limits(JointVector::Zero(3))) << n << ": home q = 0 must be inside";
  }
}

TEST(RobotModelFactory, UnknownNameThrowsNamingItAndListingKnownModels) {
  try {
    (void)make_robot_model("phantom_desktop");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("phantom_desktop"), std::string::npos) << msg;
    EXPECT_NE(msg.find("phantom_premium"), std::string::npos) << msg;
    EXPECT_NE(msg.find("phantom_omni"), std::string::npos) << msg;
  }
  EXPECT_THROW((void)make_robot_model(""), std::invalid_argument);
  EXPECT_THROW((void)make_robot_model("Phantom_Omni"), std::invalid_argument);  // names are exact
}

TEST(RobotModelFactory, TorqueLimitsAreTheDocumentedAssumptions) {
  EXPECT_EQ(make_robot_model("phantom_premium")->limits().tau_max, JointVector::Constant(3, 1.0));
  EXPECT_EQ(make_robot_model("phantom_omni")->limits().tau_max, JointVector::Constant(3, 0.4));
}

TEST(RobotModel, SaturateClampsEachJointToItsTorqueLimit) {
  const auto m = make_robot_model("phantom_omni");
  JointVector tau(3);
  tau << 1.0, -2.0, 0.1;
  const JointVector s = m->saturate(tau);
  EXPECT_DOUBLE_EQ(s(0), 0.4);
  EXPECT_DOUBLE_EQ(s(1), -0.4);
  EXPECT_DOUBLE_EQ(s(2), 0.1);  // inside the limit: untouched
  const JointVector inside = JointVector::Constant(3, -0.39);
  EXPECT_EQ(m->saturate(inside), inside);
}

TEST(RobotModel, WithinLimitsChecksEveryJointBothSides) {
  const auto m = make_robot_model("phantom_premium");
  const JointLimits& l = m->limits();
  EXPECT_TRUE(m->within_limits(l.q_min));
  EXPECT_TRUE(m->within_limits(l.q_max));
  for (int i = 0; i < 3; ++i) {
    JointVector q = JointVector::Zero(3);
    q(i) = l.q_max(i) + 1e-6;
    EXPECT_FALSE(m->within_limits(q)) << "joint " << i;
    q(i) = l.q_min(i) - 1e-6;
    EXPECT_FALSE(m->within_limits(q)) << "joint " << i;
  }
}

TEST(RobotModel, WrongSizeArgumentsThrowInvalidArgument) {
  const auto m = make_robot_model("phantom_premium");
  const JointVector q2 = JointVector::Zero(2);
  const JointVector q3 = JointVector::Zero(3);
  EXPECT_THROW((void)m->mass_matrix(q2), std::invalid_argument);
  EXPECT_THROW((void)m->forward_kinematics(q2), std::invalid_argument);
  EXPECT_THROW((void)m->coriolis_matrix(q3, q2), std::invalid_argument);
  EXPECT_THROW((void)m->forward_dynamics(q3, q3, q2), std::invalid_argument);
  EXPECT_THROW((void)m->saturate(q2), std::invalid_argument);
  EXPECT_THROW((void)m->within_limits(q2), std::invalid_argument);
}

TEST(RobotModel, KineticEnergyIsHalfDqHDq) {
  const auto m = make_robot_model("phantom_omni");
  JointVector q(3), dq(3);
  q << 0.1, 0.2, -0.1;
  dq << 0.3, -0.2, 0.5;
  EXPECT_DOUBLE_EQ(m->kinetic_energy(q, dq), 0.5 * dq.dot(m->mass_matrix(q) * dq));
  EXPECT_DOUBLE_EQ(m->total_energy(q, dq), m->kinetic_energy(q, dq) + m->potential_energy(q));
}

TEST(JointFriction, DefaultIsZeroForAnySize) {
  const JointFriction f;
  EXPECT_EQ(f.torque(JointVector::Constant(3, 2.0)), JointVector::Zero(3));
  EXPECT_EQ(f.torque(JointVector::Constant(5, -1.0)), JointVector::Zero(5));
}

TEST(JointFriction, OpposesMotionAndIsViscousPlusSmoothedCoulomb) {
  JointFriction f;
  f.viscous = JointVector::Constant(3, 1e-3);
  f.coulomb = JointVector::Constant(3, 2e-3);
  f.coulomb_smoothing_velocity = 0.01;
  JointVector dq(3);
  dq << 1.0, -0.005, 0.0;
  const JointVector t = f.torque(dq);
  EXPECT_NEAR(t(0), 1e-3 + 2e-3 * std::tanh(100.0), 1e-15);
  EXPECT_NEAR(t(1), -5e-6 + 2e-3 * std::tanh(-0.5), 1e-15);
  EXPECT_EQ(t(2), 0.0);
  EXPECT_GE(f.dissipated_power(dq), 0.0);
}

TEST(JointFriction, RejectsBadCoefficients) {
  JointFriction f;
  f.viscous = JointVector::Constant(2, 1e-3);
  EXPECT_THROW((void)f.torque(JointVector::Zero(3)), std::invalid_argument);
  JointFriction g;
  g.coulomb = JointVector::Constant(3, 1e-3);
  g.coulomb_smoothing_velocity = 0.0;
  EXPECT_THROW((void)g.torque(JointVector::Zero(3)), std::invalid_argument);
}

TEST(JointFriction, NominalValuesByNameAreDocumentedAndNonZero) {
  // The PHANToMs' proposed friction (docs/models.md); the 4B-SPM is frictionless as stated.
  EXPECT_EQ(nominal_friction("spm4b").viscous.size(), 0);
  EXPECT_EQ(nominal_friction("spm4b").coulomb.size(), 0);
  for (const auto& n : {"phantom_omni", "phantom_premium"}) {
    const JointFriction f = nominal_friction(n);
    ASSERT_EQ(f.viscous.size(), 3) << n;
    ASSERT_EQ(f.coulomb.size(), 3) << n;
    EXPECT_TRUE((f.viscous.array() >= 1e-4).all() && (f.viscous.array() <= 1e-3).all()) << n;
    EXPECT_TRUE((f.coulomb.array() >= 1e-3).all() && (f.coulomb.array() <= 5e-3).all()) << n;
    EXPECT_GT(f.coulomb_smoothing_velocity, 0.0);
  }
  EXPECT_THROW((void)nominal_friction("ur10"), std::invalid_argument);
}

}  // namespace
}  // namespace teleop::robots
