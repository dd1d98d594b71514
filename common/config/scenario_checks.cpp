// The cross-service checks of a loaded scenario: the topic graph (one simulator per robot, a writer
// of the right message type for every reader, matching QoS) and the delay-estimator links.
#include <algorithm>
#include <map>

#include "config/fields.hpp"
#include "control/laws/law_registry.hpp"
#include "config/sections.hpp"

namespace teleop::config {

std::vector<WrittenTopic> written_topics(const ServiceConfig& svc) {
  if (const auto* plant = std::get_if<PlantConfig>(&svc.role)) {
    std::vector<WrittenTopic> out{{"measured_js_topic", plant->measured_js_topic, "JointState"},
                                  {"measured_cp_topic", plant->measured_cp_topic, "TaskState"}};
    if (plant->environment) {
      out.push_back({"measured_cf_topic", plant->measured_cf_topic, "Wrench"});
      out.push_back({"measured_jf_topic", plant->measured_jf_topic, "JointEffort"});
    }
    return out;
  }
  if (const auto* st = std::get_if<StationConfig>(&svc.role)) {
    if (!svc.simulates_robot()) return {{"setpoint_js_topic", st->setpoint_js_topic, "JointState"}};  // commands the robot only
    std::vector<WrittenTopic> out{{"measured_js_topic", st->measured_js_topic, "JointState"},
                                  {"measured_cp_topic", st->measured_cp_topic, "TaskState"},
                                  {"setpoint_cp_topic", st->setpoint_cp_topic, "TaskState"}};
    if (st->operator_model) {
      out.push_back({"measured_cf_topic", st->measured_cf_topic, "Wrench"});
      out.push_back({"console.topic", st->console.topic, "OperatorConsole"});
    }
    if (st->feedback) out.push_back({"servo_cf_topic", st->servo_cf_topic, "Wrench"});
    if (st->feedback && st->feedback->channel) out.push_back({"feedback.channel", st->feedback->channel->topic, "ChannelPort"});
    return out;
  }
  if (const auto* c = std::get_if<ControllerConfig>(&svc.role)) {
    std::vector<WrittenTopic> out{{"command_topic", c->command_topic, "JointEffortCommand"}};
    if (c->channel) out.push_back({"channel", c->channel->topic, "ChannelPort"});
    return out;
  }
  return {};
}

std::vector<std::string> published_topics(const Scenario& s, const ServiceConfig& svc) {
  std::vector<std::string> topics;
  for (const auto& w : written_topics(svc)) topics.push_back(w.topic);
  topics.emplace_back(kLockstepClockTopic);
  if (std::holds_alternative<DelayEstimatorConfig>(svc.role)) {
    topics.emplace_back(kProbeTopic);
    topics.emplace_back(kEstimateTopic);
  }
  const bool responds = std::any_of(s.services.begin(), s.services.end(), [&](const ServiceConfig& e) {
    const auto* est = std::get_if<DelayEstimatorConfig>(&e.role);
    return est && std::any_of(est->links.begin(), est->links.end(), [&](const auto& l) { return l.responder == svc.name; });
  });
  if (responds) topics.emplace_back(kReplyTopic);
  return topics;
}

/// Each robot is simulated by at most one service, and every reader has a writer of its message
/// type in the scenario (otherwise the run would wait for discovery forever) whose QoS it matches;
/// that writer is the one the reader takes samples from (LinkConfig::writer).
void check_topology(Scenario& s) {
  const std::string file = s.file.string();
  struct Writer {
    const ServiceConfig* svc;
    const char* type;  // IDL message type written on the topic
  };
  std::map<std::string, std::string> simulated_by;
  std::map<std::string, Writer> writers;  // topic -> writer
  for (const auto& svc : s.services) {
    if (svc.simulates_robot()) {
      auto [it, fresh] = simulated_by.emplace(svc.robot, svc.name);
      if (!fresh)
        throw ScenarioError(file + ": services." + svc.name + ".robot: robot already simulated by service '" +
                            it->second + "' (got '" + svc.robot + "')");
    }
    for (const auto& w : written_topics(svc)) {
      auto [it, fresh] = writers.emplace(w.topic, Writer{&svc, w.type});
      if (!fresh)
        throw ScenarioError(file + ": services." + svc.name + "." + w.field + ": topic already written by service '" +
                            it->second.svc->name + "'; two writers would fight over one robot (got '" + w.topic + "')");
    }
  }
  auto check_reader = [&](const ServiceConfig& svc, const std::string& field, LinkConfig& link, const char* type) {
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
    if (auto why = dds::qos_incompatibility(writer.publish_qos_profile, link.qos_profile))
      throw ScenarioError(file + ": services." + svc.name + "." + field + ".qos: does not match the writer's QoS (" +
                          "services." + writer.name + ".publish_qos '" + writer.publish_qos + "'): " + *why +
                          " (got '" + link.qos + "')");
    link.writer = writer.name;
  };
  for (auto& svc : s.services) {
    for (auto& r : reader_links(svc)) check_reader(svc, r.field, *r.link, r.type);
    // Lockstep waits on the writers of the run; a ROS 2 controller is none of them.
    if (const auto* p = std::get_if<PlantConfig>(&svc.role); p && p->commands_from_ros2 && s.time.mode == TimeMode::lockstep)
      throw ScenarioError(file + ": services." + svc.name + ".command_format: ros2 commands come from outside the run, "
                          "which lockstep cannot wait for: run it with time.mode: realtime (got 'ros2')");
  }
}

namespace {
/// The ChannelPort links of a bilateral pair whose law or passivity method exchanges them
/// (docs/bilateral.md, "Passivity"), and the loader's checks of what such a pair needs.
void resolve_channel(const std::string& file, const ServiceConfig& svc, FeedbackConfig& fb, ServiceConfig& follower) {
  const std::string field = file + ": services." + svc.name + ".feedback";
  ControllerConfig& c = follower.controller();
  const bool exchanges = exchanges_channel_port(fb.passivity) || fb.slave_half;
  if (fb.channel_from_file && !exchanges)
    throw ScenarioError(field + ".channel: law '" + fb.law.type + "' with passivity '" +
                        std::string(to_name(fb.passivity)) + "' exchanges no ChannelPort; remove the block");
  if (!exchanges) return;
  if (fb.slave_half && fb.passivity != PassivityMethod::none)
    throw ScenarioError(field + ".passivity: law '" + fb.law.type + "' keeps its channel passive by itself; "
                        "give none (got '" + std::string(to_name(fb.passivity)) + "')");
  if (fb.slave_half && c.reference_scale != 1.0)
    throw ScenarioError(file + ": services." + follower.name + ".reference.scale: law '" + fb.law.type +
                        "' of services." + svc.name + ".feedback carries the master's power to the slave unscaled: "
                        "the scale must be 1 (got '" + fmt_num(c.reference_scale) + "')");
  if (fb.slave_half && !control::law_registry().find(c.control.name)->supports_predictor)
    throw ScenarioError(file + ": services." + follower.name + ".control.law: law '" + fb.law.type + "' of services." +
                        svc.name + ".feedback runs its slave half with a PD+G law (stateless and affine in the "
                        "target: pd_gravity_tracking) (got '" + c.control.name + "')");
  if (c.predictor)
    throw ScenarioError(field + (fb.slave_half ? ".law" : ".passivity") + ": the slave's controller (service '" +
                        follower.name + "') has a predictor, and the slave's half of the channel runs without one (got '" +
                        (fb.slave_half ? fb.law.type : std::string(to_name(fb.passivity))) + "')");
  // Both ends exchange ChannelPort samples, each on the link of its own direction of the channel:
  // master -> slave as the controller's reference, slave -> master as the feedback the law reads.
  auto channel_link = [](LinkConfig link, const std::string& writer_robot) {
    link.topic = writer_robot + "/channel";
    link.writer.clear();
    return link;
  };
  LinkConfig back = fb.channel_from_file ? *fb.channel_from_file : channel_link(fb.reads_force ? fb.force_in : fb.state_in, fb.slave);
  if (back.topic.empty()) back.topic = fb.slave + "/channel";
  fb.channel = ChannelLinks{back, svc.robot + "/channel"};
  c.channel = ChannelLinks{channel_link(c.reference_in, svc.robot), follower.robot + "/channel"};
  c.passivity = fb.passivity;
  if (fb.slave_half) c.slave_half = fb.law;
}
}  // namespace

void resolve_feedback(Scenario& s) {
  const std::string file = s.file.string();
  // A controller's console link defaults to the console of the station whose tip it follows.
  for (auto& svc : s.services) {
    auto* c = std::get_if<ControllerConfig>(&svc.role);
    if (!c || !c->console_in || !c->console_in->topic.empty()) continue;
    for (const auto& st : s.services)
      if (st.kind() == ServiceKind::station && st.station().operator_model &&
          st.station().measured_cp_topic == c->reference_in.topic)
        c->console_in->topic = st.station().console.topic;
    if (c->console_in->topic.empty())
      throw ScenarioError(file + ": services." + svc.name + ".console: no station with an operator writes the reference "
                          "this controller follows, so there is no console to read; give console.topic (got '" +
                          c->reference_in.topic + "')");
  }
  for (auto& svc : s.services) {
    auto* st = std::get_if<StationConfig>(&svc.role);
    if (!st || !st->feedback) continue;
    FeedbackConfig& fb = *st->feedback;
    const std::string field = file + ": services." + svc.name + ".feedback";
    // The controller that follows this station's master is the slave side: its mapping is the one.
    ServiceConfig* follower = nullptr;
    for (auto& c : s.services)
      if (c.kind() == ServiceKind::controller && c.controller().reference_space == ControllerConfig::ReferenceSpace::task &&
          c.controller().reference_in.topic == st->measured_cp_topic)
        follower = &c;
    if (follower == nullptr)
      throw ScenarioError(field + ": no controller follows this station's " + st->measured_cp_topic +
                          " (a task-space reference): a bilateral architecture needs the slave side (got '" +
                          fb.law.type + "')");
    if (fb.slave.empty()) fb.slave = follower->robot;
    if (fb.slave != follower->robot)
      throw ScenarioError(field + ".slave: the controller following this station (service '" + follower->name +
                          "') commands robot '" + follower->robot + "' (got '" + fb.slave + "')");
    ControllerConfig& c = follower->controller();
    fb.scale = c.reference_scale;
    fb.offset_m = c.reference_offset_m;  // "home" already resolved by the controller's section
    if (fb.state_in.topic.empty()) fb.state_in.topic = fb.slave + "/measured_cp";
    if (fb.force_in.topic.empty()) fb.force_in.topic = fb.slave + "/measured_cf";
    resolve_channel(file, svc, fb, *follower);
  }
}

void check_couplings(const Scenario& s) {
  for (const auto& svc : s.services) {
    if (svc.kind() != ServiceKind::station || !svc.station().coupling_in) continue;
    const auto& link = *svc.station().coupling_in;
    const auto& writer = s.service(link.writer);  // check_topology named it
    const auto& master = s.robot(svc.robot);
    const auto& slave = s.robot(writer.robot);
    if (slave.model != master.model || writer.robot == svc.robot)
      throw ScenarioError(s.file.string() + ": services." + svc.name + ".coupling.topic: the coupled robot must be "
                          "another robot of the master's model (" + master.model + "), so that their joints compare; "
                          "service '" + writer.name + "' writes robot '" + writer.robot + "' of model '" + slave.model +
                          "' (got '" + link.topic + "')");
  }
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
    auto* estimator = std::get_if<DelayEstimatorConfig>(&svc.role);
    if (!estimator) continue;
    for (auto& link : estimator->links) {
      const std::string field = "services." + svc.name + ".links." + link.name;
      link.forward_latency = resolve(field, link.responder, link.topic);
      if (!link.return_service.empty())
        link.return_latency = resolve(field + ".return", link.return_service, link.return_topic);
    }
  }
  // The predictor of each controller that has one.
  auto predictor_of = [](auto& svc) {
    auto* c = std::get_if<ControllerConfig>(&svc.role);
    return c && c->predictor ? &*c->predictor : nullptr;
  };
  for (auto& svc : s.services) {
    auto* predictor = predictor_of(svc);
    if (!predictor || predictor->actuation_delay_s >= 0) continue;
    predictor->actuation_delay_s = 0;
    for (const auto& other : s.services)
      if (other.kind() == ServiceKind::plant && other.robot == svc.robot)
        predictor->actuation_delay_s = 1.0 / other.rate_hz;
  }
  for (const auto& svc : s.services) {
    const auto* predictor = predictor_of(svc);
    if (!predictor || predictor->horizon_estimator.empty()) continue;
    const std::string field = "services." + svc.name + ".predictor.horizon_from";
    const ServiceConfig* est = find(predictor->horizon_estimator);
    if (est == nullptr || est->kind() != ServiceKind::delay_estimator)
      throw ScenarioError(file + ": " + field + ".estimator: names no delay_estimator service (got '" +
                          predictor->horizon_estimator + "')");
    const auto& links = est->delay_estimator().links;
    if (std::none_of(links.begin(), links.end(), [&](const auto& l) { return l.name == predictor->horizon_link; }))
      throw ScenarioError(file + ": " + field + ".link: estimator '" + est->name + "' probes no such link (got '" +
                          predictor->horizon_link + "')");
    // Controllers read estimates with the "telemetry" profile (every estimate, never a stale one).
    if (auto why = dds::qos_incompatibility(est->publish_qos_profile, dds::qos_profile("telemetry")))
      throw ScenarioError(file + ": services." + est->name + ".publish_qos: controller '" + svc.name +
                          "' reads its estimates with QoS 'telemetry': " + *why + " (got '" + est->publish_qos + "')");
  }
}

void resolve_input_ages(Scenario& s) {
  const std::string file = s.file.string();
  auto resolve = [&](LinkConfig& link) {
    if (link.max_age_from_file) return;
    link.max_age_s = derive_max_age_s(link, s.service(link.writer).rate_hz);  // check_topology named the writer
  };
  for (auto& svc : s.services) {
    if (svc.restart.when != RestartPolicy::When::never && s.time.mode == TimeMode::lockstep)
      throw ScenarioError(file + ": services." + svc.name +
                          ".restart.policy: needs time.mode realtime: a lockstep run waits for every service's "
                          "clock, so it cannot go on while one is restarted (got '" +
                          std::string(to_name(svc.restart.when)) + "')");
    if (auto* plant = std::get_if<PlantConfig>(&svc.role)) {
      plant->command_in.max_age_s = plant->command_timeout_s;
      continue;
    }
    for (auto& r : reader_links(svc)) resolve(*r.link);
  }
}

}  // namespace teleop::config
