#include "robots/spm4b.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace teleop::robots::spm4b {
namespace {

using Vec3 = Eigen::Vector3d;

/// Planar point of a leg, u = (u_x along E, u_z along N), and its partial derivatives in (psi, eta).
struct Planar {
  double ux, uz;
  double ux_p, ux_e, uz_p, uz_e;                 // first derivatives
  double ux_pp, ux_pe, ux_ee, uz_pp, uz_pe, uz_ee;  // second derivatives
};

Planar planar_B(const Parameters& p, double psi) {
  const double s = std::sin(psi), c = std::cos(psi);
  return {p.a - p.b * s, p.b * c, -p.b * c, 0.0, -p.b * s, 0.0, p.b * s, 0.0, 0.0, -p.b * c, 0.0, 0.0};
}

Planar planar_C(const Parameters& p, double psi, double eta) {
  const double s = std::sin(psi), c = std::cos(psi);
  const double s2 = std::sin(psi + eta), c2 = std::cos(psi + eta);
  return {p.a - p.b * s - p.c * c2, p.b * c - p.c * s2,
          -p.b * c + p.c * s2, p.c * s2, -p.b * s - p.c * c2, -p.c * c2,
          p.b * s + p.c * c2, p.c * c2, p.c * c2, -p.b * c + p.c * s2, p.c * s2, p.c * s2};
}

/// Leg frame in world coordinates: E = Rz(beta) e_x (motor axis), N = Rz(beta) (0, -s, c)
/// (leg-plane normal to E), Mv = dN/dtheta = Rz(beta) (0, -c, -s).
struct LegFrame {
  Vec3 E, N, Mv;
};

LegFrame leg_frame(double beta, double theta) {
  const double sb = std::sin(beta), cb = std::cos(beta);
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

}  // namespace

Angles join(const Active& theta, const Passive& x) {
  Angles q;
  q << theta, x;
  return q;
}

PointStack point_stack(const Parameters& p, const Angles& q) {
  PointStack P;
  for (int i = 0; i < 3; ++i) {
    const LegFrame f = leg_frame(p.beta[i], q(theta_index(i)));
    P.segment<3>(3 * i) = point(f, planar_B(p, q(psi_index(i))));
    P.segment<3>(9 + 3 * i) = point(f, planar_C(p, q(psi_index(i)), q(eta_index(i))));
  }
  return P;
}

Points positions(const Parameters& p, const Angles& q) {
  const PointStack P = point_stack(p, q);
  Points out;
  for (int i = 0; i < 3; ++i) {
    out.B[i] = P.segment<3>(3 * i);
    out.C[i] = P.segment<3>(9 + 3 * i);
  }
  return out;
}

PointJacobian point_jacobian(const Parameters& p, const Angles& q) {
  PointJacobian J = PointJacobian::Zero();
  for (int i = 0; i < 3; ++i) {
    const LegFrame f = leg_frame(p.beta[i], q(theta_index(i)));
    point_columns(f, planar_B(p, q(psi_index(i))), i, 3 * i, J);
    point_columns(f, planar_C(p, q(psi_index(i)), q(eta_index(i))), i, 9 + 3 * i, J);
  }
  return J;
}

PointStack point_bias(const Parameters& p, const Angles& q, const Angles& dq) {
  PointStack b;
  for (int i = 0; i < 3; ++i) {
    const LegFrame f = leg_frame(p.beta[i], q(theta_index(i)));
    const double dth = dq(theta_index(i)), dp = dq(psi_index(i)), de = dq(eta_index(i));
    b.segment<3>(3 * i) = point_acc_bias(f, planar_B(p, q(psi_index(i))), dth, dp, de);
    b.segment<3>(9 + 3 * i) = point_acc_bias(f, planar_C(p, q(psi_index(i)), q(eta_index(i))), dth, dp, de);
  }
  return b;
}

Constraints constraints(const Parameters& p, const Angles& q) {
  const PointStack P = point_stack(p, q);
  Constraints F;
  for (int k = 0; k < 3; ++k) {
    F(k) = (C_of(P, kPairs[k][0]) - C_of(P, kPairs[k][1])).squaredNorm() - p.h * p.h;
    F(3 + k) = C_of(P, k).squaredNorm() - p.r * p.r;
  }
  return F;
}

ConstraintJacobian constraint_jacobian(const Parameters& p, const Angles& q) {
  const PointStack P = point_stack(p, q);
  const PointJacobian J = point_jacobian(p, q);
  ConstraintJacobian JF;
  for (int k = 0; k < 3; ++k) {
    const int i = kPairs[k][0], j = kPairs[k][1];
    JF.row(k) = 2.0 * (C_of(P, i) - C_of(P, j)).transpose() *
                (J.block<3, kAngles>(9 + 3 * i, 0) - J.block<3, kAngles>(9 + 3 * j, 0));
    JF.row(3 + k) = 2.0 * C_of(P, k).transpose() * J.block<3, kAngles>(9 + 3 * k, 0);
  }
  return JF;
}

PassiveJacobian passive_jacobian(const Parameters& p, const Angles& q) {
  return constraint_jacobian(p, q).rightCols<kPassive>();
}

ActiveJacobian active_jacobian(const Parameters& p, const Angles& q) {
  return constraint_jacobian(p, q).leftCols<kActive>();
}

Constraints constraint_bias(const Parameters& p, const Angles& q, const Angles& dq) {
  // F = |d|^2 - const with d linear in the points: d2F/dt2 = 2 |dd/dt|^2 + 2 d . (J_d ddq + bias_d).
  const PointStack P = point_stack(p, q);
  const PointStack V = point_jacobian(p, q) * dq;
  const PointStack W = point_bias(p, q, dq);
  Constraints g;
  for (int k = 0; k < 3; ++k) {
    const int i = kPairs[k][0], j = kPairs[k][1];
    const Vec3 d = C_of(P, i) - C_of(P, j), v = C_of(V, i) - C_of(V, j), w = C_of(W, i) - C_of(W, j);
    g(k) = 2.0 * (v.squaredNorm() + d.dot(w));
    g(3 + k) = 2.0 * (C_of(V, k).squaredNorm() + C_of(P, k).dot(C_of(W, k)));
  }
  return g;
}

PassiveSolution solve_passive(const Parameters& p, const Active& theta, const Passive& guess) {
  PassiveSolution s;
  s.x = guess;
  for (;;) {
    const Angles q = join(theta, s.x);
    s.residual = constraints(p, q).cwiseAbs().maxCoeff();
    if (!std::isfinite(s.residual)) return s;
    if (s.residual <= p.newton_tolerance) {
      s.converged = true;
      return s;
    }
    if (s.iterations >= p.newton_max_iterations) return s;
    const Eigen::PartialPivLU<PassiveJacobian> lu(passive_jacobian(p, q));
    const Passive dx = lu.solve(constraints(p, q));
    // A step this large means A is (near) singular here or the guess is far: refusing it keeps
    // the solver on the branch of the guess instead of landing on another assembly mode.
    if (!dx.allFinite() || dx.cwiseAbs().maxCoeff() > p.newton_max_step) return s;
    s.x -= dx;
    ++s.iterations;
  }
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
  return -lu.solve(JF.leftCols<kActive>());
}

namespace {
/// J_P S with S = [I; G].
Eigen::Matrix<double, 18, 3> reduced_point_jacobian(const PointJacobian& J, const Sensitivity& G) {
  return J.leftCols<kActive>() + J.rightCols<kPassive>() * G;
}
}  // namespace

ReducedMatrix reduced_mass_matrix(const Parameters& p, const Angles& q) {
  const Eigen::Matrix<double, 18, 3> JS = reduced_point_jacobian(point_jacobian(p, q), sensitivity(p, q));
  return JS.transpose() * JS;
}

namespace {
/// M and n together (shares the Jacobians).
void reduced_model(const Parameters& p, const Angles& q, const Active& dtheta, ReducedMatrix& M, Active& n) {
  const ConstraintJacobian JF = constraint_jacobian(p, q);
  const Eigen::PartialPivLU<PassiveJacobian> lu(JF.rightCols<kPassive>());
  const Sensitivity G = -lu.solve(JF.leftCols<kActive>());
  const PointJacobian J = point_jacobian(p, q);
  const Eigen::Matrix<double, 18, 3> JS = reduced_point_jacobian(J, G);
  const Angles dq = join(dtheta, G * dtheta);
  // ddx = G ddtheta - A^-1 gamma: the second part is what ddtheta does not explain.
  const Passive s = -lu.solve(constraint_bias(p, q, dq));
  const PointStack acc_bias = J.rightCols<kPassive>() * s + point_bias(p, q, dq);
  M = JS.transpose() * JS;
  n = JS.transpose() * acc_bias;
}
}  // namespace

Active velocity_product(const Parameters& p, const Angles& q, const Active& dtheta) {
  ReducedMatrix M;
  Active n;
  reduced_model(p, q, dtheta, M, n);
  return n;
}

Active forward_dynamics(const Parameters& p, const Angles& q, const Active& dtheta, const Active& tau) {
  ReducedMatrix M;
  Active n;
  reduced_model(p, q, dtheta, M, n);
  return Eigen::LLT<ReducedMatrix>(M).solve(tau - n);
}

double kinetic_energy(const Parameters& p, const Angles& q, const Angles& dq) {
  return 0.5 * (point_jacobian(p, q) * dq).squaredNorm();
}

double inverse_condition(const Parameters& p, const Angles& q) {
  const Eigen::JacobiSVD<PassiveJacobian> svd(passive_jacobian(p, q));
  const auto& sv = svd.singularValues();
  return sv(kPassive - 1) / sv(0);
}

// ---------------------------------------------------------------------------------------------

Spm4bSimulator::Spm4bSimulator(const Parameters& p, const Active& theta, const Active& dtheta,
                               const Passive& guess)
    : p_(p), theta_(theta), dtheta_(dtheta) {
  const PassiveSolution s = solve_passive(p_, theta_, guess);
  if (!s.converged) throw std::invalid_argument("Spm4bSimulator: start posture does not assemble");
  x_ = s.x;
  residual_ = s.residual;
  const Angles q = join(theta_, x_);
  inv_cond_ = spm4b::inverse_condition(p_, q);
  if (inv_cond_ < p_.singularity_threshold)
    throw std::invalid_argument("Spm4bSimulator: start posture is Type-II singular");
  det_sign_ = passive_jacobian(p_, q).determinant() > 0.0 ? 1.0 : -1.0;
}

Spm4bSimulator::Spm4bSimulator(const Parameters& p, const Active& dtheta)
    : Spm4bSimulator(p, Active::Zero(), dtheta, reference_passive(p)) {}

Angles Spm4bSimulator::dq() const {
  const Angles q = join(theta_, x_);
  return join(dtheta_, sensitivity(p_, q) * dtheta_);
}

double Spm4bSimulator::kinetic_energy() const { return spm4b::kinetic_energy(p_, q(), dq()); }

bool Spm4bSimulator::derivative(const Active& theta, const Active& dtheta, const Active& tau,
                                Passive& x_guess, Active& dd) const {
  const PassiveSolution s = solve_passive(p_, theta, x_guess);
  if (!s.converged) return false;
  x_guess = s.x;
  dd = forward_dynamics(p_, join(theta, s.x), dtheta, tau);
  return dd.allFinite();
}

StepStatus Spm4bSimulator::step(const Active& tau, double dt) {
  if (status_ != StepStatus::kOk) return status_;
  if (!(dt > 0.0) || !tau.allFinite()) return StepStatus::kInvalidInput;

  // Stage guesses: the current x moved along dx = G dtheta (first-order predictor), so Newton
  // starts within O(dt^2) of the branch it continues.
  const Sensitivity G = sensitivity(p_, join(theta_, x_));
  auto guess_at = [&](const Active& th) -> Passive { return x_ + G * (th - theta_); };

  Active k1v, k2v, k3v, k4v;  // ddtheta at the stages
  const Active k1x = dtheta_;
  Passive g = x_;
  bool ok = derivative(theta_, k1x, tau, g, k1v);
  const Active th2 = theta_ + 0.5 * dt * k1x, k2x = dtheta_ + 0.5 * dt * k1v;
  if (ok) ok = derivative(th2, k2x, tau, g = guess_at(th2), k2v);
  const Active th3 = theta_ + 0.5 * dt * k2x, k3x = dtheta_ + 0.5 * dt * k2v;
  if (ok) ok = derivative(th3, k3x, tau, g = guess_at(th3), k3v);
  const Active th4 = theta_ + dt * k3x, k4x = dtheta_ + dt * k3v;
  if (ok) ok = derivative(th4, k4x, tau, g = guess_at(th4), k4v);
  if (!ok) return status_ = StepStatus::kLossOfAssembly;

  const Active theta_new = theta_ + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
  const Active dtheta_new = dtheta_ + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  // Position-level projection: x re-solved from the previous solution at the new theta.
  const PassiveSolution s = solve_passive(p_, theta_new, guess_at(theta_new));
  if (!s.converged) return status_ = StepStatus::kLossOfAssembly;

  theta_ = theta_new;
  dtheta_ = dtheta_new;
  x_ = s.x;
  residual_ = s.residual;
  time_ += dt;
  const Angles q = join(theta_, x_);
  inv_cond_ = spm4b::inverse_condition(p_, q);
  const double sign = passive_jacobian(p_, q).determinant() > 0.0 ? 1.0 : -1.0;
  // A sign change of det A means a step jumped over the singularity between two samples.
  if (inv_cond_ < p_.singularity_threshold || sign != det_sign_) status_ = StepStatus::kTypeIISingularity;
  return status_;
}

}  // namespace teleop::robots::spm4b
