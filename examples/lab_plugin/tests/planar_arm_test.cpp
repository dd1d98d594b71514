// The planar arm's model held to the identities the framework's models are tested with
// (tests/unit/robots/model_identities_test.cpp), against an inverse dynamics derived here
// independently (Newton-Euler, link by link), and to a few values worked out by hand.
#include "planar_arm.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "alloc_counter.hpp"
#include "test_util.hpp"

namespace lab {
namespace {

/// Planar cross product r x f (its z component).
double cross(const Eigen::Vector2d& r, const Eigen::Vector2d& f) { return r.x() * f.y() - r.y() * f.x(); }
/// alpha x r for an angular acceleration alpha about z.
Eigen::Vector2d turn(double alpha, const Eigen::Vector2d& r) { return alpha * Eigen::Vector2d(-r.y(), r.x()); }

/// Newton-Euler inverse dynamics of the two links, from their free-body diagrams (not from H, C, G):
/// accelerations of the centres outwards, then the joint forces and torques inwards.
JointVector newton_euler(const PlanarArmParameters& p, const JointVector& q, const JointVector& dq, const JointVector& ddq) {
  const Eigen::Vector2d u1(std::cos(q(0)), std::sin(q(0))), u12(std::cos(q(0) + q(1)), std::sin(q(0) + q(1)));
  const double w1 = dq(0), w2 = dq(0) + dq(1), a1 = ddq(0), a2 = ddq(0) + ddq(1);
  const Eigen::Vector2d up_g(0.0, p.g);  // gravity as an upward acceleration of the base
  const Eigen::Vector2d acc_c1 = turn(a1, p.lc1 * u1) - w1 * w1 * p.lc1 * u1 + up_g;
  const Eigen::Vector2d acc_elbow = turn(a1, p.l1 * u1) - w1 * w1 * p.l1 * u1 + up_g;
  const Eigen::Vector2d acc_c2 = acc_elbow + turn(a2, p.lc2 * u12) - w2 * w2 * p.lc2 * u12;
  const Eigen::Vector2d f2 = p.m2 * acc_c2;             // on the forearm at the elbow
  const Eigen::Vector2d f1 = p.m1 * acc_c1 + f2;        // on the upper arm at the shoulder
  const double tau2 = p.i2 * a2 + cross(p.lc2 * u12, f2);  // moments about each link's centre
  const double tau1 = p.i1 * a1 + tau2 + cross(p.lc1 * u1, f1) + cross((p.l1 - p.lc1) * u1, f2);
  JointVector tau(2);
  tau << tau1, tau2;
  return tau;
}

class PlanarArm : public ::testing::Test {
 protected:
  PlanarArmModel model;
  const PlanarArmParameters& p = model.parameters();
  std::mt19937 rng{20260101};
  static constexpr int kSamples = 500;
  JointVector zero = JointVector::Zero(2);
};

TEST_F(PlanarArm, HandWorkedValues) {
  EXPECT_EQ(model.name(), "planar_arm");
  EXPECT_EQ(model.dof(), 2);
  // Stretched out along +x: the tip at l1 + l2, every gravity lever arm at its longest.
  EXPECT_LT((model.forward_kinematics(zero) - Vector3(0.6, 0.0, 0.0)).norm(), 1e-15);
  JointVector G0(2);
  G0 << 9.81 * (1.2 * 0.15 + 0.8 * 0.30 + 0.8 * 0.15), 9.81 * 0.8 * 0.15;  // 5.297, 1.177 N m
  EXPECT_LT((model.gravity(zero) - G0).norm(), 1e-12);
  // Hanging straight down: no gravity torque, the lowest potential energy of the arm.
  JointVector down(2);
  down << -std::numbers::pi / 2, 0.0;
  EXPECT_LT(model.gravity(down).norm(), 1e-12);
  EXPECT_NEAR(model.potential_energy(down), -9.81 * (0.18 + 0.24 + 0.12), 1e-12);
  // Elbow at 90 deg: H12 = H22 (the l1 lc2 c2 coupling vanishes).
  JointVector bent(2);
  bent << 0.3, std::numbers::pi / 2;
  const JointMatrix H = model.mass_matrix(bent);
  EXPECT_NEAR(H(1, 1), 0.8 * 0.09 / 12 + 0.8 * 0.0225, 1e-15);
  EXPECT_NEAR(H(0, 1), H(1, 1), 1e-15);
  EXPECT_NEAR(H(0, 0), 1.2 * 0.09 / 12 + 1.2 * 0.0225 + 0.8 * 0.09 + H(1, 1), 1e-15);
}

TEST_F(PlanarArm, TorqueLimitsAreThreeTimesTheLargestGravityTorqueOverTheBox) {
  JointVector worst = JointVector::Zero(2);
  test::for_each_grid_point(model.limits(), 61,
                            [&](const JointVector& q) { worst = worst.cwiseMax(model.gravity(q).cwiseAbs()); });
  for (int i = 0; i < 2; ++i) EXPECT_GE(model.limits().tau_max(i), 2.9 * worst(i)) << "joint " << i;
}

TEST_F(PlanarArm, MassMatrixIsSymmetricPositiveDefiniteWithMarginOverTheBox) {
  // Stated margin: lambda_min(H) >= 2 % of lambda_max(H) over the box (as the framework holds its models
  // to; the worst, 2.7 %, is at the elbow stop nearest the stretched-out arm).
  double worst = 1.0;
  test::for_each_grid_point(model.limits(), 41, [&](const JointVector& q) {
    const JointMatrix H = model.mass_matrix(q);
    ASSERT_EQ(H, H.transpose());
    const Eigen::SelfAdjointEigenSolver<JointMatrix> eig(H);
    worst = std::min(worst, eig.eigenvalues().minCoeff() / eig.eigenvalues().maxCoeff());
  });
  EXPECT_GE(worst, 0.02);
  RecordProperty("worst_eigen_ratio", std::to_string(worst));
}

TEST_F(PlanarArm, HdotMinusTwoCIsSkewSymmetric) {
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model.limits(), rng), dq = test::random_vector(2, 3.0, rng);
    const JointMatrix N = test::mass_matrix_rate_fd(model, q, dq) - 2.0 * model.coriolis_matrix(q, dq);
    // N vanishes at some states; the central difference's round-off, eps |H| / h ~ 2e-10 |H|, does not.
    const double tolerance = 1e-7 * N.norm() + 1e-9 * model.mass_matrix(q).norm();
    EXPECT_LT((N + N.transpose()).norm(), tolerance) << "q = " << q.transpose() << ", dq = " << dq.transpose();
  }
}

TEST_F(PlanarArm, CoriolisTermMatchesLagrangeEquations) {
  // C dq = dH/dt dq - d/dq (dq^T H dq / 2): independent of how C is split.
  constexpr double h = 1e-6;
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model.limits(), rng), dq = test::random_vector(2, 3.0, rng);
    JointVector grad_T(2);
    for (int k = 0; k < 2; ++k) {
      const JointVector e = h * JointVector::Unit(2, k);
      grad_T(k) = (model.kinetic_energy(q + e, dq) - model.kinetic_energy(q - e, dq)) / (2 * h);
    }
    const JointVector expected = test::mass_matrix_rate_fd(model, q, dq) * dq - grad_T;
    EXPECT_LT((model.coriolis_matrix(q, dq) * dq - expected).norm(), 1e-7 * (expected.norm() + 1e-6));
  }
}

TEST_F(PlanarArm, HCAndGAreThoseOfTheNewtonEulerInverseDynamics) {
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model.limits(), rng), dq = test::random_vector(2, 3.0, rng);
    const JointVector G = newton_euler(p, q, zero, zero);
    EXPECT_LT((model.gravity(q) - G).norm(), 1e-12) << "q = " << q.transpose();
    // H column by column: tau = ID(q, 0, e_i) - G.
    JointMatrix H(2, 2);
    for (int i = 0; i < 2; ++i) H.col(i) = newton_euler(p, q, zero, JointVector::Unit(2, i)) - G;
    EXPECT_LT((model.mass_matrix(q) - H).norm(), 1e-12 * H.norm()) << "q = " << q.transpose();
    // C dq = ID(q, dq, 0) - G.
    const JointVector c_dq = newton_euler(p, q, dq, zero) - G;
    // c_dq is a difference of torques of size G: its round-off is that of G.
    EXPECT_LT((model.coriolis_matrix(q, dq) * dq - c_dq).norm(), 1e-12 * (c_dq.norm() + G.norm()));
    // And RobotModel's inverse dynamics, H ddq + C dq + G, is Newton-Euler's.
    const JointVector ddq = test::random_vector(2, 50.0, rng);
    const JointVector tau = newton_euler(p, q, dq, ddq);
    EXPECT_LT((model.inverse_dynamics(q, dq, ddq) - tau).norm(), 1e-12 * tau.norm());
  }
}

TEST_F(PlanarArm, ClosedFormForwardDynamicsEqualsTheLdltOfRobotModel) {
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model.limits(), rng), dq = test::random_vector(2, 3.0, rng);
    const JointVector tau = test::random_vector(2, 10.0, rng);
    const JointVector ddq_ldlt = model.RobotModel::forward_dynamics(q, dq, tau);
    EXPECT_LT((model.forward_dynamics(q, dq, tau) - ddq_ldlt).norm(), 1e-12 * ddq_ldlt.norm());
    // and inverts the inverse dynamics
    const JointVector ddq = test::random_vector(2, 50.0, rng);
    EXPECT_LT((model.forward_dynamics(q, dq, model.inverse_dynamics(q, dq, ddq)) - ddq).norm(), 1e-10 * ddq.norm());
  }
}

TEST_F(PlanarArm, GravityIsTheGradientOfPotentialEnergy) {
  constexpr double h = 1e-6;
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model.limits(), rng);
    for (int k = 0; k < 2; ++k) {
      const JointVector e = h * JointVector::Unit(2, k);
      const double fd = (model.potential_energy(q + e) - model.potential_energy(q - e)) / (2 * h);
      EXPECT_NEAR(model.gravity(q)(k), fd, 1e-8) << "joint " << k << " at q = " << q.transpose();
    }
  }
}

TEST_F(PlanarArm, JacobianMatchesCentralDifferencesOfForwardKinematics) {
  constexpr double h = 1e-6;
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model.limits(), rng);
    const TaskJacobian J = model.jacobian(q);
    ASSERT_EQ(J.cols(), 2);
    EXPECT_EQ(J.row(2).norm(), 0.0);  // the arm stays in its plane
    for (int j = 0; j < 2; ++j) {
      const JointVector e = h * JointVector::Unit(2, j);
      const Vector3 fd = (model.forward_kinematics(q + e) - model.forward_kinematics(q - e)) / (2 * h);
      EXPECT_LT((J.col(j) - fd).norm(), 1e-8) << "column " << j << " at q = " << q.transpose();
    }
  }
}

TEST_F(PlanarArm, InverseKinematicsInvertsForwardKinematicsOverTheBoxFacesIncluded) {
  test::for_each_grid_point(model.limits(), 31, [&](const JointVector& q) {
    const auto q_ik = model.inverse_kinematics(model.forward_kinematics(q));
    ASSERT_TRUE(q_ik.has_value()) << "q = " << q.transpose();
    EXPECT_LT((*q_ik - q).cwiseAbs().maxCoeff(), 1e-9) << "q = " << q.transpose();
    EXPECT_TRUE(model.within_limits(*q_ik));
  });
}

TEST_F(PlanarArm, TheElbowUpBranchIsTheMirrorPosture) {
  PlanarArmParameters up;
  up.elbow = ElbowBranch::up;
  up.q_min = {-1.5, -2.6};
  up.q_max = {1.5, -0.15};
  const PlanarArmModel mirrored(up);
  test::for_each_grid_point(mirrored.limits(), 21, [&](const JointVector& q) {
    const auto q_ik = mirrored.inverse_kinematics(mirrored.forward_kinematics(q));
    ASSERT_TRUE(q_ik.has_value()) << "q = " << q.transpose();
    EXPECT_LT((*q_ik - q).cwiseAbs().maxCoeff(), 1e-9) << "q = " << q.transpose();
  });
}

TEST_F(PlanarArm, InverseKinematicsRefusesWhatTheArmCannotReachOnItsBranch) {
  EXPECT_FALSE(model.inverse_kinematics(Vector3(0.61, 0.0, 0.0)).has_value());   // beyond l1 + l2
  EXPECT_FALSE(model.inverse_kinematics(Vector3(0.4, 0.1, 0.01)).has_value());   // out of the plane
  EXPECT_FALSE(model.inverse_kinematics(Vector3(0.0, 0.0, 0.0)).has_value());    // on the shoulder axis
  JointVector q(2);
  q << 1.7, 1.0;  // reachable, but the shoulder beyond its 1.5 rad stop
  EXPECT_FALSE(model.inverse_kinematics(model.forward_kinematics(q)).has_value());
  q << 0.2, 0.05;  // nearly stretched out: elbow inside its 0.15 rad clearance from the singularity
  EXPECT_FALSE(model.inverse_kinematics(model.forward_kinematics(q)).has_value());
  // An elbow-up posture is answered with the elbow-down solution of the same tip.
  q << 0.9, -1.0;
  const auto q_down = model.inverse_kinematics(model.forward_kinematics(q));
  ASSERT_TRUE(q_down.has_value());
  EXPECT_NEAR((*q_down)(1), 1.0, 1e-12);
  EXPECT_LT((model.forward_kinematics(*q_down) - model.forward_kinematics(q)).norm(), 1e-12);
}

TEST_F(PlanarArm, WrongSizesAreRefusedAtTheApiBoundary) {
  const JointVector three = JointVector::Zero(3);
  EXPECT_THROW((void)model.mass_matrix(three), std::invalid_argument);
  EXPECT_THROW((void)model.coriolis_matrix(zero, three), std::invalid_argument);
  EXPECT_THROW((void)model.forward_dynamics(zero, zero, three), std::invalid_argument);
  EXPECT_THROW((void)model.forward_kinematics(three), std::invalid_argument);
}

TEST_F(PlanarArm, ModelCallsDoNotAllocate) {
  const JointVector q = test::random_q(model.limits(), rng), dq = test::random_vector(2, 1.0, rng);
  const JointVector tau = test::random_vector(2, 1.0, rng);
  const teleop::robots::RobotModel& m = model;  // through the interface, as the services call it
  double sink = 0.0;
  const long before = test::heap_allocations();
  for (int k = 0; k < 100; ++k) {
    sink += m.forward_kinematics(q).sum() + m.jacobian(q).sum() + m.mass_matrix(q).sum();
    sink += m.coriolis_matrix(q, dq).sum() + m.gravity(q).sum() + m.potential_energy(q);
    sink += m.forward_dynamics(q, dq, tau).sum() + m.inverse_dynamics(q, dq, tau).sum() + m.saturate(tau).sum();
    const auto ik = m.inverse_kinematics(m.forward_kinematics(q));
    sink += ik ? ik->sum() : 0.0;
  }
  EXPECT_EQ(test::heap_allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace lab
