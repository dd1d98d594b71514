#pragma once
/// Linearisation and state-space controller design (seed 000 chapter 3), DDS-free.
///
/// Design time (dynamic Eigen matrices, may allocate):
///   linearize()                 A, B of x = [q; dq], dx/dt = [dq; forward_dynamics(q, dq, tau)]
///   controllability_matrix(), controllability_rank(), is_controllable(), uncontrollable_modes()
///   critically_damped_poles(), underdamped_poles(), exact_settling_poles(), settling_time(), overshoot()
///   place_poles()               MIMO pole placement in Luenberger (block controllable canonical) form
///   place_poles_integral()      the same on the plant augmented with the integral of r - C x
///   lqr(), dlqr()               continuous / discrete linear-quadratic regulators
///   discretize_zoh()            exact zero-order-hold discretisation at the loop rate
/// Loop time (fixed capacity, no heap): DiscreteStateFeedback::update().
///
/// Sign convention everywhere: u = -K x. With integral action the augmented state is
/// [x; xi], dxi/dt = r - C x, and u = -K [x; xi] = -Kx x - Kxi xi; for the seed's SISO example the
/// seed writes K^ = [K1 K2 -Ki], so Kxi = -Ki < 0 (see place_poles_integral()).
#include <complex>
#include <functional>
#include <optional>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "core/types.hpp"
#include "robots/robot_model.hpp"

namespace teleop::control {

using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;

/// Continuous linear model dx/dt = A x + B u (deviations from an operating point).
struct LinearModel {
  MatrixXd A;  ///< n x n state matrix [1/s for x = [q; dq]: blocks 0, I; d ddq/dq [1/s^2], d ddq/d dq [1/s]]
  MatrixXd B;  ///< n x m input matrix (for robots d ddq/d tau = H^-1 [1/(kg m^2)])
};

// ------------------------------------------------------------------------------- linearisation

/// Nonlinear dynamics dx/dt = f(x, u) for linearize().
using DynamicsFunction = std::function<VectorXd(const VectorXd& x, const VectorXd& u)>;

/// Jacobians A = df/dx, B = df/du at (x0, u0) by central differences.
///
/// Step per variable: h_j = cbrt(eps) * max(1, |z_j|) (eps = 2.2e-16, so h ~ 6e-6 for |z| <= 1).
/// Central differences have truncation error h^2 |f'''| / 6 and rounding error ~ eps |f| / h; this
/// h balances the two, so each entry is accurate to about eps^(2/3) ~ 4e-11 times the scale of f
/// and its third derivative (entries of a linear f come out exact up to ~1e-10 relative).
/// @param f   dynamics; must return a vector of size x0.size() for every call
/// @throws std::invalid_argument if x0 is empty or f returns a wrong size
LinearModel linearize(const DynamicsFunction& f, const VectorXd& x0, const VectorXd& u0);

/// Linearisation of a robot about (q0 [rad], dq0 [rad/s], tau0 [N m]), each of size n = dof():
/// A (2n x 2n) and B (2n x n) of x = [q; dq], u = tau, dx/dt = [dq; forward_dynamics(q, dq, tau)].
/// The upper blocks [0 I] and [0] are exact; the lower blocks by central differences as above.
/// (At an equilibrium tau0 = G(q0), dq0 = 0 the lower block of B is H(q0)^-1.)
/// @throws std::invalid_argument on a size mismatch
LinearModel linearize(const robots::RobotModel& model, const JointVector& q0, const JointVector& dq0,
                      const JointVector& tau0);

/// {"n_states": n, "n_inputs": m, "A": [[row], ...], "B": [[row], ...]} (row-major nested arrays).
/// @throws std::invalid_argument if A is not square or B has a different number of rows
nlohmann::json to_json(const MatrixXd& A, const MatrixXd& B);

// ------------------------------------------------------------------------------- controllability

/// Default relative tolerance of the rank tests: singular values below tol * sigma_max count as zero.
/// Krylov matrices [B AB ...] are badly scaled (columns shrink or grow like |A|^k), so the tolerance is
/// relative and loose compared with eps; for a badly scaled plant prefer uncontrollable_modes() (PBH).
inline constexpr double kRankTolerance = 1e-10;

/// [B, AB, A^2 B, ..., A^(n-1) B], n x (n m).
MatrixXd controllability_matrix(const MatrixXd& A, const MatrixXd& B);
/// Number of singular values of controllability_matrix(A, B) above tol * sigma_max.
int controllability_rank(const MatrixXd& A, const MatrixXd& B, double tol = kRankTolerance);
/// controllability_rank(A, B, tol) == n.
bool is_controllable(const MatrixXd& A, const MatrixXd& B, double tol = kRankTolerance);
/// Eigenvalues lambda of A whose PBH matrix [lambda I - A, B] loses rank (smallest singular value
/// below tol * its largest): the modes no input reaches. Empty iff (A, B) is controllable.
VectorXcd uncontrollable_modes(const MatrixXd& A, const MatrixXd& B, double tol = 1e-9);

// ------------------------------------------------------------------------------- pole sets

/// Seed 000 section 3.2: double pole at -sigma, sigma = 4.73 / ts [1/s] (the critically damped
/// second-order rule of thumb for the +/-5 % band), plus for order 3 a third pole at -12 sigma
/// ("d > 6 sigma -> d = 12 sigma", so it barely changes the response).
/// @param ts     settling time [s] > 0
/// @param order  2 or 3
VectorXcd critically_damped_poles(double ts, int order = 3);

/// Seed 000 section 3.4: -sigma +/- j omega_d and -12 sigma with ts = pi / sigma and
/// Mp = exp(-pi / tan(theta)), tan(theta) = omega_d / sigma, i.e. omega_d = -pi sigma / ln(Mp).
/// (The seed's printed P_R(s) has 14 pi / ts^2 for the s^2 coefficient; 2 sigma + 12 sigma = 14 pi / ts.)
/// ts = pi / sigma is the envelope e^(-sigma t) reaching e^-pi = 4.3 %, not the exact 5 % settling time.
/// @param ts  settling time [s] > 0
/// @param Mp  overshoot as a fraction, 0 < Mp < 1
VectorXcd underdamped_poles(double ts, double Mp);

/// The poles `pattern` scaled by k > 0 so that settling_time(k pattern, band) == ts.
/// Why no search: scaling all poles by k scales time by 1/k (y_k(t) = y(k t)) and leaves the overshoot
/// unchanged, so k = settling_time(pattern, band) / ts exactly; the accuracy is that of settling_time().
/// @param pattern  stable poles (conjugate pairs complete); default critically_damped_poles(1, 3)
VectorXcd exact_settling_poles(double ts, double band = 0.05, const VectorXcd& pattern = VectorXcd());

/// Underdamped pattern -sigma +/- j omega_d, -12 sigma whose whole third-order block has overshoot Mp
/// exactly (omega_d / sigma found by bisection on overshoot()), scaled to settling time ts in `band`.
VectorXcd exact_underdamped_poles(double ts, double Mp, double band = 0.05);

/// Settling time [s] of the step response of G(s) = prod(-p_i) / prod(s - p_i) (unit DC gain, no
/// zeros): the last time |y(t) - 1| = band. Evaluated exactly by the matrix exponential of a companion
/// realisation on a dense grid (at least 20 points per fastest time constant and per oscillation
/// period), the last crossing refined by bisection to ~1e-12 s.
/// @throws std::invalid_argument if a pole is not strictly stable, pairs are incomplete, or band not in (0, 1)
double settling_time(const VectorXcd& poles, double band = 0.05);
/// Overshoot max_t y(t) - 1 (a fraction, >= 0) of the same unit step response.
double overshoot(const VectorXcd& poles);

/// Characteristic polynomial coefficients [1, a_{n-1}, ..., a_0] of the poles (real parts only).
VectorXd poly(const VectorXcd& poles);

// ------------------------------------------------------------------------------- pole placement

/// K (m x n) with eig(A - B K) = poles, for a controllable (A, B) with rank B = m.
///
/// Method: Luenberger's block controllable canonical form, the seed's chapter 3.3 procedure made
/// general. Columns of [B AB ...] are taken in the order b1..bm, Ab1..Abm, ... while independent;
/// input i gets mu_i of them (its controllability index). With L = [b1 .. A^(mu1-1) b1, b2 ...] and
/// q_i = row mu1+..+mu_i of L^-1, T^-1 = [q1; q1 A; ..; q1 A^(mu1-1); q2; ...] brings (A, B) to m
/// companion-like blocks whose last rows carry all the coupling and B~ is zero outside those rows.
/// The target is block diagonal: block i a companion matrix of a real polynomial of degree mu_i
/// built from the poles in the given order (conjugate pairs kept together; if a pair cannot fit a
/// block, that block is chained to the next one), then K~ = B~_m^-1 (A~ - A~_R)_rows, K = K~ T^-1.
/// Why this method and not a robust eigenstructure one (Kautsky-Nichols-Van Dooren): the seed's
/// 4B-SPM design repeats each pole three times with three inputs (multiplicity up to 6 > rank B),
/// which KNV cannot place; the block form places any multiplicity, each block non-derogatory.
/// Its price is conditioning: T can be ill conditioned for large or badly scaled systems (fine for
/// the n <= 3 kMaxJoints = 21 robot designs with integral action here). Repeated poles are sensitive by nature
/// (a Jordan block of size k moves by ~eps^(1/k)); compare them by characteristic polynomial.
/// @param poles  n values, complex ones in conjugate pairs (tolerance 1e-9 relative)
/// @throws std::invalid_argument on sizes, unpaired complex poles, rank B < m, or an uncontrollable
///         (A, B) (the message names the rank and the uncontrollable modes)
MatrixXd place_poles(const MatrixXd& A, const MatrixXd& B, const VectorXcd& poles);

/// Plant augmented with the integral of the output error: [A 0; -C 0], [B; 0] (xi' = r - C x).
LinearModel augment_integral(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C);

/// K = [Kx Kxi] (m x (n + p)) placing the n + p poles of the integral-augmented plant:
/// u = -Kx x - Kxi xi, xi' = r - C x, so the closed loop tracks a constant r with zero error.
/// Needs p <= m and the augmented plant controllable (i.e. (A, B) controllable and no transmission
/// zero of (A, B, C) at s = 0); otherwise refused with a message naming the rank.
MatrixXd place_poles_integral(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const VectorXcd& poles);

/// p x 2p output matrix [I 0] selecting the positions q from x = [q; dq].
MatrixXd position_selector(int dof);

// ------------------------------------------------------------------------------- LQR

/// Gain and Riccati solution of a linear-quadratic regulator.
struct LqrResult {
  MatrixXd K;  ///< m x n, u = -K x
  MatrixXd X;  ///< n x n stabilising solution of the Riccati equation, symmetric PSD
};

/// Continuous LQR: minimises integral (x'Qx + u'Ru) dt. X solves the CARE
/// A'X + XA - X B R^-1 B' X + Q = 0, K = R^-1 B' X.
/// Method: matrix sign function of the Hamiltonian H = [A -BR^-1B'; -Q -A'] (Newton iteration with
/// determinant scaling, Byers 1987), X from the stable invariant subspace by least squares, then
/// Newton-Kleinman refinement steps (a Lyapunov solve each) until the residual stops decreasing.
/// No eigenvalue ordering is needed, which Eigen's real Schur does not provide.
/// @throws std::invalid_argument on sizes, Q not symmetric PSD, R not symmetric PD, or no stabilising
///         solution ((A, B) not stabilisable or (Q, A) with an unobservable mode on the imaginary axis)
LqrResult lqr(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R);

/// Discrete LQR: minimises sum (x'Qx + u'Ru). X solves the DARE
/// X = A'XA - A'XB (R + B'XB)^-1 B'XA + Q, K = (R + B'XB)^-1 B'XA.
/// Method: structure-preserving doubling (Chu, Fan, Lin 2005), quadratically convergent.
/// @throws std::invalid_argument like lqr(), or if the doubling does not converge
LqrResult dlqr(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R);

/// Residual norm ||A'X + XA - XBR^-1B'X + Q||_F (for tests and reports).
double care_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& X);
/// Residual norm ||A'XA - X - A'XB (R + B'XB)^-1 B'XA + Q||_F.
double dare_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& X);

// ------------------------------------------------------------------------------- discretisation

/// Zero-order-hold discretisation x_{k+1} = Ad x_k + Bd u_k over the sample time Ts [s]:
/// expm([A B; 0 0] Ts) = [Ad Bd; 0 I] (one matrix exponential, Pade with scaling and squaring).
/// @throws std::invalid_argument on sizes or Ts <= 0
LinearModel discretize_zoh(const MatrixXd& A, const MatrixXd& B, double Ts);

/// Gains and rate of DiscreteStateFeedback (validated by its constructor).
struct DiscreteStateFeedbackConfig {
  /// K = [Kq Kdq Kxi], dof x 3 dof: tau = tau0 - Kq (q - q0) - Kdq dq - Kxi xi
  /// (the layout place_poles_integral() returns for x = [q; dq] and C = position_selector(dof)).
  MatrixXd K;
  double sample_time_s = 1e-3;  ///< Ts of the loop [s] > 0: xi_{k+1} = xi_k + Ts (q_ref_k - q_k)
  VectorXd q0;                  ///< operating point of the linearisation [rad] (empty: zero)
  VectorXd tau0;                ///< torque at the operating point [N m] (empty: zero)
  /// Optional symmetric limit |tau_i| <= tau_max_i [N m]; while an output is saturated in the direction
  /// the error would push it, its integrator holds (conditional integration against wind-up).
  std::optional<VectorXd> tau_max;
};

/// State feedback with integral action running at the loop rate. update() does not allocate: the gains
/// live in fixed-capacity matrices sized by kMaxJoints.
class DiscreteStateFeedback {
 public:
  /// @throws std::invalid_argument naming the field: K not dof x 3 dof (1 <= dof <= kMaxJoints),
  ///         Ts <= 0, q0 / tau0 / tau_max of the wrong size, tau_max not positive
  explicit DiscreteStateFeedback(const DiscreteStateFeedbackConfig& config);

  int dof() const { return dof_; }
  /// One tick: tau_k from the measured q [rad], dq [rad/s] and the reference q_ref [rad] (each of size
  /// dof), then the integrator advances by Ts (q_ref - q) (forward Euler, so tau_k uses errors up to
  /// k - 1). Returns the (saturated, if configured) torque [N m].
  /// @throws std::invalid_argument on a wrong size (before touching the state)
  JointVector update(const JointVector& q, const JointVector& dq, const JointVector& q_ref);
  /// Integrator state xi [rad s].
  const JointVector& integral() const { return xi_; }
  /// Zeroes the integrator.
  void reset() { xi_.setZero(); }

 private:
  using GainMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxJoints, kMaxJoints>;
  int dof_;
  double ts_;
  GainMatrix kq_, kdq_, kxi_;
  JointVector q0_, tau0_, tau_max_, xi_;
  bool saturate_;
};

}  // namespace teleop::control
