// Seed 002 Appendix A: integral control via linearisation (u = -k1 x - k2 sigma, sigma' = y - r),
// its config section, its rank check (eq. A.14) at load, and its registration.
//
// Tracking form. The seed's design stabilises the equilibrium (x_ss, sigma_ss) of a constant r; its
// closed loop is xi_d' = (Lambda - beta kappa) xi_d with xi_d = [x - x_ss; sigma - sigma_ss]. For a
// moving reference the law takes x_ss = [qd; dqd] (the joint target the controller gets from the
// inverse kinematics of position and velocity, as the seed does):
//   tau = g - k1 [q - qd; dq - dqd] - k2 sigma,   sigma_{k+1} = sigma_k + Ts (q_k - qd_k),
// where u_ss - k2 sigma_ss is what the integrator settles to. For a constant qd this is the seed's
// law exactly (k1 x_ss is a constant the integrator absorbs).
//
// Gravity. With gravity, u_ss = G(q_ss) depends on the posture. `gravity: feedforward` (default)
// adds g = G(q) of the controller's model and designs kappa on the linearisation of the
// gravity-compensated robot (u = tau - G(q)), so the integrator only has to absorb model error and
// friction. `gravity: operating_point` adds g = G(q0) and designs on the linearisation with gravity
// at q0 (its stiffness dG/dq in A): the integrator absorbs G(q) - G(q0) as the posture moves away.
#include "control/laws/linearized_integral.hpp"

#include <Eigen/QR>
#include <nlohmann/json.hpp>

#include "config/fields.hpp"
#include "control/laws/law_registry.hpp"

namespace teleop::control::laws {

int rank_condition_a14(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double tol) {
  const auto n = A.rows(), p = B.cols();
  if (A.cols() != n || B.rows() != n || C.cols() != n || C.rows() != B.cols())
    throw std::invalid_argument("rank_condition_a14: A must be n x n, B n x p, C p x n");
  MatrixXd M = MatrixXd::Zero(n + C.rows(), n + p);
  M.topLeftCorner(n, n) = A;
  M.topRightCorner(n, p) = B;
  M.bottomLeftCorner(C.rows(), n) = C;
  Eigen::ColPivHouseholderQR<MatrixXd> qr(M);
  qr.setThreshold(tol);
  return static_cast<int>(qr.rank());
}

LinearModel integral_design_plant(const robots::RobotModel& model, const JointVector& q0, GravityHandling gravity) {
  const int n = model.dof();
  const JointVector zero = JointVector::Zero(n);
  if (gravity == GravityHandling::operating_point) return linearize(model, q0, zero, model.gravity(q0));
  // u = tau - G(q): the robot as the law sees it once G(q) is fed forward.
  const DynamicsFunction f = [&model, n](const VectorXd& x, const VectorXd& u) {
    const JointVector q = x.head(n), dq = x.tail(n);
    VectorXd dx(2 * n);
    dx << dq, model.forward_dynamics(q, dq, JointVector(u) + model.gravity(q));
    return dx;
  };
  VectorXd x0 = VectorXd::Zero(2 * n);
  x0.head(n) = q0;
  return linearize(f, x0, VectorXd::Zero(n));
}

namespace {

constexpr const char* kName = "linearized_integral";

/// The integrator state the law adds to the controller's CSV.
constexpr runfolder::ColumnSpec kSigmaColumns[] = {
    {"sigma", runfolder::Repeat::per_joint, runfolder::ColumnType::real, "rad s",
     "integrator state after this tick, sigma += Ts (q - qd) (seed 002 App. A)"},
};

class LinearizedIntegral final : public ControlLaw {
 public:
  LinearizedIntegral(const robots::RobotModel& model, const MatrixXd& k1, const MatrixXd& k2, double Ts,
                     GravityHandling gravity, const JointVector& tau0)
      : model_(model), n_(model.dof()), ts_(Ts), gravity_(gravity), tau0_(tau0),
        tau_max_(model.limits().tau_max), sigma_(JointVector::Zero(model.dof())) {
    k1q_ = k1.leftCols(n_);
    k1dq_ = k1.rightCols(n_);
    k2_ = k2;
  }
  std::string name() const override { return kName; }
  JointVector compute(const JointVector& q, const JointVector& dq, const JointVector& qd, const JointVector& dqd,
                      bool& clipped) override {
    JointVector tau = gravity_ == GravityHandling::feedforward ? model_.gravity(q) : tau0_;
    const JointVector e = q - qd;
    tau.noalias() -= k1q_ * e;
    tau.noalias() -= k1dq_ * (dq - dqd);
    tau.noalias() -= k2_ * sigma_;
    // Conditional integration against wind-up: sigma_j holds while its increment (-k2 e Ts on tau)
    // would push an output further past its limit.
    for (int j = 0; j < n_; ++j) {
      bool hold = false;
      for (int i = 0; i < n_; ++i) {
        const double push = -k2_(i, j) * e(j);
        if ((tau(i) > tau_max_(i) && push > 0.0) || (tau(i) < -tau_max_(i) && push < 0.0)) hold = true;
      }
      if (!hold) sigma_(j) += ts_ * e(j);
    }
    clipped = (tau.cwiseAbs().array() > tau_max_.array()).any();
    return tau;  // the controller saturates it to the model's limits
  }
  std::vector<std::string> csv_columns() const override {
    std::vector<std::string> c;
    for (const auto& column : runfolder::expand(kSigmaColumns, n_)) c.push_back(column.name);
    return c;
  }
  void csv_values(JointVector& out) const override { out = sigma_; }
  void report(nlohmann::json& design) const override { design.update(report_); }
  std::vector<std::string> startup_log() const override {
    return {"k1 = " + report_["k1"].dump(), "k2 = " + report_["k2"].dump(),
            "closed-loop eigenvalues [re, im] 1/s = " + report_["poles"].dump()};
  }
  nlohmann::json report_;

 private:
  const robots::RobotModel& model_;
  int n_;
  double ts_;
  GravityHandling gravity_;
  JointVector tau0_, tau_max_, sigma_;
  JointMatrix k1q_, k1dq_, k2_;
};

nlohmann::json rows(const MatrixXd& m) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::vector<double> r(static_cast<size_t>(m.cols()));
    for (Eigen::Index c = 0; c < m.cols(); ++c) r[static_cast<size_t>(c)] = m(i, c);
    j.push_back(r);
  }
  return j;
}

std::shared_ptr<const config::LawSettings> parse_linearized_integral(config::Fields& f, const LawSectionContext& ctx) {
  auto s = std::make_shared<LinearizedIntegralSettings>();
  s->gravity = config::enum_field<GravityHandling>(f, "gravity", "gravity handling", GravityHandling::feedforward);
  s->design = parse_state_feedback_design(f, ctx.robot);
  const auto model = robots::make_robot_model(ctx.robot.model);
  const JointVector q0 = joint_vector(s->design.operating_point);
  const LinearModel plant = integral_design_plant(*model, q0, s->gravity);
  const int n = static_cast<int>(plant.A.rows()), p = static_cast<int>(plant.B.cols());
  s->rank_a14 = rank_condition_a14(plant.A, plant.B, position_selector(model->dof()));
  if (s->rank_a14 != n + p)
    f.fail(f.child_path("operating_point"),
           "the integral control's rank condition (seed 002 eq. A.14) fails at this operating point: rank [A B; C 0] = " +
               std::to_string(s->rank_a14) + " < n + p = " + std::to_string(n + p),
           config::join(s->design.operating_point));
  return s;
}

/// `gravity` and the state-feedback design keys, its `gains` being kappa (what parse_linearized_integral() reads).
std::vector<config::schema::Node> schema_linearized_integral() {
  using config::schema::Type;
  auto keys = state_feedback_design_schema();
  for (auto& key : keys)
    if (key.key == "gains")
      key.meaning = "kappa = [k1 k2] given in the seed's convention (sigma = q - qd), dof rows of 3 dof numbers";
  const config::schema::Node gravity{.key = "gravity", .type = Type::enumeration,
                                     .fallback = config::schema::name(LinearizedIntegralSettings{}.gravity),
                                     .meaning = "what G(q) is left to: fed forward, or G(q0) and the integrator",
                                     .names = config::schema::names_of<GravityHandling>()};
  keys.insert(keys.begin(), gravity);
  return keys;
}

std::unique_ptr<ControlLaw> build_linearized_integral(const LawBuildContext& ctx) {
  const auto& s = settings_of<LinearizedIntegralSettings>(ctx);
  const int n = ctx.model.dof();
  StateFeedbackDesignSpec spec = design_spec(s.design);
  // Given gains are the seed's kappa = [k1 k2] (sigma = y - r); the design's K integrates r - y.
  if (spec.method == DesignMethod::given) spec.gains.rightCols(n) *= -1.0;
  const JointVector q0 = spec.q0;
  StateFeedbackDesign d =
      checked_design(integral_design_plant(ctx.model, q0, s.gravity), spec, ctx.sample_time_s, ctx.where, kName);
  d.q0 = q0;
  d.tau0 = ctx.model.gravity(q0);
  const MatrixXd k1 = d.K.leftCols(2 * n), k2 = -d.K.rightCols(n);
  auto law = std::make_unique<LinearizedIntegral>(ctx.model, k1, k2, ctx.sample_time_s, s.gravity,
                                                  JointVector(d.tau0));
  auto& r = law->report_;
  r = to_json(d);
  r["gravity"] = std::string(to_name(s.gravity));
  r["rank_a14"] = s.rank_a14;
  r["k1"] = rows(k1);
  r["k2"] = rows(k2);
  r["method"] = std::string(to_name(s.design.design));
  if (s.design.design == DesignMethod::pole_placement) {
    r["settling_time_s"] = s.design.settling_time_s;
    r["band"] = s.design.band;
  }
  return law;
}

}  // namespace

void register_linearized_integral_law(core::Registry<LawEntry>& registry) {
  registry.add({.name = kName,
                .schema = schema_linearized_integral,
                .parse = parse_linearized_integral,
                .build = build_linearized_integral,
                .columns = kSigmaColumns});
}

}  // namespace teleop::control::laws
