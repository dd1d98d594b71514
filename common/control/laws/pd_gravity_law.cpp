// PD plus gravity compensation (seed 002 eq. 2.2), literal and tracking forms.
#include <nlohmann/json.hpp>

#include "control/law_registry.hpp"
#include "control/laws/builtin_laws.hpp"

namespace teleop::control {
namespace {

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
  bool supports_predictor() const override { return true; }

 private:
  const robots::RobotModel& model_;
  PdForm form_;
  PdGains gains_;
};

/// kp and kd per joint (read by the scenario loader: config::ControlLawConfig's own keys).
std::vector<config::schema::Node> pd_schema() {
  using config::schema::Type;
  return {{.key = "kp", .type = Type::per_joint, .required = true, .unit = "N m/rad", .range = "(0, 10000]",
           .meaning = "proportional gain per joint"},
          {.key = "kd", .type = Type::per_joint, .required = true, .unit = "N m s/rad", .range = "[0, 1000]",
           .meaning = "damping gain per joint"}};
}

LawEntry pd_entry(std::string_view name, PdForm form) {
  return {name, true, nullptr, pd_schema, [form](const LawBuildContext& ctx) {
            return make_pd_gravity_law(ctx.model, form,
                                       {laws::joint_vector(ctx.law.kp_nm_per_rad),
                                        laws::joint_vector(ctx.law.kd_nms_per_rad)});
          }};
}

}  // namespace

std::unique_ptr<ControlLaw> make_pd_gravity_law(const robots::RobotModel& model, PdForm form, PdGains gains) {
  return std::make_unique<PdGravity>(model, form, std::move(gains));
}

namespace laws {
LawEntry pd_gravity_literal_law() { return pd_entry("pd_gravity_literal", PdForm::literal); }
LawEntry pd_gravity_tracking_law() { return pd_entry("pd_gravity_tracking", PdForm::tracking); }
}  // namespace laws

}  // namespace teleop::control
