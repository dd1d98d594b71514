// The planar arm's simulated device: energy conserved without torque or friction, dissipated with
// friction, gravity held by G(q), end stops, the built-in serial device's numbers, its refusals, and
// a step() that does not allocate.
#include "planar_arm_rk4.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "alloc_counter.hpp"
#include "planar_arm.hpp"
#include "robots/robot_model.hpp"
#include "robots/scaled_mass_model.hpp"
#include "robots/simulated_robot.hpp"

namespace lab {
namespace {

using teleop::robots::JointFriction;

constexpr double kDt = 1e-3;  // [s]: the plant's 1 kHz period

JointVector joints(double a, double b) {
  JointVector v(2);
  v << a, b;
  return v;
}

class PlanarArmRk4 : public ::testing::Test {
 protected:
  PlanarArmModel model;
  JointVector zero = JointVector::Zero(2);
};

TEST_F(PlanarArmRk4, StartsAtRestInsideItsJointBox) {
  const PlanarArmRk4Device device(model, {});
  EXPECT_EQ(device.q(), joints(0.0, 0.15));  // q = 0 moved onto the elbow's stop
  EXPECT_EQ(device.dq(), zero);
  EXPECT_TRUE(model.within_limits(device.q()));
}

TEST_F(PlanarArmRk4, ConservesEnergyWithoutTorqueOrFrictionOverOneSecondAt1kHz) {
  // End stops off: an inelastic stop takes energy away by design; this is the integrator's identity.
  PlanarArmRk4Device device(model, {}, /*end_stops=*/false);
  device.set_state(joints(0.3, 0.8), zero);  // released above horizontal: it falls and swings
  const double e0 = device.energy();
  double max_kinetic = 0.0, max_drift = 0.0;
  for (int k = 0; k < 1000; ++k) {
    device.step(zero, kDt);
    max_kinetic = std::max(max_kinetic, model.kinetic_energy(device.q(), device.dq()));
    max_drift = std::max(max_drift, std::abs(device.energy() - e0));
  }
  EXPECT_GT(max_kinetic, 1.0) << "the released arm did not swing";  // [J]
  EXPECT_LT(max_drift, 1e-6 * max_kinetic);
  EXPECT_NEAR(device.time_s(), 1.0, 1e-12);
  char drift[32];
  std::snprintf(drift, sizeof drift, "%.3g", max_drift);
  RecordProperty("max_energy_drift_J", drift);
}

TEST_F(PlanarArmRk4, FrictionOnlyDissipates) {
  PlanarArmRk4Device device(model, nominal_friction(), /*end_stops=*/false);
  device.set_state(joints(0.3, 0.8), zero);
  const double e0 = device.energy();
  double previous = e0;
  for (int k = 0; k < 1000; ++k) {
    device.step(zero, kDt);
    EXPECT_LE(device.energy(), previous + 1e-9) << "energy grew at step " << k;
    previous = device.energy();
  }
  EXPECT_LT(device.energy(), e0 - 0.1);  // [J]: the friction did work
}

TEST_F(PlanarArmRk4, GravityCompensationHoldsTheArmAtRest) {
  PlanarArmRk4Device device(model, nominal_friction());
  const JointVector q0 = joints(-0.4, 1.3);
  device.set_state(q0, zero);
  for (int k = 0; k < 1000; ++k) device.step(model.gravity(device.q()), kDt);
  EXPECT_LT((device.q() - q0).norm(), 1e-9);
  // And without it the arm falls: gravity acts along -y in the device as in the model.
  device.set_state(q0, zero);
  for (int k = 0; k < 100; ++k) device.step(zero, kDt);
  EXPECT_LT(device.tip_position().y(), model.forward_kinematics(q0).y() - 0.01);
}

TEST_F(PlanarArmRk4, EndStopsHoldTheArmInsideItsJointBox) {
  PlanarArmRk4Device device(model, {});
  device.set_state(joints(-1.2, 0.5), zero);  // falls towards the shoulder's lower stop
  for (int k = 0; k < 2000; ++k) {
    device.step(zero, kDt);
    ASSERT_TRUE(model.within_limits(device.q())) << "q = " << device.q().transpose() << " at step " << k;
  }
  EXPECT_GT(device.end_stop_hits(), 0);
}

TEST_F(PlanarArmRk4, MatchesTheBuiltInSerialDeviceOnTheSameModelAndFriction) {
  // The framework's serial_rigid_body (robots::SimulatedRobot) is the same RK4 with the same friction
  // and stops: a lab's device that agrees with it applies the friction as the framework does.
  const JointFriction friction = nominal_friction();
  PlanarArmRk4Device device(model, friction);
  teleop::robots::SimulatedRobot reference(model, friction);
  reference.set_end_stops(true);
  device.set_state(joints(0.2, 1.0), joints(0.5, -1.0));
  reference.set_state(device.q(), device.dq());
  for (int k = 0; k < 1000; ++k) {
    const JointVector tau = joints(2.0 * std::sin(3.0 * k * kDt), -0.5);
    device.step(tau, kDt, 2);
    reference.step(tau, kDt, 2);
  }
  EXPECT_LT((device.q() - reference.q()).norm(), 1e-12);
  EXPECT_LT((device.dq() - reference.dq()).norm(), 1e-12);
  EXPECT_EQ(device.end_stop_hits(), reference.end_stop_hits());
}

TEST_F(PlanarArmRk4, SubstepsSplitThePeriod) {
  PlanarArmRk4Device split(model, {}), fine(model, {});
  split.set_state(joints(0.1, 1.0), zero);
  fine.set_state(split.q(), zero);
  split.step(joints(1.0, 0.2), kDt, 4);
  for (int i = 0; i < 4; ++i) fine.step(joints(1.0, 0.2), kDt / 4);
  EXPECT_LT((split.q() - fine.q()).norm(), 1e-15);
  EXPECT_NEAR(split.time_s(), kDt, 1e-18);
}

TEST_F(PlanarArmRk4, SimulatesTheMassScaledArmAPlantMayHandIt) {
  // `mass_scale: 1.3` in a scenario: the plant wraps the model (robots::ScaledMassModel), keeping its name.
  const auto scaled = teleop::robots::with_mass_scale(std::make_unique<PlanarArmModel>(), 1.3);
  PlanarArmRk4Device device(*scaled, {});
  device.set_state(joints(-0.4, 1.3), zero);
  device.step(model.gravity(device.q()), kDt);  // the nominal G does not hold the heavier arm
  EXPECT_LT(device.dq()(0), 0.0);
}

TEST_F(PlanarArmRk4, RefusesOtherModelsBadFrictionAndBadSteps) {
  const auto entry = planar_arm_rk4_entry();
  EXPECT_EQ(entry.name, "planar_arm_rk4");
  EXPECT_NE(dynamic_cast<PlanarArmRk4Device*>(entry.make(model, {}, {}).get()), nullptr);
  const auto omni = teleop::robots::make_robot_model("phantom_omni");
  try {
    (void)entry.make(*omni, {}, {});
    ADD_FAILURE() << "the planar arm's device accepted the PHANToM Omni";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("planar_arm_rk4: simulates the planar_arm model only (got 'phantom_omni'"),
              std::string::npos)
        << e.what();
  }
  JointFriction three_joints;
  three_joints.viscous = JointVector::Constant(3, 0.1);
  EXPECT_THROW(PlanarArmRk4Device(model, three_joints), std::invalid_argument);
  PlanarArmRk4Device device(model, {});
  EXPECT_THROW(device.step(JointVector::Zero(3), kDt), std::invalid_argument);
  EXPECT_THROW(device.step(joints(std::nan(""), 0.0), kDt), std::invalid_argument);
  EXPECT_THROW(device.step(zero, 0.0), std::invalid_argument);
  EXPECT_THROW(device.step(zero, kDt, 0), std::invalid_argument);
  EXPECT_THROW(device.set_state(JointVector::Zero(3), zero), std::invalid_argument);
  EXPECT_EQ(device.time_s(), 0.0);  // nothing moved
}

TEST_F(PlanarArmRk4, StepDoesNotAllocate) {
  PlanarArmRk4Device device(model, nominal_friction());
  device.set_state(joints(0.1, 1.0), joints(0.3, -0.2));
  double sink = 0.0;
  const long before = test::heap_allocations();
  for (int k = 0; k < 1000; ++k) {
    device.step(joints(1.0, 0.1), kDt, 2);
    sink += device.tip_position().sum() + device.tip_velocity().sum() + device.energy();
  }
  EXPECT_EQ(test::heap_allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace lab
