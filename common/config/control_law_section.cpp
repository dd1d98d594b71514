// The `control` section of stations and controllers: the law by its registry name (control/law_registry.hpp) and
// the built-in laws' keys.
#include "config/fields.hpp"
#include "config/sections.hpp"
#include "control/law_registry.hpp"

namespace teleop::config {

StateFeedbackLawConfig parse_state_feedback_section(Fields& f, const RobotConfig& robot) {
  using SF = StateFeedbackLawConfig;
  SF sf;
  sf.operating_point = joint_positions(f, "operating_point", robot.model, robot.initial_q);
  const int dof = static_cast<int>(sf.operating_point.size());
  if (f.has("gains")) {
    reject_keys(f, {"design", "poles", "settling_time_s", "overshoot", "band", "lqr"},
                "not allowed with gains (the gains are given, nothing is designed)");
    sf.design = control::DesignMethod::given;
    sf.gains = f.matrix("gains", dof, 3 * dof);
    return sf;
  }
  // `given` is not a value of `design`: it is what `gains` means.
  const bool lqr = choice(f, "design", {"pole_placement", "lqr"}, "design", "pole_placement") == 1;
  sf.design = lqr ? control::DesignMethod::lqr : control::DesignMethod::pole_placement;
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
  sf.poles = enum_field<control::PoleSetKind>(f, "poles", "pole set", control::PoleSetKind::critically_damped);
  sf.settling_time_s = f.number("settling_time_s");
  require(sf.settling_time_s > 0, f, "settling_time_s", "must be > 0 s", fmt_num(sf.settling_time_s));
  if (sf.poles == control::PoleSetKind::underdamped || sf.poles == control::PoleSetKind::exact_underdamped)
    sf.overshoot = in_unit_interval(f, "overshoot");
  else
    reject_keys(f, {"overshoot"}, "applies to the underdamped pole sets only (poles is " + std::string(to_name(sf.poles)) + ")");
  sf.band = in_unit_interval(f, "band", sf.band);
  return sf;
}

namespace {

ComputedTorqueLawConfig parse_computed_torque(Fields& f, int dof) {
  ComputedTorqueLawConfig ct;
  if (f.has("settling_time_s")) {
    reject_keys(f, {"kp", "kd"}, "not allowed with settling_time_s (the gains follow from it)");
    ct.settling_time_s = f.number("settling_time_s");
    require(ct.settling_time_s > 0, f, "settling_time_s", "must be > 0 s", fmt_num(ct.settling_time_s));
    ct.band = in_unit_interval(f, "band", ct.band);
    return ct;
  }
  reject_keys(f, {"band"}, "applies with settling_time_s only");
  if (!f.has("kp") && !f.has("kd")) f.fail(f.child_path("settling_time_s"), "is required (or give kp and kd)", "");
  ct.kp_per_s2 = per_joint(f, "kp", dof, 0.0, true);
  ct.kd_per_s = per_joint(f, "kd", dof, 0.0, false);
  return ct;
}

}  // namespace

/// A control law. `controlled` is the robot a controller commands (nullptr for a station's local
/// loop, which runs the PD+G laws only).
ControlLawConfig parse_law(Fields f, int dof, const RobotConfig* controlled) {
  using Form = ControlLawConfig::Form;
  ControlLawConfig law;
  std::vector<std::string> names;  // control::law_registry()'s order; a station runs the PD+G laws only
  for (const auto& entry : control::law_registry())
    if (controlled || entry.runs_in_station) names.emplace_back(entry.name);
  law.name = names[choice(f, "law", names, controlled ? "control law" : "control law of a station")];
  const control::LawEntry& entry = *control::find_law(law.name);
  law.form = Form::registered;
  for (auto form : {Form::literal, Form::tracking, Form::state_feedback_integral, Form::computed_torque})
    if (law.name == to_string(form)) law.form = form;
  switch (law.form) {
    case Form::state_feedback_integral: law.state_feedback = parse_state_feedback_section(f, *controlled); break;
    case Form::computed_torque: law.computed_torque = parse_computed_torque(f, dof); break;
    case Form::registered: law.settings = entry.parse(f, *controlled); break;
    default:
      law.kp_nm_per_rad = per_joint(f, "kp", dof, 0.0, true);
      law.kd_nms_per_rad = per_joint(f, "kd", dof, 0.0, false);
  }
  f.finish();
  return law;
}

const char* to_string(ControlLawConfig::Form form) {
  switch (form) {
    case ControlLawConfig::Form::literal: return "pd_gravity_literal";
    case ControlLawConfig::Form::tracking: return "pd_gravity_tracking";
    case ControlLawConfig::Form::state_feedback_integral: return "state_feedback_integral";
    case ControlLawConfig::Form::computed_torque: return "computed_torque";
    case ControlLawConfig::Form::registered: return "registered";
  }
  return "?";
}

}  // namespace teleop::config
