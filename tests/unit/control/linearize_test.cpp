// State-space design library (common/control/state_space.hpp): linearisation and controllability.
// Each test prints the figures it checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "control/state_space.hpp"
#include "error_of.hpp"  // tests/unit/common
#include "robots/robot_model.hpp"
#include "state_space_test_util.hpp"

namespace teleop::control {
namespace {

using namespace teleop::control::state_space_fixtures;
using test::error_of;

// ------------------------------------------------------------------------------- linearisation

TEST(Linearize, LinearFunctionIsRecoveredExactly) {
  std::mt19937 rng(7);
  std::normal_distribution<double> N;
  MatrixXd A = MatrixXd::NullaryExpr(4, 4, [&] { return N(rng); });
  MatrixXd B = MatrixXd::NullaryExpr(4, 2, [&] { return N(rng); });
  const DynamicsFunction f = [&](const VectorXd& x, const VectorXd& u) { return VectorXd(A * x + B * u); };
  const LinearModel lm = linearize(f, VectorXd::Constant(4, 3.0), VectorXd::Constant(2, -20.0));
  const double ea = (lm.A - A).cwiseAbs().maxCoeff(), eb = (lm.B - B).cwiseAbs().maxCoeff();
  std::printf("linear f: max |A - A_fd| = %.2e, max |B - B_fd| = %.2e\n", ea, eb);
  EXPECT_LT(ea, 1e-9);
  EXPECT_LT(eb, 1e-9);
}

TEST(Linearize, PendulumMatchesAnalyticJacobian) {
  // x = [phi; dphi], dx = [dphi; -(g/l) sin(phi) - c dphi + u / (m l^2)].
  const double g = 9.81, l = 0.7, c = 0.3, ml2 = 0.4;
  const DynamicsFunction f = [&](const VectorXd& x, const VectorXd& u) {
    VectorXd d(2);
    d << x(1), -(g / l) * std::sin(x(0)) - c * x(1) + u(0) / ml2;
    return d;
  };
  VectorXd x0(2), u0(1);
  x0 << 0.8, -0.4;
  u0 << 0.2;
  const LinearModel lm = linearize(f, x0, u0);
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, -(g / l) * std::cos(0.8), -c;
  B << 0, 1 / ml2;
  const double err = std::max((lm.A - A).cwiseAbs().maxCoeff(), (lm.B - B).cwiseAbs().maxCoeff());
  std::printf("pendulum: max Jacobian error %.2e (entries up to %.1f)\n", err, A.cwiseAbs().maxCoeff());
  EXPECT_LT(err, 1e-9);
}

TEST(Linearize, RobotAtRestHasInverseInertiaInB) {
  for (const auto& name : robots::known_robot_models()) {
    const auto model = robots::make_robot_model(name);
    const int n = model->dof();
    const JointVector q0 = 0.5 * (model->limits().q_min + model->limits().q_max);
    const JointVector dq0 = JointVector::Zero(n), tau0 = model->gravity(q0);
    const LinearModel lm = linearize(*model, q0, dq0, tau0);
    ASSERT_EQ(lm.A.rows(), 2 * n);
    ASSERT_EQ(lm.B.cols(), n);
    const MatrixXd Hinv = MatrixXd(model->mass_matrix(q0)).inverse();
    const double eb = (lm.B.bottomRows(n) - Hinv).cwiseAbs().maxCoeff() / Hinv.cwiseAbs().maxCoeff();
    // At dq = 0 the Coriolis term is quadratic in dq, so d ddq / d dq = 0.
    const double ed = lm.A.bottomRightCorner(n, n).cwiseAbs().maxCoeff();
    std::printf("%s: |B_fd - H^-1| / |H^-1| = %.2e, |d ddq/d dq| at rest = %.2e\n", name.c_str(), eb, ed);
    EXPECT_LT(eb, 1e-7);
    EXPECT_LT(ed, 1e-6 * Hinv.cwiseAbs().maxCoeff());
    EXPECT_TRUE(lm.A.topRightCorner(n, n).isIdentity(0.0));
    EXPECT_TRUE(lm.A.topLeftCorner(n, n).isZero(0.0));
    // Equilibrium: dx = 0 at (q0, 0, G(q0)).
    EXPECT_LT(model->forward_dynamics(q0, dq0, tau0).norm(), 1e-9);
    const nlohmann::json j = to_json(lm.A, lm.B);
    EXPECT_EQ(j["n_states"], 2 * n);
    EXPECT_EQ(j["n_inputs"], n);
    EXPECT_EQ(j["A"].size(), static_cast<size_t>(2 * n));
    EXPECT_EQ(j["B"][0].size(), static_cast<size_t>(n));
    EXPECT_DOUBLE_EQ(j["B"][n][0].get<double>(), lm.B(n, 0));
  }
}

TEST(Linearize, SizeErrorsAreNamed) {
  const auto model = robots::make_robot_model("phantom_premium");
  EXPECT_NE(error_of([&] { linearize(*model, JointVector::Zero(2), JointVector::Zero(3), JointVector::Zero(3)); })
                .find("q0, dq0, tau0"),
            std::string::npos);
  const DynamicsFunction bad = [](const VectorXd&, const VectorXd&) { return VectorXd(VectorXd::Zero(1)); };
  EXPECT_NE(error_of([&] { linearize(bad, VectorXd::Zero(2), VectorXd::Zero(1)); }).find("size 1, expected 2"),
            std::string::npos);
  EXPECT_NE(error_of([&] { to_json(MatrixXd::Zero(2, 2), MatrixXd::Zero(3, 1)); }).find("rows"), std::string::npos);
}

// ------------------------------------------------------------------------------- controllability

TEST(Controllability, SeedModelsAndAnUncontrollableOne) {
  const LinearModel s = siso_model();
  MatrixXd Qexp(2, 2);
  Qexp << 0, 12, 12, -0.3;  // the seed's Q = [B AB]
  EXPECT_TRUE(controllability_matrix(s.A, s.B).isApprox(Qexp, 1e-15));
  EXPECT_TRUE(is_controllable(s.A, s.B));
  const LinearModel spm = spm_model();
  const LinearModel aug = augment_integral(spm.A, spm.B, position_selector(3));
  EXPECT_EQ(controllability_matrix(aug.A, aug.B).cols(), 27);  // the seed's 9 x 27 matrix
  EXPECT_EQ(controllability_rank(aug.A, aug.B), 9);
  EXPECT_EQ(uncontrollable_modes(aug.A, aug.B).size(), 0);
  // Two equal decoupled modes driven by one input: rank 1, mode s = -1 unreachable.
  const MatrixXd A = -MatrixXd::Identity(2, 2);
  const MatrixXd B = MatrixXd::Ones(2, 1);
  EXPECT_EQ(controllability_rank(A, B), 1);
  EXPECT_FALSE(is_controllable(A, B));
  const VectorXcd modes = uncontrollable_modes(A, B);
  ASSERT_GE(modes.size(), 1);
  EXPECT_NEAR(std::abs(modes(0) - cd(-1, 0)), 0.0, 1e-12);
}

}  // namespace
}  // namespace teleop::control
