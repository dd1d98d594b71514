// Identities every RobotModel must satisfy, checked for each registered model over its joint box.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "robots/robot_model.hpp"
#include "robots/scaled_mass_model.hpp"
#include "test_util.hpp"

namespace teleop::robots {
namespace {

class ModelIdentities : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { model = make_robot_model(GetParam()); }
  std::unique_ptr<RobotModel> model;
  std::mt19937 rng{20240611};
  static constexpr int kSamples = 500;
};

TEST_P(ModelIdentities, InverseKinematicsInvertsForwardKinematicsOnRandomStates) {
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model->limits(), rng);
    const auto q_ik = model->inverse_kinematics(model->forward_kinematics(q));
    ASSERT_TRUE(q_ik.has_value()) << "q = " << q.transpose();
    EXPECT_LT((*q_ik - q).cwiseAbs().maxCoeff(), 1e-9) << "q = " << q.transpose();
  }
}

TEST_P(ModelIdentities, InverseKinematicsInvertsForwardKinematicsOnGridIncludingFaces) {
  test::for_each_grid_point(model->limits(), 9, [&](const JointVector& q) {
    const auto q_ik = model->inverse_kinematics(model->forward_kinematics(q));
    ASSERT_TRUE(q_ik.has_value()) << "q = " << q.transpose();
    EXPECT_LT((*q_ik - q).cwiseAbs().maxCoeff(), 1e-9) << "q = " << q.transpose();
    EXPECT_TRUE(model->within_limits(*q_ik));
  });
}

TEST_P(ModelIdentities, InverseKinematicsRejectsUnreachableAndOutOfBoxTargets) {
  EXPECT_FALSE(model->inverse_kinematics(Vector3(1.0, 1.0, 1.0)).has_value());  // beyond L1 + L2
  // Reachable by the arm but with q1 beyond its limit.
  JointVector q = JointVector::Zero(model->dof());
  q(0) = model->limits().q_max(0) + 0.2;
  EXPECT_FALSE(model->inverse_kinematics(model->forward_kinematics(q)).has_value());
  // Same for q3 below its limit.
  q(0) = 0.0;
  q(2) = model->limits().q_min(2) - 0.1;
  EXPECT_FALSE(model->inverse_kinematics(model->forward_kinematics(q)).has_value());
}

TEST_P(ModelIdentities, ReferenceCircleAroundHomeTipIsInsideTheBoxWithMargin) {
  // Seed eq. 4.1: r = 35 mm circle in the X-Z plane, centred here at the home tip FK(0).
  const Vector3 centre = model->forward_kinematics(JointVector::Zero(model->dof()));
  const JointLimits& l = model->limits();
  constexpr double kMargin = 0.1;  // [rad] to every face of the box
  for (int k = 0; k < 360; ++k) {
    const double t = 2.0 * 3.141592653589793 * k / 360.0;
    const Vector3 x = centre + Vector3(0.035 * std::cos(t), 0.0, 0.035 * std::sin(t));
    const auto q = model->inverse_kinematics(x);
    ASSERT_TRUE(q.has_value()) << "angle " << t;
    EXPECT_TRUE(((q->array() - l.q_min.array()).minCoeff() >= kMargin) &&
                ((l.q_max.array() - q->array()).minCoeff() >= kMargin))
        << "q = " << q->transpose();
    EXPECT_LT((model->forward_kinematics(*q) - x).norm(), 1e-12);
  }
}

TEST_P(ModelIdentities, JacobianMatchesCentralDifferencesOfForwardKinematics) {
  constexpr double h = 1e-6;
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model->limits(), rng);
    const TaskJacobian J = model->jacobian(q);
    ASSERT_EQ(J.cols(), model->dof());
    for (int j = 0; j < model->dof(); ++j) {
      JointVector e = JointVector::Zero(model->dof());
      e(j) = h;
      const Vector3 fd = (model->forward_kinematics(q + e) - model->forward_kinematics(q - e)) / (2 * h);
      EXPECT_LT((J.col(j) - fd).norm(), 1e-6 * J.norm()) << "column " << j << " at q = " << q.transpose();
    }
  }
}

TEST_P(ModelIdentities, MassMatrixIsSymmetricPositiveDefiniteWithMarginOverTheBox) {
  // Stated margin: lambda_min(H) >= 2 % of lambda_max(H) everywhere in the joint box.
  constexpr double kMinEigenRatio = 0.02;
  double worst = 1.0;
  test::for_each_grid_point(model->limits(), 21, [&](const JointVector& q) {
    const JointMatrix H = model->mass_matrix(q);
    ASSERT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::SelfAdjointEigenSolver<JointMatrix> eig(H);
    const double ratio = eig.eigenvalues().minCoeff() / eig.eigenvalues().maxCoeff();
    worst = std::min(worst, ratio);
    EXPECT_GE(ratio, kMinEigenRatio) << "q = " << q.transpose();
  });
  RecordProperty("worst_eigen_ratio", std::to_string(worst));
}

TEST_P(ModelIdentities, AnalyticMassMatrixRateMatchesFiniteDifferences) {
  // dH/dt = sum_k dH/dq_k dq_k is hidden inside C; check it through C + C^T = dH/dt,
  // which holds for the Christoffel choice.
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model->limits(), rng);
    const JointVector dq = test::random_vector(model->dof(), 2.0, rng);
    const JointMatrix C = model->coriolis_matrix(q, dq);
    const JointMatrix Hdot = test::mass_matrix_rate_fd(*model, q, dq);
    EXPECT_LT((C + C.transpose() - Hdot).norm(), 1e-7 * (Hdot.norm() + 1e-6));
  }
}

TEST_P(ModelIdentities, HdotMinusTwoCIsSkewSymmetric) {
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model->limits(), rng);
    const JointVector dq = test::random_vector(model->dof(), 2.0, rng);
    const JointMatrix N = test::mass_matrix_rate_fd(*model, q, dq) - 2.0 * model->coriolis_matrix(q, dq);
    const double scale = N.norm() + 1e-9;
    EXPECT_LT((N + N.transpose()).norm(), 1e-7 * scale) << "q = " << q.transpose();
    EXPECT_LT(std::abs(dq.dot(N * dq)), 1e-7 * scale * dq.squaredNorm());
  }
}

TEST_P(ModelIdentities, CoriolisTermMatchesLagrangeEquations) {
  // Euler-Lagrange: C(q, dq) dq = dH/dt dq - 1/2 d/dq (dq^T H(q) dq), independent of how C is split.
  constexpr double h = 1e-6;
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model->limits(), rng);
    const JointVector dq = test::random_vector(model->dof(), 2.0, rng);
    JointVector grad_T(model->dof());
    for (int k = 0; k < model->dof(); ++k) {
      JointVector e = JointVector::Zero(model->dof());
      e(k) = h;
      grad_T(k) = (model->kinetic_energy(q + e, dq) - model->kinetic_energy(q - e, dq)) / (2 * h);
    }
    const JointVector expected = test::mass_matrix_rate_fd(*model, q, dq) * dq - grad_T;
    const JointVector actual = model->coriolis_matrix(q, dq) * dq;
    EXPECT_LT((actual - expected).norm(), 1e-7 * (expected.norm() + 1e-6)) << "q = " << q.transpose();
  }
}

TEST_P(ModelIdentities, MassMatrixRebuiltColumnByColumnFromInverseDynamics) {
  for (int s = 0; s < 100; ++s) {
    const JointVector q = test::random_q(model->limits(), rng);
    const JointVector dq = test::random_vector(model->dof(), 2.0, rng);
    const JointVector bias = model->inverse_dynamics(q, dq, JointVector::Zero(model->dof()));
    // bias = C dq + G, assembled here independently of inverse_dynamics.
    EXPECT_LT((bias - model->coriolis_matrix(q, dq) * dq - model->gravity(q)).norm(), 1e-14);
    JointMatrix H(model->dof(), model->dof());
    for (int j = 0; j < model->dof(); ++j) {
      H.col(j) = model->inverse_dynamics(q, dq, JointVector::Unit(model->dof(), j)) - bias;
    }
    const JointMatrix H_direct = model->mass_matrix(q);
    EXPECT_LT((H - H_direct).norm(), 1e-12 * H_direct.norm());
  }
}

TEST_P(ModelIdentities, ForwardDynamicsInvertsInverseDynamics) {
  for (int s = 0; s < 100; ++s) {
    const JointVector q = test::random_q(model->limits(), rng);
    const JointVector dq = test::random_vector(model->dof(), 2.0, rng);
    const JointVector ddq = test::random_vector(model->dof(), 50.0, rng);
    const JointVector tau = model->inverse_dynamics(q, dq, ddq);
    EXPECT_LT((model->forward_dynamics(q, dq, tau) - ddq).norm(), 1e-9 * ddq.norm());
  }
}

TEST_P(ModelIdentities, ClosedFormDynamicsEqualTheLdltOfHAgainstCAndG) {
  // The models override forward/inverse dynamics with a closed form; RobotModel's defaults build
  // them from mass_matrix, coriolis_matrix and gravity. Both must be the same equation. The same
  // for a mass-scaled model (the plant of a mismatch experiment), whose override divides tau by s.
  const auto scaled = with_mass_scale(make_robot_model(GetParam()), 1.3);
  for (const RobotModel* m : {model.get(), scaled.get()}) {
    for (int s = 0; s < kSamples; ++s) {
      const JointVector q = test::random_q(m->limits(), rng);
      const JointVector dq = test::random_vector(m->dof(), 2.0, rng);
      const JointVector tau = test::random_vector(m->dof(), 0.3, rng);
      const JointVector ddq_ldlt = m->RobotModel::forward_dynamics(q, dq, tau);
      EXPECT_LT((m->forward_dynamics(q, dq, tau) - ddq_ldlt).norm(), 1e-12 * ddq_ldlt.norm())
          << "q = " << q.transpose() << ", dq = " << dq.transpose();
      const JointVector ddq = test::random_vector(m->dof(), 50.0, rng);
      const JointVector tau_direct = m->RobotModel::inverse_dynamics(q, dq, ddq);
      EXPECT_LT((m->inverse_dynamics(q, dq, ddq) - tau_direct).norm(), 1e-13 * tau_direct.norm())
          << "q = " << q.transpose() << ", dq = " << dq.transpose();
    }
  }
}

TEST_P(ModelIdentities, GravityIsTheGradientOfPotentialEnergy) {
  constexpr double h = 1e-6;
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = test::random_q(model->limits(), rng);
    const JointVector G = model->gravity(q);
    for (int k = 0; k < model->dof(); ++k) {
      JointVector e = JointVector::Zero(model->dof());
      e(k) = h;
      const double fd = (model->potential_energy(q + e) - model->potential_energy(q - e)) / (2 * h);
      EXPECT_NEAR(G(k), fd, 1e-8) << "joint " << k << " at q = " << q.transpose();
    }
  }
}

TEST_P(ModelIdentities, RepeatedCallsGiveIdenticalResults) {
  const JointVector q = test::random_q(model->limits(), rng);
  const JointVector dq = test::random_vector(model->dof(), 1.0, rng);
  EXPECT_EQ(model->mass_matrix(q), model->mass_matrix(q));
  EXPECT_EQ(model->coriolis_matrix(q, dq), model->coriolis_matrix(q, dq));
  EXPECT_EQ(model->forward_kinematics(q), model->forward_kinematics(q));
}

// The serial robots: identities over their whole joint box, IK included. The 4B-SPM has no IK and
// is not defined over its whole box; its identities are in spm4b_test.cpp.
INSTANTIATE_TEST_SUITE_P(SerialModels, ModelIdentities, ::testing::Values("phantom_omni", "phantom_premium"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace teleop::robots
