#include "config/scenario.hpp"
#include "config/fields.hpp"
#include "control/law_registry.hpp"
#include "robots/robot_model.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace teleop::config {

StateFeedbackLawConfig parse_state_feedback_section(Fields& f, const RobotConfig& robot) {
  using SF = StateFeedbackLawConfig;
  SF sf;
  sf.operating_point = joint_positions(f, "operating_point", robot.model, robot.initial_q);
  const int dof = static_cast<int>(sf.operating_point.size());
  if (f.has("gains")) {
    reject_keys(f, {"design", "poles", "settling_time_s", "overshoot", "band", "lqr"},
                "not allowed with gains (the gains are given, nothing is designed)");
    sf.design = SF::Design::given;
    sf.gains = f.matrix("gains", dof, 3 * dof);
    return sf;
  }
  const bool lqr = choice(f, "design", {"pole_placement", "lqr"}, "design", "pole_placement") == 1;
  sf.design = lqr ? SF::Design::lqr : SF::Design::pole_placement;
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
  // In SF::Poles' order.
  const std::vector<std::string> kinds = {"critically_damped", "underdamped", "exact_settling", "exact_underdamped"};
  const auto kind = choice(f, "poles", kinds, "pole set", kinds[0]);
  sf.poles = static_cast<SF::Poles>(kind);
  sf.settling_time_s = f.number("settling_time_s");
  require(sf.settling_time_s > 0, f, "settling_time_s", "must be > 0 s", fmt_num(sf.settling_time_s));
  if (sf.poles == SF::Poles::underdamped || sf.poles == SF::Poles::exact_underdamped)
    sf.overshoot = in_unit_interval(f, "overshoot");
  else
    reject_keys(f, {"overshoot"}, "applies to the underdamped pole sets only (poles is " + kinds[kind] + ")");
  sf.band = in_unit_interval(f, "band", 0.05);
  return sf;
}

namespace {

ComputedTorqueLawConfig parse_computed_torque(Fields& f, int dof) {
  ComputedTorqueLawConfig ct;
  if (f.has("settling_time_s")) {
    reject_keys(f, {"kp", "kd"}, "not allowed with settling_time_s (the gains follow from it)");
    ct.settling_time_s = f.number("settling_time_s");
    require(ct.settling_time_s > 0, f, "settling_time_s", "must be > 0 s", fmt_num(ct.settling_time_s));
    ct.band = in_unit_interval(f, "band", 0.05);
    return ct;
  }
  reject_keys(f, {"band"}, "applies with settling_time_s only");
  if (!f.has("kp") && !f.has("kd")) f.fail(f.child_path("settling_time_s"), "is required (or give kp and kd)", "");
  ct.kp_per_s2 = per_joint(f, "kp", dof, 0.0, true);
  ct.kd_per_s = per_joint(f, "kd", dof, 0.0, false);
  return ct;
}

/// A control law. `controlled` is the robot a controller commands (nullptr for a station's local
/// loop, which runs the PD+G laws only).
ControlLawConfig parse_law(Fields f, int dof, const RobotConfig* controlled = nullptr) {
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

/// The path of a reference CSV in `file`, resolved relative to the scenario's folder; it must exist.
std::filesystem::path reference_file(Fields& f, const std::filesystem::path& scenario_dir) {
  std::filesystem::path file = f.string("file");
  if (file.is_relative()) file = scenario_dir / file;
  require(std::filesystem::exists(file), f, "file", "file does not exist", file.string());
  return file;
}

ReferenceConfig parse_reference(Fields f, const std::filesystem::path& scenario_dir) {
  ReferenceConfig r;
  const auto type = f.string("type");
  if (type == "circle") {
    r.type = ReferenceConfig::Type::circle;
    r.center_m = f.vector3("center_m", Vector3::Zero());
    r.radius_m = f.number("radius_m");
    require(r.radius_m > 0, f, "radius_m", "must be > 0", fmt_num(r.radius_m));
    r.period_s = f.number("period_s");
    require(r.period_s > 0, f, "period_s", "must be > 0", fmt_num(r.period_s));
    r.plane = f.string("plane", std::string("xz"));
    require(r.plane == "xz" || r.plane == "xy" || r.plane == "yz", f, "plane", "must be xz, xy or yz", r.plane);
  } else if (type == "step") {
    r.type = ReferenceConfig::Type::step;
    r.step_start_m = f.vector3("start_m", Vector3::Zero());
    r.step_target_m = f.vector3("target_m", Vector3::Zero());
    r.step_time_s = f.number("time_s", 0.0);
    require(r.step_time_s >= 0, f, "time_s", "must be >= 0", fmt_num(r.step_time_s));
  } else if (type == "csv") {
    r.type = ReferenceConfig::Type::csv;
    r.csv_path = reference_file(f, scenario_dir);
  } else {
    f.fail(f.child_path("type"), "unknown reference type (known: circle, step, csv)", type);
  }
  f.finish();
  return r;
}

/// The `reference` block of a joint-space station commanding `robot` (its `space` key already read).
JointReferenceConfig parse_joint_reference(Fields f, const RobotConfig& robot, const std::filesystem::path& scenario_dir) {
  JointReferenceConfig r;
  const auto type = f.string("type");
  if (type == "step" || type == "ramp") {
    r.type = type == "step" ? JointReferenceConfig::Type::step : JointReferenceConfig::Type::ramp;
    r.start_rad = joint_positions(f, "start", robot.model, robot.initial_q);
    r.target_rad = joint_positions(f, "target", robot.model);
    r.time_s = f.number("time_s", 0.0);
    require(r.time_s >= 0, f, "time_s", "must be >= 0 s", fmt_num(r.time_s));
    if (r.type == JointReferenceConfig::Type::ramp) {
      r.duration_s = f.number("duration_s");
      require(r.duration_s > 0, f, "duration_s", "must be > 0 s", fmt_num(r.duration_s));
    }
  } else if (type == "csv") {
    r.type = JointReferenceConfig::Type::csv;
    r.csv_path = reference_file(f, scenario_dir);
  } else {
    f.fail(f.child_path("type"), "unknown joint reference type (known: step, ramp, csv)", type);
  }
  f.finish();
  return r;
}

/// A station: task space (a reference for the simulated master device and its local law) or joint
/// space (a setpoint for the joints of the robot it commands, no device).
void parse_station(Fields& f, ServiceConfig& svc, const Scenario& s, int dof) {
  const std::string& r = svc.robot;
  auto ref = f.map("reference");
  const auto space = ref.string("space", std::string("task"));
  if (space == "task") {
    svc.reference = parse_reference(ref, s.file.parent_path());
    svc.local_control = parse_law(f.map("control"), dof);
    svc.measured_js_topic = f.string("measured_js_topic", r + "/measured_js");
    svc.measured_cp_topic = f.string("measured_cp_topic", r + "/measured_cp");
    svc.setpoint_cp_topic = f.string("setpoint_cp_topic", r + "/setpoint_cp");
    require(!f.has("setpoint_js_topic"), f, "setpoint_js_topic",
            "only a joint-space station (reference.space: joint) writes a joint setpoint",
            f.has("setpoint_js_topic") ? Fields::describe(f.raw("setpoint_js_topic")) : "");
  } else if (space == "joint") {
    svc.joint_reference = parse_joint_reference(ref, s.robots.at(r), s.file.parent_path());
    // It simulates no master device: nothing for a local law to act on, no measured state.
    const std::string why = "a joint-space station (reference.space: joint) simulates no device";
    require(!f.has("control"), f, "control", why + ", so it has no local control law; remove the block",
            f.has("control") ? Fields::describe(f.raw("control")) : "");
    for (const char* key : {"measured_js_topic", "measured_cp_topic", "setpoint_cp_topic"})
      require(!f.has(key), f, key, why + " and writes only setpoint_js_topic; remove it",
              f.has(key) ? Fields::describe(f.raw(key)) : "");
    svc.setpoint_js_topic = f.string("setpoint_js_topic", r + "/setpoint_js");
  } else {
    ref.fail(ref.child_path("space"), "unknown reference space (known: task, joint)", space);
  }
}

RobotConfig parse_robot(Fields f, const std::string& name) {
  RobotConfig r;
  r.name = name;
  r.model = f.string("model");
  const auto dof_found = model_dof(r.model);
  if (!dof_found)
    f.fail(f.child_path("model"), "unknown robot model (known: " + list(robots::known_robot_models()) + ")", r.model);
  const int dof = *dof_found;
  r.initial_q = joint_positions(f, "initial_q", r.model, std::vector<double>(dof, 0.0));
  if (f.has("friction")) {
    auto fr = f.map("friction");
    r.friction.viscous_nms_per_rad = per_joint(fr, "viscous", dof, 0.0, false);
    r.friction.coulomb_nm = per_joint(fr, "coulomb", dof, 0.0, false);
    r.friction.smoothing_velocity_rad_s = fr.number("smoothing_velocity", 0.01);
    require(r.friction.smoothing_velocity_rad_s > 0, fr, "smoothing_velocity", "must be > 0",
            fmt_num(r.friction.smoothing_velocity_rad_s));
    fr.finish();
    r.friction_given = true;
  }
  r.mass_scale = f.number("mass_scale", 1.0);
  require(r.mass_scale > 0 && r.mass_scale <= 10, f, "mass_scale", "must be in (0, 10]", fmt_num(r.mass_scale));
  require(r.mass_scale == 1.0 || r.model != "spm4b", f, "mass_scale",
          "is not supported for the spm4b (its simulator has the seed's unit point masses)", fmt_num(r.mass_scale));
  f.finish();
  return r;
}

/// Optional `latency:` block of a link: delay_s, jitter {type, s}, loss_probability, seed,
/// preserve_order. Absent: nullopt.
std::optional<dds::LinkImpairment> parse_latency(Fields& parent, const std::string& key) {
  if (!parent.has(key)) {
    parent.raw(key);
    return std::nullopt;
  }
  auto f = parent.map(key);
  dds::LinkImpairment imp;
  imp.delay_s = f.number("delay_s", 0.0);
  require(imp.delay_s >= 0, f, "delay_s", "must be >= 0 s", fmt_num(imp.delay_s));
  if (f.has("jitter")) {
    auto j = f.map("jitter");
    const auto type = j.string("type", std::string("none"));
    if (type == "none") imp.jitter = dds::LinkImpairment::Jitter::none;
    else if (type == "uniform") imp.jitter = dds::LinkImpairment::Jitter::uniform;
    else if (type == "normal") imp.jitter = dds::LinkImpairment::Jitter::normal;
    else j.fail(j.child_path("type"), "unknown jitter type (known: none, uniform, normal)", type);
    imp.jitter_s = j.number("s", 0.0);
    require(imp.jitter_s >= 0, j, "s", "must be >= 0 s", fmt_num(imp.jitter_s));
    j.finish();
  } else {
    f.raw("jitter");
  }
  if (f.has("steps")) {
    auto steps = f.raw("steps");
    const std::string path = f.child_path("steps");
    if (!steps.IsSequence()) f.fail(path, "must be a list of {at_s, delay_s}", Fields::describe(steps));
    for (std::size_t i = 0; i < steps.size(); ++i) {
      Fields step(steps[i], path + "[" + std::to_string(i) + "]", f.file());
      dds::LinkImpairment::DelayStep st;
      st.at_s = step.number("at_s");
      require(st.at_s >= 0, step, "at_s", "must be >= 0 s", fmt_num(st.at_s));
      require(imp.delay_steps.empty() || st.at_s > imp.delay_steps.back().at_s, step, "at_s",
              "must be later than the previous step", fmt_num(st.at_s));
      st.delay_s = step.number("delay_s");
      require(st.delay_s >= 0, step, "delay_s", "must be >= 0 s", fmt_num(st.delay_s));
      step.finish();
      imp.delay_steps.push_back(st);
    }
  } else {
    f.raw("steps");
  }
  imp.loss_probability = f.number("loss_probability", 0.0);
  require(imp.loss_probability >= 0 && imp.loss_probability <= 1, f, "loss_probability", "must be in [0, 1]",
          fmt_num(imp.loss_probability));
  const double seed = f.number("seed", 1.0);
  require(seed >= 0 && seed <= 9007199254740992.0 && seed == std::floor(seed), f, "seed",
          "must be an integer in [0, 2^53]", fmt_num(seed));
  imp.seed = static_cast<uint64_t>(seed);
  if (f.has("preserve_order")) {
    const auto word = f.string("preserve_order");
    require(word == "true" || word == "false", f, "preserve_order", "must be true or false", word);
    imp.preserve_order = word == "true";
  } else {
    f.raw("preserve_order");
  }
  f.finish();
  imp.validate();  // the checks above name the scenario field; this one guards the struct's own rules
  return imp;
}

LinkConfig parse_link(Fields& parent, const std::string& key, const std::string& default_topic) {
  LinkConfig link{default_topic, "control", std::nullopt};
  if (!parent.has(key)) {
    parent.raw(key);
    return link;
  }
  auto f = parent.map(key);
  link.topic = f.string("topic", default_topic);
  require(!link.topic.empty(), f, "topic", "must not be empty", link.topic);
  link.qos = qos(f, "qos", "control");
  link.latency = parse_latency(f, "latency");
  f.finish();
  return link;
}

PredictorSettings parse_predictor(Fields f) {
  PredictorSettings p;
  p.mode = f.string("mode", p.mode);
  require(p.mode == "incremental_rectangle" || p.mode == "incremental_trapezoid" || p.mode == "forward_integration" ||
              p.mode == "forward_amortized",
          f, "mode",
          "unknown predictor mode (known: incremental_rectangle, incremental_trapezoid, forward_integration, "
          "forward_amortized)",
          p.mode);
  p.horizon_s = f.number("horizon_s");
  require(p.horizon_s >= 0, f, "horizon_s", "must be >= 0 s", fmt_num(p.horizon_s));
  p.max_horizon_s = f.number("max_horizon_s", std::max(1.0, 2 * p.horizon_s));
  require(p.max_horizon_s >= p.horizon_s && p.max_horizon_s <= 10, f, "max_horizon_s", "must be in [horizon_s, 10] s",
          fmt_num(p.max_horizon_s));
  if (f.has("horizon_from")) {
    auto h = f.map("horizon_from");
    p.horizon_estimator = h.string("estimator");
    p.horizon_link = h.string("link");
    const auto stat = h.string("statistic", std::string("bound"));
    if (stat == "bound") p.horizon_statistic = PredictorSettings::Statistic::bound;
    else if (stat == "p50") p.horizon_statistic = PredictorSettings::Statistic::p50;
    else h.fail(h.child_path("statistic"), "unknown statistic (known: bound, p50)", stat);
    p.horizon_hysteresis_s = h.number("hysteresis_s", p.horizon_hysteresis_s);
    require(p.horizon_hysteresis_s >= 0, h, "hysteresis_s", "must be >= 0 s", fmt_num(p.horizon_hysteresis_s));
    h.finish();
  } else {
    f.raw("horizon_from");
  }
  if (f.has("actuation_delay_s")) {
    p.actuation_delay_s = f.number("actuation_delay_s");
    require(p.actuation_delay_s >= 0 && p.actuation_delay_s <= 1, f, "actuation_delay_s", "must be in [0, 1] s",
            fmt_num(p.actuation_delay_s));
  } else {
    f.raw("actuation_delay_s");
    p.actuation_delay_s = -1;  // resolved to the plant's period once all services are known
  }
  p.correction_time_constant_s = f.number("correction_time_constant_s", 0.0);
  require(p.correction_time_constant_s >= 0 && p.correction_time_constant_s <= 100, f, "correction_time_constant_s",
          "must be in [0, 100] s (0 = no correction)", fmt_num(p.correction_time_constant_s));
  const auto friction = f.string("model_friction", std::string("none"));
  require(friction == "none" || friction == "nominal", f, "model_friction", "must be none or nominal", friction);
  p.model_nominal_friction = friction == "nominal";
  if (f.has("use_state_age")) {
    const auto word = f.string("use_state_age");
    require(word == "true" || word == "false", f, "use_state_age", "must be true or false", word);
    p.use_state_age = word == "true";
  } else {
    f.raw("use_state_age");
  }
  f.finish();
  return p;
}

/// The `links:` map of a delay_estimator; the rest of its keys come from `svc`.
DelayEstimatorSettings parse_estimator(Fields links, Fields& svc) {
  DelayEstimatorSettings e;
  e.window_s = svc.number("window_s", e.window_s);
  require(e.window_s > 0 && e.window_s <= 60, svc, "window_s", "must be in (0, 60] s", fmt_num(e.window_s));
  const double every = svc.number("clock_probe_every", e.clock_probe_every);
  require(every >= 1 && every <= 1e6 && every == std::floor(every), svc, "clock_probe_every",
          "must be an integer >= 1 (ticks)", fmt_num(every));
  e.clock_probe_every = static_cast<int>(every);
  e.probe_timeout_s = svc.number("probe_timeout_s", e.probe_timeout_s);
  require(e.probe_timeout_s > 0, svc, "probe_timeout_s", "must be > 0 s", fmt_num(e.probe_timeout_s));
  for (const auto& kv : links.node()) {
    ProbedLinkConfig link;
    link.name = kv.first.as<std::string>();
    require(!link.name.empty() && link.name.size() <= 63, links, link.name, "link names need 1..63 characters", link.name);
    auto l = links.map(link.name);
    link.responder = l.string("service");
    link.topic = l.string("topic");
    if (l.has("return")) {
      auto ret = l.map("return");
      link.return_service = ret.string("service");
      link.return_topic = ret.string("topic");
      ret.finish();
    } else {
      l.raw("return");
    }
    l.finish();
    e.links.push_back(std::move(link));
  }
  links.finish();
  if (e.links.empty()) links.fail(links.path(), "must name at least one link", "");
  return e;
}

ServiceConfig parse_service(Fields f, const std::string& name, const Scenario& s) {
  ServiceConfig svc;
  svc.name = name;
  const auto kind = f.string("kind");
  if (kind == "station") svc.kind = ServiceKind::station;
  else if (kind == "plant") svc.kind = ServiceKind::plant;
  else if (kind == "controller") svc.kind = ServiceKind::controller;
  else if (kind == "delay_estimator") svc.kind = ServiceKind::delay_estimator;
  else f.fail(f.child_path("kind"), "unknown service kind (known: station, plant, controller, delay_estimator)", kind);

  int dof = 0;
  if (svc.kind == ServiceKind::delay_estimator) {
    require(!f.has("robot"), f, "robot", "a delay_estimator commands no robot; remove the key",
            f.has("robot") ? Fields::describe(f.raw("robot")) : "");
  } else {
    svc.robot = f.string("robot");
    auto robot_it = s.robots.find(svc.robot);
    if (robot_it == s.robots.end())
      f.fail(f.child_path("robot"), "names no robot of the scenario's robots section", svc.robot);
    dof = *model_dof(robot_it->second.model);
  }
  const std::string& r = svc.robot;

  svc.rate_hz = f.number("rate_hz", 1000.0);
  require(svc.rate_hz > 0 && svc.rate_hz <= 20000, f, "rate_hz", "must be in (0, 20000] Hz", fmt_num(svc.rate_hz));
  // The estimator's estimates are state for monitors and controllers: every one of them counts.
  svc.publish_qos = qos(f, "publish_qos", svc.kind == ServiceKind::delay_estimator ? "telemetry" : "control");
  const double prio = f.number("realtime_priority", 0);
  require(prio >= 0 && prio <= 99 && prio == std::floor(prio), f, "realtime_priority", "must be an integer in [0, 99]",
          fmt_num(prio));
  svc.realtime_priority = static_cast<int>(prio);
  svc.phase_s = f.number("phase_s", 0.0);
  require(svc.phase_s >= 0 && svc.phase_s < 1.0 / svc.rate_hz, f, "phase_s", "must be in [0, 1/rate_hz) s",
          fmt_num(svc.phase_s));
  svc.clock_offset_s = f.number("clock_offset_s", 0.0);
  require(std::abs(svc.clock_offset_s) <= 10, f, "clock_offset_s", "must be in [-10, 10] s", fmt_num(svc.clock_offset_s));

  switch (svc.kind) {
    case ServiceKind::station:
      parse_station(f, svc, s, dof);
      break;
    case ServiceKind::plant: {
      svc.command_in = parse_link(f, "command", r + "/servo_jf");
      svc.measured_js_topic = f.string("measured_js_topic", r + "/measured_js");
      svc.measured_cp_topic = f.string("measured_cp_topic", r + "/measured_cp");
      svc.command_timeout_s = f.number("command_timeout_s", 0.05);
      require(svc.command_timeout_s > 0, f, "command_timeout_s", "must be > 0", fmt_num(svc.command_timeout_s));
      if (f.has("safe_stop")) {
        auto ss = f.map("safe_stop");
        svc.safe_stop_damping_nms_per_rad = per_joint(ss, "damping", dof, 0.0, false);
        svc.safe_stop_stiffness_nm_per_rad = per_joint(ss, "stiffness", dof, 0.0, false);
        ss.finish();
      } else {
        f.raw("safe_stop");
      }
      break;
    }
    case ServiceKind::controller: {
      svc.control = parse_law(f.map("control"), dof, &s.robots.at(r));
      svc.state_in = parse_link(f, "state", r + "/measured_js");
      svc.command_topic = f.string("command_topic", r + "/servo_jf");
      auto ref = f.map("reference");
      svc.reference_space = choice(ref, "space", {"task", "joint"}, "reference space", "task") == 0
                                ? ServiceConfig::ReferenceSpace::task
                                : ServiceConfig::ReferenceSpace::joint;
      svc.reference_in.topic = ref.string("topic");
      svc.reference_in.qos = qos(ref, "qos", "control");
      svc.reference_in.latency = parse_latency(ref, "latency");
      if (svc.reference_space == ServiceConfig::ReferenceSpace::joint) {
        reject_keys(ref, {"scale", "offset_m"}, "not allowed with space: joint (the reference is qd itself)");
      } else {
        svc.reference_scale = ref.number("scale", 1.0);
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
      break;
    }
    case ServiceKind::delay_estimator:
      svc.estimator = parse_estimator(f.map("links"), f);
      break;
  }
  f.finish();
  return svc;
}

/// Checks every estimator link and the controllers' horizon_from against the services, and copies
/// each probed reader's latency into the link (the probes take the same injected latency).
void resolve_delay_links(Scenario& s) {
  const std::string file = s.file.string();
  auto find = [&](const std::string& name) -> const ServiceConfig* {
    for (const auto& svc : s.services)
      if (svc.name == name) return &svc;
    return nullptr;
  };
  auto resolve = [&](const std::string& field, const std::string& service, const std::string& topic)
      -> std::optional<dds::LinkImpairment> {
    const ServiceConfig* owner = find(service);
    if (owner == nullptr)
      throw ScenarioError(file + ": " + field + ".service: names no service of the scenario (got '" + service + "')");
    const LinkConfig* link = owner->reader_link(topic);
    if (link == nullptr)
      throw ScenarioError(file + ": " + field + ".topic: service '" + service +
                          "' reads no such topic (a probed link is one of its readers) (got '" + topic + "')");
    return link->latency;
  };
  for (auto& svc : s.services) {
    if (!svc.estimator) continue;
    for (auto& link : svc.estimator->links) {
      const std::string field = "services." + svc.name + ".links." + link.name;
      link.forward_latency = resolve(field, link.responder, link.topic);
      if (!link.return_service.empty())
        link.return_latency = resolve(field + ".return", link.return_service, link.return_topic);
    }
  }
  for (auto& svc : s.services) {
    if (!svc.predictor || svc.predictor->actuation_delay_s >= 0) continue;
    svc.predictor->actuation_delay_s = 0;
    for (const auto& other : s.services)
      if (other.kind == ServiceKind::plant && other.robot == svc.robot) svc.predictor->actuation_delay_s = 1.0 / other.rate_hz;
  }
  for (const auto& svc : s.services) {
    if (!svc.predictor || svc.predictor->horizon_estimator.empty()) continue;
    const std::string field = "services." + svc.name + ".predictor.horizon_from";
    const ServiceConfig* est = find(svc.predictor->horizon_estimator);
    if (est == nullptr || !est->estimator)
      throw ScenarioError(file + ": " + field + ".estimator: names no delay_estimator service (got '" +
                          svc.predictor->horizon_estimator + "')");
    const auto& links = est->estimator->links;
    if (std::none_of(links.begin(), links.end(), [&](const auto& l) { return l.name == svc.predictor->horizon_link; }))
      throw ScenarioError(file + ": " + field + ".link: estimator '" + est->name + "' probes no such link (got '" +
                          svc.predictor->horizon_link + "')");
    // Controllers read estimates with the "telemetry" profile (every estimate, never a stale one).
    if (auto why = qos_mismatch(dds::qos_profile(est->publish_qos), dds::qos_profile("telemetry")))
      throw ScenarioError(file + ": services." + est->name + ".publish_qos: controller '" + svc.name +
                          "' reads its estimates with QoS 'telemetry': " + *why + " (got '" + est->publish_qos + "')");
  }
}

}  // namespace

std::optional<std::string> qos_mismatch(const dds::QosProfile& writer, const dds::QosProfile& reader) {
  // DDS request/offered rules: a reader matches only a writer that offers at least what it requests.
  if (reader.reliability == dds::Reliability::kReliable && writer.reliability != dds::Reliability::kReliable)
    return std::string("a reliable reader needs a reliable writer");
  if (reader.durability == dds::Durability::kTransientLocal && writer.durability != dds::Durability::kTransientLocal)
    return std::string("a transient-local reader needs a transient-local writer");
  if (reader.deadline_s && (!writer.deadline_s || *writer.deadline_s > *reader.deadline_s))
    return "the reader requests a deadline of " + fmt_num(*reader.deadline_s) + " s, the writer offers " +
           (writer.deadline_s ? fmt_num(*writer.deadline_s) + " s" : std::string("none"));
  return std::nullopt;
}

const LinkConfig* ServiceConfig::reader_link(const std::string& topic) const {
  switch (kind) {
    case ServiceKind::plant: return command_in.topic == topic ? &command_in : nullptr;
    case ServiceKind::controller:
      if (state_in.topic == topic) return &state_in;
      if (reference_in.topic == topic) return &reference_in;
      return nullptr;
    default: return nullptr;
  }
}

const ServiceConfig& Scenario::service(const std::string& name) const {
  for (const auto& s : services)
    if (s.name == name) return s;
  throw ScenarioError(file.string() + ": services." + name + ": no such service in the scenario");
}

const RobotConfig& Scenario::robot(const std::string& name) const {
  auto it = robots.find(name);
  if (it == robots.end()) throw ScenarioError(file.string() + ": robots." + name + ": no such robot in the scenario");
  return it->second;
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

const char* to_string(ServiceKind kind) {
  switch (kind) {
    case ServiceKind::station: return "station";
    case ServiceKind::plant: return "plant";
    case ServiceKind::controller: return "controller";
    case ServiceKind::delay_estimator: return "delay_estimator";
  }
  return "?";
}

std::string read_scenario_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ScenarioError(file.string() + ": cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Scenario load_scenario(const std::filesystem::path& path) {
  Scenario s;
  s.file = std::filesystem::absolute(path);
  const std::string file = s.file.string();
  if (!std::filesystem::exists(s.file)) throw ScenarioError(file + ": file does not exist");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file + ": not valid YAML: " + e.what());
  }
  Fields top(root, "", file);
  s.name = top.string("scenario");
  s.description = top.string("description", std::string());
  s.duration_s = top.number("duration_s");
  require(s.duration_s > 0 && s.duration_s <= 24 * 3600, top, "duration_s", "must be in (0, 86400] s", fmt_num(s.duration_s));
  if (top.has("domain_id")) {
    const double d = top.number("domain_id");
    require(d >= 0 && d <= 232 && d == std::floor(d), top, "domain_id", "must be an integer in [0, 232]", fmt_num(d));
    s.domain_id = static_cast<int>(d);
  } else {
    top.raw("domain_id");
  }

  auto robots = top.map("robots");
  for (const auto& kv : robots.node()) {
    const auto name = kv.first.as<std::string>();
    s.robots.emplace(name, parse_robot(robots.map(name), name));
  }
  robots.finish();
  if (s.robots.empty()) top.fail("robots", "must name at least one robot", "");

  auto services = top.map("services");
  for (const auto& kv : services.node()) {
    const auto name = kv.first.as<std::string>();
    s.services.push_back(parse_service(services.map(name), name, s));
  }
  services.finish();
  if (s.services.empty()) top.fail("services", "must name at least one service", "");

  if (top.has("analysis")) {
    auto a = top.map("analysis");
    s.analysis.settle_s = a.number("settle_s", 3.0);
    require(s.analysis.settle_s >= 0 && s.analysis.settle_s < s.duration_s, a, "settle_s",
            "must be in [0, duration_s)", fmt_num(s.analysis.settle_s));
    a.finish();
  } else {
    top.raw("analysis");
  }
  top.finish();

  // Cross-checks: each robot is simulated by at most one service, and every reader has a writer
  // of its message type in the scenario (otherwise the run would wait for discovery forever).
  struct Writer {
    const ServiceConfig* svc;
    const char* type;  // IDL message type written on the topic
  };
  std::map<std::string, std::string> simulated_by;
  std::map<std::string, Writer> writers;  // topic -> writer
  auto add_writer = [&](const ServiceConfig& svc, const std::string& field, const std::string& topic, const char* type) {
    auto [it, fresh] = writers.emplace(topic, Writer{&svc, type});
    if (!fresh)
      throw ScenarioError(file + ": services." + svc.name + "." + field + ": topic already written by service '" +
                          it->second.svc->name + "'; two writers would fight over one robot (got '" + topic + "')");
  };
  for (const auto& svc : s.services) {
    if (svc.simulates_robot()) {
      auto [it, fresh] = simulated_by.emplace(svc.robot, svc.name);
      if (!fresh)
        throw ScenarioError(file + ": services." + svc.name + ".robot: robot already simulated by service '" +
                            it->second + "' (got '" + svc.robot + "')");
      add_writer(svc, "measured_js_topic", svc.measured_js_topic, "JointState");
      add_writer(svc, "measured_cp_topic", svc.measured_cp_topic, "TaskState");
      if (svc.kind == ServiceKind::station) add_writer(svc, "setpoint_cp_topic", svc.setpoint_cp_topic, "TaskState");
    } else if (svc.kind == ServiceKind::station) {
      // joint space: commands the robot only
      add_writer(svc, "setpoint_js_topic", svc.setpoint_js_topic, "JointState");
    } else if (svc.kind == ServiceKind::controller) {
      add_writer(svc, "command_topic", svc.command_topic, "JointEffortCommand");
    }
  }
  auto check_reader = [&](const ServiceConfig& svc, const std::string& field, const LinkConfig& link, const char* type) {
    auto w = writers.find(link.topic);
    if (w == writers.end()) {
      throw ScenarioError(file + ": services." + svc.name + "." + field +
                          ".topic: no service of the scenario writes this topic (got '" + link.topic + "')");
    }
    if (std::string(w->second.type) != type)
      throw ScenarioError(file + ": services." + svc.name + "." + field + ".topic: reads " + type +
                          " samples, but service '" + w->second.svc->name + "' writes " + w->second.type +
                          " on this topic (got '" + link.topic + "')");
    const ServiceConfig& writer = *w->second.svc;
    if (auto why = qos_mismatch(dds::qos_profile(writer.publish_qos), dds::qos_profile(link.qos)))
      throw ScenarioError(file + ": services." + svc.name + "." + field + ".qos: does not match the writer's QoS (" +
                          "services." + writer.name + ".publish_qos '" + writer.publish_qos + "'): " + *why +
                          " (got '" + link.qos + "')");
  };
  for (const auto& svc : s.services) {
    if (svc.kind == ServiceKind::plant) check_reader(svc, "command", svc.command_in, "JointEffortCommand");
    if (svc.kind == ServiceKind::controller) {
      check_reader(svc, "state", svc.state_in, "JointState");
      if (svc.reference_space == ServiceConfig::ReferenceSpace::joint)
        check_reader(svc, "reference", svc.reference_in, "JointState");
      else
        check_reader(svc, "reference", svc.reference_in, "TaskState");
    }
  }
  resolve_delay_links(s);
  return s;
}

}  // namespace teleop::config
