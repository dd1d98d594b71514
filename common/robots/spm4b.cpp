#include "robots/spm4b.hpp"

#include "robots/spm4b_legs.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace teleop::robots::spm4b {
namespace {

using Vec3 = Eigen::Vector3d;

using detail::LegAzimuths;
using detail::Legs;
using detail::LegFrame;
using detail::Planar;
using detail::Trig;
using detail::bias_in_frame;
using detail::in_world;
using detail::kDistancePairs;
using detail::point_in_world;

Planar planar_B(const Parameters& p, double s, double c) {
  return {p.a - p.b * s, p.b * c, -p.b * c, 0.0, -p.b * s, 0.0, p.b * s, 0.0, 0.0, -p.b * c, 0.0, 0.0};
}

Planar planar_C(const Parameters& p, double s, double c, double s2, double c2) {
  return {p.a - p.b * s - p.c * c2, p.b * c - p.c * s2,
          -p.b * c + p.c * s2, p.c * s2, -p.b * s - p.c * c2, -p.c * c2,
          p.b * s + p.c * c2, p.c * c2, p.c * c2, -p.b * c + p.c * s2, p.c * s2, p.c * s2};
}

LegFrame leg_frame(double sb, double cb, double st, double ct) {
  return {Vec3(cb, sb, 0.0), Vec3(sb * st, -cb * st, ct), Vec3(sb * ct, -cb * ct, -st)};
}

inline int theta_index(int leg) { return leg; }
inline int psi_index(int leg) { return kActive + 2 * leg; }
inline int eta_index(int leg) { return kActive + 2 * leg + 1; }

void point_columns(const LegFrame& f, const Planar& u, int leg, int row, PointJacobian& J) {
  J.block<3, 1>(row, theta_index(leg)) = u.uz * f.Mv;
  J.block<3, 1>(row, psi_index(leg)) = u.ux_p * f.E + u.uz_p * f.N;
  J.block<3, 1>(row, eta_index(leg)) = u.ux_e * f.E + u.uz_e * f.N;
}

Vec3 point_acc_bias(const LegFrame& f, const Planar& u, double dth, double dp, double de) {
  return in_world(f, bias_in_frame(u, dth, dp, de));
}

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

/// The frames from l.trig's theta part.
void set_frames(const LegAzimuths& az, Legs& l) {
  for (int i = 0; i < 3; ++i) l.frame[i] = leg_frame(az.sin[i], az.cos[i], l.trig.st[i], l.trig.ct[i]);
}


/// (s, c) of a turned to those of a + d; |d| is a Newton step or a stage's move (<~1e-3 rad),
/// where the Taylor series to d^8 is exact in double precision (next terms < 1e-22 |d|).
inline void turn(double& s, double& c, double d) {
  double sd, cd;
  if (std::abs(d) > 1e-2) {
    sd = std::sin(d);
    cd = std::cos(d);
  } else {
    // Reciprocals, not divisions: the series' coefficients 1/(k (k+1)).
    const double d2 = d * d;
    sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0))));
    cd = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0))));
  }
  const double s0 = s;
  s = s0 * cd + c * sd;
  c = c * cd - s0 * sd;
}

void turn(Trig& t, const Passive& d) {
  for (int i = 0; i < 3; ++i) {
    turn(t.sp[i], t.cp[i], d(2 * i));
    turn(t.spe[i], t.cpe[i], d(2 * i) + d(2 * i + 1));
  }
}

/// Every leg's planar C point and C_world from l.trig and the frames: what the constraints need.
void set_planar_C(const Parameters& p, Legs& l) {
  const Trig& t = l.trig;
  for (int i = 0; i < 3; ++i) {
    l.C[i] = planar_C(p, t.sp[i], t.cp[i], t.spe[i], t.cpe[i]);
    l.C_world[i] = point_in_world(l.frame[i], l.C[i]);
  }
}

/// Every leg's planar B point (the dynamics' other masses; the constraints do not involve B).
void set_planar_B(const Parameters& p, Legs& l) {
  for (int i = 0; i < 3; ++i) l.B[i] = planar_B(p, l.trig.sp[i], l.trig.cp[i]);
}

PointStack point_stack(const Legs& l) {
  PointStack P;
  for (int i = 0; i < 3; ++i) {
    P.segment<3>(3 * i) = point_in_world(l.frame[i], l.B[i]);
    P.segment<3>(9 + 3 * i) = l.C_world[i];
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

/// F from the legs' C_world (the sphere rows from the planar C: |C|^2 = ux^2 + uz^2 in an orthonormal frame).
Constraints constraints(const Parameters& p, const Legs& l) {
  Constraints F;
  for (int k = 0; k < 3; ++k) {
    F(k) = (l.C_world[kDistancePairs[k][0]] - l.C_world[kDistancePairs[k][1]]).squaredNorm() - p.h * p.h;
    F(3 + k) = l.C[k].ux * l.C[k].ux + l.C[k].uz * l.C[k].uz - p.r * p.r;
  }
  return F;
}

ConstraintJacobian constraint_jacobian(const PointStack& P, const PointJacobian& J) {
  ConstraintJacobian JF;
  for (int k = 0; k < 3; ++k) {
    const int i = kDistancePairs[k][0], j = kDistancePairs[k][1];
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
    const int i = kDistancePairs[k][0], j = kDistancePairs[k][1];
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

PointStack point_stack(const Parameters& p, const Angles& q) { return point_stack(detail::legs_at(p, q)); }

Points positions(const Parameters& p, const Angles& q) {
  const PointStack P = point_stack(p, q);
  Points out;
  for (int i = 0; i < 3; ++i) {
    out.B[i] = P.segment<3>(3 * i);
    out.C[i] = P.segment<3>(9 + 3 * i);
  }
  return out;
}

PointJacobian point_jacobian(const Parameters& p, const Angles& q) { return point_jacobian(detail::legs_at(p, q)); }

PointStack point_bias(const Parameters& p, const Angles& q, const Angles& dq) {
  return point_bias(detail::legs_at(p, q), dq);
}

Constraints constraints(const Parameters& p, const Angles& q) { return constraints(p, detail::legs_at(p, q)); }

ConstraintJacobian constraint_jacobian(const Parameters& p, const Angles& q) {
  const Legs l = detail::legs_at(p, q);
  return constraint_jacobian(point_stack(l), point_jacobian(l));
}

PassiveJacobian passive_jacobian(const Parameters& p, const Angles& q) {
  return constraint_jacobian(p, q).rightCols<kPassive>();
}

ActiveJacobian active_jacobian(const Parameters& p, const Angles& q) {
  return constraint_jacobian(p, q).leftCols<kActive>();
}

Constraints constraint_bias(const Parameters& p, const Angles& q, const Angles& dq) {
  const Legs l = detail::legs_at(p, q);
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
  return solve_passive(p, az, guess, trig_at(theta, guess), l);
}

PassiveSolution solve_passive(const Parameters& p, const LegAzimuths& az, const Passive& guess, const Trig& guess_trig,
                              Legs& l, const LegElimination* chord) {
  PassiveSolution s;
  // Chord steps (A factored at a nearby posture) while each divides the residual by >= 4.
  constexpr int kChordIterations = 3;
  constexpr double kChordContraction = 0.25;
  double last_residual = std::numeric_limits<double>::infinity();
  s.x = guess;
  l.trig = guess_trig;  // later iterates: turned by the Newton step, no sin/cos
  set_frames(az, l);    // theta is fixed: the frames once, not per iteration
  PassiveJacobian A;
  Eigen::Matrix3d Bm;
  for (;;) {
    // One evaluation of the C points per iteration: F for the residual and the step, A for the step.
    set_planar_C(p, l);
    const Constraints F = constraints(p, l);
    s.residual = F.cwiseAbs().maxCoeff();
    if (!std::isfinite(s.residual)) break;
    if (s.residual <= p.newton_tolerance) {
      s.converged = true;
      break;
    }
    if (s.iterations >= p.newton_max_iterations) break;
    if (chord != nullptr && (s.iterations >= kChordIterations || s.residual > kChordContraction * last_residual))
      chord = nullptr;  // not contracting fast enough: Newton from here
    last_residual = s.residual;
    Passive dx;
    if (chord != nullptr) {
      dx = chord->solve(F);
    } else {
      constraint_blocks(l, A, Bm);
      dx = LegElimination(A).solve(F);
    }
    // A step this large means A is (near) singular here or the guess is far: refusing it keeps
    // the solver on the branch of the guess instead of landing on another assembly mode.
    if (!dx.allFinite() || dx.cwiseAbs().maxCoeff() > p.newton_max_step) break;
    s.x -= dx;
    turn(l.trig, -dx);
    ++s.iterations;
  }
  set_planar_B(p, l);  // the legs of the last iterate complete
  return s;
}

Legs legs_at(const Parameters& p, const Angles& q) {
  Legs l;
  l.trig = trig_at(active_part(q), passive_part(q));
  set_frames(leg_azimuths(p), l);
  set_planar_C(p, l);
  set_planar_B(p, l);
  return l;
}

void constraint_blocks(const Legs& l, PassiveJacobian& A, Eigen::Matrix3d& Bm, DistanceInFrames* distances) {
  A.setZero();
  Bm.setZero();
  // 2 d . (dC_i/d(theta_i, psi_i, eta_i)) for a world vector d: its frame coordinates, then J^T.
  auto add_distance_row = [&](int row, int leg, const Vec3& d, int side) {
    const LegFrame& f = l.frame[leg];
    const Vec3 d_frame(d.dot(f.E), d.dot(f.N), d.dot(f.Mv));
    if (distances != nullptr) (*distances)[row][side] = d_frame;
    const Vec3 g = detail::transpose_times(l.C[leg], d_frame);
    Bm(row, leg) += g(0);
    A(row, 2 * leg) += g(1);
    A(row, 2 * leg + 1) += g(2);
  };
  for (int k = 0; k < 3; ++k) {
    const int i = kDistancePairs[k][0], j = kDistancePairs[k][1];
    const Vec3 d = 2.0 * (l.C_world[i] - l.C_world[j]);
    add_distance_row(k, i, d, 0);
    add_distance_row(k, j, -d, 1);
    // Sphere row: 2 C . dC/d(psi, eta) with C = (ux, uz, 0) in its frame; dC/dtheta is along Mv.
    const Planar& u = l.C[k];
    A(3 + k, 2 * k) = 2.0 * (u.ux * u.ux_p + u.uz * u.uz_p);
    A(3 + k, 2 * k + 1) = 2.0 * (u.ux * u.ux_e + u.uz * u.uz_e);
  }
}

Trig trig_at(const Active& theta, const Passive& x) {
  Trig t;
  for (int i = 0; i < 3; ++i) {
    t.st[i] = std::sin(theta(i));
    t.ct[i] = std::cos(theta(i));
    t.sp[i] = std::sin(x(2 * i));
    t.cp[i] = std::cos(x(2 * i));
    t.spe[i] = std::sin(x(2 * i) + x(2 * i + 1));
    t.cpe[i] = std::cos(x(2 * i) + x(2 * i + 1));
  }
  return t;
}

Trig turned(const Trig& t, const Active& dtheta, const Passive& dx) {
  Trig out = t;
  for (int i = 0; i < 3; ++i) turn(out.st[i], out.ct[i], dtheta(i));
  turn(out, dx);
  return out;
}

LegElimination::LegElimination(const PassiveJacobian& A) {
  double sign = 1.0, pivots = 1.0;
  Eigen::Matrix3d S;
  for (int k = 0; k < 3; ++k) {
    const bool eta = std::abs(A(3 + k, 2 * k + 1)) > std::abs(A(3 + k, 2 * k));
    pivot_[k] = 2 * k + (eta ? 1 : 0);
    free_[k] = 2 * k + (eta ? 0 : 1);
    if (eta) sign = -sign;  // the leg's two columns swapped
    const double cp = A(3 + k, pivot_[k]);
    pivots *= cp;
    inv_pivot_(k) = 1.0 / cp;
    ratio_(k) = A(3 + k, free_[k]) * inv_pivot_(k);
    for (int j = 0; j < 3; ++j) {
      Xp_(j, k) = A(j, pivot_[k]);
      S(j, k) = A(j, free_[k]) - Xp_(j, k) * ratio_(k);
    }
  }
  // Columns ordered (pivots, free) and rows (distance, sphere): A' = [Xp Xf; Dp Df], det A' =
  // -det(Dp) det(S); that column order is an odd permutation of A's (psi, eta per leg) one.
  const double det_S = S.determinant();
  det_ = sign * pivots * det_S;
  Sinv_ = S.inverse();
}

template <int Cols>
Eigen::Matrix<double, kPassive, Cols> LegElimination::solve(const Eigen::Matrix<double, kPassive, Cols>& R) const {
  using Block3 = Eigen::Matrix<double, 3, Cols>;
  const Block3 U = inv_pivot_.asDiagonal() * R.template bottomRows<3>();
  const Block3 Y_free = Sinv_ * (R.template topRows<3>() - Xp_ * U);
  return interleave<Cols>(U - ratio_.asDiagonal() * Y_free, Y_free);
}

template <int Cols>
Eigen::Matrix<double, kPassive, Cols> LegElimination::solve_distance_rows(const Eigen::Matrix<double, 3, Cols>& R) const {
  // solve() with the sphere rows' right-hand side zero: U = 0.
  const Eigen::Matrix<double, 3, Cols> Y_free = Sinv_ * R;
  return interleave<Cols>(-(ratio_.asDiagonal() * Y_free), Y_free);
}

template <int Cols>
Eigen::Matrix<double, kPassive, Cols> LegElimination::interleave(const Eigen::Matrix<double, 3, Cols>& Y_pivot,
                                                                 const Eigen::Matrix<double, 3, Cols>& Y_free) const {
  Eigen::Matrix<double, kPassive, Cols> Y;
  for (int k = 0; k < 3; ++k) {
    Y.row(pivot_[k]) = Y_pivot.row(k);
    Y.row(free_[k]) = Y_free.row(k);
  }
  return Y;
}

template Passive LegElimination::solve<1>(const Passive&) const;
template Sensitivity LegElimination::solve_distance_rows<kActive>(const Eigen::Matrix<double, 3, kActive>&) const;

double LegElimination::inverse_norm() const {
  // solve(I) by blocks: the distance rows' unit vectors give Y_free = Sinv, Y_pivot = -ratio Sinv; the
  // sphere rows' give U = D = diag(inv_pivot), Y_free = -Sinv Xp D, Y_pivot = D - ratio Y_free. The
  // rows' order does not change the norm. ~100 flops, against ~300 and a scatter for solve<6>(I).
  const Eigen::Matrix3d T = Sinv_ * Xp_ * inv_pivot_.asDiagonal();  // -Y_free of the sphere columns
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double r2 = ratio_(k) * ratio_(k);
    for (int c = 0; c < 3; ++c) {
      const double y_pivot = (c == k ? inv_pivot_(k) : 0.0) + ratio_(k) * T(k, c);
      sum += (1.0 + r2) * Sinv_(k, c) * Sinv_(k, c) + T(k, c) * T(k, c) + y_pivot * y_pivot;
    }
  }
  return std::sqrt(sum);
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


double kinetic_energy(const Parameters& p, const Angles& q, const Angles& dq) {
  return 0.5 * (point_jacobian(p, q) * dq).squaredNorm();
}

namespace detail {
double singular_value_ratio(const PassiveJacobian& A) {
  const Eigen::JacobiSVD<PassiveJacobian> svd(A);
  const auto& sv = svd.singularValues();
  return sv(kPassive - 1) / sv(0);
}
}  // namespace detail

double inverse_condition(const Parameters& p, const Angles& q) { return detail::singular_value_ratio(passive_jacobian(p, q)); }

}  // namespace teleop::robots::spm4b
