#include "control/state_feedback_design.hpp"
#include "control/detail/fail.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

namespace teleop::control {

namespace {

using detail::fail;

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string complex_text(std::complex<double> z) {
  char buf[64];
  if (z.imag() == 0.0) std::snprintf(buf, sizeof buf, "%.6g", z.real());
  else std::snprintf(buf, sizeof buf, "%.6g%+.6gj", z.real(), z.imag());
  return buf;
}

VectorXcd sorted(VectorXcd ev) {
  std::sort(ev.begin(), ev.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return ev;
}

nlohmann::json complex_json(const VectorXcd& v) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& z : v) j.push_back({z.real(), z.imag()});
  return j;
}

nlohmann::json vector_json(const VectorXd& v) { return std::vector<double>(v.begin(), v.end()); }

void check_weight(const VectorXd& w, Eigen::Index dof, const char* name, bool positive) {
  if (w.size() != dof)
    fail(std::string("design_state_feedback: lqr.") + name + " needs one entry per joint (" + std::to_string(dof) +
         "), got " + std::to_string(w.size()));
  if (positive ? !(w.array() > 0.0).all() : !(w.array() >= 0.0).all())
    fail(std::string("design_state_feedback: lqr.") + name + " entries must be " + (positive ? "> 0" : ">= 0"));
}

MatrixXd lqr_gain(const LinearModel& aug, const LqrWeights& w, Eigen::Index dof) {
  check_weight(w.q_position, dof, "q_position", false);
  check_weight(w.q_velocity, dof, "q_velocity", false);
  check_weight(w.q_integral, dof, "q_integral", false);
  check_weight(w.r, dof, "r", true);
  VectorXd q(3 * dof);
  q << w.q_position, w.q_velocity, w.q_integral;
  return lqr(aug.A, aug.B, q.asDiagonal().toDenseMatrix(), w.r.asDiagonal().toDenseMatrix()).K;
}

/// place_poles_integral(A, B, [I 0], poles) on the plant in time units of 1/w0 and with unit input
/// columns, mapped back. Why: a robot's B = H^-1 is large (~1e3 for the Omni) and so is its gravity
/// stiffness, so the Krylov matrix [B AB ... A^8 B] spans some 15 decades and its rank test fails
/// although the plant is controllable. With t' = w0 t, x = T x' (T = diag(I, w0 I): dq' = dq / w0),
/// xi' = w0 xi and u = S u', the scaled plant is A' = T^-1 A T / w0, B' = T^-1 B S / w0 with poles
/// p / w0; its gain K' gives K = S [K'x T^-1, w0 K'xi]. Luenberger's construction only rescales its
/// chains under these diagonal maps, so in exact arithmetic K is the unscaled design's.
MatrixXd place_scaled(const LinearModel& plant, const VectorXcd& poles) {
  const Eigen::Index dof = plant.B.cols(), n = 2 * dof;
  // Refused here, on the plant as given, so that the modes are named in its units (PBH needs no scaling).
  if (const VectorXcd modes = uncontrollable_modes(plant.A, plant.B); modes.size() > 0) {
    std::string msg = "design_state_feedback: (A, B) is not controllable; uncontrollable mode(s) at s =";
    for (Eigen::Index i = 0; i < modes.size(); ++i)
      msg += (i ? ", " : " ") + complex_text(modes(i));
    fail(msg);
  }
  // The fastest closed-loop pole, or the plant's own stiffness frequency if that is faster.
  const double w0 = std::max(poles.cwiseAbs().maxCoeff(), std::sqrt(plant.A.bottomLeftCorner(dof, dof).norm()));
  VectorXd t(n), s(dof);
  t << VectorXd::Ones(dof), VectorXd::Constant(dof, w0);
  for (Eigen::Index j = 0; j < dof; ++j) {
    const double b = plant.B.col(j).norm();
    s(j) = w0 * w0 / b;  // b > 0: the plant is controllable
  }
  const MatrixXd A = t.cwiseInverse().asDiagonal() * plant.A * t.asDiagonal() / w0;
  const MatrixXd B = t.cwiseInverse().asDiagonal() * plant.B * s.asDiagonal() / w0;
  const MatrixXd Ks = place_poles_integral(A, B, position_selector(static_cast<int>(dof)), poles / w0);
  MatrixXd K(dof, n + dof);
  K.leftCols(n) = s.asDiagonal() * Ks.leftCols(n) * t.cwiseInverse().asDiagonal();
  K.rightCols(dof) = w0 * (s.asDiagonal() * Ks.rightCols(dof));
  return K;
}

}  // namespace

VectorXcd block_poles(const PoleSetSpec& d) {
  switch (d.kind) {
    case PoleSetKind::critically_damped: return critically_damped_poles(d.ts_s, 3);
    case PoleSetKind::underdamped: return underdamped_poles(d.ts_s, d.overshoot);
    case PoleSetKind::exact_settling: return exact_settling_poles(d.ts_s, d.band);
    case PoleSetKind::exact_underdamped: return exact_underdamped_poles(d.ts_s, d.overshoot, d.band);
  }
  fail("block_poles: unknown pole set kind");
}

std::string describe(const PoleSetSpec& d) {
  const std::string ts = "ts = " + fixed(d.ts_s, 2) + " s";
  switch (d.kind) {
    case PoleSetKind::critically_damped: return "critically damped " + ts;
    case PoleSetKind::underdamped: return "underdamped " + ts + " Mp = " + fixed(d.overshoot, 2);
    case PoleSetKind::exact_settling: return "exact settling " + ts;
    case PoleSetKind::exact_underdamped: return "exact underdamped " + ts + " Mp = " + fixed(d.overshoot, 2);
  }
  return "unknown design";
}

StateFeedbackDesign design_state_feedback(const LinearModel& plant, const StateFeedbackDesignSpec& spec, double Ts) {
  const Eigen::Index dof = plant.B.cols();
  if (dof < 1 || plant.A.rows() != 2 * dof || plant.A.cols() != 2 * dof || plant.B.rows() != 2 * dof)
    fail("design_state_feedback: the plant must have x = [q; dq] (A 2 dof x 2 dof, B 2 dof x dof), got A " +
         std::to_string(plant.A.rows()) + " x " + std::to_string(plant.A.cols()) + ", B " +
         std::to_string(plant.B.rows()) + " x " + std::to_string(plant.B.cols()));
  if (!(Ts > 0.0) || !std::isfinite(Ts)) fail("design_state_feedback: Ts must be > 0 s, got " + std::to_string(Ts));

  StateFeedbackDesign d;
  d.plant = plant;
  const MatrixXd C = position_selector(static_cast<int>(dof));
  const LinearModel aug = augment_integral(plant.A, plant.B, C);
  switch (spec.method) {
    case DesignMethod::pole_placement: {
      d.block_poles = block_poles(spec.poles);
      VectorXcd poles(3 * dof);
      for (Eigen::Index j = 0; j < dof; ++j) poles.segment(3 * j, 3) = d.block_poles;
      d.K = place_scaled(plant, poles);
      d.predicted_settling_time_s = settling_time(d.block_poles, spec.poles.band);
      d.predicted_overshoot = overshoot(d.block_poles);
      break;
    }
    case DesignMethod::lqr: d.K = lqr_gain(aug, spec.lqr, dof); break;
    case DesignMethod::given:
      if (spec.gains.rows() != dof || spec.gains.cols() != 3 * dof || !spec.gains.allFinite())
        fail("design_state_feedback: the given gains must be finite and dof x 3 dof = " + std::to_string(dof) + " x " +
             std::to_string(3 * dof) + ", got " + std::to_string(spec.gains.rows()) + " x " +
             std::to_string(spec.gains.cols()));
      d.K = spec.gains;
      break;
  }

  d.closed_loop_eigenvalues = sorted(Eigen::EigenSolver<MatrixXd>(aug.A - aug.B * d.K, false).eigenvalues());
  const double worst = d.closed_loop_eigenvalues.real().maxCoeff();
  if (!(worst < 0.0))
    fail("design_state_feedback: the closed loop of the linearisation is unstable (an eigenvalue has Re = " +
         std::to_string(worst) + " 1/s)");

  // The loop as DiscreteStateFeedback runs it: u_k = -Kx x_k - Kxi xi_k on the ZOH plant, and
  // xi_{k+1} = xi_k - Ts C x_k (deviations, constant reference).
  const LinearModel zoh = discretize_zoh(plant.A, plant.B, Ts);
  const Eigen::Index n = 2 * dof;
  MatrixXd loop = MatrixXd::Identity(n + dof, n + dof);
  loop.topLeftCorner(n, n) = zoh.A - zoh.B * d.K.leftCols(n);
  loop.topRightCorner(n, dof) = -zoh.B * d.K.rightCols(dof);
  loop.bottomLeftCorner(dof, n) = -Ts * C;
  d.discrete_spectral_radius = Eigen::EigenSolver<MatrixXd>(loop, false).eigenvalues().cwiseAbs().maxCoeff();
  if (!(d.discrete_spectral_radius < 1.0))
    fail("design_state_feedback: the loop is unstable at Ts = " + std::to_string(Ts) + " s (spectral radius " +
         std::to_string(d.discrete_spectral_radius) + "): the closed-loop poles are too fast for the loop rate");
  return d;
}

StateFeedbackDesign design_state_feedback(const robots::RobotModel& model, const StateFeedbackDesignSpec& spec,
                                          double Ts) {
  const int dof = model.dof();
  if (spec.q0.size() != 0 && spec.q0.size() != dof)
    fail("design_state_feedback: the operating point needs one entry per joint (" + std::to_string(dof) + "), got " +
         std::to_string(spec.q0.size()));
  const JointVector q0 = spec.q0.size() ? JointVector(spec.q0) : JointVector(JointVector::Zero(dof));
  const JointVector tau0 = model.gravity(q0);
  StateFeedbackDesign d = design_state_feedback(linearize(model, q0, JointVector::Zero(dof), tau0), spec, Ts);
  d.q0 = q0;
  d.tau0 = tau0;
  return d;
}

DiscreteStateFeedbackConfig feedback_config(const StateFeedbackDesign& design, double Ts,
                                            std::optional<VectorXd> tau_max) {
  DiscreteStateFeedbackConfig c;
  c.K = design.K;
  c.sample_time_s = Ts;
  c.q0 = design.q0;
  c.tau0 = design.tau0;
  c.tau_max = std::move(tau_max);
  return c;
}

namespace {
nlohmann::json matrix_json(const MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) rows.push_back(vector_json(M.row(i).transpose()));
  return rows;
}

MatrixXd matrix_of(const nlohmann::json& rows, const char* what) {
  if (!rows.is_array() || rows.empty() || !rows[0].is_array())
    throw std::invalid_argument(std::string("design json: '") + what + "' is not a matrix");
  MatrixXd M(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != rows[0].size())
      throw std::invalid_argument(std::string("design json: '") + what + "' has rows of different lengths");
    for (std::size_t j = 0; j < rows[i].size(); ++j)
      M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j].get<double>();
  }
  return M;
}

VectorXd vector_of(const nlohmann::json& v, const char* what) {
  if (!v.is_array()) throw std::invalid_argument(std::string("design json: '") + what + "' is not a vector");
  const auto x = v.get<std::vector<double>>();
  return Eigen::Map<const VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
}
}  // namespace

StateFeedbackDesign design_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("design json: not an object");
  for (const char* key : {"A", "B", "K", "q0", "tau0"})
    if (!j.contains(key)) throw std::invalid_argument(std::string("design json: no '") + key + "'");
  StateFeedbackDesign d;
  d.plant.A = matrix_of(j["A"], "A");
  d.plant.B = matrix_of(j["B"], "B");
  d.K = matrix_of(j["K"], "K");
  d.q0 = vector_of(j["q0"], "q0");
  d.tau0 = vector_of(j["tau0"], "tau0");
  const Eigen::Index n = d.K.rows();  // q0 and tau0 are empty for a design from a bare linear model
  if (d.plant.A.rows() != 2 * n || d.plant.A.cols() != 2 * n || d.plant.B.rows() != 2 * n || d.plant.B.cols() != n ||
      d.K.cols() != 3 * n || (d.q0.size() != 0 && d.q0.size() != n) || (d.tau0.size() != 0 && d.tau0.size() != n))
    throw std::invalid_argument("design json: A, B, K, q0, tau0 have inconsistent sizes");
  return d;
}

nlohmann::json to_json(const StateFeedbackDesign& d) {
  nlohmann::json j = {{"A", matrix_json(d.plant.A)},
                      {"B", matrix_json(d.plant.B)},
                      {"K", matrix_json(d.K)},
                      {"poles", complex_json(d.closed_loop_eigenvalues)},
                      {"block_poles", complex_json(d.block_poles)},
                      {"q0", vector_json(d.q0)},
                      {"tau0", vector_json(d.tau0)},
                      {"discrete_spectral_radius", d.discrete_spectral_radius},
                      {"predicted_settling_time_s", nullptr},
                      {"predicted_overshoot", nullptr}};
  if (d.predicted_settling_time_s) j["predicted_settling_time_s"] = *d.predicted_settling_time_s;
  if (d.predicted_overshoot) j["predicted_overshoot"] = *d.predicted_overshoot;
  return j;
}

}  // namespace teleop::control
