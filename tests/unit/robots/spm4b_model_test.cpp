// The 4B-SPM as a RobotModel (robots/spm4b_model.hpp) and as a simulated device
// (robots/simulated_device.hpp): the RobotModel identities on assembled postures, the branch
// continuation, NaN outside the assembled set, faults of the device.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "robots/simulated_device.hpp"
#include "robots/simulated_robot.hpp"
#include "robots/spm4b_model.hpp"

namespace teleop::robots::spm4b {
namespace {

JointVector jv(double a, double b, double c) {
  JointVector v(3);
  v << a, b, c;
  return v;
}

/// Random motor angles well inside the assembled, non-singular region (|theta_i| <= 0.5 rad).
std::vector<JointVector> sample_postures(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<JointVector> out;
  for (int i = 0; i < n; ++i) out.push_back(jv(u(rng), u(rng), u(rng)));
  return out;
}

TEST(Spm4bModel, RegisteredUnderItsNameWithoutGravityOrIk) {
  const auto m = make_robot_model("spm4b");
  EXPECT_EQ(m->name(), "spm4b");
  EXPECT_EQ(m->dof(), 3);
  const JointVector q = jv(0.2, -0.1, 0.3);
  EXPECT_TRUE(m->gravity(q).isZero(0.0));
  EXPECT_EQ(m->potential_energy(q), 0.0);
  EXPECT_FALSE(m->inverse_kinematics(m->forward_kinematics(q)).has_value());
  EXPECT_TRUE(m->within_limits(JointVector::Zero(3)));
}

TEST(Spm4bModel, AgreesWithTheFreeFunctionsOnTheContinuedPosture) {
  const Model m;
  const Parameters p;
  for (const auto& q : sample_postures(50, 1)) {
    const auto full = m.posture(q);
    ASSERT_TRUE(full.has_value()) << q.transpose();
    EXPECT_LT(constraints(p, *full).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((m.mass_matrix(q) - reduced_mass_matrix(p, *full)).cwiseAbs().maxCoeff(), 1e-13);
    const JointVector dq = jv(0.3, -0.7, 0.5);
    const Active n = velocity_product(p, *full, Active(dq(0), dq(1), dq(2)));
    // C dq = n exactly: the symbols come from n by polarisation.
    EXPECT_LT((m.coriolis_matrix(q, dq) * dq - JointVector(n)).cwiseAbs().maxCoeff(), 1e-12 * (1 + n.norm()));
  }
}

TEST(Spm4bModel, MassMatrixSymmetricPositiveDefinite) {
  const Model m;
  for (const auto& q : sample_postures(100, 2)) {
    const JointMatrix H = m.mass_matrix(q);
    EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::SelfAdjointEigenSolver<JointMatrix> eig(H);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << q.transpose();
  }
}

TEST(Spm4bModel, MdotMinusTwoCIsSkewSymmetric) {
  const Model m;
  const double h = 1e-6;
  for (const auto& q : sample_postures(30, 3)) {
    const JointVector dq = jv(0.4, 0.9, -0.6);
    const JointMatrix Mdot = (m.mass_matrix(q + h * dq) - m.mass_matrix(q - h * dq)) / (2 * h);
    const JointMatrix S = Mdot - 2.0 * m.coriolis_matrix(q, dq);
    EXPECT_LT((S + S.transpose()).cwiseAbs().maxCoeff(), 1e-7 * (1 + Mdot.cwiseAbs().maxCoeff())) << q.transpose();
  }
}

TEST(Spm4bModel, JacobianMatchesCentralDifferencesOfThePlatformCentre) {
  const Model m;
  const double h = 1e-6;
  for (const auto& q : sample_postures(30, 4)) {
    const TaskJacobian J = m.jacobian(q);
    for (int j = 0; j < 3; ++j) {
      const JointVector e = JointVector::Unit(3, j);
      const Vector3 fd = (m.forward_kinematics(q + h * e) - m.forward_kinematics(q - h * e)) / (2 * h);
      EXPECT_LT((J.col(j) - fd).cwiseAbs().maxCoeff(), 1e-8);
    }
    // The centre stays on its sphere about O: the task space is two-dimensional.
    const Parameters p;
    EXPECT_NEAR(m.forward_kinematics(q).norm(), std::sqrt(p.r * p.r - p.h * p.h / 3), 1e-12);
  }
}

TEST(Spm4bModel, ForwardDynamicsInvertsInverseDynamics) {
  const Model m;
  for (const auto& q : sample_postures(30, 5)) {
    const JointVector dq = jv(-0.2, 0.5, 0.1), ddq = jv(1.0, -2.0, 0.5);
    const JointVector tau = m.inverse_dynamics(q, dq, ddq);
    EXPECT_LT((m.forward_dynamics(q, dq, tau) - ddq).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(Spm4bModel, DynamicsOverridesEqualTheDefaultsBuiltFromMAndC) {
  // Model::forward_dynamics / inverse_dynamics use M and n of one ReducedDynamics; RobotModel's
  // defaults go through mass_matrix and the polarised coriolis_matrix. Same equation.
  const Model m;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& q : sample_postures(50, 7)) {
    const JointVector dq = jv(u(rng), u(rng), u(rng)), tau = jv(u(rng), u(rng), u(rng));
    const JointVector ddq_default = m.RobotModel::forward_dynamics(q, dq, tau);
    EXPECT_LT((m.forward_dynamics(q, dq, tau) - ddq_default).norm(), 1e-11 * ddq_default.norm()) << q.transpose();
    const JointVector ddq = 10.0 * jv(u(rng), u(rng), u(rng));
    const JointVector tau_default = m.RobotModel::inverse_dynamics(q, dq, ddq);
    EXPECT_LT((m.inverse_dynamics(q, dq, ddq) - tau_default).norm(), 1e-12 * tau_default.norm()) << q.transpose();
  }
  // Past the Type-II singularity on the seed's step direction there is no model.
  EXPECT_TRUE(m.forward_dynamics(jv(0.9, 0.9, -0.9), jv(0, 0, 0), jv(0, 0, 0)).array().isNaN().all());
  EXPECT_TRUE(m.inverse_dynamics(jv(0.9, 0.9, -0.9), jv(0, 0, 0), jv(0, 0, 0)).array().isNaN().all());
}

TEST(Spm4bModel, ResultsDoNotDependOnTheCallHistory) {
  const Model fresh, travelled;
  (void)travelled.mass_matrix(jv(0.5, -0.4, 0.45));  // the cache now sits elsewhere
  (void)travelled.mass_matrix(jv(-0.5, 0.3, -0.2));
  const JointVector q = jv(0.7, 0.7, -0.7), dq = jv(0.1, 0.2, 0.3);
  EXPECT_LT((fresh.mass_matrix(q) - travelled.mass_matrix(q)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((fresh.coriolis_matrix(q, dq) - travelled.coriolis_matrix(q, dq)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Spm4bModel, NaNWhereTheMechanismIsSingularOrDoesNotAssemble) {
  const Model m;
  // The seed's step direction (1, 1, -1) meets a Type-II singularity near 0.797 rad.
  for (double s : {0.85, 0.95}) {
    const JointVector q = jv(s, s, -s);
    EXPECT_FALSE(m.assembles(q)) << s;
    EXPECT_FALSE(m.mass_matrix(q).allFinite()) << s;
    EXPECT_FALSE(m.forward_kinematics(q).allFinite()) << s;
  }
  EXPECT_FALSE(m.assembles(jv(std::nan(""), 0, 0)));
  // And it recovers: the cache kept the last good posture.
  EXPECT_TRUE(m.assembles(jv(0.7, 0.7, -0.7)));
  EXPECT_TRUE(m.mass_matrix(JointVector::Zero(3)).allFinite());
}

// ------------------------------------------------------------------------------- the device

TEST(Spm4bDevice, MakeSimulatedDevicePicksTheClosedChainSimulator) {
  const Model m;
  auto dev = make_simulated_device(m, {});
  EXPECT_NE(dynamic_cast<Spm4bDevice*>(dev.get()), nullptr);
  const auto omni = make_robot_model("phantom_omni");
  auto serial = make_simulated_device(*omni, {});
  EXPECT_NE(dynamic_cast<SimulatedRobot*>(serial.get()), nullptr);
  EXPECT_EQ(serial->fault(), DeviceFault::none);
  EXPECT_EQ(serial->singularity_measure(), 1.0);
}

TEST(Spm4bDevice, ConservesEnergyAndClosureWithoutTorque) {
  const Model m;
  Spm4bDevice dev(m);
  dev.set_state(jv(0.1, -0.05, 0.08), jv(0.3, -0.2, 0.25));
  const double e0 = 0.5 * dev.dq().dot(m.mass_matrix(dev.q()) * dev.dq());
  double worst_residual = 0;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(dev.step(JointVector::Zero(3), 1e-3), DeviceFault::none);
    worst_residual = std::max(worst_residual, dev.constraint_residual());
  }
  const double e1 = 0.5 * dev.dq().dot(m.mass_matrix(dev.q()) * dev.dq());
  EXPECT_LT(std::abs(e1 - e0) / e0, 1e-9);
  EXPECT_LT(worst_residual, 1e-12);
  EXPECT_NEAR(dev.time_s(), 2.0, 1e-9);
  // The device's tip is the model's forward kinematics of its state.
  EXPECT_LT((dev.tip_position() - m.forward_kinematics(dev.q())).norm(), 1e-12);
  EXPECT_LT((dev.tip_velocity() - m.jacobian(dev.q()) * dev.dq()).norm(), 1e-10);
}

TEST(Spm4bDevice, ReportsTheSingularityAndThenHolds) {
  const Model m;
  Spm4bDevice dev(m);
  const JointVector push = jv(0.5, 0.5, -0.5);  // towards the singularity on (1, 1, -1)
  DeviceFault f = DeviceFault::none;
  int k = 0;
  for (; k < 5000 && f == DeviceFault::none; ++k) f = dev.step(push, 1e-3);
  ASSERT_EQ(f, DeviceFault::type_ii_singularity) << "after " << k << " steps, q = " << dev.q().transpose();
  ASSERT_TRUE(dev.fault_time_s().has_value());
  EXPECT_NEAR(*dev.fault_time_s(), k * 1e-3, 1e-9);
  EXPECT_LT(dev.singularity_measure(), 0.02);  // below the threshold, or det A changed sign within the step
  EXPECT_TRUE(dev.dq().isZero(0.0));
  const JointVector held = dev.q();
  EXPECT_EQ(dev.step(push, 1e-3), DeviceFault::type_ii_singularity);
  EXPECT_EQ(dev.q(), held);
  EXPECT_STREQ(to_string(dev.fault()), "type_ii_singularity");
}

TEST(Spm4bDevice, RefusesPosturesThatDoNotAssembleAndBadTorques) {
  const Model m;
  Spm4bDevice dev(m);
  EXPECT_THROW(dev.set_state(jv(0.95, 0.95, -0.95), JointVector::Zero(3)), std::invalid_argument);
  EXPECT_THROW(dev.step(jv(std::nan(""), 0, 0), 1e-3), std::invalid_argument);
  EXPECT_THROW(dev.step(JointVector::Zero(2), 1e-3), std::invalid_argument);
  EXPECT_THROW(dev.step(JointVector::Zero(3), 0.0), std::invalid_argument);
  EXPECT_EQ(dev.fault(), DeviceFault::none);
  EXPECT_TRUE(dev.q().isZero(0.0));
}

}  // namespace
}  // namespace teleop::robots::spm4b
