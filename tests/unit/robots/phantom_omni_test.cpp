// PHANToM Omni: printed model (appendix D) facts that motivated the implementation choices.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>

#include "robots/phantom_omni.hpp"
#include "test_util.hpp"

namespace teleop::robots::phantom_omni {
namespace {

constexpr double kPi = std::numbers::pi;

JointVector make_q(double a, double b, double c) {
  JointVector q(3);
  q << a, b, c;
  return q;
}

double min_eigenvalue(const JointMatrix& H) {
  return Eigen::SelfAdjointEigenSolver<JointMatrix>(H).eigenvalues().minCoeff();
}

TEST(PhantomOmni, ForwardKinematicsKeepsThePrintedOffsetOrigin) {
  const Parameters p;
  const Vector3 home = forward_kinematics(p, make_q(0, 0, 0));
  EXPECT_LT((home - Vector3(0.0, p.L3 - p.L2, p.L1 - p.L4)).norm(), 1e-15);
  // Base turned by +90 deg: the arm points along -x (printed sign of x).
  EXPECT_LT((forward_kinematics(p, make_q(kPi / 2, 0, 0)) - Vector3(-p.L1, p.L3 - p.L2, -p.L4)).norm(), 1e-15);
}

TEST(PhantomOmni, PrintedInertiaIsIndefiniteOutsideTheChosenBox) {
  const Parameters p;
  // h11 < 0 at q2 = 0, q3 = -pi/2 (k1 + k2 - k3 - k4 < 0).
  EXPECT_LT(mass_matrix(p, make_q(0, 0, -kPi / 2))(0, 0), 0.0);
  // The lower 2x2 block loses definiteness once |q2 - q3| exceeds ~1.19 rad.
  EXPECT_LT(min_eigenvalue(mass_matrix(p, make_q(0, 0, -1.25))), 0.0);
  EXPECT_GT(min_eigenvalue(mass_matrix(p, make_q(0, 0, -1.0))), 0.0);
  // The box keeps |q2 - q3| <= 0.95 rad.
  const JointLimits l = limits(p);
  EXPECT_LE(std::max(l.q_max(1) - l.q_min(2), l.q_max(2) - l.q_min(1)), 0.95 + 1e-12);
}

TEST(PhantomOmni, GravityAndPotentialAreThePrintedOnes) {
  const Parameters p;
  const JointVector q = make_q(0.1, 0.3, -0.2);
  const JointVector G = gravity(p, q);
  EXPECT_EQ(G(0), 0.0);
  EXPECT_NEAR(G(1), p.k8 * std::cos(q(1)) + p.k10 * (q(1) - kPi / 2), 1e-15);
  EXPECT_NEAR(G(2), p.k9 * std::sin(q(2)), 1e-15);
  const double U = p.k8 * std::sin(q(1)) + 0.5 * p.k10 * std::pow(q(1) - kPi / 2, 2) - p.k9 * std::cos(q(2));
  const double U0 = 0.5 * p.k10 * std::pow(kPi / 2, 2) - p.k9;
  EXPECT_NEAR(potential_energy(p, q), U - U0, 1e-15);
}

TEST(PhantomOmni, PrintedJacobianAgreesWithTheDerivativeOfTheFk) {
  const Parameters p;
  std::mt19937 rng(3);
  for (int s = 0; s < 50; ++s) {
    const JointVector q = test::random_q(limits(p), rng);
    const double s1 = std::sin(q(0)), c1 = std::cos(q(0)), s2 = std::sin(q(1)), c2 = std::cos(q(1));
    const double s3 = std::sin(q(2)), c3 = std::cos(q(2));
    Eigen::Matrix3d printed;
    printed << -c1 * (p.L2 * s3 + p.L1 * c2), p.L1 * s1 * s2, -p.L2 * s1 * c3,  //
        0, p.L1 * c2, p.L2 * s3,                                                //
        -p.L1 * s1 * c2 - p.L2 * s1 * s3, -p.L1 * s2 * c1, p.L2 * c1 * c3;
    EXPECT_LT((Eigen::Matrix3d(jacobian(p, q)) - printed).norm(), 1e-15);
  }
}

TEST(PhantomOmni, PrintedInverseKinematicsTheta1UsesZNotY) {
  // Seed: theta1 = -atan(x / (y + L4)). Correct (from the FK): atan2(-x, z + L4).
  const Parameters p;
  const JointVector q = make_q(0.4, 0.1, 0.2);
  const Vector3 x = forward_kinematics(p, q);
  EXPECT_NEAR(std::atan2(-x(0), x(2) + p.L4), q(0), 1e-12);
  EXPECT_GT(std::abs(-std::atan(x(0) / (x(1) + p.L4)) - q(0)), 1e-2);
  ASSERT_TRUE(inverse_kinematics(p, x).has_value());
  EXPECT_NEAR((*inverse_kinematics(p, x))(0), q(0), 1e-12);
}

// Printed c_ij (appendix D).
Eigen::Matrix3d printed_coriolis(const Parameters& p, const JointVector& q, const JointVector& dq) {
  const double s2 = std::sin(q(1)), c2 = std::cos(q(1)), s3 = std::sin(q(2)), c3 = std::cos(q(2));
  const double s22 = std::sin(2 * q(1)), s33 = std::sin(2 * q(2)), c23 = std::cos(q(1) - q(2));
  Eigen::Matrix3d C;
  C(0, 0) = -p.k2 * dq(1) * s22 - p.k3 * dq(2) * s33 - 0.5 * p.k4 * dq(1) * s2 * s3 + 0.5 * p.k4 * dq(2) * c2 * c3;
  C(0, 1) = -p.k2 * dq(0) * s22 + p.k5 * dq(1) * c2 - 0.5 * p.k4 * dq(0) * s2 * s3;
  C(0, 2) = -p.k3 * dq(0) * s33 + 0.5 * p.k4 * dq(0) * c2 * c3;
  C(1, 0) = p.k2 * dq(0) * s22 + 0.5 * p.k4 * dq(0) * s2 * s3;
  C(1, 1) = 0;
  C(1, 2) = 0.5 * p.k4 * dq(2) * c23;
  C(2, 0) = p.k3 * dq(0) * s33 + 0.5 * p.k4 * dq(0) * c2 * c3;
  C(2, 1) = -0.5 * p.k4 * dq(1) * c23;
  C(2, 2) = 0;
  return C;
}

TEST(PhantomOmni, PrintedCoriolisDisagreesWithChristoffelOnlyInC31) {
  // Christoffel: c31 = (k3 sin 2q3 - 0.5 k4 cos q2 cos q3) dq1; the seed prints + for the k4 term.
  const Parameters p;
  std::mt19937 rng(4);
  for (int s = 0; s < 50; ++s) {
    const JointVector q = test::random_q(limits(p), rng, 0.05);
    const JointVector dq = test::random_vector(3, 1.0, rng);
    const Eigen::Matrix3d diff = Eigen::Matrix3d(coriolis_matrix(p, q, dq)) - printed_coriolis(p, q, dq);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        if (i == 2 && j == 0) {
          EXPECT_NEAR(diff(i, j), -p.k4 * std::cos(q(1)) * std::cos(q(2)) * dq(0), 1e-15);
        } else {
          EXPECT_NEAR(diff(i, j), 0.0, 1e-15) << "c" << i + 1 << j + 1;
        }
      }
    }
  }
}

}  // namespace
}  // namespace teleop::robots::phantom_omni

namespace teleop::robots::phantom_omni {
namespace {

TEST(PhantomOmni, KinematicsHoldWithUnequalLinkLengths) {
  Parameters p;
  p.L2 = 0.12;
  const Model m(p);
  std::mt19937 rng(12);
  for (int s = 0; s < 200; ++s) {
    const JointVector q = test::random_q(m.limits(), rng);
    const TaskJacobian J = m.jacobian(q);
    for (int j = 0; j < 3; ++j) {
      JointVector e = JointVector::Zero(3);
      e(j) = 1e-6;
      const Vector3 fd = (m.forward_kinematics(q + e) - m.forward_kinematics(q - e)) / 2e-6;
      EXPECT_LT((J.col(j) - fd).norm(), 1e-6 * J.norm());
    }
    const auto q_ik = m.inverse_kinematics(m.forward_kinematics(q));
    ASSERT_TRUE(q_ik.has_value());
    EXPECT_LT((*q_ik - q).cwiseAbs().maxCoeff(), 1e-9);
  }
}

}  // namespace
}  // namespace teleop::robots::phantom_omni
