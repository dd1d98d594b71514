// State-space design library: the pole sets of seed 000 chapter 3 (settling time, overshoot).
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

}  // namespace
}  // namespace teleop::control
