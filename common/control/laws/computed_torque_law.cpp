// Computed torque (inverse dynamics): e'' + Kd e' + Kp e = 0 with an exact model.
#include <nlohmann/json.hpp>

#include "config/fields.hpp"
#include "control/laws/builtin_laws.hpp"
#include "control/laws/law_registry.hpp"

namespace teleop::control::laws {
namespace {

class ComputedTorque : public ControlLaw {
 public:
  ComputedTorque(const robots::RobotModel& model, ComputedTorqueGains gains)
      : model_(model), gains_(std::move(gains)), zero_(JointVector::Zero(model.dof())) {}
  std::string name() const override { return "computed_torque"; }
  JointVector compute(const JointVector& q, const JointVector& dq, const JointVector& qd, const JointVector& dqd,
                      bool&) override {
    return computed_torque(model_, gains_, q, dq, qd, dqd, zero_);  // references carry no acceleration
  }
  void report(nlohmann::json& design) const override {
    design["kp_per_s2"] = std::vector<double>(gains_.kp.begin(), gains_.kp.end());
    design["kd_per_s"] = std::vector<double>(gains_.kd.begin(), gains_.kd.end());
  }

 private:
  const robots::RobotModel& model_;
  ComputedTorqueGains gains_;
  JointVector zero_;
};

std::shared_ptr<const config::LawSettings> parse_computed_torque(config::Fields& f, const LawSectionContext& ctx) {
  auto ct = std::make_shared<ComputedTorqueSettings>();
  if (f.has("settling_time_s")) {
    config::reject_keys(f, {"kp", "kd"}, "not allowed with settling_time_s (the gains follow from it)");
    ct->settling_time_s = f.number("settling_time_s");
    config::require(ct->settling_time_s > 0, f, "settling_time_s", "must be > 0 s", config::fmt_num(ct->settling_time_s));
    ct->band = config::in_unit_interval(f, "band", ct->band);
    return ct;
  }
  config::reject_keys(f, {"band"}, "applies with settling_time_s only");
  if (!f.has("kp") && !f.has("kd")) f.fail(f.child_path("settling_time_s"), "is required (or give kp and kd)", "");
  ct->kp_per_s2 = config::per_joint(f, "kp", ctx.dof, 0.0, true);
  ct->kd_per_s = config::per_joint(f, "kd", ctx.dof, 0.0, false);
  return ct;
}

std::unique_ptr<ControlLaw> build_computed_torque(const LawBuildContext& ctx) {
  const auto& ct = settings_of<ComputedTorqueSettings>(ctx);
  if (ct.settling_time_s <= 0)
    return make_computed_torque_law(ctx.model, {joint_vector(ct.kp_per_s2), joint_vector(ct.kd_per_s)});
  // Exact model, no saturation: a step settles into the band in exactly ts.
  struct Exact final : public ComputedTorque {
    Exact(const robots::RobotModel& m, ComputedTorqueGains g, double ts, double band)
        : ComputedTorque(m, std::move(g)), ts_(ts), band_(band) {}
    void report(nlohmann::json& design) const override {
      design["predicted_settling_time_s"] = ts_;
      design["band"] = band_;
      ComputedTorque::report(design);
    }
    double ts_, band_;
  };
  return std::make_unique<Exact>(ctx.model, critically_damped_gains(ctx.model.dof(), ct.settling_time_s, ct.band),
                                 ct.settling_time_s, ct.band);
}

/// settling_time_s (and band), or kp and kd (what parse_computed_torque() reads).
std::vector<config::schema::Node> schema_computed_torque() {
  using config::schema::Type;
  using config::schema::absent;
  using config::schema::present;
  return {{.key = "settling_time_s", .type = Type::number, .default_note = "none: kp and kd given", .unit = "s",
           .range = "(0, 100]", .meaning = "critically damped error dynamics entering the band exactly at ts"},
          {.key = "band", .type = Type::number, .fallback = ComputedTorqueSettings{}.band, .range = "(0, 1)",
           .meaning = "settling band of settling_time_s", .when = {present("settling_time_s")}},
          {.key = "kp", .type = Type::per_joint, .required = true, .unit = "1/s^2", .range = "(0, 1e6]",
           .meaning = "Kp per joint", .when = {absent("settling_time_s")}},
          {.key = "kd", .type = Type::per_joint, .required = true, .unit = "1/s", .range = "[0, 2000]",
           .meaning = "Kd per joint", .when = {absent("settling_time_s")}}};
}

}  // namespace

std::unique_ptr<ControlLaw> make_computed_torque_law(const robots::RobotModel& model, ComputedTorqueGains gains) {
  if (gains.kp.size() != model.dof() || gains.kd.size() != model.dof())
    throw std::invalid_argument("computed torque: the gains need one entry per joint");
  return std::make_unique<ComputedTorque>(model, std::move(gains));
}

void register_computed_torque_law(core::Registry<LawEntry>& registry) {
  registry.add({.name = "computed_torque",
                .schema = schema_computed_torque,
                .parse = parse_computed_torque,
                .build = build_computed_torque});
}

}  // namespace teleop::control::laws
