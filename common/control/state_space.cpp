#include "control/state_space.hpp"
#include "control/detail/fail.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <unsupported/Eigen/MatrixFunctions>

namespace teleop::control {
namespace {

using cd = std::complex<double>;

using detail::fail;

void check_square(const MatrixXd& A, const char* fn) {
  if (A.rows() == 0 || A.rows() != A.cols())
    fail(std::string(fn) + ": A must be square and non-empty, got " + std::to_string(A.rows()) + " x " +
         std::to_string(A.cols()));
}

void check_ab(const MatrixXd& A, const MatrixXd& B, const char* fn) {
  check_square(A, fn);
  if (B.rows() != A.rows() || B.cols() == 0)
    fail(std::string(fn) + ": B must have " + std::to_string(A.rows()) + " rows (as A) and at least one column, got " +
         std::to_string(B.rows()) + " x " + std::to_string(B.cols()));
}

std::string format_complex(cd z) {
  std::ostringstream s;
  s.precision(6);
  s << z.real();
  if (z.imag() != 0.0) s << (z.imag() > 0 ? " + " : " - ") << std::abs(z.imag()) << "j";
  return s.str();
}

/// One real pole or one conjugate pair (p with Im p > 0 stands for p and conj(p)).
struct PoleItem {
  cd p;
  int size;  // 1 or 2
};

/// Groups poles into real ones and conjugate pairs, in order of first occurrence.
std::vector<PoleItem> pair_poles(const VectorXcd& poles, const char* fn) {
  constexpr double kTol = 1e-9;
  std::vector<bool> used(static_cast<size_t>(poles.size()), false);
  std::vector<PoleItem> items;
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    if (used[static_cast<size_t>(i)]) continue;
    const cd p = poles(i);
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag())) fail(std::string(fn) + ": pole " + std::to_string(i) + " is not finite");
    const double scale = std::max(1.0, std::abs(p));
    used[static_cast<size_t>(i)] = true;
    if (std::abs(p.imag()) <= kTol * scale) {
      items.push_back({cd(p.real(), 0.0), 1});
      continue;
    }
    Eigen::Index best = -1;
    double best_d = kTol * scale;
    for (Eigen::Index j = i + 1; j < poles.size(); ++j) {
      if (used[static_cast<size_t>(j)]) continue;
      const double d = std::abs(poles(j) - std::conj(p));
      if (d <= best_d) best = j, best_d = d;
    }
    if (best < 0) fail(std::string(fn) + ": complex pole " + format_complex(p) + " has no conjugate partner in the list");
    used[static_cast<size_t>(best)] = true;
    items.push_back({cd(p.real(), std::abs(p.imag())), 2});
  }
  return items;
}

/// Real polynomial [1, c_{d-1}, ..., c_0] of a list of items.
VectorXd poly_of(const std::vector<PoleItem>& items) {
  VectorXd c = VectorXd::Ones(1);
  for (const auto& it : items) {
    VectorXd f(it.size + 1);
    if (it.size == 1)
      f << 1.0, -it.p.real();
    else
      f << 1.0, -2.0 * it.p.real(), std::norm(it.p);
    VectorXd r = VectorXd::Zero(c.size() + f.size() - 1);
    for (Eigen::Index i = 0; i < c.size(); ++i)
      for (Eigen::Index j = 0; j < f.size(); ++j) r(i + j) += c(i) * f(j);
    c = r;
  }
  return c;
}

int rank_of(const MatrixXd& M, double tol) {
  if (M.size() == 0) return 0;
  const Eigen::JacobiSVD<MatrixXd> svd(M);
  const VectorXd& s = svd.singularValues();
  if (s.size() == 0 || s(0) == 0.0) return 0;
  int r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s(i) > tol * s(0)) ++r;
  return r;
}

/// Throws naming the rank and the PBH-uncontrollable modes if (A, B) is not controllable.
void require_controllable(const MatrixXd& A, const MatrixXd& B, const std::string& what) {
  const int n = static_cast<int>(A.rows());
  const int r = controllability_rank(A, B);
  if (r == n) return;
  std::string msg = what + " is not controllable: rank of the controllability matrix is " + std::to_string(r) +
                    " < n = " + std::to_string(n);
  const VectorXcd modes = uncontrollable_modes(A, B);
  if (modes.size() > 0) {
    msg += "; uncontrollable mode(s) at s =";
    for (Eigen::Index i = 0; i < modes.size(); ++i) msg += (i ? ", " : " ") + format_complex(modes(i));
  }
  fail(msg);
}

/// Unit-DC-gain companion realisation of prod(-p) / prod(s - p), time normalised so that max |p| = 1.
struct StepModel {
  MatrixXd A;
  VectorXd b, c;
  double time_scale;  // real time = normalised time / time_scale
  double alpha;       // min |Re p| (normalised)
  double omega;       // max |Im p| (normalised)
};

StepModel make_step_model(const VectorXcd& poles, const char* fn) {
  if (poles.size() == 0) fail(std::string(fn) + ": no poles given");
  const auto items = pair_poles(poles, fn);
  double wmax = 0.0, alpha = std::numeric_limits<double>::infinity(), omega = 0.0;
  for (const auto& it : items) {
    if (!(it.p.real() < 0.0))
      fail(std::string(fn) + ": pole " + format_complex(it.p) + " is not strictly stable (Re p must be < 0)");
    wmax = std::max(wmax, std::abs(it.p));
  }
  std::vector<PoleItem> scaled = items;
  for (auto& it : scaled) {
    it.p /= wmax;
    alpha = std::min(alpha, -it.p.real());
    omega = std::max(omega, std::abs(it.p.imag()));
  }
  const VectorXd c = poly_of(scaled);
  const int n = static_cast<int>(c.size()) - 1;
  StepModel m;
  m.A = MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) m.A(i, i + 1) = 1.0;
  for (int j = 0; j < n; ++j) m.A(n - 1, j) = -c(n - j);
  m.b = VectorXd::Zero(n);
  m.b(n - 1) = 1.0;
  m.c = VectorXd::Zero(n);
  m.c(0) = c(n);  // a_0: unit DC gain
  m.time_scale = wmax;
  m.alpha = alpha;
  m.omega = omega;
  return m;
}

/// Exact unit step response at normalised time t: y = c' int_0^t e^{A s} ds b.
double step_at(const StepModel& m, double t) {
  const Eigen::Index n = m.A.rows();
  MatrixXd M = MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = m.A * t;
  M.topRightCorner(n, 1) = m.b * t;
  const MatrixXd E = M.exp();
  return m.c.dot(E.topRightCorner(n, 1).col(0));
}

/// Dense grid of the normalised step response: samples y_k at t_k = k dt, k = 0..N.
struct StepGrid {
  double dt;
  std::vector<double> y;
};

StepGrid step_grid(const StepModel& m, double t_end) {
  const Eigen::Index n = m.A.rows();
  StepGrid g;
  // At least 20 samples per fastest time constant (|p| <= 1 here) and per oscillation period.
  g.dt = 0.05;
  if (m.omega > 0) g.dt = std::min(g.dt, 2.0 * std::numbers::pi / m.omega / 20.0);
  const auto steps = static_cast<size_t>(std::ceil(t_end / g.dt));
  MatrixXd M = MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = m.A * g.dt;
  M.topRightCorner(n, 1) = m.b * g.dt;
  const MatrixXd E = M.exp();
  const MatrixXd Phi = E.topLeftCorner(n, n);
  const VectorXd Gam = E.topRightCorner(n, 1);
  VectorXd x = VectorXd::Zero(n);
  g.y.reserve(steps + 1);
  g.y.push_back(0.0);
  for (size_t k = 0; k < steps; ++k) {
    x = Phi * x + Gam;
    g.y.push_back(m.c.dot(x));
  }
  return g;
}

}  // namespace

// ------------------------------------------------------------------------------- linearisation

LinearModel linearize(const DynamicsFunction& f, const VectorXd& x0, const VectorXd& u0) {
  if (!f) fail("linearize: dynamics function is empty");
  const Eigen::Index n = x0.size(), m = u0.size();
  if (n == 0) fail("linearize: x0 is empty");
  auto eval = [&](const VectorXd& x, const VectorXd& u) {
    VectorXd d = f(x, u);
    if (d.size() != n)
      fail("linearize: f returned a vector of size " + std::to_string(d.size()) + ", expected " + std::to_string(n) +
           " (size of x0)");
    return d;
  };
  static const double kStep = std::cbrt(std::numeric_limits<double>::epsilon());
  LinearModel lm{MatrixXd(n, n), MatrixXd(n, m)};
  auto column = [&](VectorXd& z, Eigen::Index j, bool is_state) {
    const double z0 = z(j);
    const double h = kStep * std::max(1.0, std::abs(z0));
    z(j) = z0 + h;
    const double zp = z(j);
    const VectorXd fp = is_state ? eval(z, u0) : eval(x0, z);
    z(j) = z0 - h;
    const double zm = z(j);
    const VectorXd fm = is_state ? eval(z, u0) : eval(x0, z);
    z(j) = z0;
    return VectorXd((fp - fm) / (zp - zm));  // the representable step, not 2h
  };
  VectorXd x = x0, u = u0;
  for (Eigen::Index j = 0; j < n; ++j) lm.A.col(j) = column(x, j, true);
  for (Eigen::Index j = 0; j < m; ++j) lm.B.col(j) = column(u, j, false);
  return lm;
}

LinearModel linearize(const robots::RobotModel& model, const JointVector& q0, const JointVector& dq0,
                      const JointVector& tau0) {
  const int n = model.dof();
  if (q0.size() != n || dq0.size() != n || tau0.size() != n)
    fail("linearize: q0, dq0, tau0 must have size dof = " + std::to_string(n) + ", got " + std::to_string(q0.size()) +
         ", " + std::to_string(dq0.size()) + ", " + std::to_string(tau0.size()));
  const DynamicsFunction f = [&model, n](const VectorXd& x, const VectorXd& u) {
    const JointVector q = x.head(n), dq = x.tail(n), tau = u;
    VectorXd d(2 * n);
    d.head(n) = dq;
    d.tail(n) = model.forward_dynamics(q, dq, tau);
    return d;
  };
  VectorXd x0(2 * n);
  x0 << q0, dq0;
  LinearModel lm = linearize(f, x0, VectorXd(tau0));
  // The kinematic rows are exact.
  lm.A.topRows(n).setZero();
  lm.A.topRightCorner(n, n).setIdentity();
  lm.B.topRows(n).setZero();
  return lm;
}

nlohmann::json to_json(const MatrixXd& A, const MatrixXd& B) {
  check_square(A, "to_json");
  if (B.rows() != A.rows())
    fail("to_json: B must have " + std::to_string(A.rows()) + " rows (as A), got " + std::to_string(B.rows()));
  auto rows = [](const MatrixXd& M) {
    nlohmann::json j = nlohmann::json::array();
    for (Eigen::Index r = 0; r < M.rows(); ++r) {
      nlohmann::json row = nlohmann::json::array();
      for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
      j.push_back(row);
    }
    return j;
  };
  return {{"n_states", A.rows()}, {"n_inputs", B.cols()}, {"A", rows(A)}, {"B", rows(B)}};
}

// ------------------------------------------------------------------------------- controllability

MatrixXd controllability_matrix(const MatrixXd& A, const MatrixXd& B) {
  check_ab(A, B, "controllability_matrix");
  const Eigen::Index n = A.rows(), m = B.cols();
  MatrixXd Q(n, n * m);
  MatrixXd AkB = B;
  for (Eigen::Index k = 0; k < n; ++k) {
    Q.middleCols(k * m, m) = AkB;
    AkB = A * AkB;
  }
  return Q;
}

int controllability_rank(const MatrixXd& A, const MatrixXd& B, double tol) {
  if (!(tol > 0.0 && tol < 1.0)) fail("controllability_rank: tol must be in (0, 1), got " + std::to_string(tol));
  return rank_of(controllability_matrix(A, B), tol);
}

bool is_controllable(const MatrixXd& A, const MatrixXd& B, double tol) {
  return controllability_rank(A, B, tol) == A.rows();
}

VectorXcd uncontrollable_modes(const MatrixXd& A, const MatrixXd& B, double tol) {
  check_ab(A, B, "uncontrollable_modes");
  const Eigen::Index n = A.rows(), m = B.cols();
  const VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues();
  std::vector<cd> modes;
  for (Eigen::Index i = 0; i < n; ++i) {
    // PBH test: rank [lambda I - A, B] < n. The complex matrix M = Mr + j Mi has the singular values
    // of the real [Mr -Mi; Mi Mr], each twice, so the real SVD (instantiated once, for rank_of)
    // serves and the complex one need not be compiled.
    MatrixXd M = MatrixXd::Zero(2 * n, 2 * (n + m));
    MatrixXd Mr(n, n + m), Mi = MatrixXd::Zero(n, n + m);
    Mr << lambda(i).real() * MatrixXd::Identity(n, n) - A, B;
    Mi.leftCols(n).diagonal().setConstant(lambda(i).imag());
    M << Mr, -Mi, Mi, Mr;
    const VectorXd s = Eigen::JacobiSVD<MatrixXd>(M).singularValues();
    if (s(2 * n - 1) <= tol * s(0)) modes.push_back(lambda(i));
  }
  VectorXcd out(static_cast<Eigen::Index>(modes.size()));
  for (size_t i = 0; i < modes.size(); ++i) out(static_cast<Eigen::Index>(i)) = modes[i];
  return out;
}

// ------------------------------------------------------------------------------- pole sets

VectorXcd critically_damped_poles(double ts, int order) {
  if (!(ts > 0.0) || !std::isfinite(ts)) fail("critically_damped_poles: ts must be > 0 s, got " + std::to_string(ts));
  if (order != 2 && order != 3) fail("critically_damped_poles: order must be 2 or 3, got " + std::to_string(order));
  const double sigma = 4.73 / ts;
  VectorXcd p(order);
  p(0) = p(1) = -sigma;
  if (order == 3) p(2) = -12.0 * sigma;
  return p;
}

VectorXcd underdamped_poles(double ts, double Mp) {
  if (!(ts > 0.0) || !std::isfinite(ts)) fail("underdamped_poles: ts must be > 0 s, got " + std::to_string(ts));
  if (!(Mp > 0.0 && Mp < 1.0)) fail("underdamped_poles: Mp must be in (0, 1), got " + std::to_string(Mp));
  const double sigma = std::numbers::pi / ts;
  const double omega_d = -std::numbers::pi * sigma / std::log(Mp);  // tan(theta) = -pi / ln Mp
  VectorXcd p(3);
  p << cd(-sigma, omega_d), cd(-sigma, -omega_d), cd(-12.0 * sigma, 0.0);
  return p;
}

VectorXcd exact_settling_poles(double ts, double band, const VectorXcd& pattern) {
  if (!(ts > 0.0) || !std::isfinite(ts)) fail("exact_settling_poles: ts must be > 0 s, got " + std::to_string(ts));
  const VectorXcd pat = pattern.size() == 0 ? critically_damped_poles(1.0, 3) : pattern;
  const double k = settling_time(pat, band) / ts;
  return pat * k;
}

VectorXcd exact_underdamped_poles(double ts, double Mp, double band) {
  if (!(Mp > 0.0 && Mp < 1.0)) fail("exact_underdamped_poles: Mp must be in (0, 1), got " + std::to_string(Mp));
  auto pattern = [](double r) {
    VectorXcd p(3);
    p << cd(-1.0, r), cd(-1.0, -r), cd(-12.0, 0.0);
    return p;
  };
  // Overshoot grows monotonically with omega_d / sigma; the second-order value is a lower bracket
  // neighbour (the real pole at -12 sigma only lowers the overshoot).
  double lo = 0.0, hi = -std::numbers::pi / std::log(Mp);
  while (overshoot(pattern(hi)) < Mp) lo = hi, hi *= 1.5;
  for (int i = 0; i < 60 && hi - lo > 1e-13 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (overshoot(pattern(mid)) < Mp ? lo : hi) = mid;
  }
  return exact_settling_poles(ts, band, pattern(0.5 * (lo + hi)));
}

double settling_time(const VectorXcd& poles, double band) {
  if (!(band > 0.0 && band < 1.0)) fail("settling_time: band must be in (0, 1), got " + std::to_string(band));
  const StepModel m = make_step_model(poles, "settling_time");
  double t_end = 40.0 / m.alpha;
  for (int attempt = 0; attempt < 8; ++attempt, t_end *= 2.0) {
    const StepGrid g = step_grid(m, t_end);
    size_t last = g.y.size();
    for (size_t k = g.y.size(); k-- > 0;)
      if (std::abs(g.y[k] - 1.0) > band) {
        last = k;
        break;
      }
    if (last == g.y.size()) return 0.0;  // never leaves the band (cannot happen from y(0) = 0)
    if (last > g.y.size() / 2) continue;  // too close to the end of the window: extend it
    // The last crossing lies in (t_last, t_last + dt]: bisection on the exact response.
    double a = static_cast<double>(last) * g.dt, b = a + g.dt;
    for (int i = 0; i < 200 && b - a > 1e-13 * b; ++i) {
      const double mid = 0.5 * (a + b);
      (std::abs(step_at(m, mid) - 1.0) > band ? a : b) = mid;
    }
    return 0.5 * (a + b) / m.time_scale;
  }
  fail("settling_time: the response did not settle within the simulated window (poles too spread)");
}

double overshoot(const VectorXcd& poles) {
  const StepModel m = make_step_model(poles, "overshoot");
  const StepGrid g = step_grid(m, 40.0 / m.alpha);
  const auto it = std::max_element(g.y.begin(), g.y.end());
  const auto k = static_cast<size_t>(it - g.y.begin());
  if (*it <= 1.0) return 0.0;
  // Golden-section search of the peak between the neighbouring samples.
  double a = (k == 0 ? 0.0 : static_cast<double>(k - 1) * g.dt), b = static_cast<double>(k + 1) * g.dt;
  const double phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = b - phi * (b - a), d = a + phi * (b - a);
  double yc = step_at(m, c), yd = step_at(m, d);
  for (int i = 0; i < 100 && b - a > 1e-12 * b; ++i) {
    if (yc > yd) {
      b = d, d = c, yd = yc, c = b - phi * (b - a), yc = step_at(m, c);
    } else {
      a = c, c = d, yc = yd, d = a + phi * (b - a), yd = step_at(m, d);
    }
  }
  return std::max({*it, yc, yd}) - 1.0;
}

VectorXd poly(const VectorXcd& poles) { return poly_of(pair_poles(poles, "poly")); }

// ------------------------------------------------------------------------------- pole placement

MatrixXd place_poles(const MatrixXd& A, const MatrixXd& B, const VectorXcd& poles) {
  check_ab(A, B, "place_poles");
  const Eigen::Index n = A.rows(), m = B.cols();
  if (poles.size() != n)
    fail("place_poles: need " + std::to_string(n) + " poles (one per state), got " + std::to_string(poles.size()));
  const auto items = pair_poles(poles, "place_poles");
  if (rank_of(B, kRankTolerance) < m)
    fail("place_poles: B (" + std::to_string(n) + " x " + std::to_string(m) +
         ") has dependent columns; remove redundant inputs first");
  require_controllable(A, B, "place_poles: (A, B)");

  // Luenberger selection of independent Krylov columns: b1..bm, Ab1..Abm, ...
  constexpr double kIndepTol = 1e-9;
  std::vector<int> mu(static_cast<size_t>(m), 0);
  std::vector<bool> active(static_cast<size_t>(m), true);
  MatrixXd basis(n, 0);
  MatrixXd AkB = B;
  Eigen::Index count = 0;
  for (Eigen::Index k = 0; k < n && count < n; ++k) {
    for (Eigen::Index i = 0; i < m && count < n; ++i) {
      if (!active[static_cast<size_t>(i)]) continue;
      const VectorXd v = AkB.col(i);
      VectorXd r = v;
      for (int pass = 0; pass < 2; ++pass) r -= basis * (basis.transpose() * r);  // re-orthogonalised
      if (r.norm() > kIndepTol * v.norm()) {
        basis.conservativeResize(n, count + 1);
        basis.col(count++) = r.normalized();
        ++mu[static_cast<size_t>(i)];
      } else {
        active[static_cast<size_t>(i)] = false;  // higher powers of this input add nothing new
      }
    }
    AkB = A * AkB;
  }
  if (count < n)
    fail("place_poles: only " + std::to_string(count) + " of " + std::to_string(n) +
         " Krylov columns are numerically independent (badly scaled plant)");

  MatrixXd L(n, n);
  std::vector<Eigen::Index> offset(static_cast<size_t>(m) + 1, 0);
  for (Eigen::Index i = 0; i < m; ++i) {
    offset[static_cast<size_t>(i) + 1] = offset[static_cast<size_t>(i)] + mu[static_cast<size_t>(i)];
    VectorXd v = B.col(i);
    for (int k = 0; k < mu[static_cast<size_t>(i)]; ++k, v = A * v) L.col(offset[static_cast<size_t>(i)] + k) = v;
  }
  const Eigen::FullPivLU<MatrixXd> Llu(L);
  if (!Llu.isInvertible()) fail("place_poles: the Luenberger basis is singular (badly scaled plant)");
  const MatrixXd Linv = Llu.inverse();
  MatrixXd Tinv(n, n);
  for (Eigen::Index i = 0; i < m; ++i) {
    Eigen::RowVectorXd q = Linv.row(offset[static_cast<size_t>(i) + 1] - 1);
    for (int k = 0; k < mu[static_cast<size_t>(i)]; ++k, q = q * A) Tinv.row(offset[static_cast<size_t>(i)] + k) = q;
  }
  const Eigen::FullPivLU<MatrixXd> Tlu(Tinv);
  if (!Tlu.isInvertible()) fail("place_poles: the canonical-form transformation is singular");
  const MatrixXd T = Tlu.inverse();
  const MatrixXd At = Tinv * A * T, Bt = Tinv * B;

  // Target: companion blocks; a block chains to the next when a conjugate pair does not fit.
  MatrixXd AR = MatrixXd::Zero(n, n);
  std::vector<PoleItem> remaining = items;
  std::vector<PoleItem> group;
  Eigen::Index group_start = 0;
  int need = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Index o = offset[static_cast<size_t>(i)], size = mu[static_cast<size_t>(i)];
    if (need > 0) AR(o - 1, o) = 1.0;  // chain from the previous block
    for (Eigen::Index j = 0; j + 1 < size; ++j) AR(o + j, o + j + 1) = 1.0;
    need += static_cast<int>(size);
    while (need > 0) {
      auto it = std::find_if(remaining.begin(), remaining.end(), [need](const PoleItem& p) { return p.size <= need; });
      if (it == remaining.end()) break;
      group.push_back(*it);
      need -= it->size;
      remaining.erase(it);
    }
    if (need == 0) {
      const VectorXd c = poly_of(group);  // [1, c_{d-1}, ..., c_0]
      const Eigen::Index d = static_cast<Eigen::Index>(c.size()) - 1, last = o + size - 1;
      for (Eigen::Index j = 0; j < d; ++j) AR(last, group_start + j) = -c(d - j);
      group.clear();
      group_start = o + size;
    }
  }
  if (need != 0 || !remaining.empty()) fail("place_poles: internal error distributing the poles over the blocks");

  MatrixXd Bm(m, m), Rm(m, n);
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Index row = offset[static_cast<size_t>(i) + 1] - 1;
    Bm.row(i) = Bt.row(row);
    Rm.row(i) = At.row(row) - AR.row(row);
  }
  const Eigen::FullPivLU<MatrixXd> Blu(Bm);
  if (!Blu.isInvertible()) fail("place_poles: the input block of the canonical form is singular");
  const MatrixXd K = Blu.solve(Rm) * Tinv;

  // The canonical form holds only up to rounding through T; refuse a design it spoiled.
  const MatrixXd err = Tinv * (A - B * K) * T - AR;
  if (err.norm() > 1e-6 * std::max(1.0, At.norm() + AR.norm()))
    fail("place_poles: the canonical-form transformation is too ill conditioned (residual " +
         std::to_string(err.norm()) + "); scale the states or use lqr()");
  return K;
}

LinearModel augment_integral(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C) {
  check_ab(A, B, "augment_integral");
  const Eigen::Index n = A.rows(), m = B.cols(), p = C.rows();
  if (C.cols() != n || p == 0)
    fail("augment_integral: C must be p x " + std::to_string(n) + " with p >= 1, got " + std::to_string(C.rows()) +
         " x " + std::to_string(C.cols()));
  LinearModel aug{MatrixXd::Zero(n + p, n + p), MatrixXd::Zero(n + p, m)};
  aug.A.topLeftCorner(n, n) = A;
  aug.A.bottomLeftCorner(p, n) = -C;
  aug.B.topRows(n) = B;
  return aug;
}

MatrixXd place_poles_integral(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const VectorXcd& poles) {
  const LinearModel aug = augment_integral(A, B, C);
  const Eigen::Index n = A.rows(), m = B.cols(), p = C.rows();
  if (p > m)
    fail("place_poles_integral: " + std::to_string(p) + " integrated outputs need at least as many inputs, got " +
         std::to_string(m));
  if (poles.size() != n + p)
    fail("place_poles_integral: need n + p = " + std::to_string(n + p) + " poles, got " + std::to_string(poles.size()));
  require_controllable(A, B, "place_poles_integral: (A, B)");
  const int r = controllability_rank(aug.A, aug.B);
  if (r < n + p)
    fail("place_poles_integral: the integral-augmented plant [A 0; -C 0], [B; 0] is not controllable (rank " +
         std::to_string(r) + " < " + std::to_string(n + p) +
         "): (A, B, C) has a transmission zero at s = 0 or C has dependent rows");
  return place_poles(aug.A, aug.B, poles);
}

MatrixXd position_selector(int dof) {
  if (dof < 1) fail("position_selector: dof must be >= 1, got " + std::to_string(dof));
  MatrixXd C = MatrixXd::Zero(dof, 2 * dof);
  C.leftCols(dof).setIdentity();
  return C;
}

// ------------------------------------------------------------------------------- LQR

namespace {

MatrixXd check_lqr_args(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const char* fn) {
  check_ab(A, B, fn);
  const Eigen::Index n = A.rows(), m = B.cols();
  if (Q.rows() != n || Q.cols() != n)
    fail(std::string(fn) + ": Q must be " + std::to_string(n) + " x " + std::to_string(n));
  if (R.rows() != m || R.cols() != m)
    fail(std::string(fn) + ": R must be " + std::to_string(m) + " x " + std::to_string(m));
  if ((Q - Q.transpose()).norm() > 1e-12 * std::max(1.0, Q.norm())) fail(std::string(fn) + ": Q is not symmetric");
  if ((R - R.transpose()).norm() > 1e-12 * std::max(1.0, R.norm())) fail(std::string(fn) + ": R is not symmetric");
  const VectorXd qe = Eigen::SelfAdjointEigenSolver<MatrixXd>(Q, Eigen::EigenvaluesOnly).eigenvalues();
  if (qe.minCoeff() < -1e-12 * std::max(1.0, Q.norm()))
    fail(std::string(fn) + ": Q is not positive semidefinite (smallest eigenvalue " + std::to_string(qe.minCoeff()) + ")");
  const Eigen::LLT<MatrixXd> Rllt(R);
  if (Rllt.info() != Eigen::Success) fail(std::string(fn) + ": R is not positive definite");
  return Rllt.solve(B.transpose());  // R^-1 B'
}

/// Solves Ac' X + X Ac = -W by the Kronecker form (n^2 unknowns; n is small at design time).
MatrixXd lyapunov(const MatrixXd& Ac, const MatrixXd& W) {
  const Eigen::Index n = Ac.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);
  MatrixXd M = MatrixXd::Zero(n * n, n * n);
  // vec(Ac' X) = (I kron Ac') vec X, vec(X Ac) = (Ac' kron I) vec X.
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      M.block(i * n, j * n, n, n) += I(i, j) * Ac.transpose();
      M.block(i * n, j * n, n, n) += Ac(j, i) * I;
    }
  const VectorXd w = Eigen::Map<const VectorXd>(W.data(), n * n);
  const VectorXd x = M.partialPivLu().solve(-w);
  MatrixXd X = Eigen::Map<const MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

}  // namespace

double care_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& X) {
  return (A.transpose() * X + X * A - X * B * R.llt().solve(B.transpose()) * X + Q).norm();
}

double dare_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& X) {
  const MatrixXd S = R + B.transpose() * X * B;
  return (A.transpose() * X * A - X - A.transpose() * X * B * S.llt().solve(B.transpose() * X * A) + Q).norm();
}

LqrResult lqr(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R) {
  const MatrixXd RinvBt = check_lqr_args(A, B, Q, R, "lqr");
  const Eigen::Index n = A.rows();
  MatrixXd H(2 * n, 2 * n);
  H << A, -B * RinvBt, -Q, -A.transpose();
  MatrixXd Z = H;
  bool converged = false;
  for (int it = 0; it < 100; ++it) {
    const Eigen::PartialPivLU<MatrixXd> lu(Z);
    const MatrixXd Zi = lu.inverse();
    double logdet = 0.0;
    for (Eigen::Index i = 0; i < 2 * n; ++i) logdet += std::log(std::abs(lu.matrixLU()(i, i)));
    if (!std::isfinite(logdet) || !Zi.allFinite())
      fail("lqr: the Hamiltonian has eigenvalues on the imaginary axis (no stabilising solution: check that (A, B) "
           "is stabilisable and (Q, A) detectable)");
    const double c = std::exp(-logdet / static_cast<double>(2 * n));  // determinant scaling
    const MatrixXd Zn = 0.5 * (c * Z + Zi / c);
    const double change = (Zn - Z).lpNorm<1>();
    Z = Zn;
    if (change <= 1e-12 * Z.lpNorm<1>()) {
      converged = true;
      break;
    }
  }
  if (!converged) fail("lqr: the sign iteration did not converge (Hamiltonian eigenvalues near the imaginary axis)");
  // Stable invariant subspace: (Z + I) [I; X] = 0  ->  [Z12; Z22 + I] X = -[Z11 + I; Z21].
  MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + MatrixXd::Identity(n, n);
  rhs << Z.topLeftCorner(n, n) + MatrixXd::Identity(n, n), Z.bottomLeftCorner(n, n);
  MatrixXd X = lhs.colPivHouseholderQr().solve(-rhs);
  X = 0.5 * (X + X.transpose());
  // Newton-Kleinman refinement while it helps (each step is one Lyapunov solve).
  double res = care_residual(A, B, Q, R, X);
  for (int it = 0; it < 5 && res > 0.0; ++it) {
    const MatrixXd K = RinvBt * X;
    const MatrixXd Xn = lyapunov(A - B * K, Q + K.transpose() * R * K);
    const double rn = care_residual(A, B, Q, R, Xn);
    if (!(rn < res)) break;
    X = Xn, res = rn;
  }
  LqrResult out{RinvBt * X, X};
  const VectorXcd ev = Eigen::EigenSolver<MatrixXd>(A - B * out.K, false).eigenvalues();
  if (ev.real().maxCoeff() >= 0.0)
    fail("lqr: no stabilising solution found (closed-loop eigenvalue with Re >= 0); check stabilisability of (A, B) "
         "and detectability of (Q, A)");
  return out;
}

LqrResult dlqr(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R) {
  const MatrixXd RinvBt = check_lqr_args(A, B, Q, R, "dlqr");
  const Eigen::Index n = A.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);
  MatrixXd Ak = A, Gk = B * RinvBt, Hk = Q;
  bool converged = false;
  for (int it = 0; it < 100; ++it) {
    const Eigen::PartialPivLU<MatrixXd> W(I + Gk * Hk);
    const MatrixXd WA = W.solve(Ak), WG = W.solve(Gk);
    const MatrixXd An = Ak * WA;
    MatrixXd Gn = Gk + Ak * WG * Ak.transpose();
    MatrixXd Hn = Hk + Ak.transpose() * Hk * WA;
    Gn = 0.5 * (Gn + Gn.transpose());
    Hn = 0.5 * (Hn + Hn.transpose());
    if (!Hn.allFinite()) break;
    const double change = (Hn - Hk).norm();
    Ak = An, Gk = Gn, Hk = Hn;
    if (change <= 1e-14 * std::max(1.0, Hk.norm())) {
      converged = true;
      break;
    }
  }
  if (!converged)
    fail("dlqr: the doubling iteration did not converge; check stabilisability of (A, B) and detectability of (Q, A)");
  const MatrixXd S = R + B.transpose() * Hk * B;
  LqrResult out{S.llt().solve(B.transpose() * Hk * A), Hk};
  const VectorXcd ev = Eigen::EigenSolver<MatrixXd>(A - B * out.K, false).eigenvalues();
  if (ev.cwiseAbs().maxCoeff() >= 1.0) fail("dlqr: no stabilising solution found (closed-loop eigenvalue with |z| >= 1)");
  return out;
}

// ------------------------------------------------------------------------------- discretisation

LinearModel discretize_zoh(const MatrixXd& A, const MatrixXd& B, double Ts) {
  check_ab(A, B, "discretize_zoh");
  if (!(Ts > 0.0) || !std::isfinite(Ts)) fail("discretize_zoh: Ts must be > 0 s, got " + std::to_string(Ts));
  const Eigen::Index n = A.rows(), m = B.cols();
  MatrixXd M = MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * Ts;
  M.topRightCorner(n, m) = B * Ts;
  const MatrixXd E = M.exp();
  return {E.topLeftCorner(n, n), E.topRightCorner(n, m)};
}

DiscreteStateFeedback::DiscreteStateFeedback(const DiscreteStateFeedbackConfig& c) {
  const Eigen::Index n = c.K.rows();
  if (n < 1 || n > kMaxJoints || c.K.cols() != 3 * n)
    fail("DiscreteStateFeedback: K must be dof x 3 dof with 1 <= dof <= " + std::to_string(kMaxJoints) + ", got " +
         std::to_string(c.K.rows()) + " x " + std::to_string(c.K.cols()));
  if (!c.K.allFinite()) fail("DiscreteStateFeedback: K has non-finite entries");
  if (!(c.sample_time_s > 0.0) || !std::isfinite(c.sample_time_s))
    fail("DiscreteStateFeedback: sample_time_s must be > 0 s, got " + std::to_string(c.sample_time_s));
  if (c.q0.size() != 0 && c.q0.size() != n)
    fail("DiscreteStateFeedback: q0 must be empty or of size dof = " + std::to_string(n));
  if (c.tau0.size() != 0 && c.tau0.size() != n)
    fail("DiscreteStateFeedback: tau0 must be empty or of size dof = " + std::to_string(n));
  dof_ = static_cast<int>(n);
  ts_ = c.sample_time_s;
  kq_ = c.K.leftCols(n);
  kdq_ = c.K.middleCols(n, n);
  kxi_ = c.K.rightCols(n);
  q0_ = c.q0.size() ? JointVector(c.q0) : JointVector(JointVector::Zero(n));
  tau0_ = c.tau0.size() ? JointVector(c.tau0) : JointVector(JointVector::Zero(n));
  xi_ = JointVector::Zero(n);
  saturate_ = c.tau_max.has_value();
  if (saturate_) {
    if (c.tau_max->size() != n || !(c.tau_max->array() > 0.0).all())
      fail("DiscreteStateFeedback: tau_max must have size dof = " + std::to_string(n) + " and positive entries");
    tau_max_ = *c.tau_max;
  } else {
    tau_max_ = JointVector::Zero(n);
  }
}

JointVector DiscreteStateFeedback::update(const JointVector& q, const JointVector& dq, const JointVector& q_ref) {
  if (q.size() != dof_ || dq.size() != dof_ || q_ref.size() != dof_)
    fail("DiscreteStateFeedback::update: q, dq, q_ref must have size dof = " + std::to_string(dof_));
  JointVector tau = tau0_;
  tau.noalias() -= kq_ * (q - q0_);
  tau.noalias() -= kdq_ * dq;
  tau.noalias() -= kxi_ * xi_;
  const JointVector e = q_ref - q;
  // The integrator's effect on tau_i is -Kxi e Ts; hold xi_j when it would push a saturated output further.
  for (int j = 0; j < dof_; ++j) {
    bool hold = false;
    if (saturate_) {
      for (int i = 0; i < dof_; ++i) {
        const double push = -kxi_(i, j) * e(j);
        if ((tau(i) > tau_max_(i) && push > 0.0) || (tau(i) < -tau_max_(i) && push < 0.0)) hold = true;
      }
    }
    if (!hold) xi_(j) += ts_ * e(j);
  }
  if (saturate_) tau = tau.cwiseMax(-tau_max_).cwiseMin(tau_max_);
  return tau;
}

}  // namespace teleop::control
