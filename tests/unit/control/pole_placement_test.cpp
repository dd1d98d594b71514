// State-space design library: Luenberger pole placement with integral action, and LQR.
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

#include "control/state_space.hpp"
#include "error_of.hpp"  // tests/unit/common
#include "robots/robot_model.hpp"
#include "state_space_test_util.hpp"

namespace teleop::control {
namespace {

using namespace teleop::control::state_space_fixtures;
using test::error_of;

// ------------------------------------------------------------------------------- pole placement

TEST(PolePlacement, SeedSisoIntegralGainsMatchTheClosedForms) {
  // Seed 000 section 3.2: u = -K1 q - K2 dq + Ki xi with xi' = r - q, i.e. K = [K1 K2 -Ki] in u = -K [x; xi].
  const LinearModel s = siso_model();
  MatrixXd C(1, 2);
  C << 1, 0;
  for (double ts : {1.0, 2.5}) {
    const MatrixXd K = place_poles_integral(s.A, s.B, C, critically_damped_poles(ts));
    const double Ki = 105.823817 / std::pow(ts, 3), K1 = 559.3225 / (12 * ts * ts), K2 = (66.22 / ts - 0.025) / 12;
    std::printf("ts = %.1f: K = [%.9f %.9f %.9f], seed K1 = %.9f K2 = %.9f -Ki = %.9f\n", ts, K(0, 0), K(0, 1),
                K(0, 2), K1, K2, -Ki);
    EXPECT_NEAR(K(0, 0), K1, 1e-9 * K1);
    EXPECT_NEAR(K(0, 1), K2, 1e-9 * K2);
    EXPECT_NEAR(K(0, 2), -Ki, 1e-6 * Ki);  // the seed rounds 4.73^3 = 105.823817 to 6 decimals
    const LinearModel aug = augment_integral(s.A, s.B, C);
    EXPECT_LT(pole_error(eig(aug.A - aug.B * K), critically_damped_poles(ts)), 1e-6);
  }
}

TEST(PolePlacement, SisoWithoutIntegral) {
  const LinearModel s = siso_model();
  const VectorXcd p = critically_damped_poles(1.0, 2);
  const MatrixXd K = place_poles(s.A, s.B, p);
  // The seed's K~ = [22.3729/ts^2, 9.46/ts - 0.025] in CCF; with T_C = 12 I, K = K~ / 12.
  EXPECT_NEAR(K(0, 0), 22.3729 / 12, 1e-9);
  EXPECT_NEAR(K(0, 1), (9.46 - 0.025) / 12, 1e-9);
  EXPECT_LT(poly_error(eig(s.A - s.B * K), p), 1e-12);
}

TEST(PolePlacement, SeedSpmMimoCriticallyDampedAndUnderdamped) {
  const LinearModel spm = spm_model();
  const MatrixXd C = position_selector(3);
  const LinearModel aug = augment_integral(spm.A, spm.B, C);
  for (const bool critical : {true, false}) {
    const VectorXcd poles = repeat3(critical ? critically_damped_poles(2.5) : underdamped_poles(2.5, 0.4));
    const MatrixXd K = place_poles_integral(spm.A, spm.B, C, poles);
    ASSERT_EQ(K.rows(), 3);
    ASSERT_EQ(K.cols(), 9);
    const VectorXcd ev = eig(aug.A - aug.B * K);
    const double pe = pole_error(ev, poles), ce = poly_error(ev, poles);
    std::printf("4B-SPM %s, 9 poles: max eigenvalue error %.2e, max rel. char. poly coefficient error %.2e\n",
                critical ? "critically damped (poles x6 at -sigma)" : "underdamped Mp = 0.4", pe, ce);
    // The double pole -sigma appears six times; each block is a companion matrix, so it splits as a
    // Jordan block of size 2 would: ~sqrt(eps * |A|) ~ 1e-8. The polynomial is compared to 1e-9.
    EXPECT_LT(pe, 1e-6);
    EXPECT_LT(ce, 1e-9);
  }
}

TEST(PolePlacement, RandomMimoDistinctPolesAndChainedBlocks) {
  std::mt19937 rng(42);
  std::normal_distribution<double> N;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 6, m = 2;
    const MatrixXd A = MatrixXd::NullaryExpr(n, n, [&] { return N(rng); });
    const MatrixXd B = MatrixXd::NullaryExpr(n, m, [&] { return N(rng); });
    VectorXcd poles(n);
    if (trial % 2 == 0)
      poles << -1.0, -2.0, cd(-1.5, 2.0), cd(-1.5, -2.0), -4.0, -6.0;
    else  // three pairs over two blocks of 3: the first block must chain to the second
      poles << cd(-1, 1), cd(-1, -1), cd(-2, 0.5), cd(-2, -0.5), cd(-3, 2), cd(-3, -2);
    const MatrixXd K = place_poles(A, B, poles);
    const double pe = pole_error(eig(A - B * K), poles);
    if (trial < 2) std::printf("random 6x2 system, trial %d: max eigenvalue error %.2e\n", trial, pe);
    EXPECT_LT(pe, 1e-6) << "trial " << trial;
  }
}

TEST(PolePlacement, UncontrollableIsRefusedNamingRankAndMode) {
  const MatrixXd A = -MatrixXd::Identity(2, 2);
  const MatrixXd B = MatrixXd::Ones(2, 1);
  VectorXcd p(2);
  p << -2.0, -3.0;
  const std::string msg = error_of([&] { place_poles(A, B, p); });
  std::printf("refusal: %s\n", msg.c_str());
  EXPECT_NE(msg.find("not controllable"), std::string::npos);
  EXPECT_NE(msg.find("rank of the controllability matrix is 1 < n = 2"), std::string::npos);
  EXPECT_NE(msg.find("s = -1"), std::string::npos);
  // Integrating a velocity output: the plant has a zero at s = 0, so the augmented plant is not controllable.
  const LinearModel s = siso_model();
  MatrixXd Cv(1, 2);
  Cv << 0, 1;
  const std::string msg2 = error_of([&] { place_poles_integral(s.A, s.B, Cv, critically_damped_poles(1.0)); });
  std::printf("refusal: %s\n", msg2.c_str());
  EXPECT_NE(msg2.find("transmission zero at s = 0"), std::string::npos);
  EXPECT_NE(error_of([&] { place_poles(A, B, VectorXcd::Constant(3, -1.0)); }).find("need 2 poles"),
            std::string::npos);
}

// ------------------------------------------------------------------------------- LQR

TEST(Lqr, DoubleIntegratorClosedFormAndSpm) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const LqrResult r = lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  MatrixXd X(2, 2);
  X << std::sqrt(3.0), 1, 1, std::sqrt(3.0);
  std::printf("lqr double integrator: K = [%.12f %.12f], |X - X_exact| = %.2e\n", r.K(0, 0), r.K(0, 1),
              (r.X - X).norm());
  EXPECT_LT((r.X - X).norm(), 1e-10);
  EXPECT_NEAR(r.K(0, 1), std::sqrt(3.0), 1e-10);

  const LinearModel spm = spm_model();
  const LinearModel aug = augment_integral(spm.A, spm.B, position_selector(3));
  MatrixXd Q = MatrixXd::Identity(9, 9);
  Q.bottomRightCorner(3, 3) *= 10.0;
  const MatrixXd R = 0.1 * MatrixXd::Identity(3, 3);
  const LqrResult s = lqr(aug.A, aug.B, Q, R);
  const double res = care_residual(aug.A, aug.B, Q, R, s.X) / s.X.norm();
  const double re = eig(aug.A - aug.B * s.K).real().maxCoeff();
  std::printf("lqr 4B-SPM + integral (9 states): relative CARE residual %.2e, slowest closed-loop Re %.4f 1/s\n", res,
              re);
  EXPECT_LT(res, 1e-10);
  EXPECT_LT(re, 0.0);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(s.X).eigenvalues().minCoeff(), 0.0);
  EXPECT_NE(error_of([&] { lqr(A, B, -MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)); }).find("semidefinite"),
            std::string::npos);
  EXPECT_NE(error_of([&] { lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Zero(1, 1)); }).find("R is not positive"),
            std::string::npos);
  // Uncontrollable and unstable mode: no stabilising solution.
  MatrixXd Au(2, 2), Bu(2, 1);
  Au << 1, 0, 0, -1;
  Bu << 0, 1;
  EXPECT_THROW(lqr(Au, Bu, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)), std::invalid_argument);
}

TEST(Lqr, DiscreteRiccatiResidualAndStability) {
  const LinearModel spm = spm_model();
  const LinearModel aug = augment_integral(spm.A, spm.B, position_selector(3));
  const LinearModel d = discretize_zoh(aug.A, aug.B, 1e-3);
  const MatrixXd Q = MatrixXd::Identity(9, 9), R = MatrixXd::Identity(3, 3);
  const LqrResult r = dlqr(d.A, d.B, Q, R);
  const double res = dare_residual(d.A, d.B, Q, R, r.X) / r.X.norm();
  const double rho = eig(d.A - d.B * r.K).cwiseAbs().maxCoeff();
  std::printf("dlqr 4B-SPM + integral at 1 kHz: relative DARE residual %.2e, spectral radius %.8f\n", res, rho);
  EXPECT_LT(res, 1e-10);
  EXPECT_LT(rho, 1.0);
  // With Q Ts, R Ts the discrete gain approaches the continuous one as Ts -> 0.
  const LqrResult c = lqr(aug.A, aug.B, Q, R);
  const LqrResult dd = dlqr(d.A, d.B, Q * 1e-3, R * 1e-3);
  const double rel = (dd.K - c.K).norm() / c.K.norm();
  std::printf("dlqr(Q Ts, R Ts) vs lqr: relative gain difference %.2e at Ts = 1 ms\n", rel);
  EXPECT_LT(rel, 1e-2);
}

}  // namespace
}  // namespace teleop::control
