#pragma once
// Shared pieces of the state-space design tests: the seed's linear models and pole comparisons.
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

namespace teleop::control::state_space_fixtures {

using cd = std::complex<double>;

/// The seed's 4B-SPM linearisation at theta = 0 (seed 000 section 3.3), x = [theta; dtheta].
inline LinearModel spm_model() {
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
inline LinearModel siso_model() {
  LinearModel m{MatrixXd(2, 2), MatrixXd(2, 1)};
  m.A << 0, 1, 0, -0.025;
  m.B << 0, 12;
  return m;
}

inline VectorXcd eig(const MatrixXd& M) { return Eigen::EigenSolver<MatrixXd>(M, false).eigenvalues(); }

/// Largest distance from each requested pole to the nearest unused closed-loop eigenvalue.
inline double pole_error(const VectorXcd& got, const VectorXcd& want) {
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
inline double poly_error(const VectorXcd& got, const VectorXcd& want) {
  const VectorXd a = poly(got), b = poly(want);
  return ((a - b).cwiseAbs().array() / b.cwiseAbs().array().max(1.0)).maxCoeff();
}

inline VectorXcd repeat3(const VectorXcd& p) {
  VectorXcd out(9);
  out << p, p, p;
  return out;
}

}  // namespace teleop::control::state_space_fixtures
