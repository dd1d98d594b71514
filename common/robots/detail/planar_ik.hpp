#pragma once
/// Shared inverse-kinematics pieces of the two PHANToM devices (same arm-plane geometry).
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>

#include "core/types.hpp"

namespace teleop::robots::detail {

/// Joint angles q2, q3 of the PHANToM arm plane [rad].
struct PlanarSolution {
  double q2;
  double q3;
};

/// Solves L1 (cos q2, sin q2) + L2 (sin q3, -cos q3) = (radial, height) on the normal-posture
/// branch: elbow angle e = q3 - pi/2 - q2 in [-pi, 0] (e = -pi/2 at q = 0).
/// @return nullopt if the point is farther than L1 + L2, nearer than |L1 - L2|, or on the joint-1
///         axis (radial <= 0, where q1 is undefined).
inline std::optional<PlanarSolution> solve_planar_arm(double L1, double L2, double radial,
                                                      double height) {
  if (!(radial > 1e-9)) return std::nullopt;
  const double r2 = radial * radial + height * height;
  double cos_e = (r2 - L1 * L1 - L2 * L2) / (2.0 * L1 * L2);
  // Accept round-off at the workspace boundary, reject anything beyond it.
  constexpr double kBoundaryTolerance = 1e-12;
  if (std::abs(cos_e) > 1.0 + kBoundaryTolerance) return std::nullopt;
  cos_e = std::clamp(cos_e, -1.0, 1.0);
  const double e = -std::acos(cos_e);
  const double q2 = std::atan2(height, radial) - std::atan2(L2 * std::sin(e), L1 + L2 * std::cos(e));
  return PlanarSolution{q2, q2 + e + 0.5 * std::numbers::pi};
}

/// Returns q if it lies in [q_min, q_max] up to 1e-9 rad (then clamped into the box), else nullopt.
template <std::size_t N>
std::optional<JointVector> accept_in_box(JointVector q, const std::array<double, N>& q_min,
                                         const std::array<double, N>& q_max) {
  constexpr double kTolerance = 1e-9;  // round-off of IK at a box face
  for (std::size_t i = 0; i < N; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    if (!(q(k) >= q_min[i] - kTolerance && q(k) <= q_max[i] + kTolerance)) return std::nullopt;
    q(k) = std::clamp(q(k), q_min[i], q_max[i]);
  }
  return q;
}

}  // namespace teleop::robots::detail
