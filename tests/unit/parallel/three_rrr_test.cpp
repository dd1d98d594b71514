// The 3RRR-(RRR)v of seed 003 (robots/parallel/three_rrr.hpp): identities only. The assembly
// solver closes the loops, A(q) is the derivative of Phi(q), S(q) spans A's null space and moves
// along the constraint manifold, the virtual chain's inverted velocity propagation inverts its
// forward Jacobian, and the singularity margin falls to zero as a leg stretches out.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "robots/parallel/three_rrr.hpp"

namespace teleop::robots::parallel::three_rrr {
namespace {

const Parameters kP{};

/// Random assembled postures in a workspace around the home pose (|x|, |y| <= 4 cm,
/// |theta_p| <= 0.3 rad), every chain on its +1 branch.
std::vector<Coordinates> sample(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-0.04, 0.04), th(-0.3, 0.3);
  std::vector<Coordinates> out;
  while (static_cast<int>(out.size()) < n) {
    const auto q = assemble(kP, Pose(xy(rng), xy(rng), th(rng)));
    EXPECT_TRUE(q.has_value());
    if (q) out.push_back(*q);
  }
  return out;
}

Eigen::Matrix3d rot(double a) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  r.topLeftCorner<2, 2>() << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

TEST(ThreeRrr, SeedParametersAreTheDefaults) {
  for (const auto& l : kP.link_m) {
    EXPECT_DOUBLE_EQ(l[0], 0.096);
    EXPECT_DOUBLE_EQ(l[1], 0.115);
    EXPECT_DOUBLE_EQ(l[2], 0.125);
  }
  constexpr double pi = std::numbers::pi;
  EXPECT_DOUBLE_EQ(kP.mount_rad[0], pi / 6);
  EXPECT_DOUBLE_EQ(kP.mount_rad[1], 5 * pi / 6);
  EXPECT_DOUBLE_EQ(kP.mount_rad[2], 3 * pi / 2);
  EXPECT_DOUBLE_EQ(kP.mount_rad[kVirtual], pi / 4);
}

TEST(ThreeRrr, AssemblySolverClosesEveryLoopOnBothBranches) {
  for (const Branches& b : {Branches{1, 1, 1, 1}, Branches{-1, -1, -1, -1}, Branches{1, -1, 1, -1}}) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> xy(-0.04, 0.04), th(-0.3, 0.3);
    for (int i = 0; i < 50; ++i) {
      const Pose pose(xy(rng), xy(rng), th(rng));
      const auto q = assemble(kP, pose, b);
      ASSERT_TRUE(q.has_value());
      EXPECT_LT(loop_closure(kP, *q).norm(), 1e-13);
      EXPECT_TRUE(q->head<3>().isApprox(pose));
      for (int k = 0; k < kChains; ++k) EXPECT_GT(b[static_cast<size_t>(k)] * std::sin((*q)(3 + 3 * k + 1)), 0.0);
    }
  }
}

TEST(ThreeRrr, ForwardPositionThroughTheVirtualChainAssembles) {
  for (const auto& q0 : sample(30, 11)) {
    const ChainAngles tv = chain_block(q0, kVirtual);
    const auto q = assemble_from_chain(kP, tv);
    ASSERT_TRUE(q.has_value());
    EXPECT_LT(loop_closure(kP, *q).norm(), 1e-13);
    EXPECT_LT((*q - q0).norm(), 1e-12);
  }
}

TEST(ThreeRrr, ConstraintMatrixMatchesCentralDifferencesOfPhi) {
  const double h = 1e-6;
  for (const auto& q : sample(20, 1)) {
    const ConstraintMatrix a = constraint_matrix(kP, q);
    ConstraintMatrix fd;
    for (int j = 0; j < kCoordinates; ++j) {
      const Coordinates dq = h * Coordinates::Unit(j);
      fd.col(j) = (loop_closure(kP, q + dq) - loop_closure(kP, q - dq)) / (2 * h);
    }
    EXPECT_LT((a - fd).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(ThreeRrr, NullSpaceBasisAnnihilatesTheConstraints) {
  for (const auto& q : sample(40, 2)) {
    const ConstraintMatrix a = constraint_matrix(kP, q);
    const NullSpaceBasis s = null_space_basis(kP, q);
    EXPECT_LT((a * s).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + s.cwiseAbs().maxCoeff()));
    EXPECT_LT((a * null_space_basis_body(kP, q)).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + s.cwiseAbs().maxCoeff()));
    // S has full column rank 3 (it contains I), so with rank A = 12 it spans the whole null space.
    Eigen::JacobiSVD<ConstraintMatrix> svd(a);
    EXPECT_GT(svd.singularValues()(kConstraints - 1), 1e-3);
  }
}

TEST(ThreeRrr, MovingAlongSKeepsTheLoopsClosedToSecondOrder) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& q : sample(20, 4)) {
    const Twist eta(0.05 * u(rng), 0.05 * u(rng), 0.5 * u(rng));
    const Coordinates dq = null_space_basis(kP, q) * eta;
    const double h = 1e-3;
    const double r1 = loop_closure(kP, q + h * dq).norm();
    const double r2 = loop_closure(kP, q + 0.5 * h * dq).norm();
    EXPECT_LT(r1, 1e-5);
    EXPECT_NEAR(r1 / r2, 4.0, 0.1);  // O(h^2): halving the step quarters the residual
    // A direction off the null space opens the loops at first order.
    Coordinates off = dq;
    off(3) += 1.0;
    EXPECT_GT(loop_closure(kP, q + h * off).norm(), 0.5 * h * kP.link_m[0][0]);
  }
}

TEST(ThreeRrr, InvertedPropagationInvertsTheChainJacobian) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& q : sample(30, 6)) {
    for (int k = 0; k < kChains; ++k) {
      const SerialChain c = chain(kP, k);
      const ChainAngles th = chain_block(q, k);
      const Twist eta(0.05 * u(rng), 0.05 * u(rng), 0.5 * u(rng));
      const ChainAngles rates = chain_rates(c, th, eta);
      EXPECT_LT((chain_jacobian(c, th) * rates - eta).norm(), 1e-13);
      // The literal recursion of eqs. 3.13-3.15 leaves the base at rest with these rates only.
      EXPECT_LT(inverted_propagation_base_twist(c, th, eta, rates).norm(), 1e-13);
      ChainAngles wrong = rates;
      wrong(1) += 0.1;
      EXPECT_GT(inverted_propagation_base_twist(c, th, eta, wrong).norm(), 1e-3);
    }
  }
}

TEST(ThreeRrr, ChainAndMechanismPlatformVelocitiesAgree) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& q : sample(30, 9)) {
    const SerialChain v = chain(kP, kVirtual);
    const ChainAngles tv = chain_block(q, kVirtual);
    const ChainAngles dtv(u(rng), u(rng), u(rng));
    const Twist eta = chain_jacobian(v, tv) * dtv;  // the platform velocity the chain imposes
    const Coordinates dq = null_space_basis(kP, q) * eta;
    EXPECT_LT((dq.head<3>() - eta).norm(), 1e-15);                     // the mechanism's platform
    EXPECT_LT((chain_block(dq, kVirtual) - dtv).norm(), 1e-11);       // back to the chain's rates
    // The seed's platform-frame eta: S_T eta_body gives the base-frame twist R(theta_p) eta_body.
    const Twist eta_body = rot(q(2)).transpose() * eta;
    EXPECT_LT((null_space_basis_body(kP, q) * eta_body - dq).norm(), 1e-11);
    // Finite motion: step the chain, assemble the mechanism to it, difference the platform pose.
    const double h = 1e-6;
    const auto qp = assemble_from_chain(kP, tv + h * dtv), qm = assemble_from_chain(kP, tv - h * dtv);
    ASSERT_TRUE(qp && qm);
    EXPECT_LT(((*qp - *qm) / (2 * h) - dq).norm(), 1e-6);
  }
}

/// The seed's appendix 9.1.1 chain block (rows d(theta_v3), d(theta_v2), d(theta_v1); inputs the
/// platform-frame velocity (V_x, V_y, w); tvP = pi/4), transcribed as printed.
Eigen::Matrix3d seed_911_rows(const ChainAngles& tv, double tvp) {
  const double ev1 = 0.096, ev2 = 0.115, ev3 = 0.125, c = 1.0 / std::sin(tv(1));
  const double t2 = tv(1), t3 = tv(2);
  Eigen::Matrix3d m;
  m.row(0) << std::cos(t2 + t3 - tvp) * c / ev2, -c * std::sin(t2 + t3 - tvp) / ev2, -1 - c * std::sin(t2 + t3) * ev3 / ev2;
  m.row(1) << c * (-std::cos(t3 - tvp) / ev1 - std::cos(t2 + t3 - tvp) / ev2),
      c * (std::sin(t3 - tvp) / ev1 + std::sin(t2 + t3 - tvp) / ev2), c * (std::sin(t3) / ev1 + std::sin(t2 + t3) / ev2) * ev3;
  m.row(2) << std::cos(t3 - tvp) * c / ev1, -c * std::sin(t3 - tvp) / ev1, -c * std::sin(t3) * ev3 / ev1;
  return m;
}

TEST(ThreeRrr, SeedAppendix911ChainRowsAgreeUpToTheRateSign) {
  // With theta_v as in this model and eta in the platform frame, the printed rows are minus this
  // model's rates in reverse order: the seed's rates are those of the opposite turning sense.
  for (const auto& q : sample(20, 12)) {
    const NullSpaceBasis sb = null_space_basis_body(kP, q);
    const Eigen::Matrix3d mine = sb.middleRows<3>(3 + 3 * kVirtual).colwise().reverse();
    EXPECT_LT((seed_911_rows(chain_block(q, kVirtual), kP.mount_rad[kVirtual]) + mine).cwiseAbs().maxCoeff(), 1e-9);
  }
}

/// The seed's appendix 9.1.2 rows of leg n (rows d(t_n3), d(t_n2), d(t_n1); inputs the virtual
/// chain's rates (wv3, wv2, wv1)), transcribed as printed except for one parenthesis: the print's
/// first entry of the d(t_n1) row reads (csc(t_n2) sin(.) ev3 + sin(t_n3) e_n3) / e_n1, where its
/// other two entries (and the other rows) keep csc(t_n2) over the whole sum.
Eigen::Matrix3d seed_912_leg_rows(double tpn, double tpv, const ChainAngles& t, const ChainAngles& tv) {
  const double e1 = 0.096, e2 = 0.115, e3 = 0.125, ev1 = 0.096, ev2 = 0.115, ev3 = 0.125;
  const double t2 = t(1), t3 = t(2), v2 = tv(1), v3 = tv(2), a = tpn - tpv, c = 1.0 / std::sin(t2);
  using std::sin;
  const double k3 = sin(a - t2 - t3) * ev3, k2 = sin(a + v3 - t2 - t3) * ev2, k1 = sin(a + v2 + v3 - t2 - t3) * ev1;
  const double base = sin(t2) * e2 + sin(t2 + t3) * e3;
  const double m3 = ev3 * (sin(a - t2 - t3) * e1 + sin(a - t3) * e2);
  const double m2 = ev2 * (sin(a + v3 - t2 - t3) * e1 + sin(a + v3 - t3) * e2);
  const double m1 = ev1 * (sin(a + v2 + v3 - t2 - t3) * e1 + sin(a + v2 + v3 - t3) * e2);
  const double n = (sin(t2 + t3) * e1 + sin(t3) * e2) * e3;
  const double l3 = sin(a - t3) * ev3, l2 = sin(a + v3 - t3) * ev2, l1 = sin(a + v2 + v3 - t3) * ev1;
  Eigen::Matrix3d m;
  m.row(0) << (e2 + c * (k3 + sin(t2 + t3) * e3)) / e2, c * (k2 + k3 + base) / e2, c * (k1 + k2 + k3 + base) / e2;
  m.row(1) << -c * (m3 + n) / (e1 * e2), -c * (m3 + m2 + n) / (e1 * e2), -c * (m3 + m2 + m1 + n) / (e1 * e2);
  m.row(2) << c * (l3 + sin(t3) * e3) / e1, c * (l2 + l3 + sin(t3) * e3) / e1, c * (l1 + l2 + l3 + sin(t3) * e3) / e1;
  return m;
}

TEST(ThreeRrr, SeedAppendix912LegRowsAgreeInReverseOrder) {
  // d(theta_leg) = J_leg^-1 J_v d(theta_v): the seed's rows and columns run from the platform joint
  // to the base joint. Its rates are all of the opposite sense (see 9.1.1), which cancels here.
  for (const auto& q : sample(20, 13)) {
    const Eigen::Matrix3d jv = chain_jacobian(chain(kP, kVirtual), chain_block(q, kVirtual));
    const NullSpaceBasis s = null_space_basis(kP, q);
    for (int n = 0; n < kLegs; ++n) {
      const Eigen::Matrix3d mine = (s.middleRows<3>(3 + 3 * n) * jv).reverse();  // rows and columns
      const Eigen::Matrix3d seed = seed_912_leg_rows(kP.mount_rad[static_cast<size_t>(n)], kP.mount_rad[kVirtual],
                                                     chain_block(q, n), chain_block(q, kVirtual));
      EXPECT_LT((seed - mine).cwiseAbs().maxCoeff(), 1e-9) << "leg " << n;
    }
    // The top rows: the platform twist from the seed's chain rates is -J_v, columns reversed.
    const double tp = q(2), tpv = kP.mount_rad[kVirtual];
    const ChainAngles tv = chain_block(q, kVirtual);
    const double ev1 = 0.096, ev2 = 0.115, ev3 = 0.125, g = tp + tpv;
    Eigen::Matrix3d top;
    top.row(0) << -std::sin(g) * ev3, -std::sin(g - tv(2)) * ev2 - std::sin(g) * ev3,
        -std::sin(g - tv(1) - tv(2)) * ev1 - std::sin(g - tv(2)) * ev2 - std::sin(g) * ev3;
    top.row(1) << std::cos(g) * ev3, std::cos(g - tv(2)) * ev2 + std::cos(g) * ev3,
        std::cos(g - tv(1) - tv(2)) * ev1 + std::cos(g - tv(2)) * ev2 + std::cos(g) * ev3;
    top.row(2) << -1, -1, -1;
    EXPECT_LT((top + jv.rowwise().reverse()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(ThreeRrr, SingularityMarginFallsToZeroAsLegZeroStretches) {
  // Moving P away from leg 0's base along -u(beta_0) at theta_p = 0 stretches leg 0: its last
  // joint is then 0.125 + s from its base, fully stretched at s = e1 + e2 - 0.125 = 0.086 m.
  const double beta = kP.mount_rad[0];
  const Eigen::Vector2d dir(-std::cos(beta), -std::sin(beta));
  const double s_sing = kP.link_m[0][0] + kP.link_m[0][1] - (kP.base_radius_m[0] - kP.link_m[0][2]);
  double last_margin = 2.0, last_s_norm = 0.0;
  for (double s = 0.0; s < s_sing - 1e-6; s += s_sing / 20) {
    const auto q = assemble(kP, Pose(s * dir.x(), s * dir.y(), 0.0));
    ASSERT_TRUE(q.has_value());
    const double m = singularity_margin(kP, *q);
    const double s_norm = null_space_basis(kP, *q).norm();
    EXPECT_LT(m, last_margin);
    EXPECT_GT(s_norm, last_s_norm);  // the joint rates S demands grow
    last_margin = m;
    last_s_norm = s_norm;
  }
  const auto near = assemble(kP, Pose((s_sing - 1e-8) * dir.x(), (s_sing - 1e-8) * dir.y(), 0.0));
  ASSERT_TRUE(near.has_value());
  EXPECT_LT(singularity_margin(kP, *near), 1e-3);
  EXPECT_EQ(worst_chain(kP, *near), 0);
  EXPECT_FALSE(assemble(kP, Pose((s_sing + 1e-4) * dir.x(), (s_sing + 1e-4) * dir.y(), 0.0)).has_value());
  // Home is far from it: every elbow near 108 degrees.
  EXPECT_GT(singularity_margin(kP, *assemble(kP, Pose::Zero())), 0.9);
}

}  // namespace
}  // namespace teleop::robots::parallel::three_rrr
