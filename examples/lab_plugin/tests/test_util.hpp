#pragma once
// Helpers of the lab's tests: random states in the joint box, finite differences (as the
// framework's tests/unit/robots/test_util.hpp has them; a lab's project cannot include those).
#include <random>

#include "core/types.hpp"
#include "robots/robot_model.hpp"

namespace lab::test {

/// Uniform random q in [q_min + margin, q_max - margin] (fixed seed: reproducible).
inline teleop::JointVector random_q(const teleop::robots::JointLimits& l, std::mt19937& rng, double margin = 0.0) {
  teleop::JointVector q(l.q_min.size());
  for (Eigen::Index i = 0; i < q.size(); ++i)
    q(i) = std::uniform_real_distribution<double>(l.q_min(i) + margin, l.q_max(i) - margin)(rng);
  return q;
}

/// Uniform random vector in [-scale, scale]^n.
inline teleop::JointVector random_vector(int n, double scale, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-scale, scale);
  teleop::JointVector v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

/// dH/dt along dq by central differences: (H(q + h dq) - H(q - h dq)) / 2h [kg m^2/s].
inline teleop::JointMatrix mass_matrix_rate_fd(const teleop::robots::RobotModel& m, const teleop::JointVector& q,
                                               const teleop::JointVector& dq, double h = 1e-6) {
  return (m.mass_matrix(q + h * dq) - m.mass_matrix(q - h * dq)) / (2.0 * h);
}

/// Every point of an n x n grid over a 2-joint box, faces included.
template <class F>
void for_each_grid_point(const teleop::robots::JointLimits& l, int n, F&& f) {
  teleop::JointVector q(2);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      q << l.q_min(0) + (l.q_max(0) - l.q_min(0)) * i / (n - 1), l.q_min(1) + (l.q_max(1) - l.q_min(1)) * j / (n - 1);
      f(q);
    }
}

}  // namespace lab::test
