#pragma once
/// The planar 3RRR-(RRR)v of seed 003 (docs/models.md): three RRR legs from the fixed base to the
/// platform centre P, and a massless virtual RRR chain, also from the base to P, whose joint rates
/// drive the mechanism (kinematics only; no heap, fixed-size Eigen types throughout).
///
/// Frames and conventions (all planar, angles positive counter-clockwise, lengths in metres):
/// - Base frame {O}: origin at the base centre. Chain k (legs k = 0, 1, 2 and the virtual chain
///   k = 3) has its first joint at B_k = r_k (cos beta_k, sin beta_k), beta_k its mounting angle
///   (pi/6, 5 pi/6, 3 pi/2 for the legs, pi/4 for the virtual chain).
/// - Relative joint angles theta_k1, theta_k2, theta_k3; absolute link directions
///   phi_k1 = beta_k + theta_k1, phi_k2 = phi_k1 + theta_k2, phi_k3 = phi_k2 + theta_k3.
/// - Link lengths e_k1, e_k2, e_k3. The third "link" is the platform's arm from the chain's last
///   joint C_k = P + e_k3 (cos(theta_p + beta_k), sin(theta_p + beta_k)) to P, rigid with the
///   platform: phi_k3 = theta_p + beta_k + pi. At theta_p = 0 every arm points back along its
///   chain's mounting direction (a symmetric home posture).
/// - Coordinates q (15): [x_p, y_p, theta_p, theta_01..03, theta_11..13, theta_21..23,
///   theta_v1..v3] [m, m, rad, rad...]. Independent velocities eta = (dx_p, dy_p, dtheta_p) in the
///   base frame [m/s, m/s, rad/s] (null_space_basis_body() gives the seed's platform-frame eta).
#include <Eigen/Core>
#include <array>
#include <optional>

namespace teleop::robots::parallel::three_rrr {

/// Number of real legs.
inline constexpr int kLegs = 3;
/// Number of serial RRR chains from the base to P: the three legs and the virtual chain.
inline constexpr int kChains = 4;
/// Index of the virtual chain among the chains.
inline constexpr int kVirtual = 3;
/// Length of q: platform pose (3) + 3 joints per chain.
inline constexpr int kCoordinates = 3 + 3 * kChains;
/// Number of loop-closure equations: 3 (x, y, angle) per chain.
inline constexpr int kConstraints = 3 * kChains;
/// Number of independent velocities (the platform twist eta).
inline constexpr int kDof = 3;

/// Generalised coordinates q (layout in the file comment).
using Coordinates = Eigen::Matrix<double, kCoordinates, 1>;
/// Loop-closure residual Phi(q) [m, m, rad per chain].
using Residual = Eigen::Matrix<double, kConstraints, 1>;
/// A(q) = dPhi/dq.
using ConstraintMatrix = Eigen::Matrix<double, kConstraints, kCoordinates>;
/// S(q): dq = S(q) eta, A(q) S(q) = 0.
using NullSpaceBasis = Eigen::Matrix<double, kCoordinates, kDof>;
/// Platform pose (x_p [m], y_p [m], theta_p [rad]) in the base frame.
using Pose = Eigen::Vector3d;
/// Platform twist (dx_p [m/s], dy_p [m/s], dtheta_p [rad/s]) in the base frame.
using Twist = Eigen::Vector3d;
/// One chain's relative joint angles (theta_1, theta_2, theta_3) [rad] or rates [rad/s].
using ChainAngles = Eigen::Vector3d;
/// Elbow branch per chain: +1 takes sin(theta_k2) > 0, -1 takes sin(theta_k2) < 0.
using Branches = std::array<int, kChains>;

/// Seed 003's 3RRR-(RRR)v. The seed gives the link lengths and angles; it prints no base radius,
/// so the default radii below are this model's choice (see docs/models.md).
struct Parameters {
  /// Link lengths e_k1, e_k2, e_k3 [m] of the legs (rows 0-2) and the virtual chain (row 3); the
  /// seed's 9.6, 11.5, 12.5 cm for all four (Illustration 4-8).
  std::array<std::array<double, 3>, kChains> link_m{{{0.096, 0.115, 0.125},
                                                      {0.096, 0.115, 0.125},
                                                      {0.096, 0.115, 0.125},
                                                      {0.096, 0.115, 0.125}}};
  /// Mounting angles beta_k [rad]: legs at pi/6, 5 pi/6, 3 pi/2, the virtual chain at pi/4 (the
  /// seed's tP_1, tP_2, tP_3, tP_v of appendix 9.1.2).
  std::array<double, kChains> mount_rad{0.5235987755982988, 2.6179938779914944, 4.71238898038469,
                                        0.7853981633974483};
  /// Distance r_k [m] of each chain's first joint from O (not in the seed: chosen so that the home
  /// posture P = O, theta_p = 0 has every elbow near 108 degrees, far from both singularities).
  std::array<double, kChains> base_radius_m{0.25, 0.25, 0.25, 0.25};
};

/// One serial RRR chain from the base to P, as the functions below need it.
struct SerialChain {
  Eigen::Vector2d base_m;        ///< First joint B_k [m] in the base frame.
  double mount_rad;              ///< beta_k [rad]: direction of theta_k1 = 0 and of the platform arm.
  std::array<double, 3> link_m;  ///< e_k1, e_k2, e_k3 [m].
};

/// Chain k (0-2 legs, 3 the virtual chain) of p.
SerialChain chain(const Parameters& p, int k);
/// Chain k's three joint angles [rad] (or rates [rad/s]) taken from q (or dq).
ChainAngles chain_block(const Coordinates& q, int k);

/// Forward position of one chain: the platform pose it imposes (P = tip, theta_p = phi_3 - beta - pi).
Pose chain_forward(const SerialChain& c, const ChainAngles& theta);
/// d(pose)/d(theta) [m/rad; 1] of one chain: the chain's forward velocity Jacobian, twist = J dtheta.
Eigen::Matrix3d chain_jacobian(const SerialChain& c, const ChainAngles& theta);
/// Inverse position of one chain: the joint angles that reach `pose` on the elbow branch `branch`
/// (+1 or -1), or nullopt if the last joint C_k is out of the two-link reach [|e1 - e2|, e1 + e2].
std::optional<ChainAngles> chain_inverse(const SerialChain& c, const Pose& pose, int branch);

/// Inverted velocity propagation (seed eqs. 3.13-3.15), closed form: the joint rates [rad/s] that
/// give the platform twist `eta`. Propagating from P back to the base, the last joint moves at
/// v_C = v_P - w e3 u3'; the base is fixed, so v_C = dphi1 e1 u1' + dphi2 e2 u2', solved by
/// projection on u2 and u1 (the csc(theta_2) of the seed's matrices). Not finite at sin(theta_2) = 0.
ChainAngles chain_rates(const SerialChain& c, const ChainAngles& theta, const Twist& eta);

/// The literal recursion of eqs. 3.13-3.15 in link frames: start at P with (v_P, w), for link
/// i = 3, 2, 1 express the twist in link i's frame (x along the link), move the linear velocity to
/// the link's proximal joint (eq. 3.15, v += w x P) and subtract the joint rate from the angular
/// velocity (eq. 3.13, see the sign note in docs/models.md). Returns the twist (vx [m/s], vy [m/s],
/// w [rad/s]) reached at the fixed base in the first link's frame: zero iff `rates` are consistent.
Eigen::Vector3d inverted_propagation_base_twist(const SerialChain& c, const ChainAngles& theta,
                                                const Twist& eta, const ChainAngles& rates);

/// Assembly solver: q for the platform pose `pose`, every chain on its branch; nullopt if any chain
/// cannot reach.
std::optional<Coordinates> assemble(const Parameters& p, const Pose& pose, const Branches& branches = {1, 1, 1, 1});
/// Forward position through the virtual chain: its angles fix the pose, the legs are assembled to it.
std::optional<Coordinates> assemble_from_chain(const Parameters& p, const ChainAngles& theta_v,
                                               const Branches& branches = {1, 1, 1, 1});

/// Loop-closure residual Phi(q): per chain k, rows 3k, 3k+1 = tip of chain k minus P [m]; row 3k+2 =
/// phi_k3 - theta_p - beta_k - pi wrapped to (-pi, pi] [rad]. Zero iff q is assembled.
Residual loop_closure(const Parameters& p, const Coordinates& q);
/// A(q) = dPhi/dq, analytic. Column blocks: pose (-I for every chain) and each chain's own
/// Jacobian chain_jacobian() on its three columns (block diagonal in the joints).
ConstraintMatrix constraint_matrix(const Parameters& p, const Coordinates& q);
/// S(q) with eta the base-frame platform twist: rows 0-2 = I, chain k's rows = J_k^-1, assembled
/// column by column from chain_rates(). A(q) S(q) = 0. Not finite at a chain singularity.
NullSpaceBasis null_space_basis(const Parameters& p, const Coordinates& q);
/// S_T(q) of the seed (eqs. 3.45-3.48) with eta = (v_x, v_y, w) in the platform frame:
/// null_space_basis(p, q) * diag(R(theta_p), 1); rows 0-2 = the seed's R(theta_p) block.
NullSpaceBasis null_space_basis_body(const Parameters& p, const Coordinates& q);

/// Closeness to singularity / loss of assembly, dimensionless in [0, 1]: min over the four chains of
/// |sin theta_k2|. det(J_k) = e_k1 e_k2 sin(theta_k2), and A's joint columns are block diagonal in
/// the J_k, so this is zero exactly where A loses rank in a chain's joints (a leg or the virtual
/// chain stretched or folded: the joint rates of S blow up and the leg cannot follow the platform).
/// A device latches a fault when it falls below its threshold.
double singularity_margin(const Parameters& p, const Coordinates& q);
/// Index (0-3) of the chain that sets singularity_margin().
int worst_chain(const Parameters& p, const Coordinates& q);

}  // namespace teleop::robots::parallel::three_rrr
