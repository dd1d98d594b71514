// Identities of seed 003's Delta-4 (4-RUSR) and its (RRR)v chain: assembly, A S = 0, A and S
// against finite differences of the loop closure, the chain's and the mechanism's platform
// velocities, and the singularity measures toward known singular postures.
#include "robots/parallel/delta4.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace teleop::robots::parallel::delta4 {
namespace {

const Parameters kP{};
// The chain's base at O, where these identities were sampled: none depends on the base (the
// default moved to (0, 0, -0.25) m for the kinematic device, robots/virtual_chain_models.hpp), but
// the seeded chain postures, and so the Euler step's O(dt^2) bound below, do.
const ChainParameters kC{.base_m = Eigen::Vector3d::Zero()};

/// Seeded random assembled postures inside the workspace, away from singularity.
std::vector<Coordinates> random_postures(int count, const Branch& branch, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-0.05, 0.05), z(-0.30, -0.15), phi(-0.3, 0.3);
  std::vector<Coordinates> out;
  while (static_cast<int>(out.size()) < count) {
    const PlatformPose x{xy(rng), xy(rng), z(rng), phi(rng)};
    Coordinates q;
    if (assemble(kP, x, branch, q) && singularity_measure(kP, q) > 0.05) out.push_back(q);
  }
  return out;
}

/// Seeded random chain postures whose tip the Delta can follow (both assembled, both regular).
std::vector<std::pair<ChainAngles, Coordinates>> random_chain_postures(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::vector<std::pair<ChainAngles, Coordinates>> out;
  while (static_cast<int>(out.size()) < count) {
    const ChainAngles t{angle(rng), angle(rng), angle(rng)};
    Coordinates q;
    if (chain_singularity_measure(t) > 0.2 && assemble(kP, platform_pose_from_chain(kC, t), kDefaultBranch, q) &&
        singularity_measure(kP, q) > 0.05)
      out.emplace_back(t, q);
  }
  return out;
}

TEST(Delta4, AssemblySolverClosesTheLoopsOnBothBranches) {
  for (const Branch& branch : {kDefaultBranch, Branch{1, 1, 1, 1}, Branch{1, -1, 1, -1}}) {
    for (const Coordinates& q : random_postures(20, branch, 11)) {
      EXPECT_LT(loop_closure(kP, q).norm(), 1e-12);
      for (int n = 0; n < kLegs; ++n) EXPECT_EQ(std::sin(q[kPlatform + 3 * n + 1]) > 0, branch[n] > 0);
    }
  }
}

TEST(Delta4, AssemblyFailsOutOfReach) {
  Coordinates q = Coordinates::Constant(7.0);
  EXPECT_FALSE(assemble(kP, PlatformPose{0.0, 0.0, -0.40, 0.0}, kDefaultBranch, q));  // > e2 + e3
  EXPECT_FALSE(assemble(kP, PlatformPose{0.30, 0.0, -0.2, 0.0}, kDefaultBranch, q));  // |c_y| > e3
  EXPECT_EQ(q, Coordinates::Constant(7.0));
}

TEST(Delta4, LegJacobianDeterminantIsTheClosedForm) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int i = 0; i < 50; ++i) {
    const LegAngles t{angle(rng), angle(rng), angle(rng)};
    const double expected =
        kP.arm_m * kP.forearm_m * kP.forearm_m * std::pow(std::sin(t[2]), 2) * std::sin(t[1]);
    EXPECT_NEAR(leg_jacobian(kP, t).determinant(), expected, 1e-15);
  }
}

TEST(Delta4, ConstraintMatrixMatchesCentralDifferences) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1e-6;
  for (int i = 0; i < 20; ++i) {
    Coordinates q;  // A is defined off the constraint manifold too
    for (int k = 0; k < kCoordinates; ++k) q[k] = (k < 3 ? 0.2 : 2.0) * u(rng);
    ConstraintMatrix fd;
    for (int k = 0; k < kCoordinates; ++k) {
      Coordinates qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      fd.col(k) = (loop_closure(kP, qp) - loop_closure(kP, qm)) / (2 * h);
    }
    EXPECT_LT((constraint_matrix(kP, q) - fd).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(Delta4, NullSpaceBasisAnnihilatesTheConstraints) {
  for (const Coordinates& q : random_postures(50, kDefaultBranch, 17)) {
    const NullSpaceBasis s = null_space_basis(kP, q);
    ASSERT_TRUE(s.allFinite());
    EXPECT_LT((constraint_matrix(kP, q) * s).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_TRUE(s.topRows<kPlatform>().isIdentity(0.0));
    // Full column rank: S spans the whole four-dimensional null space.
    EXPECT_EQ(Eigen::FullPivLU<NullSpaceBasis>(s).rank(), kPlatform);
  }
}

TEST(Delta4, MotionAlongTheNullSpaceStaysAssembledToSecondOrder) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Coordinates& q : random_postures(20, kDefaultBranch, 29)) {
    const PlatformVelocity eta{0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng), u(rng)};
    const NullSpaceBasis s = null_space_basis(kP, q);
    const double h = 1e-3;
    const double r1 = loop_closure(kP, q + h * s * eta).norm();
    const double r2 = loop_closure(kP, q + 0.5 * h * s * eta).norm();
    EXPECT_GT(r1 / r2, 3.5);  // O(h^2): halving h quarters the residual
    EXPECT_LT(r1 / r2, 4.5);
    EXPECT_LT(r1, 1e-5);
  }
}

TEST(Delta4, EveryLegReadsBackThePlatformVelocity) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Coordinates& q : random_postures(30, kDefaultBranch, 37)) {
    const PlatformVelocity eta{u(rng), u(rng), u(rng), u(rng)};
    const Coordinates qdot = null_space_basis(kP, q) * eta;
    EXPECT_LT((qdot.head<kPlatform>() - eta).norm(), 1e-15);
    for (int n = 0; n < kLegs; ++n) {
      const LegAngles dtheta = qdot.segment<kLegAngles>(kPlatform + 3 * n);
      EXPECT_LT((platform_velocity_from_leg(kP, q, n, dtheta, eta[3]) - eta.head<3>()).norm(), 1e-12);
    }
  }
}

TEST(Delta4, ChainJacobianMatchesCentralDifferencesAndInverseRoundTrips) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  const double h = 1e-6;
  for (int i = 0; i < 30; ++i) {
    const ChainAngles t{angle(rng), angle(rng), angle(rng)};
    Eigen::Matrix3d fd;
    for (int k = 0; k < 3; ++k) {
      ChainAngles tp = t, tm = t;
      tp[k] += h;
      tm[k] -= h;
      fd.col(k) = (chain_forward(kC, tp) - chain_forward(kC, tm)) / (2 * h);
    }
    EXPECT_LT((chain_jacobian(kC, t) - fd).cwiseAbs().maxCoeff(), 1e-9);
    ChainAngles back;
    ASSERT_TRUE(chain_inverse(kC, chain_forward(kC, t), std::sin(t[1]) >= 0 ? 1 : -1, back));
    const ChainPose d = chain_forward(kC, back) - chain_forward(kC, t);
    EXPECT_LT(d.head<2>().norm(), 1e-12);
    EXPECT_NEAR(std::remainder(d[2], 2 * M_PI), 0.0, 1e-12);
    EXPECT_NEAR(std::remainder(back[1] - t[1], 2 * M_PI), 0.0, 1e-9);
  }
}

TEST(Delta4, ChainAndMechanismPlatformVelocitiesAgree) {
  std::mt19937 rng(43);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& [t, q] : random_chain_postures(30, 47)) {
    const ChainVelocity v{u(rng), u(rng), u(rng)};
    // Inverted propagation, then the chain's forward Jacobian gives the tip velocity back.
    const ChainAngles tdot = chain_inverse_velocity(kC, t, v);
    EXPECT_LT((chain_jacobian(kC, t) * tdot - v).norm(), 1e-12);
    // The mechanism driven by the chain's tip velocity: each leg reads back the same velocity.
    const PlatformVelocity eta = platform_velocity_from_chain(chain_jacobian(kC, t) * tdot);
    const Coordinates qdot = null_space_basis(kP, q) * eta;
    for (int n = 0; n < kLegs; ++n) {
      const Eigen::Vector3d vp = platform_velocity_from_leg(kP, q, n, qdot.segment<3>(kPlatform + 3 * n), 0.0);
      EXPECT_LT((vp - Eigen::Vector3d{v[0], 0.0, v[1]}).norm(), 1e-12);
    }
    // One explicit Euler step of both models: the Delta stays assembled at the chain's tip to O(dt^2).
    const double dt = 1e-4;
    const Coordinates q1 = q + dt * qdot;
    EXPECT_LT(loop_closure(kP, q1).norm(), 1e-6);
    EXPECT_LT((platform_pose(q1) - platform_pose_from_chain(kC, t + dt * tdot)).norm(), 1e-6);
  }
}

TEST(Delta4, ChainInverseVelocityMatchesSeedEquations542To544) {
  // Eqs. 5.42-5.44 take the tip velocity in the tip frame: xm along the last link, zm along minus
  // its in-plane normal, and thp the rotation rate in the opposite sense to eq. 4.5's angles
  // (docs/models.md, deviations). With that mapping they are the propagation's result exactly.
  std::mt19937 rng(53);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), u(-1.0, 1.0);
  const double e1 = kC.e1_m, e2 = kC.e2_m, e3 = kC.e3_m;
  int checked = 0;
  while (checked < 30) {
    const ChainAngles t{angle(rng), angle(rng), angle(rng)};
    if (chain_singularity_measure(t) < 0.2) continue;
    ++checked;
    const double xm = u(rng), zm = u(rng), thp = u(rng);
    const double a = t.sum();
    const Eigen::Vector2d along{std::cos(a), std::sin(a)}, normal{-std::sin(a), std::cos(a)};
    const Eigen::Vector2d world = xm * along - zm * normal;
    const ChainAngles tdot = chain_inverse_velocity(kC, t, ChainVelocity{world.x(), world.y(), -thp});
    const double csc2 = 1.0 / std::sin(t[1]), s3 = std::sin(t[2]), c3 = std::cos(t[2]);
    const double s23 = std::sin(t[1] + t[2]), c23 = std::cos(t[1] + t[2]);
    const double eq542 = csc2 * (c3 * xm + s3 * (-e3 * thp + zm)) / e1;
    const double eq543 =
        -csc2 / (e1 * e2) * (-e3 * thp * (e2 * s3 + e1 * s23) + (e2 * c3 + e1 * c23) * xm + (e2 * s3 + e1 * s23) * zm);
    const double eq544 = (-thp * (e2 + e3 * csc2 * s23) + csc2 * (c23 * xm + s23 * zm)) / e2;
    EXPECT_NEAR(tdot[0], eq542, 1e-11);
    EXPECT_NEAR(tdot[1], eq543, 1e-11);
    EXPECT_NEAR(tdot[2], eq544, 1e-11);
  }
}

TEST(Delta4, SingularityMeasureFallsTowardTheStretchedAndFoldedLegs) {
  // Straight down the Z axis (the seed's trajectory direction): every leg reaches full stretch
  // (theta_n2 = 0, |c| = e2 + e3) at z* = -sqrt((e2 + e3)^2 - (e1 - G)^2); past it no assembly.
  const double reach = kP.arm_m + kP.forearm_m, offset = kP.base_radius_m - kP.platform_radius_m;
  const double z_star = -std::sqrt(reach * reach - offset * offset);
  double previous = 1.0;
  for (const double fraction : {0.6, 0.8, 0.9, 0.99, 0.999, 0.99999}) {
    Coordinates q;
    ASSERT_TRUE(assemble(kP, PlatformPose{0.0, 0.0, fraction * z_star, 0.0}, kDefaultBranch, q));
    const double m = singularity_measure(kP, q);
    EXPECT_LT(m, previous);
    previous = m;
  }
  EXPECT_LT(previous, 0.01);
  Coordinates q;
  EXPECT_FALSE(assemble(kP, PlatformPose{0.0, 0.0, 1.001 * z_star, 0.0}, kDefaultBranch, q));
  // Upward the legs fold instead (theta_n2 -> -pi, |c| = e3 - e2) at z_fold.
  const double fold = kP.forearm_m - kP.arm_m;
  const double z_fold = -std::sqrt(fold * fold - offset * offset);
  previous = 1.0;
  for (const double fraction : {1.5, 1.2, 1.05, 1.001, 1.00001}) {
    ASSERT_TRUE(assemble(kP, PlatformPose{0.0, 0.0, fraction * z_fold, 0.0}, kDefaultBranch, q));
    const double m = singularity_measure(kP, q);
    EXPECT_LT(m, previous);
    previous = m;
  }
  EXPECT_LT(previous, 0.01);
  EXPECT_FALSE(assemble(kP, PlatformPose{0.0, 0.0, 0.999 * z_fold, 0.0}, kDefaultBranch, q));
}

TEST(Delta4, ChainSingularityMeasureFallsTowardTheStretchedChain) {
  double previous = 2.0;
  for (const double t2 : {1.0, 0.3, 0.1, 0.01}) {
    const ChainAngles t{0.4, t2, -0.7};
    EXPECT_LT(chain_singularity_measure(t), previous);
    previous = chain_singularity_measure(t);
    // The joint rates for a unit tip speed along the stretched direction grow like csc t2.
    const ChainAngles tdot = chain_inverse_velocity(kC, t, ChainVelocity{std::cos(0.4), std::sin(0.4), 0.0});
    EXPECT_GT(std::abs(tdot[0]) * std::sin(t2), 0.5 / (kC.e1_m + kC.e2_m));
  }
}

}  // namespace
}  // namespace teleop::robots::parallel::delta4
