// `kind: controller`: law, reference and state links, command topic, predictor.
#include "config/fields.hpp"
#include "config/sections.hpp"

namespace teleop::config {

void parse_controller(Fields& f, ServiceConfig& svc, const Scenario& s, int dof) {
  const std::string& r = svc.robot;
  svc.control = parse_law(f.map("control"), dof, &s.robots.at(r));
  svc.state_in = parse_link(f, "state", r + "/measured_js");
  svc.command_topic = f.string("command_topic", r + "/servo_jf");
  auto ref = f.map("reference");
  svc.reference_space = enum_field<ServiceConfig::ReferenceSpace>(ref, "space", "reference space", svc.reference_space);
  svc.reference_in.topic = ref.string("topic");
  {
    auto q = qos(ref, "qos", "control");
    svc.reference_in.qos = q.name;
    svc.reference_in.qos_profile = q.profile;
  }
  svc.reference_in.latency = parse_latency(ref, "latency");
  if (svc.reference_space == ServiceConfig::ReferenceSpace::joint) {
    reject_keys(ref, {"scale", "offset_m"}, "not allowed with space: joint (the reference is qd itself)");
  } else {
    svc.reference_scale = ref.number("scale", svc.reference_scale);
    require(svc.reference_scale > 0, ref, "scale", "must be > 0", fmt_num(svc.reference_scale));
    if (ref.has("offset_m") && ref.node()["offset_m"].IsScalar()) {
      const auto word = ref.string("offset_m");
      require(word == "home", ref, "offset_m", "must be [x, y, z] or 'home'", word);
      svc.reference_offset_home = true;
    } else {
      svc.reference_offset_m = ref.vector3("offset_m", Vector3::Zero());
    }
  }
  ref.finish();
  if (f.has("predictor")) {
    // The Krstic predictor and its correction are built around PD+G (docs/predictor.md).
    require(svc.control->pd_gravity(), f, "predictor", "runs with the pd_gravity_* laws only, not with control.law",
            svc.control->name);
    svc.predictor = parse_predictor(f.map("predictor"));
  } else {
    f.raw("predictor");
  }
}

}  // namespace teleop::config
