// State feedback with integral action designed on the linearisation (seed 000 chapter 3):
// tau = tau0 - Kq (q - q0) - Kdq dq - Kxi xi, xi' = qd - q, run by DiscreteStateFeedback.
#include <nlohmann/json.hpp>

#include "config/scenario.hpp"
#include "control/law_registry.hpp"
#include "control/laws/builtin_laws.hpp"

namespace teleop::control {
namespace {

class StateFeedbackIntegral final : public ControlLaw {
 public:
  explicit StateFeedbackIntegral(const DiscreteStateFeedbackConfig& config)
      : feedback_(config), tau_max_(config.tau_max) {}
  std::string name() const override { return "state_feedback_integral"; }
  JointVector compute(const JointVector& q, const JointVector& dq, const JointVector& qd, const JointVector&,
                      bool& clipped) override {
    const JointVector tau = feedback_.update(q, dq, qd);
    // With limits update() has clamped already (its anti-windup needs them): an output sitting on
    // its limit was cut.
    clipped = tau_max_ && (tau.cwiseAbs().array() >= tau_max_->array()).any();
    return tau;
  }
  std::vector<std::string> csv_columns() const override {
    std::vector<std::string> c;
    for (int i = 0; i < feedback_.dof(); ++i) c.push_back("xi" + std::to_string(i));
    return c;
  }
  void csv_values(JointVector& out) const override { out = feedback_.integral(); }
  void report(nlohmann::json& design) const override { design.update(report_); }
  std::vector<std::string> startup_log() const override {
    if (report_.is_null()) return {};
    return {"K = " + report_["K"].dump(), "closed-loop eigenvalues [re, im] 1/s = " + report_["poles"].dump()};
  }
  const DiscreteStateFeedback* state_feedback() const override { return &feedback_; }
  nlohmann::json report_;  ///< filled by the registry's builder (the design it came from)

 private:
  DiscreteStateFeedback feedback_;
  std::optional<VectorXd> tau_max_;
};

std::unique_ptr<ControlLaw> build_state_feedback(const LawBuildContext& ctx) {
  const auto& sf = *ctx.law.state_feedback;
  const auto spec = laws::design_spec(sf);
  StateFeedbackDesign d;
  try {
    d = design_state_feedback(ctx.model, spec, ctx.sample_time_s);
  } catch (const std::invalid_argument& e) {
    throw config::ScenarioError(ctx.where + ": the state_feedback_integral design failed: " + e.what());
  }
  auto law = std::make_unique<StateFeedbackIntegral>(
      feedback_config(d, ctx.sample_time_s, Eigen::VectorXd(ctx.model.limits().tau_max)));
  auto& r = law->report_;
  r["method"] = std::string(to_name(sf.design));
  if (sf.design == DesignMethod::pole_placement) {
    r["settling_time_s"] = sf.settling_time_s;
    r["band"] = sf.band;
  }
  r.update(to_json(d));
  return law;
}

}  // namespace

std::unique_ptr<ControlLaw> make_state_feedback_law(const DiscreteStateFeedbackConfig& config) {
  return std::make_unique<StateFeedbackIntegral>(config);
}

namespace laws {

JointVector joint_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

StateFeedbackDesignSpec design_spec(const config::StateFeedbackLawConfig& c) {
  StateFeedbackDesignSpec spec;
  spec.q0 = joint_vector(c.operating_point);
  switch (c.design) {
    case DesignMethod::pole_placement:
      spec.method = DesignMethod::pole_placement;
      spec.poles = {c.poles, c.settling_time_s, c.overshoot, c.band};
      break;
    case DesignMethod::lqr:
      spec.method = DesignMethod::lqr;
      spec.lqr = {joint_vector(c.lqr_q_position), joint_vector(c.lqr_q_velocity), joint_vector(c.lqr_q_integral),
                  joint_vector(c.lqr_r)};
      break;
    case DesignMethod::given: {
      spec.method = DesignMethod::given;
      const auto rows = static_cast<Eigen::Index>(c.gains.size());
      spec.gains.resize(rows, rows ? static_cast<Eigen::Index>(c.gains[0].size()) : 0);
      for (Eigen::Index i = 0; i < rows; ++i)
        spec.gains.row(i) = Eigen::Map<const Eigen::RowVectorXd>(c.gains[static_cast<size_t>(i)].data(),
                                                                 spec.gains.cols());
      break;
    }
  }
  return spec;
}

StateFeedbackDesign checked_design(const LinearModel& plant, const StateFeedbackDesignSpec& spec, double Ts,
                                   const std::string& where, const std::string& law) {
  try {
    return design_state_feedback(plant, spec, Ts);
  } catch (const std::invalid_argument& e) {
    throw config::ScenarioError(where + ": the " + law + " design failed: " + e.what());
  }
}

/// The design keys (read by the scenario loader: config::parse_state_feedback_section).
LawEntry state_feedback_integral_law() {
  return {"state_feedback_integral", false, nullptr, config::schema::state_feedback_design, build_state_feedback};
}

}  // namespace laws
}  // namespace teleop::control
