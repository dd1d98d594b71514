#include "robots/parallel/three_rrr.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace teleop::robots::parallel::three_rrr {
namespace {

constexpr double kPi = std::numbers::pi;

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

Eigen::Vector2d unit(double a) { return {std::cos(a), std::sin(a)}; }
/// k x unit(a): the direction a point moves when its link turns positively.
Eigen::Vector2d unit_perp(double a) { return {-std::sin(a), std::cos(a)}; }

/// Absolute link directions phi_1, phi_2, phi_3 [rad].
Eigen::Vector3d absolute(const SerialChain& c, const ChainAngles& theta) {
  const double phi1 = c.mount_rad + theta(0);
  const double phi2 = phi1 + theta(1);
  return {phi1, phi2, phi2 + theta(2)};
}

Eigen::Vector2d rotate(double a, const Eigen::Vector2d& v) {
  const double ca = std::cos(a), sa = std::sin(a);
  return {ca * v.x() - sa * v.y(), sa * v.x() + ca * v.y()};
}

}  // namespace

SerialChain chain(const Parameters& p, int k) {
  const double beta = p.mount_rad[static_cast<size_t>(k)];
  return {p.base_radius_m[static_cast<size_t>(k)] * unit(beta), beta, p.link_m[static_cast<size_t>(k)]};
}

ChainAngles chain_block(const Coordinates& q, int k) { return q.segment<3>(3 + 3 * k); }

Pose chain_forward(const SerialChain& c, const ChainAngles& theta) {
  const Eigen::Vector3d phi = absolute(c, theta);
  Eigen::Vector2d tip = c.base_m;
  for (int i = 0; i < 3; ++i) tip += c.link_m[static_cast<size_t>(i)] * unit(phi(i));
  return {tip.x(), tip.y(), wrap(phi(2) - c.mount_rad - kPi)};
}

Eigen::Matrix3d chain_jacobian(const SerialChain& c, const ChainAngles& theta) {
  const Eigen::Vector3d phi = absolute(c, theta);
  Eigen::Matrix3d j;
  Eigen::Vector2d col = Eigen::Vector2d::Zero();
  // Column j sums the arms of links j..3: turning joint j swings everything beyond it.
  for (int i = 2; i >= 0; --i) {
    col += c.link_m[static_cast<size_t>(i)] * unit_perp(phi(i));
    j.block<2, 1>(0, i) = col;
    j(2, i) = 1.0;
  }
  return j;
}

std::optional<ChainAngles> chain_inverse(const SerialChain& c, const Pose& pose, int branch) {
  const auto& e = c.link_m;
  const double phi3 = pose(2) + c.mount_rad + kPi;
  // The last joint sits on the platform arm: C = P - e3 unit(phi3).
  const Eigen::Vector2d d = pose.head<2>() - e[2] * unit(phi3) - c.base_m;
  const double c2 = (d.squaredNorm() - e[0] * e[0] - e[1] * e[1]) / (2.0 * e[0] * e[1]);
  if (!(std::abs(c2) <= 1.0)) return std::nullopt;
  const double s2 = (branch >= 0 ? 1.0 : -1.0) * std::sqrt(1.0 - c2 * c2);
  const double th2 = std::atan2(s2, c2);
  const double phi1 = std::atan2(d.y(), d.x()) - std::atan2(e[1] * s2, e[0] + e[1] * c2);
  return ChainAngles{wrap(phi1 - c.mount_rad), th2, wrap(phi3 - phi1 - th2)};
}

ChainAngles chain_rates(const SerialChain& c, const ChainAngles& theta, const Twist& eta) {
  const auto& e = c.link_m;
  const Eigen::Vector3d phi = absolute(c, theta);
  // Eq. 3.15 from P to the last joint C (the platform arm turns at w).
  const Eigen::Vector2d v_c = eta.head<2>() - eta(2) * e[2] * unit_perp(phi(2));
  // The base is fixed: v_C = dphi1 e1 u1' + dphi2 e2 u2'; u1'.u2 = sin(theta2), u2'.u1 = -sin(theta2).
  const double s2 = std::sin(theta(1));
  const double dphi1 = v_c.dot(unit(phi(1))) / (e[0] * s2);
  const double dphi2 = -v_c.dot(unit(phi(0))) / (e[1] * s2);
  // Eq. 3.13: each joint rate is the step in absolute angular velocity across it.
  return {dphi1, dphi2 - dphi1, eta(2) - dphi2};
}

Eigen::Vector3d inverted_propagation_base_twist(const SerialChain& c, const ChainAngles& theta,
                                                const Twist& eta, const ChainAngles& rates) {
  const Eigen::Vector3d phi = absolute(c, theta);
  // Into link 3's frame (x along the platform arm, origin at its proximal joint C).
  Eigen::Vector2d v = rotate(-phi(2), eta.head<2>());
  double w = eta(2);
  for (int i = 2; i >= 0; --i) {
    // Eq. 3.15: v_{i-1} = R (v_i + w_i x P), P = (-e_i, 0) from the distal to the proximal joint;
    // k x (-e, 0) = (0, -e). R re-expresses the result in the frame of link i-1 (a turn by theta_i);
    // for i = 0 the "previous link" is the base joint's own frame, so no turn.
    v += w * Eigen::Vector2d(0.0, -c.link_m[static_cast<size_t>(i)]);
    if (i > 0) v = rotate(theta(i), v);
    // Eq. 3.13 read from the tip back: the proximal link turns at w_i minus joint i's rate.
    w -= rates(i);
  }
  return {v.x(), v.y(), w};
}

std::optional<Coordinates> assemble(const Parameters& p, const Pose& pose, const Branches& branches) {
  Coordinates q;
  q.head<3>() = pose;
  for (int k = 0; k < kChains; ++k) {
    const auto theta = chain_inverse(chain(p, k), pose, branches[static_cast<size_t>(k)]);
    if (!theta) return std::nullopt;
    q.segment<3>(3 + 3 * k) = *theta;
  }
  return q;
}

std::optional<Coordinates> assemble_from_chain(const Parameters& p, const ChainAngles& theta_v,
                                               const Branches& branches) {
  auto q = assemble(p, chain_forward(chain(p, kVirtual), theta_v), branches);
  // Keep the given chain angles (the solver's branch may differ from the caller's chain posture).
  if (q) q->segment<3>(3 + 3 * kVirtual) = theta_v;
  return q;
}

Residual loop_closure(const Parameters& p, const Coordinates& q) {
  Residual phi;
  for (int k = 0; k < kChains; ++k) {
    const Pose tip = chain_forward(chain(p, k), chain_block(q, k));
    phi.segment<2>(3 * k) = tip.head<2>() - q.head<2>();
    phi(3 * k + 2) = wrap(tip(2) - q(2));
  }
  return phi;
}

ConstraintMatrix constraint_matrix(const Parameters& p, const Coordinates& q) {
  ConstraintMatrix a = ConstraintMatrix::Zero();
  for (int k = 0; k < kChains; ++k) {
    a.block<3, 3>(3 * k, 0) = -Eigen::Matrix3d::Identity();
    a.block<3, 3>(3 * k, 3 + 3 * k) = chain_jacobian(chain(p, k), chain_block(q, k));
  }
  return a;
}

NullSpaceBasis null_space_basis(const Parameters& p, const Coordinates& q) {
  NullSpaceBasis s;
  for (int col = 0; col < kDof; ++col) {
    const Twist eta = Twist::Unit(col);
    s.block<3, 1>(0, col) = eta;
    for (int k = 0; k < kChains; ++k) s.block<3, 1>(3 + 3 * k, col) = chain_rates(chain(p, k), chain_block(q, k), eta);
  }
  return s;
}

NullSpaceBasis null_space_basis_body(const Parameters& p, const Coordinates& q) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  const double c = std::cos(q(2)), s = std::sin(q(2));
  r.topLeftCorner<2, 2>() << c, -s, s, c;
  return null_space_basis(p, q) * r;
}

double singularity_margin(const Parameters& p, const Coordinates& q) {
  return std::abs(std::sin(q(3 + 3 * worst_chain(p, q) + 1)));
}

int worst_chain(const Parameters& /*p*/, const Coordinates& q) {
  int worst = 0;
  for (int k = 1; k < kChains; ++k)
    if (std::abs(std::sin(q(3 + 3 * k + 1))) < std::abs(std::sin(q(3 + 3 * worst + 1)))) worst = k;
  return worst;
}

}  // namespace teleop::robots::parallel::three_rrr
