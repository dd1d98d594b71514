// PHANToM Premium 1.0: the model against an independently built point-mass description and
// against the seed's printed formulas (appendix C).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <random>

#include "robots/phantom_premium.hpp"
#include "test_util.hpp"

namespace teleop::robots::phantom_premium {
namespace {

constexpr double kPi = std::numbers::pi;

JointVector make_q(double a, double b, double c) {
  JointVector q(3);
  q << a, b, c;
  return q;
}

// Point masses of the model, written from the geometry: arm plane spanned by the radial direction
// (sin q1, 0, cos q1) and the vertical y; (rho, eta) = radial and vertical coordinates.
struct PointMass {
  double m;
  Vector3 (*position)(const Parameters&, const JointVector&);
};

Vector3 in_arm_plane(const JointVector& q, double rho, double eta) {
  return {std::sin(q(0)) * rho, eta, std::cos(q(0)) * rho};
}
Vector3 pos_a(const Parameters& p, const JointVector& q) {
  return in_arm_plane(q, p.L1 * std::cos(q(1)) + 0.5 * p.L2 * std::sin(q(2)),
                      p.L1 * std::sin(q(1)) - 0.5 * p.L2 * std::cos(q(2)));
}
Vector3 pos_c(const Parameters& p, const JointVector& q) {
  return in_arm_plane(q, 0.5 * p.L1 * std::cos(q(1)) + p.L3 * std::sin(q(2)),
                      0.5 * p.L1 * std::sin(q(1)) - p.L3 * std::cos(q(2)));
}
Vector3 pos_be(const Parameters& p, const JointVector& q) {
  return in_arm_plane(q, p.l_be * std::cos(q(1)), p.l_be * std::sin(q(1)));
}
Vector3 pos_df(const Parameters& p, const JointVector& q) {
  return in_arm_plane(q, -p.l_df * std::sin(q(2)), p.l_df * std::cos(q(2)));
}

Eigen::Matrix3d point_jacobian_fd(Vector3 (*pos)(const Parameters&, const JointVector&),
                                  const Parameters& p, const JointVector& q) {
  constexpr double h = 1e-6;
  Eigen::Matrix3d J;
  for (int j = 0; j < 3; ++j) {
    JointVector e = JointVector::Zero(3);
    e(j) = h;
    J.col(j) = (pos(p, q + e) - pos(p, q - e)) / (2 * h);
  }
  return J;
}

TEST(PhantomPremium, ForwardKinematicsHasItsOriginAtHomeAndKnownPoses) {
  const Parameters p;
  EXPECT_LT(forward_kinematics(p, make_q(0, 0, 0)).norm(), 1e-15);
  // Upper arm straight up: the tip rises by L1 and moves back by L1.
  EXPECT_LT((forward_kinematics(p, make_q(0, kPi / 2, 0)) - Vector3(0, p.L1, -p.L1)).norm(), 1e-15);
  // Base turned by 90 deg: the arm points along +x.
  EXPECT_LT((forward_kinematics(p, make_q(kPi / 2, 0, 0)) - Vector3(p.L1, 0, -p.L1)).norm(), 1e-15);
}

TEST(PhantomPremium, MassMatrixIsTheKineticEnergyOfThePointMasses) {
  // Fails with the seed's printed 0.125 coefficient of cos(q2) sin(q3) in h11.
  const Parameters p;
  std::mt19937 rng(7);
  for (int s = 0; s < 200; ++s) {
    const JointVector q = test::random_q(limits(p), rng);
    const Eigen::Matrix3d Ja = point_jacobian_fd(pos_a, p, q);
    const Eigen::Matrix3d Jc = point_jacobian_fd(pos_c, p, q);
    const Eigen::Matrix3d H_pm = p.m_a * Ja.transpose() * Ja + p.m_c * Jc.transpose() * Jc;
    const JointMatrix H = mass_matrix(p, q);
    EXPECT_LT((H - H_pm).norm(), 1e-9 * H.norm()) << "q = " << q.transpose();
  }
}

TEST(PhantomPremium, PotentialEnergyIsGravityOfAllFourMassesWithCavusogluOffsets) {
  const Parameters p;
  EXPECT_DOUBLE_EQ(p.l_be, -0.0368);
  EXPECT_DOUBLE_EQ(p.l_df, 0.0527);
  const auto U_pm = [&](const JointVector& q) {
    return p.g * (p.m_a * pos_a(p, q).y() + p.m_c * pos_c(p, q).y() + p.m_be * pos_be(p, q).y() +
                  p.m_df * pos_df(p, q).y());
  };
  const double U0 = U_pm(JointVector::Zero(3));
  std::mt19937 rng(8);
  for (int s = 0; s < 200; ++s) {
    const JointVector q = test::random_q(limits(p), rng);
    EXPECT_NEAR(potential_energy(p, q), U_pm(q) - U0, 1e-15);
  }
  EXPECT_EQ(potential_energy(p, JointVector::Zero(3)), 0.0);
}

TEST(PhantomPremium, GravityMatchesThePrintedFormWithTheChosenOffsets) {
  const Parameters p;
  const JointVector q = make_q(0.3, 0.2, -0.4);
  const double g2 = p.g * (p.L1 * (p.m_a + 0.5 * p.m_c) + p.l_be * p.m_be) * std::cos(q(1));
  const double g3 = p.g * (0.5 * p.L2 * p.m_a + p.L3 * p.m_c - p.l_df * p.m_df) * std::sin(q(2));
  const JointVector G = gravity(p, q);
  EXPECT_EQ(G(0), 0.0);
  EXPECT_NEAR(G(1), g2, 1e-15);
  EXPECT_NEAR(G(2), g3, 1e-15);
}

TEST(PhantomPremium, JacobianDeterminantVanishesOnlyAtTheElbowSingularity) {
  // det J = +-L1 L2 (L1 C2 + L2 S3) cos(q2 - q3): away from zero in the box.
  const Parameters p;
  test::for_each_grid_point(limits(p), 11, [&](const JointVector& q) {
    const double radial = p.L1 * std::cos(q(1)) + p.L2 * std::sin(q(2));
    const double expected = p.L1 * p.L2 * radial * std::cos(q(1) - q(2));
    EXPECT_NEAR(std::abs(Eigen::Matrix3d(jacobian(p, q)).determinant()), std::abs(expected), 1e-15);
    EXPECT_GT(std::abs(expected), 4e-4);  // docs/models.md: |det J| >= 4.2e-4 m^3 in the box
  });
}

// The seed's printed c_ij (appendix C), with the h11 coefficient as the printed c11 uses it.
Eigen::Matrix3d printed_coriolis(const Parameters& p, const JointVector& q, const JointVector& dq) {
  const double ma = p.m_a, mc = p.m_c, L1 = p.L1, L2 = p.L2, L3 = p.L3;
  const double A = L1 * L1 * (4 * ma + mc), B = L1 * (L2 * ma + L3 * mc), D = L2 * L2 * ma + 4 * L3 * L3 * mc;
  const double s2 = std::sin(q(1)), c2 = std::cos(q(1)), s3 = std::sin(q(2)), c3 = std::cos(q(2));
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  C(0, 0) = 0.25 * (-2 * s2 * (A * c2 + 2 * B * s3) * dq(1)) + 0.25 * c3 * (2 * B * c2 + D * s3) * dq(2);
  C(0, 1) = -0.25 * (A * std::sin(2 * q(1)) + 4 * B * s2 * s3) * dq(0);
  C(0, 2) = -0.125 * (-4 * B * c2 * c3 - D * std::sin(2 * q(2))) * dq(0);
  C(1, 0) = 0.25 * (A * std::sin(2 * q(1)) - 4 * B * s2 * s3) * dq(0);
  C(1, 2) = 0.5 * B * std::cos(q(1) - q(2)) * dq(2);
  C(2, 0) = 0.125 * (-4 * B * c2 * c3 + D * std::sin(2 * q(2))) * dq(0);
  C(2, 1) = 0.5 * B * std::cos(q(1) - q(2)) * dq(1);
  return C;
}

TEST(PhantomPremium, PrintedCoriolisEntriesThatDisagreeWithChristoffelSymbols) {
  // Documented in docs/models.md: c11 (its dq2 part is doubled), c12 (doubled), c21 (doubled,
  // wrong sign of the sin q2 sin q3 term), c31 (sign of the sin 2q3 term) and c32 (sign) disagree;
  // c13, c22, c23, c33 agree.
  const Parameters p;
  const Eigen::Matrix<bool, 3, 3> expected_agree =
      (Eigen::Matrix<bool, 3, 3>() << false, false, true, false, true, true, false, false, true).finished();
  std::mt19937 rng(9);
  for (int s = 0; s < 50; ++s) {
    const JointVector q = test::random_q(limits(p), rng, 0.05);
    const JointVector dq = test::random_vector(3, 1.0, rng);
    const Eigen::Matrix3d ours = coriolis_matrix(p, q, dq);
    const Eigen::Matrix3d printed = printed_coriolis(p, q, dq);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const bool agree = std::abs(ours(i, j) - printed(i, j)) <= 1e-12 + 1e-9 * std::abs(ours(i, j));
        EXPECT_EQ(agree, expected_agree(i, j)) << "c" << i + 1 << j + 1 << " at q = " << q.transpose();
      }
    }
  }
}

}  // namespace
}  // namespace teleop::robots::phantom_premium

namespace teleop::robots::phantom_premium {
namespace {

TEST(PhantomPremium, KinematicsHoldWithUnequalLinkLengths) {
  // The nominal L1 = L2 hides swapped lengths (the seed's J13); catch them with L2 != L1.
  Parameters p;
  p.L2 = 0.12;
  const Model m(p);
  std::mt19937 rng(11);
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
}  // namespace teleop::robots::phantom_premium
