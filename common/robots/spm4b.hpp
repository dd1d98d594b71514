#pragma once
/// 4B-SPM rehabilitation robot (seed 000), simplified as in the seed: three legs A (universal) -
/// B (revolute) - C (spherical) whose C joints hold a triangular platform on a sphere around O.
/// DDS-free: kinematics, reduced dynamics on the three motors, and a simulator with
/// singularity / loss-of-assembly detection.
///
/// Geometry (seed section 6.2, `positions()`): leg i is leg 1 turned about z by beta_i
/// (0, +120, -120 deg; the seed's alpha_i = 90 deg). Leg 1: A1 = (a, 0, 0); theta_1 turns the leg
/// plane about x; in that plane (coordinates along x and along n = (0, -sin theta, cos theta))
///   B - A = b (-sin psi, cos psi),  C - B = c (-cos(psi + eta), -sin(psi + eta)).
///
/// Coordinate ordering used everywhere here (the seed's Java code puts the passive angles first):
///   q = [theta1 theta2 theta3 | psi1 eta1 psi2 eta2 psi3 eta3]  (active, then passive x, by leg).
/// Constraints, squared forms in the seed's order [m^2]:
///   F = [|C1-C2|^2 - h^2, |C3-C2|^2 - h^2, |C3-C1|^2 - h^2, |C1|^2 - r^2, |C2|^2 - r^2, |C3|^2 - r^2].
/// Dynamics: unit point masses at B1..B3, C1..C3 [kg], no gravity; see forward_dynamics().
#include <array>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/LU>

namespace teleop::robots::spm4b {

inline constexpr int kActive = 3;
inline constexpr int kPassive = 6;
inline constexpr int kAngles = 9;
inline constexpr int kConstraints = 6;
inline constexpr int kPoints = 6;  ///< B1, B2, B3, C1, C2, C3

using Active = Eigen::Vector3d;                     ///< theta [rad] (or rad/s, rad/s^2, N m)
using Passive = Eigen::Matrix<double, 6, 1>;        ///< x = [psi1 eta1 psi2 eta2 psi3 eta3] [rad]
using Angles = Eigen::Matrix<double, 9, 1>;         ///< q = [theta; x] [rad]
using Constraints = Eigen::Matrix<double, 6, 1>;    ///< F(q) [m^2]
using PassiveJacobian = Eigen::Matrix<double, 6, 6>;  ///< A = dF/dx [m^2/rad]
using ActiveJacobian = Eigen::Matrix<double, 6, 3>;   ///< Bm = dF/dtheta [m^2/rad]
using ConstraintJacobian = Eigen::Matrix<double, 6, 9>;  ///< dF/dq = [Bm | A] [m^2/rad]
using PointStack = Eigen::Matrix<double, 18, 1>;         ///< [B1; B2; B3; C1; C2; C3] [m]
using PointJacobian = Eigen::Matrix<double, 18, 9>;      ///< d(PointStack)/dq [m/rad]
using ReducedMatrix = Eigen::Matrix3d;                   ///< M(theta) [kg m^2]
using Sensitivity = Eigen::Matrix<double, 6, 3>;         ///< G = -A^-1 Bm [rad/rad]

/// Geometry [m], leg azimuths [rad] and the numerical settings of the solvers.
struct Parameters {
  double a = 0.4;   ///< |O - A_i|, centre of the sphere to the universal joint [m]
  double b = 0.2;   ///< |A_i - B_i| [m]
  double c = 0.3;   ///< |B_i - C_i| [m]
  double r = 0.2;   ///< sphere radius, |C_i| [m]
  double h = 0.25;  ///< side of the platform triangle, |C_i - C_j| [m]
  /// Azimuth beta_i of leg i's motor axis in the xy plane [rad] (seed: 0, 120, -120 deg).
  std::array<double, 3> beta{0.0, 2.0 * std::numbers::pi / 3.0, -2.0 * std::numbers::pi / 3.0};
  /// Newton stops when max |F_k| <= this [m^2] (values are ~0.04 m^2; round-off ~1e-17).
  double newton_tolerance = 1e-14;
  /// Newton gives up after this many iterations: loss of assembly.
  int newton_max_iterations = 20;
  /// A Newton step larger than this [rad, max norm] is refused: the solver would jump branch.
  double newton_max_step = 0.5;
  /// Type-II singularity flag when sigma_min(A) / sigma_max(A) drops below this [-].
  double singularity_threshold = 1e-3;
};

namespace detail {
/// Planar point of a leg, u = (u_x along E, u_z along N), and its partial derivatives in (psi, eta).
struct Planar {
  double ux, uz;
  double ux_p, ux_e, uz_p, uz_e;                    // first derivatives
  double ux_pp, ux_pe, ux_ee, uz_pp, uz_pe, uz_ee;  // second derivatives
};
/// Leg frame in world coordinates: E = Rz(beta) e_x (motor axis), N = Rz(beta) (0, -s, c)
/// (leg-plane normal to E), Mv = dN/dtheta = Rz(beta) (0, -c, -s).
struct LegFrame {
  Eigen::Vector3d E, N, Mv;
};
/// sin and cos of one posture's angles: theta_i, psi_i and psi_i + eta_i of every leg.
struct Trig {
  std::array<double, 3> st, ct;     // theta_i
  std::array<double, 3> sp, cp;     // psi_i
  std::array<double, 3> spe, cpe;   // psi_i + eta_i
};
/// The trigonometry of one posture (every leg's frame and planar points with their derivatives),
/// computed once and shared by the points, their Jacobian and their acceleration bias.
struct Legs {
  Trig trig;
  std::array<LegFrame, 3> frame;
  std::array<Planar, 3> B, C;
  std::array<Eigen::Vector3d, 3> C_world;  ///< C_i = ux E + uz N [m]: the constraints' points
};
/// The legs at q (trigonometry, frames, planar points, C_world).
Legs legs_at(const Parameters& p, const Angles& q);
/// Per distance row k = (i, j): 2 (C_i - C_j) in leg i's frame, and 2 (C_j - C_i) in leg j's [m]:
/// the row's gradient through each leg's point, and its acceleration terms, in frame coordinates.
using DistanceInFrames = std::array<std::array<Eigen::Vector3d, 2>, 3>;
/// A = dF/dx and the distance rows of Bm = dF/dtheta at the legs' posture (and, if given, the
/// distance vectors in the legs' frames). Bm's sphere rows are zero: a leg turns about its motor
/// axis E, which passes through O, so theta_i keeps |C_i|.
void constraint_blocks(const Legs& l, Eigen::Matrix<double, 6, 6>& A, Eigen::Matrix3d& Bm_distance,
                       DistanceInFrames* distances = nullptr);
/// trig of (theta, x) + (dtheta, dx), turned by the angle sum formulas: exact (Taylor series to
/// d^8, no sin/cos) for |d| <= 1e-2 rad, the step of a stage or a Newton iterate.
Trig turned(const Trig& t, const Active& dtheta, const Passive& dx);
/// A = dF/dx factored by eliminating, per leg, one passive angle with that leg's sphere row
/// (rows 3..5 of A touch only their own leg's psi and eta): what is left is a 3 x 3 system on the
/// other three angles. The pivot is the larger of the row's two entries, so multipliers are <= 1
/// (the growth of partial pivoting); a vanishing sphere row is a vanishing singular value of A.
/// Fixed size, no allocation: ~60 flops to factor and ~30 per solve, against Eigen's 6 x 6 LU,
/// whose fixed-size path still runs its general loops.
class LegElimination {
 public:
  LegElimination() = default;
  explicit LegElimination(const Eigen::Matrix<double, 6, 6>& A);
  /// Y with A Y = R, for Cols right-hand sides at once (1: a vector, 6: A^-1).
  template <int Cols>
  Eigen::Matrix<double, 6, Cols> solve(const Eigen::Matrix<double, 6, Cols>& R) const;
  /// Y with A Y = [R; 0]: right-hand sides in the three distance rows only (Bm, for G).
  template <int Cols>
  Eigen::Matrix<double, 6, Cols> solve_distance_rows(const Eigen::Matrix<double, 3, Cols>& R) const;
  /// det A (+-1 from the column order, times the pivots, times det of the 3 x 3 Schur complement).
  double determinant() const { return det_; }
  /// |A^-1|_F [rad/m^2].
  double inverse_norm() const;

 private:
  /// Y with Y's pivot rows (the leg's psi or eta) from Y_pivot and its free rows from Y_free.
  template <int Cols>
  Eigen::Matrix<double, 6, Cols> interleave(const Eigen::Matrix<double, 3, Cols>& Y_pivot,
                                            const Eigen::Matrix<double, 3, Cols>& Y_free) const;

  std::array<int, 3> pivot_{};         // leg k's pivot column in A: 2k (psi) or 2k + 1 (eta)
  std::array<int, 3> free_{};          // the other one
  Eigen::Vector3d inv_pivot_, ratio_;  // 1 / A(3+k, pivot), A(3+k, free) / A(3+k, pivot)
  Eigen::Matrix3d Xp_, Sinv_;          // distance rows at the pivot columns; Schur complement^-1
  double det_ = 0.0;
};
/// sin and cos of the constant leg azimuths beta_i, computed once per simulator.
struct LegAzimuths {
  std::array<double, 3> sin, cos;
};
}  // namespace detail

/// Positions of the B and C joints [m].
struct Points {
  std::array<Eigen::Vector3d, 3> B;
  std::array<Eigen::Vector3d, 3> C;
};

/// q = [theta; x].
Angles join(const Active& theta, const Passive& x);
inline Active active_part(const Angles& q) { return q.head<3>(); }
inline Passive passive_part(const Angles& q) { return q.tail<6>(); }

/// B_i, C_i from the 9 angles (seed `positions()`, generalised to the leg azimuths) [m].
Points positions(const Parameters& p, const Angles& q);
/// Same, stacked as [B1; B2; B3; C1; C2; C3] [m].
PointStack point_stack(const Parameters& p, const Angles& q);
/// Analytic d(PointStack)/dq [m/rad]: point velocities are v = J_P dq.
PointJacobian point_jacobian(const Parameters& p, const Angles& q);
/// Analytic velocity-product part of the point accelerations, (dJ_P/dt) dq [m/s^2]:
/// point accelerations are J_P ddq + point_bias(q, dq).
PointStack point_bias(const Parameters& p, const Angles& q, const Angles& dq);

/// The six constraints F(q) (squared forms, order in the file comment) [m^2]; zero when assembled.
Constraints constraints(const Parameters& p, const Angles& q);
/// Analytic dF/dq = [Bm | A] (6 x 9) [m^2/rad].
ConstraintJacobian constraint_jacobian(const Parameters& p, const Angles& q);
/// A = dF/dx (6 x 6) [m^2/rad]; det A = 0 is a Type-II (parallel) singularity.
PassiveJacobian passive_jacobian(const Parameters& p, const Angles& q);
/// Bm = dF/dtheta (6 x 3) [m^2/rad]; det(Bm^T Bm) = 0 would be a Type-I (serial) singularity.
ActiveJacobian active_jacobian(const Parameters& p, const Angles& q);
/// gamma = (dA/dt) dx + (dBm/dt) dtheta [m^2/s^2], so that d^2F/dt^2 = Bm ddtheta + A ddx + gamma.
Constraints constraint_bias(const Parameters& p, const Angles& q, const Angles& dq);

/// Result of the forward position problem.
struct PassiveSolution {
  Passive x = Passive::Zero();  ///< passive angles [rad]
  int iterations = 0;
  double residual = 0.0;  ///< max |F_k| at x [m^2]
  bool converged = false;  ///< false: loss of assembly (no solution near the guess)
};

/// Forward kinematics: Newton on F(theta, x) = 0 in x, started at `guess` (pass the previous
/// solution, so the assembly branch is continued and never jumps). Does not allocate.
PassiveSolution solve_passive(const Parameters& p, const Active& theta, const Passive& guess);

namespace detail {
LegAzimuths leg_azimuths(const Parameters& p);
/// solve_passive() with the azimuths' trigonometry given; on return `legs` holds the legs of the
/// last iterate (of the solution when converged), ready for ReducedDynamics(legs).
PassiveSolution solve_passive(const Parameters& p, const LegAzimuths& azimuths, const Active& theta,
                              const Passive& guess, Legs& legs);
/// The same from the trigonometry of (theta, guess) already known (turned() from a nearby posture).
/// With `chord` (A factored at a nearby posture), up to 3 chord steps with it while each divides
/// the residual by 4 or more, then Newton: the same tolerance, without building A per iterate.
PassiveSolution solve_passive(const Parameters& p, const LegAzimuths& azimuths, const Passive& guess,
                              const Trig& guess_trig, Legs& legs, const LegElimination* chord = nullptr);
/// sin and cos of (theta, x).
Trig trig_at(const Active& theta, const Passive& x);
/// sigma_min(A) / sigma_max(A) by the JacobiSVD of A [-].
double singular_value_ratio(const PassiveJacobian& A);
}  // namespace detail

/// The symmetric reference posture at theta = 0 (the seed's linearisation point; the seed prints
/// no passive angles, so it is derived): every C_i at h/sqrt(3) from the z axis and at height
/// z = +sqrt(r^2 - h^2/3) in its leg plane, the knee B_i above the line A_i C_i. With the
/// defaults psi_i = -0.19484 rad, eta_i = 0.38863 rad. Of the four symmetric postures (z sign x
/// knee) this one and its mirror in z = 0 give the seed's M(0)^-1; the two others give
/// M(0)^-1 = [14.22 5.82 5.82; ...].
Passive reference_passive(const Parameters& p);

/// G = -A^-1 Bm: passive velocities dx = G dtheta. Does not allocate.
Sensitivity sensitivity(const Parameters& p, const Angles& q);

/// Reduced inertia on the motors [kg m^2]: with S = [I; G] and unit masses,
/// M(theta) = (J_P S)^T (J_P S), so the kinetic energy is T = dtheta^T M dtheta / 2.
ReducedMatrix reduced_mass_matrix(const Parameters& p, const Angles& q);

/// Reduced model M ddtheta + n(q, dtheta) = tau (Peidro et al. 2022 via S^T on the
/// multiplier equations; unlike the seed's code, n keeps the constraint term gamma).
/// Velocity-product term [N m]:
/// n = (J_P S)^T (J_P s + (dJ_P/dt) dq), with dq = S dtheta and s = [0; -A^-1 gamma]
/// (the part of ddq not produced by ddtheta).
Active velocity_product(const Parameters& p, const Angles& q, const Active& dtheta);

/// The reduced model's posture terms at one assembled q, computed once (one evaluation of the
/// legs' trigonometry, one leg elimination of A): M(theta), G, and n(q, dtheta) for any number of velocities
/// without further trigonometry. The same numbers as reduced_mass_matrix() and
/// velocity_product(), which use it. Does not allocate.
///
/// Written in each leg's own frame (E, N, Mv), which is orthonormal: a point of leg i moves with
/// (theta_i, psi_i, eta_i) only, and its 3 x 3 Jacobian block there is [0 ux_p ux_e; 0 uz_p uz_e; uz 0 0]
/// (Planar's partials). So M = sum_i L_i^T W_i L_i with W_i the leg's planar Gram matrix and L_i the
/// rows [e_i^T; G_psi_i; G_eta_i] of S = [I; G], and n likewise, with no 18 x 3 J_P S formed; only the
/// constraints (distances between legs' C points) need world coordinates.
class ReducedDynamics {
 public:
  ReducedDynamics(const Parameters& p, const Angles& q);
  /// From legs already evaluated at an assembled q (detail::solve_passive() leaves them).
  explicit ReducedDynamics(const detail::Legs& legs);
  /// M(theta) [kg m^2].
  const ReducedMatrix& mass_matrix() const { return M_; }
  /// G = -A^-1 Bm [rad/rad].
  const Sensitivity& sensitivity() const { return G_; }
  /// n(q, dtheta) [N m] (velocity_product()).
  Active velocity_product(const Active& dtheta) const;
  /// ddtheta = M^-1 (tau - n) [rad/s^2] (forward_dynamics()).
  Active acceleration(const Active& dtheta, const Active& tau) const;
  /// M(theta)^-1 [1/(kg m^2)].
  const ReducedMatrix& mass_matrix_inverse() const { return M_inv_; }
  /// A = dF/dx [m^2/rad] and its factorisation.
  const PassiveJacobian& passive_jacobian() const { return A_; }
  const detail::LegElimination& passive_factor() const { return factor_; }
  /// 1 / (|A|_F |A^-1|_F) [-]: a lower bound on sigma_min(A) / sigma_max(A), at least 1/6 of it
  /// (|A|_F <= sqrt(6) sigma_max, |A^-1|_F <= sqrt(6) / sigma_min), from the factor: no SVD.
  double inverse_condition_bound() const;
  /// B1..B3, C1..C3 [m] (formed on call).
  PointStack points() const;
  /// The legs' trigonometry at this posture (a nearby posture's Newton guess turns it).
  const detail::Legs& legs() const { return legs_; }
  /// J_P S [m/rad]: point velocities per motor velocity (formed on call; the step does not need it).
  Eigen::Matrix<double, 18, 3> point_velocity_jacobian() const;

 private:
  // The simulator's Newton solves write the legs of its buffers in place (a Legs is ~1 kB: its
  // copies into each posture's terms were ~5 % of a step), then evaluate() fills the terms.
  friend class Spm4bSimulator;
  ReducedDynamics() = default;
  /// The terms from legs_ (an assembled posture).
  void evaluate();

  detail::Legs legs_;
  detail::DistanceInFrames distances_;
  PassiveJacobian A_;
  detail::LegElimination factor_;
  Sensitivity G_;
  ReducedMatrix M_;
  ReducedMatrix M_inv_;  // by cofactors: M is SPD and well conditioned on the non-singular set
};

/// ddtheta = M^-1 (tau - n) [rad/s^2] at an assembled q (x must solve F = 0). Does not allocate.
Active forward_dynamics(const Parameters& p, const Angles& q, const Active& dtheta, const Active& tau);

/// Kinetic energy 0.5 sum |v_i|^2 of the six unit masses [J] for full velocities dq.
double kinetic_energy(const Parameters& p, const Angles& q, const Angles& dq);

/// sigma_min(A) / sigma_max(A): the Type-II singularity measure [-]. Does not allocate.
double inverse_condition(const Parameters& p, const Angles& q);

/// Status of a simulator step.
enum class StepStatus {
  kOk,
  kTypeIISingularity,  ///< inverse_condition(A) below threshold, or det A changed sign
  kLossOfAssembly,     ///< Newton did not converge near the previous solution
  kInvalidInput,       ///< non-finite torque or dt <= 0; the state is unchanged
};

/// Full-state simulator: a 4th-order Runge-Kutta-Nystrom method on theta'' = f(theta, theta', tau)
/// (Nystrom's, for the general equation: Hairer, Norsett & Wanner, Solving ODEs I, sec. II.14;
/// Kreyszig, Advanced Engineering Mathematics, "Runge-Kutta-Nystrom methods"), with its stage 4
/// moved to the new posture; at each stage and after each step the passive angles are re-solved by
/// Newton from a nearby solution (position-level projection: the constraint residual stays at Newton
/// tolerance, and dx = G dtheta is exact). Once a singularity or a loss of assembly is flagged it
/// refuses to step. A step of h from (theta, w), tau held:
///   k1 = f(theta, w)
///   P  = theta + h/2 w + h^2/8 k1 + h^3/48 j       (j: theta''' estimated, below)
///   k2 = f(P, w + h/2 k1),  k3 = f(P, w + h/2 k2)  (one posture, two velocities)
///   theta+ = theta + h w + h^2/6 (k1 + k2 + k3)
///   k4 = f(theta+, w + h k3)                       (Nystrom: at theta + h w + h^2/2 k3)
///   w+ = w + h/6 (k1 + 2 k2 + 2 k3 + k4)
/// A posture (its Newton solve and its terms) is what a stage costs; another velocity at a known
/// posture is only n(q, dtheta). RK4 on (theta, w) needs three postures per step besides the new one,
/// Nystrom two (its stages 2 and 3 share P), and this variant one: Nystrom's stage 4 posture is what
/// makes up for P's missing h^3 term (the order conditions' f_theta theta''' term), so with that term
/// in P stage 4 can sit at theta+, which the next step needs anyway. j = (k1 - f(P-, w3-)) / (h-/2),
/// from the last step's stage 3 (M^-1 and n kept) under this step's torque (f is affine in tau); the
/// first step, without one, is Nystrom's. spm4b_step_test measures order 4 and an error at 4 ms 2-3
/// times below RK4's, and holds the 1 ms trajectory to the dense RK4 reference within 1e-12.
/// Cost: stage 1 reuses the new posture's terms of the last step; P and the new posture are one
/// Newton solve each (guess: the first-order predictor from the current posture for P, from P for the
/// new one; sin/cos turned from there, and computed afresh every kExactTrigPeriod steps) whose
/// converged legs feed ReducedDynamics directly. The Type-II check uses inverse_condition_bound() and
/// runs the SVD only where the bound is below the threshold, so the flag is exactly
/// "sigma_min / sigma_max < threshold or det A changed sign".
class Spm4bSimulator {
 public:
  /// Starts at `theta` with velocity `dtheta`; the passive angles are solved from `guess`.
  /// @throws std::invalid_argument if the start is not assembled or is singular.
  Spm4bSimulator(const Parameters& p, const Active& theta, const Active& dtheta, const Passive& guess);
  /// Starts at theta = 0 in the reference posture.
  explicit Spm4bSimulator(const Parameters& p = {}, const Active& dtheta = Active::Zero());

  /// Advances by dt [s] under motor torques tau [N m]. Does not allocate.
  StepStatus step(const Active& tau, double dt);

  const Active& theta() const { return theta_; }
  const Active& dtheta() const { return dtheta_; }
  const Passive& passive() const { return x_; }
  Angles q() const { return join(theta_, x_); }
  /// Full velocities [dtheta; G dtheta].
  Angles dq() const;
  double kinetic_energy() const;
  double residual() const { return residual_; }          ///< max |F_k| after the last solve [m^2]
  /// sigma_min(A) / sigma_max(A) at the current state [-]: exact, by an SVD computed on the first
  /// call after a step (so not thread-safe against a concurrent call on the same simulator).
  double inverse_condition() const;
  /// 1 / (|A|_F |A^-1|_F) at the current state [-]: a lower bound on inverse_condition(), at
  /// least 1/6 of it, computed at every step without an SVD.
  double inverse_condition_bound() const { return inv_cond_bound_; }
  /// What the plant logs as the distance to a Type-II singularity [-]: inverse_condition() (exact)
  /// where the bound is below the threshold (the step computed it then anyway), the bound above. So
  /// it is below singularity_threshold exactly when the step flags the singularity, and costs no SVD
  /// away from it.
  double singularity_measure() const;
  /// M, G, A, the points and J_P S at the current state.
  const ReducedDynamics& posture_terms() const { return posture(); }
  double time() const { return time_; }
  StepStatus status() const { return status_; }

 private:
  /// A solved posture a Newton solve starts from: its angles and its terms.
  struct Posture {
    const Active& theta;
    const Passive& x;
    const ReducedDynamics& terms;
  };
  /// Passive angles at theta by Newton from `from`'s first-order predictor, chord steps on its
  /// factor; the guess's sin/cos turned from `from`'s, or computed if `exact_trig`.
  PassiveSolution solve_near(const Posture& from, const Active& theta, detail::Legs& legs,
                             bool exact_trig = false) const;
  /// stage_ at theta (its passive angles into stage_x); false on a loss of assembly.
  bool solve_stage(const Posture& from, const Active& theta, Passive& stage_x) const;
  const ReducedDynamics& posture() const { return posture_[current_]; }
  /// At the current posture (posture()): sets the bound, forgets the exact ratio, returns the sign of det A.
  double measure_posture();
  /// The bound is too low to rule the singularity out (then the exact ratio decides).
  bool bound_near_threshold() const;
  /// sigma_min / sigma_max < threshold at the current posture (an SVD only if the bound is below).
  bool is_singular() const;

  static constexpr double kNotComputed = -1.0;
  /// The new posture's sin/cos are computed (not turned) once in this many steps. A turn adds about
  /// one rounding (~1e-16) to them, ~4 per step: ~1e-14 at most between two fresh ones, far inside
  /// Newton's tolerance; the 9 sincos per step were ~8 % of it.
  static constexpr int kExactTrigPeriod = 32;

  Parameters p_;
  detail::LegAzimuths azimuths_;
  Active theta_ = Active::Zero();
  Active dtheta_ = Active::Zero();
  Passive x_ = Passive::Zero();
  double residual_ = 0.0;
  mutable double inv_cond_ = kNotComputed;  ///< exact ratio, on demand
  double inv_cond_bound_ = 0.0;
  double det_sign_ = 1.0;
  /// Terms at the current posture (posture_[current_], set by every constructor) and the buffer the
  /// next projection solves into; stage_: those of the stage being evaluated.
  ReducedDynamics posture_[2];
  int current_ = 0;
  mutable ReducedDynamics stage_;
  /// The last step's stage 3 (at its shared posture): M^-1 and n there, and its lead on that step's
  /// end [s]; not valid before the first step, whose stage 4 has a posture of its own.
  struct LastMidStage {
    ReducedMatrix M_inv = ReducedMatrix::Zero();
    Active n = Active::Zero();
    double lead = 0.0;
    bool valid = false;
  } last_mid_;
  int steps_since_exact_trig_ = kExactTrigPeriod;  // the first step computes them
  double time_ = 0.0;
  StepStatus status_ = StepStatus::kOk;
};

}  // namespace teleop::robots::spm4b
