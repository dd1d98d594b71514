// PD plus gravity compensation (seed 002 eq. 2.2), literal and tracking forms: the laws a station's
// local loop may run, and the ones the controller's predictor is built around.
#include <nlohmann/json.hpp>

#include "config/fields.hpp"
#include "control/laws/builtin_laws.hpp"
#include "control/laws/law_registry.hpp"

namespace teleop::control {
namespace laws {
namespace {

/// The predictor (control/predictor.hpp) models PD+G: the one fact both the entry and the law say.
constexpr bool kSupportsPredictor = true;

class PdGravity final : public ControlLaw {
 public:
  PdGravity(const robots::RobotModel& model, PdForm form, PdGains gains)
      : model_(model), form_(form), gains_(std::move(gains)) {}
  std::string name() const override {
    return form_ == PdForm::literal ? "pd_gravity_literal" : "pd_gravity_tracking";
  }
  JointVector compute(const JointVector& q, const JointVector& dq, const JointVector& qd, const JointVector& dqd,
                      bool&) override {
    return pd_gravity(form_, gains_, q, dq, qd, dqd, model_.gravity(q));
  }
  void report(nlohmann::json&) const override {}
  bool supports_predictor() const override { return kSupportsPredictor; }

 private:
  const robots::RobotModel& model_;
  PdForm form_;
  PdGains gains_;
};

/// kp and kd per joint (what parse_pd() reads).
std::vector<config::schema::Node> pd_schema() {
  using config::schema::Type;
  return {{.key = "kp", .type = Type::per_joint, .required = true, .unit = "N m/rad", .range = "(0, 10000]",
           .meaning = "proportional gain per joint"},
          {.key = "kd", .type = Type::per_joint, .required = true, .unit = "N m s/rad", .range = "[0, 1000]",
           .meaning = "damping gain per joint"}};
}

std::shared_ptr<const config::LawSettings> parse_pd(config::Fields& f, const LawSectionContext& ctx) {
  auto s = std::make_shared<PdGravitySettings>();
  s->kp_nm_per_rad = config::per_joint(f, "kp", ctx.dof, 0.0, true);
  s->kd_nms_per_rad = config::per_joint(f, "kd", ctx.dof, 0.0, false);
  return s;
}

LawEntry pd_entry(std::string_view name, PdForm form) {
  return {.name = name,
          .runs_in_station = true,
          .supports_predictor = kSupportsPredictor,
          .schema = pd_schema,
          .parse = parse_pd,
          .build = [form](const LawBuildContext& ctx) {
            const auto& s = settings_of<PdGravitySettings>(ctx);
            return make_pd_gravity_law(ctx.model, form, {joint_vector(s.kp_nm_per_rad), joint_vector(s.kd_nms_per_rad)});
          }};
}

}  // namespace

std::unique_ptr<ControlLaw> make_pd_gravity_law(const robots::RobotModel& model, PdForm form, PdGains gains) {
  if (gains.kp.size() != model.dof() || gains.kd.size() != model.dof())
    throw std::invalid_argument("PD+G: the gains need one entry per joint");
  return std::make_unique<PdGravity>(model, form, std::move(gains));
}

void register_pd_gravity_laws(core::Registry<LawEntry>& registry) {
  registry.add(pd_entry("pd_gravity_literal", PdForm::literal));
  registry.add(pd_entry("pd_gravity_tracking", PdForm::tracking));
}

}  // namespace laws
}  // namespace teleop::control
