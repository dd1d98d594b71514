#pragma once
/// Seed 003's spatial Delta-4 (4-RUSR) and its planar (RRR)v virtual chain (docs/models.md).
///
/// Base frame {O}: origin at the base centre, Z up (the platform hangs at z < 0). Leg n (n = 0..3)
/// lies in the vertical half-plane at azimuth mu_n = n pi/2 (seed eq. 5.10); its leg frame is
/// Rz(mu_n). In that frame the base joint sits at (e1, 0, 0), the actuated R turns about the leg's y
/// axis (theta_n1, eq. 5.3), the U joint carries theta_n2 (about y) and theta_n3 (eq. 5.4), and the
/// S joint meets the platform at its attachment point P + G Rz(phi + mu_n) e_x (eq. 5.12, 5.17).
/// Leg n's chain from its base joint to its S joint (eq. 5.12, right-hand side):
///   L(t) = e2 (c1, 0, s1) + e3 (c12 s3, c3, s12 s3).
///
/// Coordinates q (16): the platform pose [x, y, z, phi] (metres, radians; phi = rotation about Z)
/// followed by the leg angles [theta_01, theta_02, theta_03, ..., theta_31, theta_32, theta_33].
/// Independent velocities eta = [xdot, ydot, zdot, phidot] (m/s, rad/s, base frame), as the
/// columns of the seed's 9.2.2 matrix Sq. Twelve loop-closure equations Phi(q) = 0 (three per leg),
/// A(q) = dPhi/dq (12 x 16), S(q) = [I4; -B^-1 A_p] (16 x 4) with A S = 0 (eqs. 3.41-3.49).
///
/// The (RRR)v chain lies in the X-Z plane with its base at chain_base: tip
///   X = e1v c1 + e2v c12 + e3v c123,  Z = e1v s1 + e2v s12 + e3v s123,  theta_p = t1 + t2 + t3
/// (eq. 4.5; theta_p is measured from +X toward +Z). The Delta follows its tip point; it cannot
/// follow theta_p (a rotation about Y), which the coupling drops (docs/models.md, deviations).
#include <array>

#include <Eigen/Core>

namespace teleop::robots::parallel::delta4 {

inline constexpr int kLegs = 4;
inline constexpr int kPlatform = 4;                       ///< x, y, z, phi
inline constexpr int kLegAngles = 3;                      ///< theta_n1, theta_n2, theta_n3
inline constexpr int kCoordinates = kPlatform + kLegs * kLegAngles;  ///< 16
inline constexpr int kConstraints = kLegs * kLegAngles;  ///< 12

using Coordinates = Eigen::Matrix<double, kCoordinates, 1>;              ///< q [m, rad]
using Residual = Eigen::Matrix<double, kConstraints, 1>;                 ///< Phi(q) [m]
using ConstraintMatrix = Eigen::Matrix<double, kConstraints, kCoordinates>;  ///< A(q)
using NullSpaceBasis = Eigen::Matrix<double, kCoordinates, kPlatform>;   ///< S(q)
using PlatformPose = Eigen::Matrix<double, kPlatform, 1>;      ///< [x, y, z, phi] [m, rad]
using PlatformVelocity = Eigen::Matrix<double, kPlatform, 1>;  ///< eta [m/s, rad/s]
using LegAngles = Eigen::Vector3d;    ///< [theta_n1, theta_n2, theta_n3] [rad]
using LegJacobian = Eigen::Matrix3d;  ///< dL/dtheta_n [m/rad]

/// Delta-4 dimensions [m]. The seed gives none (its trajectory is in "units"); these are chosen
/// (docs/models.md): a forearm longer than the arm, as in Clavel's Delta, sized to the virtual
/// chain's 9.6 / 11.5 / 12.5 cm so that the chain's reach covers the Delta's workspace.
struct Parameters {
  double base_radius_m = 0.10;      ///< e1: base centre to an actuated joint
  double arm_m = 0.10;              ///< e2: actuated joint to U joint
  double forearm_m = 0.25;          ///< e3: U joint to S joint
  double platform_radius_m = 0.04;  ///< G: platform centre to an S joint
  /// mu_n [rad], leg azimuths (seed eq. 5.10).
  std::array<double, kLegs> leg_azimuth_rad{0.0, 1.5707963267948966, 3.141592653589793, 4.71238898038469};
};

/// Assembly branch of each leg: the sign of sin(theta_n2) (+1 or -1). The default -1 is the
/// usual Delta posture, arm outward and down, forearm back toward the axis. theta_n3 always takes
/// sin(theta_n3) >= 0 (the seed's positive root, section 8.1).
using Branch = std::array<int, kLegs>;
inline constexpr Branch kDefaultBranch{-1, -1, -1, -1};

/// Leg n's chain L(theta_n) from its base joint to its S joint, in leg frame [m] (eq. 5.12).
Eigen::Vector3d leg_chain(const Parameters& p, const LegAngles& t);
/// dL/dtheta_n [m/rad]; det = e2 e3^2 sin^2(theta_n3) sin(theta_n2).
LegJacobian leg_jacobian(const Parameters& p, const LegAngles& t);
/// Where leg n's chain must reach, in leg frame [m]: Rz(mu_n)^T P + G (cos phi, sin phi, 0) - e1 e_x.
Eigen::Vector3d leg_target(const Parameters& p, int n, const PlatformPose& x);

/// Leg inverse position (seed section 8.1): theta_n for a target c in leg frame on branch `sign`
/// (sign of sin theta_n2). False, t untouched, where c is out of reach (|c_y| > e3 or the elbow
/// cosine leaves [-1, 1]) — the seed's decoupling of the legs.
bool solve_leg(const Parameters& p, const Eigen::Vector3d& c, int sign, LegAngles& t);
/// Assembly solver: q = [x; theta(x)] on `branch`; false (q untouched) if some leg cannot reach.
bool assemble(const Parameters& p, const PlatformPose& x, const Branch& branch, Coordinates& q);
/// The platform pose part of q.
inline PlatformPose platform_pose(const Coordinates& q) { return q.head<kPlatform>(); }

/// Loop-closure residual Phi(q) [m]: per leg, leg_target - leg_chain (zero when assembled).
Residual loop_closure(const Parameters& p, const Coordinates& q);
/// A(q) = dPhi/dq (analytic), 12 x 16: [A_p | -blockdiag(B_0..B_3)].
ConstraintMatrix constraint_matrix(const Parameters& p, const Coordinates& q);
/// S(q) = [I4; -B^-1 A_p] (16 x 4): qdot = S(q) eta (section 9.1). NaN where a leg block is
/// singular; check singularity_measure first.
NullSpaceBasis null_space_basis(const Parameters& p, const Coordinates& q);
/// Closeness to loss of assembly, dimensionless in [0, 1]: the smallest inverse condition number
/// sigma_min / sigma_max over the four leg blocks B_n. Zero where a leg is stretched or folded
/// (sin theta_n2 = 0, the edge of its reach) or its forearm lies along the leg's y axis
/// (sin theta_n3 = 0); there S is undefined and the leg can no longer follow the platform.
double singularity_measure(const Parameters& p, const Coordinates& q);
/// Platform velocity [m/s, rad/s] read back from leg n's joint rates (forward leg kinematics):
/// the S joint's velocity minus the platform rotation's share, for phidot given.
Eigen::Vector3d platform_velocity_from_leg(const Parameters& p, const Coordinates& q, int n,
                                           const LegAngles& dtheta, double phidot);

// ---- The (RRR)v virtual chain in the X-Z plane ---------------------------------------------------

/// Virtual chain dimensions [m] (seed tables 4-8: 9.6, 11.5, 12.5 cm; the seed's Delta chapter
/// takes e1v..e3v as inputs without values, so the 3RRR's chain is reused) and its base position.
struct ChainParameters {
  double e1_m = 0.096;  ///< first link
  double e2_m = 0.115;  ///< second link
  double e3_m = 0.125;  ///< third link (to the tip, which the Delta's platform centre follows)
  /// Chain base in {O} [m]: (0, 0, -0.25), level with the middle of the Delta's assembled Z range
  /// (-0.3448..-0.1375 m on the Z axis), so that the chain, its last link held at a fixed
  /// theta_p = 0 (robots/virtual_chain_models.hpp), reaches the whole range with |sin t2| > 0.95.
  Eigen::Vector3d base_m{0.0, 0.0, -0.25};
};
using ChainAngles = Eigen::Vector3d;    ///< [t1, t2, t3] [rad]
using ChainPose = Eigen::Vector3d;      ///< [X, Z, theta_p] relative to the chain base [m, m, rad]
using ChainVelocity = Eigen::Vector3d;  ///< [Xdot, Zdot, theta_p dot] [m/s, m/s, rad/s]

/// Tip pose (eq. 4.5).
ChainPose chain_forward(const ChainParameters& c, const ChainAngles& t);
/// d(tip pose)/dt [m/rad; 1] (forward differential kinematics).
Eigen::Matrix3d chain_jacobian(const ChainParameters& c, const ChainAngles& t);
/// Chain inverse position for a tip pose, elbow `sign` = sign of sin t2; false out of reach.
bool chain_inverse(const ChainParameters& c, const ChainPose& x, int sign, ChainAngles& t);
/// Inverted velocity propagation (eqs. 3.13-3.15): joint rates from the tip velocity, propagated
/// from the tip back to the base (omega_{i-1} = omega_i - tdot_i, v_{i-1} = v_i + omega_i x
/// P_{i,i-1}) and closed by the base being fixed. Singular at sin t2 = 0 (csc t2, eqs. 5.42-5.44).
ChainAngles chain_inverse_velocity(const ChainParameters& c, const ChainAngles& t, const ChainVelocity& v);
/// |sin t2| in [0, 1]: the chain's closeness to its singularity (the csc t2 of eqs. 5.42-5.45).
double chain_singularity_measure(const ChainAngles& t);
/// The Delta's platform pose that follows the chain's tip: [base + (X, 0, Z), phi = 0].
PlatformPose platform_pose_from_chain(const ChainParameters& c, const ChainAngles& t);
/// The Delta's eta from the chain's tip velocity: [Xdot, 0, Zdot, 0] (theta_p dot is dropped).
PlatformVelocity platform_velocity_from_chain(const ChainVelocity& v);

}  // namespace teleop::robots::parallel::delta4
