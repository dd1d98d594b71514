#pragma once
// Helpers shared by the robot-model tests: random states in the joint box, finite differences.
#include <random>

#include "core/types.hpp"
#include "robots/robot_model.hpp"

namespace teleop::robots::test {

/// Uniform random q in [q_min + margin, q_max - margin] (fixed seed: reproducible).
inline JointVector random_q(const JointLimits& l, std::mt19937& rng, double margin = 0.0) {
  JointVector q(l.q_min.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    std::uniform_real_distribution<double> u(l.q_min(i) + margin, l.q_max(i) - margin);
    q(i) = u(rng);
  }
  return q;
}

/// Uniform random vector in [-scale, scale]^n.
inline JointVector random_vector(int n, double scale, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-scale, scale);
  JointVector v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

/// Central difference of the inertia matrix along dq: dH/dt ~ (H(q + h dq) - H(q - h dq)) / 2h.
inline JointMatrix mass_matrix_rate_fd(const RobotModel& m, const JointVector& q,
                                       const JointVector& dq, double h = 1e-6) {
  return (m.mass_matrix(q + h * dq) - m.mass_matrix(q - h * dq)) / (2.0 * h);
}

/// Grid of q over the joint box with `n` points per joint (n^dof points), visited in order.
template <class F>
void for_each_grid_point(const JointLimits& l, int n, F&& f) {
  const int dof = static_cast<int>(l.q_min.size());
  int total = 1;
  for (int i = 0; i < dof; ++i) total *= n;
  JointVector q(dof);
  for (int k = 0; k < total; ++k) {
    int rest = k;
    for (int i = 0; i < dof; ++i) {
      const int idx = rest % n;
      rest /= n;
      q(i) = l.q_min(i) + (l.q_max(i) - l.q_min(i)) * idx / (n - 1);
    }
    f(q);
  }
}

}  // namespace teleop::robots::test
