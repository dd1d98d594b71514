// State feedback with integral action designed on the linearisation (seed 000 chapter 3):
// tau = tau0 - Kq (q - q0) - Kdq dq - Kxi xi, xi' = qd - q, run by DiscreteStateFeedback.
#include <nlohmann/json.hpp>

#include "config/fields.hpp"
#include "control/laws/builtin_laws.hpp"
#include "control/laws/law_registry.hpp"

namespace teleop::control::laws {
namespace {

/// The integrator state the law adds to the controller's CSV.
constexpr runfolder::ColumnSpec kXiColumns[] = {
    {"xi", runfolder::Repeat::per_joint, runfolder::ColumnType::real, "rad s",
     "integrator state after this tick, xi += Ts (qd - q)"},
};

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
    for (const auto& column : runfolder::expand(kXiColumns, feedback_.dof())) c.push_back(column.name);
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

std::shared_ptr<const config::LawSettings> parse_state_feedback(config::Fields& f, const LawSectionContext& ctx) {
  auto s = std::make_shared<StateFeedbackIntegralSettings>();
  s->design = parse_state_feedback_design(f, ctx.robot);
  return s;
}

std::unique_ptr<ControlLaw> build_state_feedback(const LawBuildContext& ctx) {
  const auto& sf = settings_of<StateFeedbackIntegralSettings>(ctx).design;
  const auto spec = design_spec(sf);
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

StateFeedbackDesignConfig parse_state_feedback_design(config::Fields& f, const config::RobotConfig& robot) {
  using namespace config;  // the typed readers
  using SF = StateFeedbackDesignConfig;
  SF sf;
  sf.operating_point = joint_positions(f, "operating_point", robot.model, robot.initial_q);
  const int dof = static_cast<int>(sf.operating_point.size());
  if (f.has("gains")) {
    reject_keys(f, {"design", "poles", "settling_time_s", "overshoot", "band", "lqr"},
                "not allowed with gains (the gains are given, nothing is designed)");
    sf.design = DesignMethod::given;
    sf.gains = f.matrix("gains", dof, 3 * dof);
    return sf;
  }
  // `given` is not a value of `design`: it is what `gains` means.
  const bool lqr = choice(f, "design", {"pole_placement", "lqr"}, "design", "pole_placement") == 1;
  sf.design = lqr ? DesignMethod::lqr : DesignMethod::pole_placement;
  if (lqr) {
    reject_keys(f, {"poles", "settling_time_s", "overshoot", "band"},
                "applies to design: pole_placement only (design is lqr)");
    auto l = f.map("lqr");
    sf.lqr_q_position = per_joint(l, "q_position", dof, 0.0, false);
    sf.lqr_q_velocity = per_joint(l, "q_velocity", dof, 0.0, false);
    sf.lqr_q_integral = per_joint(l, "q_integral", dof, 0.0, false);
    sf.lqr_r = per_joint(l, "r", dof, 0.0, true);
    l.finish();
    return sf;
  }
  reject_keys(f, {"lqr"}, "applies to design: lqr only (design is pole_placement)");
  sf.poles = enum_field<PoleSetKind>(f, "poles", "pole set", PoleSetKind::critically_damped);
  sf.settling_time_s = f.number("settling_time_s");
  require(sf.settling_time_s > 0, f, "settling_time_s", "must be > 0 s", fmt_num(sf.settling_time_s));
  if (sf.poles == PoleSetKind::underdamped || sf.poles == PoleSetKind::exact_underdamped)
    sf.overshoot = in_unit_interval(f, "overshoot");
  else
    reject_keys(f, {"overshoot"}, "applies to the underdamped pole sets only (poles is " + std::string(to_name(sf.poles)) + ")");
  sf.band = in_unit_interval(f, "band", sf.band);
  return sf;
}

JointVector joint_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

StateFeedbackDesignSpec design_spec(const StateFeedbackDesignConfig& c) {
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

/// The design keys, as parse_state_feedback_design() reads them.
std::vector<config::schema::Node> state_feedback_design_schema() {
  using namespace config::schema;
  const StateFeedbackDesignConfig d;
  const When no_gains = absent("gains");
  const When placed = is("design", {DesignMethod::pole_placement});
  std::vector<std::string> designs;  // `given` is no value of `design`: it is what `gains` means
  for (auto design : {DesignMethod::pole_placement, DesignMethod::lqr}) designs.push_back(name(design));
  auto weights = [](std::string key, std::string unit, std::string range, std::string of) {
    return Node{.key = std::move(key), .type = Type::per_joint, .required = true, .unit = std::move(unit),
                .range = std::move(range), .meaning = "diagonal LQR weight of " + of};
  };
  return {
      {.key = "operating_point", .type = Type::per_joint, .default_note = "the robot's initial_q", .unit = "rad",
       .range = "inside the joint limits", .meaning = "q0 of the linearisation"},
      {.key = "design", .type = Type::enumeration, .fallback = name(d.design),
       .meaning = "pole_placement: the block of `poles` per joint; lqr: continuous LQR", .names = designs,
       .when = {no_gains}},
      {.key = "poles", .type = Type::enumeration, .fallback = name(d.poles),
       .meaning = "the 3-pole block placed per joint (docs/state_space.md)", .names = names_of<PoleSetKind>(),
       .when = {no_gains, placed}},
      {.key = "settling_time_s", .type = Type::number, .required = true, .unit = "s", .range = "(0, 100]",
       .meaning = "ts of the block", .when = {no_gains, placed}},
      {.key = "overshoot", .type = Type::number, .required = true, .range = "(0, 1)", .meaning = "Mp of the block",
       .when = {no_gains, placed, is("poles", {PoleSetKind::underdamped, PoleSetKind::exact_underdamped})}},
      {.key = "band", .type = Type::number, .fallback = d.band, .range = "(0, 1)",
       .meaning = "settling band of the exact kinds and of the prediction", .when = {no_gains, placed}},
      {.key = "lqr", .type = Type::mapping, .required = true, .meaning = "the LQR weights",
       .when = {no_gains, is("design", {DesignMethod::lqr})},
       .children = {weights("q_position", "1/rad^2", "[0, 1e12]", "q - q0"),
                    weights("q_velocity", "s^2/rad^2", "[0, 1e12]", "dq"),
                    weights("q_integral", "1/(rad s)^2", "[0, 1e12]", "the integral"),
                    weights("r", "1/(N m)^2", "[1e-12, 1e12]", "tau")}},
      {.key = "gains", .type = Type::matrix, .default_note = "none: designed", .range = "[-1e7, 1e7]",
       .meaning = "K = [Kq Kdq Kxi] given, dof rows of 3 dof numbers; then nothing is designed"},
  };
}

void register_state_feedback_integral_law(core::Registry<LawEntry>& registry) {
  registry.add({.name = "state_feedback_integral",
                .schema = state_feedback_design_schema,
                .parse = parse_state_feedback,
                .build = build_state_feedback,
                .columns = kXiColumns});
}

}  // namespace teleop::control::laws
