// State-space design library: ZOH discretisation and the discrete state-feedback controller.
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

// Heap allocations of this test binary (tests/unit/common/alloc_counter.cpp replaces operator new).
long operator_new_calls();

namespace teleop::control {
namespace {

using namespace teleop::control::state_space_fixtures;
using test::error_of;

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
