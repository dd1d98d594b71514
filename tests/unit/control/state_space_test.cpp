// State-space design library (common/control/state_space.hpp): linearisation, controllability,
// pole sets of seed 000 chapter 3, Luenberger pole placement with integral action, LQR, ZOH and the
// discrete controller. Each test prints the figures it checks.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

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

// Heap allocations of this test binary (tests/unit/common/alloc_counter.cpp replaces operator new).
long operator_new_calls();

namespace teleop::control {
namespace {

using cd = std::complex<double>;

/// The seed's 4B-SPM linearisation at theta = 0 (seed 000 section 3.3), x = [theta; dtheta].
LinearModel spm_model() {
  MatrixXd D(3, 3), Bl(3, 3);
  D << -0.025, -0.0128, 0.0378, 0.0378, -0.025, -0.0128, -0.0128, 0.0378, -0.025;
  Bl << 11.7701, 2.7854, 2.7854, 2.7854, 11.7701, 2.7854, 2.7854, 2.7854, 11.7701;
  LinearModel m{MatrixXd::Zero(6, 6), MatrixXd::Zero(6, 3)};
  m.A.topRightCorner(3, 3).setIdentity();
  m.A.bottomRightCorner(3, 3) = D;
  m.B.bottomRows(3) = Bl;
  return m;
}

/// The seed's SISO plant A = [0 1; 0 -0.025], B = [0; 12] (section 3.1).
LinearModel siso_model() {
  LinearModel m{MatrixXd(2, 2), MatrixXd(2, 1)};
  m.A << 0, 1, 0, -0.025;
  m.B << 0, 12;
  return m;
}

VectorXcd eig(const MatrixXd& M) { return Eigen::EigenSolver<MatrixXd>(M, false).eigenvalues(); }

/// Largest distance from each requested pole to the nearest unused closed-loop eigenvalue.
double pole_error(const VectorXcd& got, const VectorXcd& want) {
  std::vector<bool> used(static_cast<size_t>(got.size()), false);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < want.size(); ++i) {
    Eigen::Index best = -1;
    double d = 1e300;
    for (Eigen::Index j = 0; j < got.size(); ++j)
      if (!used[static_cast<size_t>(j)] && std::abs(got(j) - want(i)) < d) d = std::abs(got(j) - want(i)), best = j;
    used[static_cast<size_t>(best)] = true;
    worst = std::max(worst, d);
  }
  return worst;
}

/// Largest relative difference of characteristic polynomial coefficients.
double poly_error(const VectorXcd& got, const VectorXcd& want) {
  const VectorXd a = poly(got), b = poly(want);
  return ((a - b).cwiseAbs().array() / b.cwiseAbs().array().max(1.0)).maxCoeff();
}

VectorXcd repeat3(const VectorXcd& p) {
  VectorXcd out(9);
  out << p, p, p;
  return out;
}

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

// ------------------------------------------------------------------------------- pole sets

TEST(PoleSets, SeedRules) {
  const VectorXcd c = critically_damped_poles(2.5);
  const double sigma = 4.73 / 2.5;
  EXPECT_DOUBLE_EQ(c(0).real(), -sigma);
  EXPECT_DOUBLE_EQ(c(1).real(), -sigma);
  EXPECT_DOUBLE_EQ(c(2).real(), -12 * sigma);
  // The seed's P_R(s) = s^3 + 66.22/ts s^2 + 559.3225/ts^2 s + 1269.885804/ts^3.
  const VectorXd p = poly(c);
  EXPECT_NEAR(p(1), 66.22 / 2.5, 1e-12);
  EXPECT_NEAR(p(2), 559.3225 / std::pow(2.5, 2), 1e-10);
  EXPECT_NEAR(p(3), 1269.885804 / std::pow(2.5, 3), 1e-9);
  const VectorXcd u = underdamped_poles(2.5, 0.4);
  const double s = std::numbers::pi / 2.5;
  EXPECT_NEAR(u(0).real(), -s, 1e-15);
  EXPECT_NEAR(std::exp(-std::numbers::pi / (u(0).imag() / s)), 0.4, 1e-15);  // Mp = exp(-pi / tan theta)
  EXPECT_NEAR(u(2).real(), -12 * s, 1e-14);
  EXPECT_THROW(critically_damped_poles(-1.0), std::invalid_argument);
  EXPECT_THROW(critically_damped_poles(1.0, 4), std::invalid_argument);
  EXPECT_THROW(underdamped_poles(1.0, 1.2), std::invalid_argument);
}

TEST(PoleSets, SettlingTimeAgainstClosedForms) {
  // First order: y = 1 - e^-t, t_s = -ln(0.05). Critically damped second order: (1 + x) e^-x = 0.05.
  VectorXcd p1(1);
  p1 << -1.0;
  EXPECT_NEAR(settling_time(p1), -std::log(0.05), 1e-10);
  double x = 4.7;
  for (int i = 0; i < 50; ++i) x -= ((1 + x) * std::exp(-x) - 0.05) / (-x * std::exp(-x));
  VectorXcd p2(2);
  p2 << -2.0, -2.0;
  const double t2 = settling_time(p2);
  std::printf("critically damped 2nd order, omega_n = 2: t_s = %.12f s (closed form %.12f s)\n", t2, x / 2);
  EXPECT_NEAR(t2, x / 2, 1e-10);
  // Second-order underdamped overshoot is exactly exp(-pi sigma / omega_d).
  VectorXcd p3(2);
  p3 << cd(-1, 2), cd(-1, -2);
  EXPECT_NEAR(overshoot(p3), std::exp(-std::numbers::pi / 2), 1e-10);
  EXPECT_EQ(overshoot(critically_damped_poles(1.0)), 0.0);
  VectorXcd unstable(1);
  unstable << 0.1;
  EXPECT_NE(error_of([&] { settling_time(unstable); }).find("not strictly stable"), std::string::npos);
  VectorXcd unpaired(1);
  unpaired << cd(-1, 1);
  EXPECT_NE(error_of([&] { settling_time(unpaired); }).find("no conjugate"), std::string::npos);
}

TEST(PoleSets, CriticallyDampedRuleAndExactSettling) {
  const double ts = 2.5;
  const double t_rule = settling_time(critically_damped_poles(ts));
  const double t_rule2 = settling_time(critically_damped_poles(ts, 2));
  std::printf("sigma = 4.73/ts rule, ts = %.2f s: 5 %% settling of (s+s)^2(s+12s) = %.6f s, of (s+s)^2 alone = %.6f s\n",
              ts, t_rule, t_rule2);
  EXPECT_GT(t_rule, ts);  // the third pole delays the response a little
  EXPECT_LT(t_rule, 1.1 * ts);
  const VectorXcd pe = exact_settling_poles(ts);
  const double t_exact = settling_time(pe);
  std::printf("exact_settling_poles(%.2f): sigma = %.6f 1/s (rule %.6f), t_s = %.12f s\n", ts, -pe(0).real(),
              4.73 / ts, t_exact);
  EXPECT_NEAR(t_exact, ts, 1e-3);
  EXPECT_NEAR(t_exact, ts, 1e-9);
  EXPECT_NEAR(pe(2).real() / pe(0).real(), 12.0, 1e-12);
  for (double t : {0.5, 1.0, 4.0}) EXPECT_NEAR(settling_time(exact_settling_poles(t)), t, 1e-9) << t;
  // Another band and an underdamped pattern.
  EXPECT_NEAR(settling_time(exact_settling_poles(1.5, 0.02), 0.02), 1.5, 1e-9);
  EXPECT_NEAR(settling_time(exact_settling_poles(1.5, 0.05, underdamped_poles(1.0, 0.2))), 1.5, 1e-9);
}

TEST(PoleSets, UnderdampedOvershootOfTheWholeBlock) {
  const double ts = 2.5, Mp = 0.4;
  const VectorXcd u = underdamped_poles(ts, Mp);
  const double mp3 = overshoot(u), t3 = settling_time(u);
  std::printf("underdamped_poles(ts = %.1f, Mp = %.2f): block overshoot %.6f (requested %.2f), 5 %% settling %.6f s\n",
              ts, Mp, mp3, Mp, t3);
  EXPECT_LT(mp3, Mp);  // the real pole at -12 sigma lowers the overshoot a little
  EXPECT_GT(mp3, Mp - 0.05);
  const VectorXcd e = exact_underdamped_poles(ts, Mp);
  const double mpe = overshoot(e), te = settling_time(e);
  std::printf("exact_underdamped_poles: omega_d/sigma = %.6f (rule %.6f), overshoot %.9f, t_s = %.9f s\n",
              e(0).imag() / -e(0).real(), u(0).imag() / -u(0).real(), mpe, te);
  EXPECT_NEAR(mpe, Mp, 1e-6);
  EXPECT_NEAR(te, ts, 1e-6);
}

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

// ------------------------------------------------------------------------------- discretisation

TEST(Discretize, DoubleIntegratorAndScalar) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const double T = 0.01;
  const LinearModel d = discretize_zoh(A, B, T);
  MatrixXd Ad(2, 2), Bd(2, 1);
  Ad << 1, T, 0, 1;
  Bd << T * T / 2, T;
  EXPECT_LT((d.A - Ad).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((d.B - Bd).cwiseAbs().maxCoeff(), 1e-15);
  const MatrixXd a = MatrixXd::Constant(1, 1, -3.0), b = MatrixXd::Constant(1, 1, 2.0);
  const LinearModel s = discretize_zoh(a, b, 0.5);
  EXPECT_NEAR(s.A(0, 0), std::exp(-1.5), 1e-15);
  EXPECT_NEAR(s.B(0, 0), 2.0 * (std::exp(-1.5) - 1) / -3.0, 1e-15);
  EXPECT_NE(error_of([&] { discretize_zoh(A, B, 0.0); }).find("Ts must be > 0"), std::string::npos);
}

// ------------------------------------------------------------------------------- discrete controller

TEST(DiscreteStateFeedback, SpmStepAtOneKilohertzWithoutAllocation) {
  const LinearModel spm = spm_model();
  const double ts = 2.5, Ts = 1e-3;
  const VectorXcd poles = repeat3(exact_settling_poles(ts));
  DiscreteStateFeedbackConfig cfg;
  cfg.K = place_poles_integral(spm.A, spm.B, position_selector(3), poles);
  cfg.sample_time_s = Ts;
  DiscreteStateFeedback ctl(cfg);
  const LinearModel d = discretize_zoh(spm.A, spm.B, Ts);
  JointVector q = JointVector::Zero(3), dq = JointVector::Zero(3), r(3);
  r << 0.1, 0.1, -0.1;
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
  const Eigen::Matrix<double, 6, 6> Ad = d.A;
  const Eigen::Matrix<double, 6, 3> Bd = d.B;
  double t_settle[3] = {0, 0, 0};
  long allocs = 0;
  const int steps = static_cast<int>(8.0 / Ts);
  for (int k = 0; k < steps; ++k) {
    q = x.head<3>();
    dq = x.tail<3>();
    const long before = operator_new_calls();
    const JointVector tau = ctl.update(q, dq, r);
    allocs += operator_new_calls() - before;
    x = Ad * x + Bd * tau;
    for (int i = 0; i < 3; ++i)
      if (std::abs(x(i) - r(i)) > 0.05 * std::abs(r(i))) t_settle[i] = (k + 1) * Ts;
  }
  std::printf("discrete 1 kHz loop on the ZOH 4B-SPM, exact-settling design ts = %.1f s: settling %.4f %.4f %.4f s, "
              "final error %.2e rad, %ld allocations in update()\n",
              ts, t_settle[0], t_settle[1], t_settle[2], (x.head<3>() - r).cwiseAbs().maxCoeff(), allocs);
  EXPECT_EQ(allocs, 0);
  for (double t : t_settle) EXPECT_NEAR(t, ts, 0.05);
  EXPECT_LT((x.head<3>() - r).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(DiscreteStateFeedback, SaturationHoldsTheIntegrator) {
  const LinearModel s = siso_model();
  MatrixXd C(1, 2);
  C << 1, 0;
  DiscreteStateFeedbackConfig cfg;
  cfg.K = place_poles_integral(s.A, s.B, C, critically_damped_poles(1.0));
  cfg.tau_max = VectorXd::Constant(1, 0.01);
  // A 1 x 3 K is a valid dof = 1 layout [Kq Kdq Kxi].
  DiscreteStateFeedback ctl(cfg);
  const JointVector z = JointVector::Zero(1);
  JointVector r = JointVector::Constant(1, 1.0);
  JointVector tau = ctl.update(z, z, r);  // xi = 0 -> tau = 0, integrates once
  EXPECT_DOUBLE_EQ(tau(0), 0.0);
  EXPECT_DOUBLE_EQ(ctl.integral()(0), 1e-3);
  for (int k = 0; k < 1000; ++k) tau = ctl.update(z, z, r);
  std::printf("saturated SISO: tau = %.4f N m (limit 0.01), xi = %.6f rad s\n", tau(0), ctl.integral()(0));
  EXPECT_DOUBLE_EQ(tau(0), 0.01);
  EXPECT_LT(ctl.integral()(0), 0.01);  // held once the output saturated
  EXPECT_THROW(ctl.update(JointVector::Zero(2), z, r), std::invalid_argument);
  DiscreteStateFeedbackConfig bad = cfg;
  bad.K = MatrixXd::Zero(2, 5);
  EXPECT_NE(error_of([&] { DiscreteStateFeedback c(bad); }).find("K must be dof x 3 dof"), std::string::npos);
  bad = cfg;
  bad.sample_time_s = 0;
  EXPECT_NE(error_of([&] { DiscreteStateFeedback c(bad); }).find("sample_time_s"), std::string::npos);
}

}  // namespace
}  // namespace teleop::control
