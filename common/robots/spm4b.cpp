#include "robots/spm4b.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace teleop::robots::spm4b {
namespace {

using Vec3 = Eigen::Vector3d;

using detail::LegAzimuths;
using detail::Legs;
using detail::LegFrame;
using detail::Planar;

Planar planar_B(const Parameters& p, double s, double c) {
  return {p.a - p.b * s, p.b * c, -p.b * c, 0.0, -p.b * s, 0.0, p.b * s, 0.0, 0.0, -p.b * c, 0.0, 0.0};
}

Planar planar_C(const Parameters& p, double s, double c, double s2, double c2) {
  return {p.a - p.b * s - p.c * c2, p.b * c - p.c * s2,
          -p.b * c + p.c * s2, p.c * s2, -p.b * s - p.c * c2, -p.c * c2,
          p.b * s + p.c * c2, p.c * c2, p.c * c2, -p.b * c + p.c * s2, p.c * s2, p.c * s2};
}

LegFrame leg_frame(double sb, double cb, double theta) {
  const double st = std::sin(theta), ct = std::cos(theta);
  return {Vec3(cb, sb, 0.0), Vec3(sb * st, -cb * st, ct), Vec3(sb * ct, -cb * ct, -st)};
}

inline int theta_index(int leg) { return leg; }
inline int psi_index(int leg) { return kActive + 2 * leg; }
inline int eta_index(int leg) { return kActive + 2 * leg + 1; }

Vec3 point(const LegFrame& f, const Planar& u) { return u.ux * f.E + u.uz * f.N; }

void point_columns(const LegFrame& f, const Planar& u, int leg, int row, PointJacobian& J) {
  J.block<3, 1>(row, theta_index(leg)) = u.uz * f.Mv;
  J.block<3, 1>(row, psi_index(leg)) = u.ux_p * f.E + u.uz_p * f.N;
  J.block<3, 1>(row, eta_index(leg)) = u.ux_e * f.E + u.uz_e * f.N;
}

Vec3 point_acc_bias(const LegFrame& f, const Planar& u, double dth, double dp, double de) {
  const double ax = u.ux_pp * dp * dp + 2.0 * u.ux_pe * dp * de + u.ux_ee * de * de;
  const double az = u.uz_pp * dp * dp + 2.0 * u.uz_pe * dp * de + u.uz_ee * de * de;
  // dN/dtheta = Mv, dMv/dtheta = -N.
  return ax * f.E + (az - u.uz * dth * dth) * f.N + 2.0 * dth * (u.uz_p * dp + u.uz_e * de) * f.Mv;
}

/// (i, j) pairs of the three distance constraints, seed order.
constexpr std::array<std::array<int, 2>, 3> kPairs{{{0, 1}, {2, 1}, {2, 0}}};

inline Vec3 C_of(const PointStack& P, int i) { return P.segment<3>(9 + 3 * i); }

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

/// A^-1 B column by column: Eigen's vector solve is unrolled for 6 x 6, its matrix solve is the
/// general blocked one (several times slower at this size).
template <int Cols>
Eigen::Matrix<double, kPassive, Cols> solve_columns(const Eigen::PartialPivLU<PassiveJacobian>& lu,
                                                     const Eigen::Matrix<double, kPassive, Cols>& B) {
  Eigen::Matrix<double, kPassive, Cols> X;
  for (int c = 0; c < Cols; ++c) X.col(c) = lu.solve(Passive(B.col(c)));
  return X;
}

void set_frames(const LegAzimuths& az, const Active& theta, Legs& l) {
  for (int i = 0; i < 3; ++i) l.frame[i] = leg_frame(az.sin[i], az.cos[i], theta(i));
}

/// sin and cos of each leg's psi and psi + eta.
struct PlanarTrig {
  std::array<double, 3> sp, cp, spe, cpe;
};

PlanarTrig planar_trig(const Passive& x) {
  PlanarTrig t;
  for (int i = 0; i < 3; ++i) {
    t.sp[i] = std::sin(x(2 * i));
    t.cp[i] = std::cos(x(2 * i));
    t.spe[i] = std::sin(x(2 * i) + x(2 * i + 1));
    t.cpe[i] = std::cos(x(2 * i) + x(2 * i + 1));
  }
  return t;
}

/// (s, c) of a turned to those of a + d; |d| is a Newton step (~1e-6 rad), where the Taylor
/// series to d^8 is exact in double precision.
void turn(double& s, double& c, double d) {
  double sd, cd;
  if (std::abs(d) > 1e-2) {
    sd = std::sin(d);
    cd = std::cos(d);
  } else {
    const double d2 = d * d;
    sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
    cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)));
  }
  const double s0 = s;
  s = s0 * cd + c * sd;
  c = c * cd - s0 * sd;
}

void turn(PlanarTrig& t, const Passive& d) {
  for (int i = 0; i < 3; ++i) {
    turn(t.sp[i], t.cp[i], d(2 * i));
    turn(t.spe[i], t.cpe[i], d(2 * i) + d(2 * i + 1));
  }
}

/// The planar points of every leg (the frames are left alone).
void set_planar(const Parameters& p, const PlanarTrig& t, Legs& l) {
  for (int i = 0; i < 3; ++i) {
    l.B[i] = planar_B(p, t.sp[i], t.cp[i]);
    l.C[i] = planar_C(p, t.sp[i], t.cp[i], t.spe[i], t.cpe[i]);
  }
}

void set_planar(const Parameters& p, const Passive& x, Legs& l) { set_planar(p, planar_trig(x), l); }

Legs legs_at(const Parameters& p, const Angles& q) {
  Legs l;
  set_frames(detail::leg_azimuths(p), active_part(q), l);
  set_planar(p, passive_part(q), l);
  return l;
}

PointStack point_stack(const Legs& l) {
  PointStack P;
  for (int i = 0; i < 3; ++i) {
    P.segment<3>(3 * i) = point(l.frame[i], l.B[i]);
    P.segment<3>(9 + 3 * i) = point(l.frame[i], l.C[i]);
  }
  return P;
}

PointJacobian point_jacobian(const Legs& l) {
  PointJacobian J = PointJacobian::Zero();
  for (int i = 0; i < 3; ++i) {
    point_columns(l.frame[i], l.B[i], i, 3 * i, J);
    point_columns(l.frame[i], l.C[i], i, 9 + 3 * i, J);
  }
  return J;
}

PointStack point_bias(const Legs& l, const Angles& dq) {
  PointStack b;
  for (int i = 0; i < 3; ++i) {
    const double dth = dq(theta_index(i)), dp = dq(psi_index(i)), de = dq(eta_index(i));
    b.segment<3>(3 * i) = point_acc_bias(l.frame[i], l.B[i], dth, dp, de);
    b.segment<3>(9 + 3 * i) = point_acc_bias(l.frame[i], l.C[i], dth, dp, de);
  }
  return b;
}

Constraints constraints(const Parameters& p, const PointStack& P) {
  Constraints F;
  for (int k = 0; k < 3; ++k) {
    F(k) = (C_of(P, kPairs[k][0]) - C_of(P, kPairs[k][1])).squaredNorm() - p.h * p.h;
    F(3 + k) = C_of(P, k).squaredNorm() - p.r * p.r;
  }
  return F;
}

ConstraintJacobian constraint_jacobian(const PointStack& P, const PointJacobian& J) {
  ConstraintJacobian JF;
  for (int k = 0; k < 3; ++k) {
    const int i = kPairs[k][0], j = kPairs[k][1];
    JF.row(k) = 2.0 * (C_of(P, i) - C_of(P, j)).transpose() *
                (J.block<3, kAngles>(9 + 3 * i, 0) - J.block<3, kAngles>(9 + 3 * j, 0));
    JF.row(3 + k) = 2.0 * C_of(P, k).transpose() * J.block<3, kAngles>(9 + 3 * k, 0);
  }
  return JF;
}

/// F = |d|^2 - const with d linear in the points: d2F/dt2 = 2 |dd/dt|^2 + 2 d . (J_d ddq + bias_d),
/// from the points P, their velocities V = J_P dq and their acceleration bias W.
Constraints constraint_bias(const PointStack& P, const PointStack& V, const PointStack& W) {
  Constraints g;
  for (int k = 0; k < 3; ++k) {
    const int i = kPairs[k][0], j = kPairs[k][1];
    const Vec3 d = C_of(P, i) - C_of(P, j), v = C_of(V, i) - C_of(V, j), w = C_of(W, i) - C_of(W, j);
    g(k) = 2.0 * (v.squaredNorm() + d.dot(w));
    g(3 + k) = 2.0 * (C_of(V, k).squaredNorm() + C_of(P, k).dot(C_of(W, k)));
  }
  return g;
}

}  // namespace

Angles join(const Active& theta, const Passive& x) {
  Angles q;
  q << theta, x;
  return q;
}

PointStack point_stack(const Parameters& p, const Angles& q) { return point_stack(legs_at(p, q)); }

Points positions(const Parameters& p, const Angles& q) {
  const PointStack P = point_stack(p, q);
  Points out;
  for (int i = 0; i < 3; ++i) {
    out.B[i] = P.segment<3>(3 * i);
    out.C[i] = P.segment<3>(9 + 3 * i);
  }
  return out;
}

PointJacobian point_jacobian(const Parameters& p, const Angles& q) { return point_jacobian(legs_at(p, q)); }

PointStack point_bias(const Parameters& p, const Angles& q, const Angles& dq) {
  return point_bias(legs_at(p, q), dq);
}

Constraints constraints(const Parameters& p, const Angles& q) { return constraints(p, point_stack(p, q)); }

ConstraintJacobian constraint_jacobian(const Parameters& p, const Angles& q) {
  const Legs l = legs_at(p, q);
  return constraint_jacobian(point_stack(l), point_jacobian(l));
}

PassiveJacobian passive_jacobian(const Parameters& p, const Angles& q) {
  return constraint_jacobian(p, q).rightCols<kPassive>();
}

ActiveJacobian active_jacobian(const Parameters& p, const Angles& q) {
  return constraint_jacobian(p, q).leftCols<kActive>();
}

Constraints constraint_bias(const Parameters& p, const Angles& q, const Angles& dq) {
  const Legs l = legs_at(p, q);
  return constraint_bias(point_stack(l), point_jacobian(l) * dq, point_bias(l, dq));
}

namespace detail {

LegAzimuths leg_azimuths(const Parameters& p) {
  LegAzimuths az;
  for (int i = 0; i < 3; ++i) {
    az.sin[i] = std::sin(p.beta[i]);
    az.cos[i] = std::cos(p.beta[i]);
  }
  return az;
}

PassiveSolution solve_passive(const Parameters& p, const LegAzimuths& az, const Active& theta, const Passive& guess,
                              Legs& l) {
  PassiveSolution s;
  s.x = guess;
  set_frames(az, theta, l);  // theta is fixed: the frames' trigonometry once, not per iteration
  PlanarTrig trig = planar_trig(s.x);  // later iterates: turned by the Newton step, no sin/cos
  for (;;) {
    // One evaluation of the planar points per iteration: F for the residual and the step, A for the step.
    set_planar(p, trig, l);
    const PointStack P = point_stack(l);
    const Constraints F = constraints(p, P);
    s.residual = F.cwiseAbs().maxCoeff();
    if (!std::isfinite(s.residual)) return s;
    if (s.residual <= p.newton_tolerance) {
      s.converged = true;
      return s;
    }
    if (s.iterations >= p.newton_max_iterations) return s;
    const Eigen::PartialPivLU<PassiveJacobian> lu(constraint_jacobian(P, point_jacobian(l)).rightCols<kPassive>());
    const Passive dx = lu.solve(F);
    // A step this large means A is (near) singular here or the guess is far: refusing it keeps
    // the solver on the branch of the guess instead of landing on another assembly mode.
    if (!dx.allFinite() || dx.cwiseAbs().maxCoeff() > p.newton_max_step) return s;
    s.x -= dx;
    turn(trig, -dx);
    ++s.iterations;
  }
}

}  // namespace detail

PassiveSolution solve_passive(const Parameters& p, const Active& theta, const Passive& guess) {
  Legs l;
  return detail::solve_passive(p, detail::leg_azimuths(p), theta, guess, l);
}

Passive reference_passive(const Parameters& p) {
  // Leg 1 at theta = 0 lies in the xz plane; C1 = (h/sqrt3, 0, +sqrt(r^2 - h^2/3)) puts the three
  // C_i (turned by beta_i) on the sphere and at mutual distance h. Two-link IK from A1 = (a, 0):
  // direction of B - A is psi + pi/2, direction of C - B is psi + eta + pi.
  const double rho = p.h / std::sqrt(3.0);
  const double z = std::sqrt(p.r * p.r - rho * rho);
  const double dx = rho - p.a, dz = z;
  const double L = std::hypot(dx, dz);
  const double phi_d = std::atan2(dz, dx);
  const double alpha = std::acos((p.b * p.b + L * L - p.c * p.c) / (2.0 * p.b * L));
  // Elbow: phi_d - alpha turns A->B clockwise from A->C, which (phi_d ~ 150 deg) puts B above
  // the line A C, i.e. the knee up, away from the sphere.
  const double phi_b = phi_d - alpha;
  const double bx = p.b * std::cos(phi_b), bz = p.b * std::sin(phi_b);
  const double phi_c = std::atan2(dz - bz, dx - bx);
  const double psi = wrap(phi_b - 0.5 * std::numbers::pi);
  const double eta = wrap(phi_c - std::numbers::pi - psi);
  Passive x;
  x << psi, eta, psi, eta, psi, eta;
  return x;
}

Sensitivity sensitivity(const Parameters& p, const Angles& q) {
  const ConstraintJacobian JF = constraint_jacobian(p, q);
  const Eigen::PartialPivLU<PassiveJacobian> lu(JF.rightCols<kPassive>());
  return -solve_columns<kActive>(lu, JF.leftCols<kActive>());
}

namespace {
/// J_P S with S = [I; G]. (lazyProduct: at 18 x 6 x 3 Eigen would otherwise take its GEMM path.)
Eigen::Matrix<double, 18, 3> reduced_point_jacobian(const PointJacobian& J, const Sensitivity& G) {
  return J.leftCols<kActive>() + J.rightCols<kPassive>().lazyProduct(G);
}
}  // namespace

ReducedDynamics::ReducedDynamics(const Parameters& p, const Angles& q) : ReducedDynamics(legs_at(p, q)) {}

ReducedDynamics::ReducedDynamics(const detail::Legs& legs)
    : legs_(legs), P_(point_stack(legs_)), J_(point_jacobian(legs_)) {
  const ConstraintJacobian JF = constraint_jacobian(P_, J_);
  A_ = JF.rightCols<kPassive>();
  lu_.compute(A_);
  G_ = -solve_columns<kActive>(lu_, JF.leftCols<kActive>());
  JS_ = reduced_point_jacobian(J_, G_);
  M_ = JS_.transpose().lazyProduct(JS_);
}

Active ReducedDynamics::velocity_product(const Active& dtheta) const {
  const Angles dq = join(dtheta, G_ * dtheta);
  const PointStack W = point_bias(legs_, dq);
  // ddx = G ddtheta - A^-1 gamma: the second part is what ddtheta does not explain.
  const Passive s = -lu_.solve(constraint_bias(P_, J_ * dq, W));
  const PointStack acc_bias = J_.rightCols<kPassive>() * s + W;
  return JS_.transpose() * acc_bias;
}

Active ReducedDynamics::acceleration(const Active& dtheta, const Active& tau) const {
  return Eigen::LLT<ReducedMatrix>(M_).solve(tau - velocity_product(dtheta));
}

double ReducedDynamics::inverse_condition_bound() const {
  return 1.0 / (A_.norm() * solve_columns<kPassive>(lu_, PassiveJacobian::Identity()).norm());
}

ReducedMatrix reduced_mass_matrix(const Parameters& p, const Angles& q) { return ReducedDynamics(p, q).mass_matrix(); }

Active velocity_product(const Parameters& p, const Angles& q, const Active& dtheta) {
  return ReducedDynamics(p, q).velocity_product(dtheta);
}

Active forward_dynamics(const Parameters& p, const Angles& q, const Active& dtheta, const Active& tau) {
  return ReducedDynamics(p, q).acceleration(dtheta, tau);
}

double kinetic_energy(const Parameters& p, const Angles& q, const Angles& dq) {
  return 0.5 * (point_jacobian(p, q) * dq).squaredNorm();
}

namespace {
double singular_value_ratio(const PassiveJacobian& A) {
  const Eigen::JacobiSVD<PassiveJacobian> svd(A);
  const auto& sv = svd.singularValues();
  return sv(kPassive - 1) / sv(0);
}
}  // namespace

double inverse_condition(const Parameters& p, const Angles& q) { return singular_value_ratio(passive_jacobian(p, q)); }

// ---------------------------------------------------------------------------------------------

Spm4bSimulator::Spm4bSimulator(const Parameters& p, const Active& theta, const Active& dtheta,
                               const Passive& guess)
    : p_(p), azimuths_(detail::leg_azimuths(p)), theta_(theta), dtheta_(dtheta) {
  Legs l;
  const PassiveSolution s = detail::solve_passive(p_, azimuths_, theta_, guess, l);
  if (!s.converged) throw std::invalid_argument("Spm4bSimulator: start posture does not assemble");
  x_ = s.x;
  residual_ = s.residual;
  posture_.emplace(l);
  det_sign_ = measure_posture();
  if (inverse_condition() < p_.singularity_threshold)
    throw std::invalid_argument("Spm4bSimulator: start posture is Type-II singular");
}

double Spm4bSimulator::measure_posture() {
  inv_cond_bound_ = posture_->inverse_condition_bound();
  inv_cond_ = kNotComputed;
  return posture_->passive_lu().determinant() > 0.0 ? 1.0 : -1.0;
}

bool Spm4bSimulator::bound_near_threshold() const {
  // bound <= sigma_min / sigma_max: where the bound clears the threshold (with a margin far above
  // the round-off of either figure) the exact ratio does too, and the SVD is not needed.
  constexpr double kRoundOffMargin = 1.001;
  return inv_cond_bound_ < kRoundOffMargin * p_.singularity_threshold;
}

bool Spm4bSimulator::is_singular() const {
  return bound_near_threshold() && inverse_condition() < p_.singularity_threshold;
}

double Spm4bSimulator::singularity_measure() const {
  return bound_near_threshold() ? inverse_condition() : inv_cond_bound_;
}

double Spm4bSimulator::inverse_condition() const {
  if (inv_cond_ == kNotComputed) inv_cond_ = singular_value_ratio(posture_->passive_jacobian());
  return inv_cond_;
}

Spm4bSimulator::Spm4bSimulator(const Parameters& p, const Active& dtheta)
    : Spm4bSimulator(p, Active::Zero(), dtheta, reference_passive(p)) {}

Angles Spm4bSimulator::dq() const { return join(dtheta_, posture_->sensitivity() * dtheta_); }

double Spm4bSimulator::kinetic_energy() const { return spm4b::kinetic_energy(p_, q(), dq()); }

bool Spm4bSimulator::derivative(const Active& theta, const Active& dtheta, const Active& tau, const Passive& x_guess,
                                Active& dd) const {
  Legs l;
  if (!detail::solve_passive(p_, azimuths_, theta, x_guess, l).converged) return false;
  // The legs of the converged iterate are those of the solution: not evaluated again.
  dd = ReducedDynamics(l).acceleration(dtheta, tau);
  return dd.allFinite();
}

StepStatus Spm4bSimulator::step(const Active& tau, double dt) {
  if (status_ != StepStatus::kOk) return status_;
  if (!(dt > 0.0) || !tau.allFinite()) return StepStatus::kInvalidInput;

  // Stage guesses: the current x moved along dx = G dtheta (first-order predictor), so Newton
  // starts within O(dt^2) of the branch it continues.
  const Sensitivity& G = posture_->sensitivity();
  auto guess_at = [&](const Active& th) -> Passive { return x_ + G * (th - theta_); };

  Active k1v, k2v, k3v, k4v;  // ddtheta at the stages
  const Active k1x = dtheta_;
  // Stage 1 is at the current posture, whose terms the last projection left in posture_.
  k1v = posture_->acceleration(k1x, tau);
  bool ok = k1v.allFinite();
  const Active th2 = theta_ + 0.5 * dt * k1x, k2x = dtheta_ + 0.5 * dt * k1v;
  if (ok) ok = derivative(th2, k2x, tau, guess_at(th2), k2v);
  const Active th3 = theta_ + 0.5 * dt * k2x, k3x = dtheta_ + 0.5 * dt * k2v;
  if (ok) ok = derivative(th3, k3x, tau, guess_at(th3), k3v);
  const Active th4 = theta_ + dt * k3x, k4x = dtheta_ + dt * k3v;
  if (ok) ok = derivative(th4, k4x, tau, guess_at(th4), k4v);
  if (!ok) return status_ = StepStatus::kLossOfAssembly;

  const Active theta_new = theta_ + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
  const Active dtheta_new = dtheta_ + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  // Position-level projection: x re-solved from the previous solution at the new theta.
  Legs l;
  const PassiveSolution s = detail::solve_passive(p_, azimuths_, theta_new, guess_at(theta_new), l);
  if (!s.converged) return status_ = StepStatus::kLossOfAssembly;

  theta_ = theta_new;
  dtheta_ = dtheta_new;
  x_ = s.x;
  residual_ = s.residual;
  time_ += dt;
  posture_.emplace(l);  // G (next step's predictor), A and its LU, and the next step's stage 1
  const double sign = measure_posture();
  // A sign change of det A means a step jumped over the singularity between two samples.
  if (is_singular() || sign != det_sign_) status_ = StepStatus::kTypeIISingularity;
  return status_;
}

}  // namespace teleop::robots::spm4b
