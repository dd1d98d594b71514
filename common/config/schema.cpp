// The scenario schema's tree (every key docs/scenario.md documents) and its JSON Schema.
// Numeric defaults come from the config structs' member initialisers, enum names from the enum
// tables, the laws' sections from the law registry: each is written once, where the reader takes it.
#include "config/schema.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <cstdint>
#include <list>
#include <map>
#include <mutex>
#include <stdexcept>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "config/scenario.hpp"
#include "config/sections.hpp"
#include "core/registry.hpp"
#include "control/inputs/input_registry.hpp"
#include "control/laws/law_registry.hpp"
#include "control/predictor.hpp"
#include "dds/link_impairment.hpp"
#include "dds/qos_profiles.hpp"
#include "robots/robot_model.hpp"

namespace teleop::config::schema {
namespace {

using Kind = ServiceKind;
using Space = ControllerConfig::ReferenceSpace;

std::vector<double> values(const Vector3& v) { return {v.x(), v.y(), v.z()}; }

When kind_is(std::initializer_list<Kind> kinds) { return is("kind", kinds); }

// ---------------------------------------------------------------- links: qos, latency

}  // namespace

/// A `qos:` / `publish_qos:` key: a profile name or {profile, single-policy overrides}
/// (config::qos in fields.cpp; docs/topics.md, "Per-link overrides").
Node qos_node(std::string key, std::string fallback, std::string note) {
  const std::string profiles_note = "the profile's";
  const std::string seconds_or_none = "[0, 3600], or none (infinite)";
  return {.key = std::move(key), .type = Type::qos, .fallback = std::move(fallback), .default_note = std::move(note),
          .meaning = "QoS profile (docs/topics.md), or a mapping overriding single policies of one",
          .names = dds::qos_profile_names(),
          .children = {
              {.key = "profile", .type = Type::enumeration, .required = true, .meaning = "the base profile",
               .names = dds::qos_profile_names()},
              {.key = "reliability", .type = Type::enumeration, .default_note = profiles_note,
               .meaning = "RELIABILITY kind", .names = names_of<dds::Reliability>()},
              {.key = "history", .type = Type::mapping, .default_note = profiles_note,
               .meaning = "HISTORY: keep_all, or {kind, depth}", .words = {name(dds::HistoryKind::keep_all)},
               .children = {{.key = "kind", .type = Type::enumeration, .required = true, .meaning = "HISTORY kind",
                             .names = names_of<dds::HistoryKind>()},
                            {.key = "depth", .type = Type::integer, .required = true, .unit = "samples",
                             .range = "[1, 10000]", .meaning = "KEEP_LAST depth",
                             .when = {is("kind", {dds::HistoryKind::keep_last})}}}},
              {.key = "durability", .type = Type::enumeration, .default_note = profiles_note,
               .meaning = "DURABILITY kind", .names = names_of<dds::Durability>()},
              {.key = "deadline_s", .type = Type::number, .default_note = profiles_note, .unit = "s",
               .range = seconds_or_none, .meaning = "DEADLINE period", .words = {"none"}},
              {.key = "liveliness", .type = Type::mapping, .default_note = profiles_note, .meaning = "LIVELINESS",
               .children = {{.key = "kind", .type = Type::enumeration, .default_note = profiles_note,
                             .meaning = "LIVELINESS kind", .names = names_of<dds::LivelinessKind>()},
                            {.key = "lease_s", .type = Type::number, .default_note = profiles_note, .unit = "s",
                             .range = seconds_or_none, .meaning = "LIVELINESS lease duration", .words = {"none"}}}},
              {.key = "latency_budget_s", .type = Type::number, .default_note = profiles_note, .unit = "s",
               .range = "[0, 10]", .meaning = "LATENCY_BUDGET duration"},
          }};
}

/// The optional `latency:` block of a reader link (parse_latency; docs/topics.md, "Latency injection").
Node latency_node() {
  const dds::LinkImpairment d;
  return {.key = "latency", .type = Type::mapping, .default_note = "absent: no injected latency",
          .meaning = "injected latency and loss on this reader",
          .children = {
              {.key = "delay_s", .type = Type::number, .fallback = d.delay_s, .unit = "s", .range = "[0, 10]",
               .meaning = "constant added delay, from the sample's source time stamp"},
              {.key = "jitter", .type = Type::mapping, .meaning = "per-sample variation of the delay",
               .children = {{.key = "type", .type = Type::enumeration, .fallback = name(d.jitter),
                             .meaning = "distribution of the variation (the total is clipped at 0)",
                             .names = names_of<dds::LinkImpairment::Jitter>()},
                            {.key = "s", .type = Type::number, .fallback = d.jitter_s, .unit = "s", .range = "[0, 10]",
                             .meaning = "uniform: half-width; normal: standard deviation"}}},
              {.key = "steps", .type = Type::list, .default_note = "none",
               .meaning = "changes of the constant delay during the run",
               .children = {{.key = "at_s", .type = Type::number, .required = true, .unit = "s",
                             .range = "[0, 86400], increasing", .meaning = "from this time after the link's first sample"},
                            {.key = "delay_s", .type = Type::number, .required = true, .unit = "s", .range = "[0, 10]",
                             .meaning = "the constant delay from then on"}}},
              {.key = "loss_probability", .type = Type::number, .fallback = d.loss_probability, .range = "[0, 1]",
               .meaning = "probability that a sample is dropped"},
              {.key = "seed", .type = Type::integer, .fallback = static_cast<double>(d.seed), .range = "[0, 2^53]",
               .meaning = "seed of the link's random engine"},
              {.key = "preserve_order", .type = Type::boolean, .fallback = d.preserve_order,
               .meaning = "never release a sample before one that arrived earlier"},
          }};
}

/// A reader link `key` of a plant or controller (parse_link): topic, qos, latency.
Node max_age_node() {
  return {.key = "max_age_s", .type = Type::number,
          .default_note = "derived: max(20 ms, 5 writer periods, or more with loss) + the jitter's spread + the largest delay step up",
          .unit = "s", .range = "(0, 60]",
          .meaning = "no valid sample for longer: the input is stale (controller: state -> no commands, reference -> safe hold; "
                     "not for a plant's command link, whose watchdog is command_timeout_s)"};
}

namespace {

/// A reader link; `max_age_s` for a controller's (a plant's command link has command_timeout_s instead).
Node link(std::string key, std::string topic_note, std::string meaning, When kind, bool with_max_age) {
  Node n{.key = std::move(key), .type = Type::mapping, .meaning = std::move(meaning), .when = {std::move(kind)},
         .children = {{.key = "topic", .type = Type::string, .default_note = std::move(topic_note),
                       .meaning = "the topic read"},
                      qos_node("qos", "control"), latency_node()}};
  if (with_max_age) n.children.push_back(max_age_node());
  return n;
}

/// A topic a service writes, by default "<robot>/<suffix>".
Node topic(std::string key, const std::string& suffix, std::vector<When> when) {
  return {.key = std::move(key), .type = Type::string, .default_note = "<robot>/" + suffix, .meaning = "topic written",
          .when = std::move(when)};
}

}  // namespace

// ---------------------------------------------------------------- control laws

/// Adds `n` to `children`, or, if a node equal to it but for its condition on `variant` (a law, an
/// input type) is there, adds n's variant to that node's condition (variants sharing a section's
/// keys share their nodes).
void add_variant_node(std::vector<Node>& children, Node n, const std::string& variant) {
  auto without_variant = [&](Node x) {
    std::erase_if(x.when, [&](const When& w) { return w.key == variant; });
    return x;
  };
  const auto own = std::find_if(n.when.begin(), n.when.end(), [&](const When& w) { return w.key == variant; });
  for (auto& c : children) {
    if (c.key != n.key || without_variant(c) != without_variant(n)) continue;
    for (auto& w : c.when)
      if (w.key == variant) w.values.push_back(own->values.front());
    return;
  }
  children.push_back(std::move(n));
}

namespace {

/// A `control:` section (parse_law): `law` and each registered law's own keys (LawEntry::schema).
/// A station's local loop runs the laws with runs_in_station only.
Node control(bool station, std::vector<When> when) {
  Node c{.key = "control", .type = Type::mapping, .required = true,
         .meaning = station ? "the master device's local control law" : "the control law", .when = std::move(when)};
  std::vector<std::string> laws;
  for (const auto* entry : control::law_registry().entries())
    if (!station || entry->runs_in_station) laws.emplace_back(entry->name);
  c.children.push_back({.key = "law", .type = Type::enumeration, .required = true,
                        .meaning = station ? "the law (a station runs the PD+G laws only)" : "the law",
                        .names = laws});
  for (const auto* entry : control::law_registry().entries()) {
    if (station && !entry->runs_in_station) continue;
    if (!entry->schema)
      throw std::logic_error("control law " + std::string(entry->name) + " of " +
                             control::law_registry().origin(entry->name) + " has no schema in its registry entry");
    for (Node n : entry->schema()) {
      n.when.insert(n.when.begin(), When{"law", {std::string(entry->name)}});
      add_variant_node(c.children, std::move(n), "law");
    }
  }
  return c;
}

// ---------------------------------------------------------------- services

/// The keys of the input registry `registry`'s entries under `space` (`space_is`): `type` naming
/// them, then each entry's own keys conditioned on its name (entries sharing a key's node share it).
template <class Entry>
void add_inputs(std::vector<Node>& children, const core::Registry<Entry>& registry, const When& space_is,
                const std::string& meaning) {
  children.push_back({.key = "type", .type = Type::enumeration, .required = true, .meaning = meaning,
                      .names = registry.names(), .when = {space_is}});
  for (const auto* entry : registry.entries())
    for (Node n : entry->schema()) {
      n.when = {space_is, When{"type", {std::string(entry->name)}}};
      add_variant_node(children, std::move(n), "type");
    }
}

std::vector<Node> station_keys() {
  const When station = kind_is({Kind::station});
  const When in_task = is("reference.space", {Space::task});
  const When in_joint = is("reference.space", {Space::joint});
  const When simulated = absent("replay");
  Node reference{.key = "reference", .type = Type::mapping, .required = true,
                 .meaning = "the station's input: a reference generator (docs/extending.md#station-inputs)",
                 .when = {station, simulated},
                 .children = {{.key = "space", .type = Type::enumeration, .fallback = name(Space::task),
                               .meaning = "task: a tip reference for the master device; joint: a joint setpoint",
                               .names = names_of<Space>()}}};
  add_inputs(reference.children, control::task_input_registry(), is("space", {Space::task}), "the reference's form");
  add_inputs(reference.children, control::joint_input_registry(), is("space", {Space::joint}), "the setpoint's form");
  const When with_operator = present("operator");
  Node replay{.key = "replay", .type = Type::mapping, .default_note = "absent: the station simulates its master",
              .meaning = "the master of a recorded run: its recorded measured_js, measured_cp and setpoint_cp "
                         "published again at their times (docs/recording.md#replay)",
              .when = {station},
              .children = {{.key = "file", .type = Type::string, .required = true,
                            .meaning = "the recording (traffic.mcap of a run with record: true, or of teleop record), "
                                       "relative to the scenario's folder"}}};
  return {reference,
          replay,
          control(true, {station, in_task, absent("operator"), simulated}),
          operator_node({station, in_task, simulated}),
          [&] {
            Node c = link("coupling", "", "seed 002 App. B: the slave's joint state; the local law's target becomes "
                          "(q_d + q_s)/2 (docs/bilateral.md#seed-002-appendix-b)", station, true);
            c.when = {station, in_task, absent("operator"), simulated};
            c.default_note = "absent: no coupling";
            c.children.front().required = true;  // no default: the slave's measured_js
            c.children.front().default_note.clear();
            return c;
          }(),
          feedback_node({station, in_task, with_operator}),
          console_node({station, in_task, with_operator}),
          topic("measured_js_topic", "measured_js", {station, in_task}),
          topic("measured_cp_topic", "measured_cp", {station, in_task}),
          topic("setpoint_cp_topic", "setpoint_cp", {station, in_task}),
          topic("measured_cf_topic", "measured_cf", {station, in_task, with_operator}),
          topic("servo_cf_topic", "servo_cf", {station, in_task, present("feedback")}),
          topic("setpoint_js_topic", "setpoint_js", {station, in_joint})};
}

std::vector<Node> plant_keys() {
  const When plant = kind_is({Kind::plant});
  return {link("command", "<robot>/servo_jf", "the effort command reader", plant, false),
          {.key = "command_format", .type = Type::enumeration, .fallback = std::string("teleop"),
           .meaning = "teleop: a JointEffortCommand from a controller of the run; ros2: sensor_msgs/JointState efforts "
                      "of a ROS 2 controller on rt/<command.topic>, real time only (docs/topics.md#ros-2-mode)",
           .names = {"teleop", "ros2"}, .when = {plant}},
          topic("measured_js_topic", "measured_js", {plant}),
          topic("measured_cp_topic", "measured_cp", {plant}),
          environment_node(plant),
          topic("measured_cf_topic", "measured_cf", {plant, present("environment")}),
          topic("measured_jf_topic", "measured_jf", {plant, present("environment")}),
          {.key = "command_timeout_s", .type = Type::number, .fallback = PlantConfig{}.command_timeout_s, .unit = "s",
           .range = "(0, 1]", .meaning = "the watchdog: no valid command for longer: safe stop (checked every tick)",
           .when = {plant}},
          {.key = "safe_stop", .type = Type::mapping,
           .default_note = "per joint a critically damped 5 Hz hold on the joint's inertia at initial_q",
           .meaning = "the safe stop tau = G(q) - D dq + K (q_stop - q)", .when = {plant},
           .children = {{.key = "damping", .type = Type::per_joint, .required = true, .unit = "N m s/rad",
                         .range = "[0, 10000]", .meaning = "D"},
                        {.key = "stiffness", .type = Type::per_joint, .required = true, .unit = "N m/rad",
                         .range = "[0, 100000]", .meaning = "K"}}}};
}

Node predictor() {
  const PredictorSettings p;
  return {.key = "predictor", .type = Type::mapping, .default_note = "absent: no delay compensation",
          .meaning = "the Krstic predictor (pd_gravity_* laws only)",
          .when = {kind_is({Kind::controller})},
          .children = {
              {.key = "mode", .type = Type::enumeration, .fallback = p.mode,
               .meaning = "how the prediction's integral is evaluated (docs/predictor.md)",
               .names = names_of<control::PredictorMode>()},
              {.key = "horizon_s", .type = Type::number, .required = true, .unit = "s", .range = "[0, 10]",
               .meaning = "fixed horizon, and the one used until an estimate arrives"},
              {.key = "max_horizon_s", .type = Type::number, .default_note = "max(1, 2 horizon_s)", .unit = "s",
               .range = "[horizon_s, 10]", .meaning = "bound on horizon + state age (sizes the buffers)"},
              {.key = "horizon_from", .type = Type::mapping, .default_note = "absent: the fixed horizon_s",
               .meaning = "follow a delay_estimator's estimate of a link",
               .children = {{.key = "estimator", .type = Type::string, .required = true,
                             .meaning = "the delay_estimator service"},
                            {.key = "link", .type = Type::string, .required = true,
                             .meaning = "the link in its links"},
                            {.key = "statistic", .type = Type::enumeration, .fallback = name(p.horizon_statistic),
                             .meaning = "which figure of the estimate is the horizon",
                             .names = names_of<PredictorSettings::Statistic>()},
                            {.key = "hysteresis_s", .type = Type::number, .fallback = p.horizon_hysteresis_s,
                             .unit = "s", .range = "[0, 10]",
                             .meaning = "re-set the horizon only when the estimate moved more than this"}}},
              {.key = "actuation_delay_s", .type = Type::number,
               .default_note = "one period of the plant simulating the robot (0 if none)", .unit = "s",
               .range = "[0, 1]", .meaning = "added to every horizon"},
              {.key = "correction_time_constant_s", .type = Type::number, .fallback = p.correction_time_constant_s,
               .unit = "s", .range = "[0, 100]", .meaning = "low-pass of the prediction-error correction; 0 = none"},
              {.key = "model_friction", .type = Type::enumeration,
               .fallback = std::string(p.model_nominal_friction ? "nominal" : "none"),
               .meaning = "friction of the prediction's model (docs/models.md §3)", .names = {"none", "nominal"}},
              {.key = "use_state_age", .type = Type::boolean, .fallback = p.use_state_age,
               .meaning = "add the state sample's age (offset-corrected) to the horizon"},
              {.key = "amortized_steps_per_tick", .type = Type::integer, .fallback = static_cast<double>(p.amortized_steps_per_tick),
               .range = "[2, 100]",
               .meaning = "forward_amortized: RK4 steps of its background integration per tick (docs/predictor.md)"},
              {.key = "rebuild_on_horizon_change", .type = Type::boolean, .fallback = p.rebuild_on_horizon_change,
               .meaning = "forward_amortized: rebuild at once when the horizon changes (false: the next background "
                          "integration takes the new window)"},
              {.key = "adaptation", .type = Type::enumeration, .fallback = p.adaptation,
               .meaning = "what the prediction's model learns from the plant's state and applied torque "
                          "(docs/predictor.md, \"Robustness to model error\")",
               .names = names_of<control::PredictorAdaptation>()},
              {.key = "observer_time_constant_s", .type = Type::number, .fallback = p.observer_time_constant_s,
               .unit = "s", .range = "[0.002, 100]", .meaning = "adaptation disturbance_observer: its time constant"},
              {.key = "identification_forgetting_time_s", .type = Type::number,
               .fallback = p.identification_forgetting_time_s, .unit = "s", .range = "[0.1, 1000]",
               .meaning = "adaptation identification: the least squares' memory"},
          }};
}

std::vector<Node> controller_keys() {
  const When controller = kind_is({Kind::controller});
  const ControllerConfig d;
  const When task_ref = is("space", {Space::task});
  Node reference{
      .key = "reference", .type = Type::mapping, .required = true, .meaning = "the reference reader",
      .when = {controller},
      .children = {{.key = "space", .type = Type::enumeration, .fallback = name(d.reference_space),
                    .meaning = "task: a TaskState mapped through the IK; joint: a JointState of qd, dqd",
                    .names = names_of<Space>()},
                   {.key = "topic", .type = Type::string, .required = true, .meaning = "the topic read"},
                   qos_node("qos", "control"),
                   latency_node(),
                   max_age_node(),
                   {.key = "scale", .type = Type::number, .fallback = d.reference_scale, .range = "(0, 100]",
                    .meaning = "target = offset + scale * reference", .when = {task_ref}},
                   {.key = "offset_m", .type = Type::numbers, .fallback = values(d.reference_offset_m), .unit = "m",
                    .range = "[-10, 10]", .meaning = "target offset; home: the robot's tip at its initial_q", .words = {"home"},
                    .size = 3, .when = {task_ref}}}};
  return {control(false, {controller}),
          reference,
          link("state", "<robot>/measured_js", "the commanded robot's joint state reader", controller, true),
          topic("command_topic", "servo_jf", {controller}),
          [&] {
            Node c = link("console", "the console of the station whose tip it follows",
                          "the operator console it obeys (absent: none): holds the slave while the operator is away or "
                          "clutched, re-indexes on a clutch release (docs/bilateral.md#console)",
                          controller, true);
            c.default_note = "absent: no console";
            return c;
          }(),
          predictor(),
          {.key = "resume_ramp_s", .type = Type::number, .fallback = d.resume_ramp_s, .unit = "s", .range = "[0, 10]",
           .meaning = "after a stale input, the target moves from the slave's position to the live reference over this long",
           .when = {controller}}};
}

std::vector<Node> delay_estimator_keys() {
  const When estimator = kind_is({Kind::delay_estimator});
  const DelayEstimatorConfig d;
  return {{.key = "window_s", .type = Type::number, .fallback = d.window_s, .unit = "s", .range = "(0, 60]",
           .meaning = "sliding window of the statistics", .when = {estimator}},
          {.key = "clock_probe_every", .type = Type::integer, .fallback = static_cast<double>(d.clock_probe_every),
           .unit = "ticks", .range = "[1, 1000000]", .meaning = "one clock-offset probe per link every this many ticks",
           .when = {estimator}},
          {.key = "probe_timeout_s", .type = Type::number, .fallback = d.probe_timeout_s, .unit = "s", .range = "(0, 60]",
           .meaning = "a probe unanswered this long is lost", .when = {estimator}},
          {.key = "links", .type = Type::entries, .required = true,
           .meaning = "the probed links by name (1..63 characters; the DelayEstimate's key), at least one",
           .when = {estimator},
           .children = {{.key = "<name>", .type = Type::mapping, .meaning = "one probed link",
                         .children = {{.key = "service", .type = Type::string, .required = true,
                                       .meaning = "the service that reads the link and answers the probes"},
                                      {.key = "topic", .type = Type::string, .required = true,
                                       .meaning = "its reader; probes take that reader's latency"},
                                      {.key = "return", .type = Type::mapping, .default_note = "absent: none",
                                       .meaning = "the reader whose latency the replies take",
                                       .children = {{.key = "service", .type = Type::string, .required = true,
                                                     .meaning = "its service"},
                                                    {.key = "topic", .type = Type::string, .required = true,
                                                     .meaning = "its topic"}}}}}}}};
}

Node service() {
  const ServiceConfig d;
  Node s{.key = "<name>", .type = Type::mapping, .meaning = "one service",
         .children = {
             {.key = "kind", .type = Type::enumeration, .required = true, .meaning = "what the service is",
              .names = names_of<Kind>()},
             {.key = "robot", .type = Type::string, .required = true,
              .meaning = "the robot instance it simulates (station, plant) or commands (controller)",
              .when = {kind_is({Kind::station, Kind::plant, Kind::controller})}},
             {.key = "rate_hz", .type = Type::number, .fallback = d.rate_hz, .unit = "Hz", .range = "[1, 20000]",
              .meaning = "loop rate"},
             {.key = "phase_s", .type = Type::number, .fallback = d.phase_s, .unit = "s", .range = "[0, 1/rate_hz)",
              .meaning = "offset of the loop's deadlines within its period"},
             qos_node("publish_qos", d.publish_qos, "telemetry for a delay_estimator"),
             {.key = "realtime_priority", .type = Type::integer, .fallback = static_cast<double>(d.realtime_priority),
              .range = "[0, 99]", .meaning = "SCHED_FIFO priority of the process; 0 = normal scheduling"},
             {.key = "lock_memory", .type = Type::boolean, .default_note = "true if realtime_priority > 0",
              .meaning = "lock the process's memory (mlockall) before the loop starts"},
             {.key = "thread_stack_kib", .type = Type::integer, .fallback = static_cast<double>(d.thread_stack_kib),
              .unit = "KiB", .range = "[64, 65536]",
              .meaning = "stack of each of the process's threads, its own and Cyclone DDS's"},
             {.key = "cpu_affinity", .type = Type::numbers, .default_note = "any CPU", .range = "[0, 1023]",
              .meaning = "CPUs the whole process (loop, DDS threads, CSV writer) may run on"},
             {.key = "log_writer_cpu_affinity", .type = Type::numbers, .default_note = "the process's CPUs",
              .range = "[0, 1023]", .meaning = "CPUs the CSV writer thread may run on"},
             {.key = "clock_offset_s", .type = Type::number, .fallback = d.clock_offset_s, .unit = "s",
              .range = "[-10, 10]", .meaning = "artificial offset of the service's application clock"},
             {.key = "host", .type = Type::string, .default_note = "the launcher's host",
              .meaning = "the host (a key of hosts) the service runs on (docs/hosts.md)"},
             {.key = "restart", .type = Type::mapping, .default_note = "never: a failure ends the run",
              .meaning = "what the launcher does when the service fails during the run (real time only)",
              .children = {{.key = "policy", .type = Type::enumeration, .required = true,
                            .meaning = "on-failure: start it again; it rejoins the running run",
                            .names = names_of<RestartPolicy::When>()},
                           {.key = "limit", .type = Type::integer, .fallback = static_cast<double>(d.restart.limit),
                            .range = "[1, 100]", .meaning = "restarts per run at most"}}},
         }};
  for (auto keys : {station_keys(), plant_keys(), controller_keys(), delay_estimator_keys()})
    for (auto& k : keys) s.children.push_back(std::move(k));
  return s;
}

Node robot() {
  const RobotConfig d;
  return {.key = "<name>", .type = Type::mapping, .meaning = "one robot instance",
          .children = {
              {.key = "model", .type = Type::enumeration, .required = true,
               .meaning = "the robot model (docs/models.md)",
               .names = robots::known_robot_models()},
              {.key = "initial_q", .type = Type::per_joint, .default_note = "zeros", .unit = "rad",
               .range = "inside the joint limits", .meaning = "initial joint position"},
              {.key = "initial_tip_m", .type = Type::numbers, .default_note = "none: initial_q", .unit = "m",
               .range = "[-10, 10]",
               .meaning = "instead of initial_q: the initial posture whose tip is here (the model's inverse kinematics)",
               .size = 3},
              {.key = "constraint_projection", .type = Type::boolean, .fallback = d.constraint_projection,
               .meaning = "a closed-chain device integrated on joint rates: project onto its loop-closure "
                          "equations after every step (false: integrate, measure the drift)"},
              {.key = "friction", .type = Type::mapping, .default_note = "the model's documented friction",
               .meaning = "simulated joint friction (plant or station side only)",
               .children = {{.key = "viscous", .type = Type::per_joint, .required = true, .unit = "N m s/rad",
                             .range = "[0, 100]", .meaning = "viscous friction"},
                            {.key = "coulomb", .type = Type::per_joint, .required = true, .unit = "N m",
                             .range = "[0, 100]", .meaning = "Coulomb friction"},
                            {.key = "smoothing_velocity", .type = Type::number,
                             .fallback = d.friction.smoothing_velocity_rad_s, .unit = "rad/s", .range = "(0, 100]",
                             .meaning = "tanh smoothing of the Coulomb term"}}},
              {.key = "mass_scale", .type = Type::number, .fallback = d.mass_scale, .range = "(0, 10]",
               .meaning = "model error of the simulated device: its masses times this (not for the spm4b)"},
          }};
}

Node host() {
  const HostConfig d;
  return {.key = "<name>", .type = Type::mapping,
          .meaning = "one host; 1..31 characters of A-Z a-z 0-9 _ - .",
          .children = {
              {.key = "address", .type = Type::string, .required = true,
               .meaning = "IPv4 address or DNS name its peers reach it at (unique)"},
              {.key = "clock_offset_s", .type = Type::number, .fallback = d.clock_offset_s, .unit = "s",
               .range = "[-10, 10]",
               .meaning = "artificial error of the host's clock, for tests on namespace hosts"},
          }};
}

void set_paths(Node& n, const std::string& path) {
  n.path = path;
  const std::string prefix = path.empty() ? "" : path + (n.type == Type::list ? "[]." : ".");
  for (auto& c : n.children) set_paths(c, prefix + c.key);
}

Node build() {
  const Scenario d;
  Node root{.key = "", .type = Type::mapping, .meaning = "a scenario file",
            .children = {
                {.key = "scenario", .type = Type::string, .required = true,
                 .meaning = "name; the run id starts with it"},
                {.key = "description", .type = Type::string, .fallback = d.description, .meaning = "free text"},
                plugins_node(),
                {.key = "duration_s", .type = Type::number, .required = true, .unit = "s", .range = "(0, 86400]",
                 .meaning = "run length"},
                {.key = "domain_id", .type = Type::integer, .default_note = "the launcher picks one per run",
                 .range = "[0, 232]", .meaning = "fixed DDS domain"},
                {.key = "record", .type = Type::boolean, .fallback = d.record,
                 .meaning = "record the run's DDS traffic into <run folder>/traffic.mcap (teleop_record, docs/recording.md)"},
                {.key = "ros2", .type = Type::boolean, .fallback = d.ros2,
                 .meaning = "ROS 2 mode: stations and plants also publish their state, controllers their commands, as "
                            "rt/<topic> in ROS 2's standard messages (docs/topics.md#ros-2-mode)"},
                {.key = "hosts", .type = Type::entries, .default_note = "absent: every service on the launcher's host",
                 .meaning = "the machines of a run over several hosts, by name (docs/hosts.md)",
                 .children = {host()}},
                {.key = "robots", .type = Type::entries, .required = true,
                 .meaning = "robot instances by name, at least one", .children = {robot()}},
                {.key = "services", .type = Type::entries, .required = true,
                 .meaning = "services by name, at least one, started in file order", .children = {service()}},
                {.key = "time", .type = Type::mapping, .meaning = "how the run's time relates to the host clock (docs/time.md)",
                 .children = {{.key = "mode", .type = Type::enumeration, .fallback = name(d.time.mode),
                               .meaning = "realtime: loops on the host clock; lockstep: simulated time, a tick "
                                          "runs once its inputs are in (results do not depend on the host)",
                               .names = names_of<TimeMode>()},
                              {.key = "paced", .type = Type::boolean, .fallback = d.time.paced,
                               .meaning = "lockstep: no tick before its wall-clock time (otherwise as fast as "
                                          "the slowest service allows)"},
                              {.key = "max_lead_s", .type = Type::number, .fallback = d.time.max_lead_s, .unit = "s",
                               .range = "(0, 10]",
                               .meaning = "lockstep: how far a service may run ahead of the others"},
                              {.key = "stall_timeout_s", .type = Type::number, .fallback = d.time.stall_timeout_s,
                               .unit = "s", .range = "(0, 3600]",
                               .meaning = "lockstep: longest wait for one tick's inputs before the service fails "
                                          "naming what it waits for"}}},
                {.key = "analysis", .type = Type::mapping, .meaning = "the run analysis",
                 .children = {{.key = "settle_s", .type = Type::number, .fallback = d.analysis.settle_s, .unit = "s",
                               .range = "[0, duration_s)", .meaning = "tracking errors are measured after this time"}}},
            }};
  set_paths(root, "");
  return root;
}

// ---------------------------------------------------------------- JSON Schema

using nlohmann::json;

json value_json(const Node& n) {
  return std::visit(
      [&](const auto& v) -> json {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, std::monostate>) return nullptr;
        else if constexpr (std::is_same_v<V, double>)
          return n.type == Type::integer ? json(static_cast<std::int64_t>(v)) : json(v);
        else return json(v);
      },
      n.fallback);
}

json numbers_json() { return {{"type", "array"}, {"items", {{"type", "number"}}}}; }

/// `s`, a number's schema, bounded by the numeric interval of `n`'s range, if it has one.
void bound(json& s, const Node& n) {
  const auto in = numeric_interval(n.range);
  if (!in) return;
  s[in->lo_open ? "exclusiveMinimum" : "minimum"] = in->lo;
  s[in->hi_open ? "exclusiveMaximum" : "maximum"] = in->hi;
}

/// {"properties": {a: {"properties": {b: inner}}}} for the dotted key "a.b.<leaf>".
json nested(const std::vector<std::string>& outer, json inner) {
  for (auto it = outer.rbegin(); it != outer.rend(); ++it) inner = {{"properties", {{*it, inner}}}};
  return inner;
}

std::vector<std::string> split(const std::string& dotted) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (auto dot = dotted.find('.'); dot != std::string::npos; from = dot + 1, dot = dotted.find('.', from))
    out.push_back(dotted.substr(from, dot - from));
  out.push_back(dotted.substr(from));
  return out;
}

/// The JSON Schema condition of `w`, seen from the mapping of `siblings`.
json condition_json(const When& w, const std::vector<Node>& siblings) {
  auto path = split(w.key);
  const std::string leaf = path.back();
  path.pop_back();
  const std::vector<Node>* level = &siblings;
  for (const auto& key : path) {
    const Node* next = nullptr;
    for (const auto& c : *level)
      if (c.key == key) next = &c;
    if (!next) throw std::logic_error("scenario schema: condition on an undeclared key " + w.key);
    level = &next->children;
  }
  const Node* discriminator = nullptr;
  for (const auto& c : *level)
    if (c.key == leaf) discriminator = &c;
  if (!discriminator) throw std::logic_error("scenario schema: condition on an undeclared key " + w.key);
  json c;
  switch (w.test) {
    case When::Test::present: c = {{"required", {leaf}}}; break;
    case When::Test::absent: c = {{"not", {{"required", {leaf}}}}}; break;
    case When::Test::one_of: {
      c = {{"properties", {{leaf, {{"enum", w.values}}}}}};
      // An absent discriminator takes its default: it meets the condition only if that is one of the values.
      const auto* dflt = std::get_if<std::string>(&discriminator->fallback);
      if (!dflt || std::find(w.values.begin(), w.values.end(), *dflt) == w.values.end()) c["required"] = {leaf};
      break;
    }
  }
  return nested(path, c);
}

json conditions_json(const Node& n, const std::vector<Node>& siblings) {
  json all = json::array();
  for (const auto& w : n.when) all.push_back(condition_json(w, siblings));
  return all.size() == 1 ? all[0] : json{{"allOf", all}};
}

/// Writes the JSON Schema of nodes. Each schema knows its JSON pointer, so a key's variants are
/// written once (in its property's anyOf) and referred to from their if/then, and a large object
/// written before (the QoS and latency blocks of every link) is referred to rather than repeated.
class Generator {
 public:
  /// The schema of `n`'s value (its conditions are its mapping's business), at pointer `at`.
  json node(const Node& n, const std::string& at) {
    const std::string base = n.words.empty() ? at : at + "/anyOf/0";
    json s;
    switch (n.type) {
      case Type::string: s = {{"type", "string"}}; break;
      case Type::number: s = {{"type", "number"}}; break;
      case Type::integer: s = {{"type", "integer"}}; break;
      case Type::boolean: s = {{"type", "boolean"}}; break;
      case Type::enumeration: s = {{"type", "string"}, {"enum", n.names}}; break;
      case Type::numbers:
        s = numbers_json();
        if (n.size > 0) s["minItems"] = s["maxItems"] = n.size;
        break;
      case Type::per_joint:
        s = numbers_json();
        s["minItems"] = 1;
        break;
      case Type::matrix: s = {{"type", "array"}, {"items", numbers_json()}}; break;
      case Type::strings: s = {{"type", "array"}, {"items", {{"type", "string"}}}}; break;
      case Type::mapping: s = mapping(n.children, base); break;
      case Type::entries:
        s = {{"type", "object"}, {"minProperties", 1},
             {"additionalProperties", node(n.children.at(0), base + "/additionalProperties")}};
        break;
      case Type::list: s = {{"type", "array"}, {"items", mapping(n.children, base + "/items")}}; break;
      case Type::qos:
        s = {{"anyOf", {{{"type", "string"}, {"enum", n.names}}, mapping(n.children, base + "/anyOf/1")}}};
        break;
    }
    switch (n.type) {
      case Type::number:
      case Type::integer: bound(s, n); break;
      case Type::numbers:
      case Type::per_joint: bound(s["items"], n); break;
      case Type::matrix: bound(s["items"]["items"], n); break;
      default: break;
    }
    if (!n.words.empty()) s = {{"anyOf", {s, {{"type", "string"}, {"enum", n.words}}}}};
    std::string d = n.meaning;
    if (!n.unit.empty()) d += " [" + n.unit + "]";
    if (!n.range.empty()) d += ", " + n.range;
    if (!n.when.empty()) d += "; applies when " + applies(n);
    if (!n.default_note.empty()) d += "; default: " + n.default_note;
    s["description"] = d;
    if (const auto v = value_json(n); !v.is_null()) s["default"] = v;
    return s;
  }

  /// An object of `children`, at pointer `at`: no other keys; a key that applies to some variants
  /// only is required (if so) where it applies and refused elsewhere (if/then/else on its
  /// discriminators).
  json mapping(const std::vector<Node>& children, const std::string& at) {
    json properties = json::object(), required = json::array(), rules = json::array();
    std::vector<std::string> keys;
    for (const auto& c : children)
      if (std::find(keys.begin(), keys.end(), c.key) == keys.end()) keys.push_back(c.key);
    for (const auto& key : keys) {
      const std::string property = at + "/properties/" + key;
      std::vector<const Node*> variants;
      for (const auto& c : children)
        if (c.key == key) variants.push_back(&c);
      if (variants.size() == 1 && variants[0]->when.empty()) {
        properties[key] = node(*variants[0], property);
        if (variants[0]->required) required.push_back(key);
        continue;
      }
      json any = json::array(), conds = json::array();
      for (const Node* v : variants) {
        if (v->when.empty())
          throw std::logic_error("scenario schema: " + v->path + " has variants, this one without a condition");
        const std::string pointer = variants.size() == 1 ? property : property + "/anyOf/" + std::to_string(any.size());
        any.push_back(node(*v, pointer));
        conds.push_back(conditions_json(*v, children));
        json then = json::object();
        if (variants.size() > 1) then["properties"] = {{key, {{"$ref", "#" + pointer}}}};
        if (v->required) then["required"] = {key};
        if (!then.empty()) rules.push_back({{"if", conds.back()}, {"then", then}});
      }
      properties[key] = variants.size() == 1 ? any[0] : json{{"anyOf", any}};
      rules.push_back({{"if", conds.size() == 1 ? conds[0] : json{{"anyOf", conds}}},
                       {"else", {{"properties", {{key, false}}}}}});
    }
    json s = {{"type", "object"}, {"properties", properties}, {"additionalProperties", false}};
    if (!required.empty()) s["required"] = required;
    if (!rules.empty()) s["allOf"] = rules;
    const auto text = s.dump();
    if (text.size() < 400) return s;
    const auto [it, first] = written_.emplace(text, at);
    return first ? s : json{{"$ref", "#" + it->second}};
  }

 private:
  std::map<std::string, std::string> written_;  ///< a large object schema's text -> where it is
};

}  // namespace

const Node& scenario() {
  // Rebuilt when a registry has gained an entry since (a plugin loaded after the first use); the
  // trees built before stay alive, so references into them stay valid.
  static std::mutex mutex;
  static std::list<Node> trees;
  static std::uint64_t built_at = 0;
  std::lock_guard lock(mutex);
  if (trees.empty() || built_at != core::registry_additions()) {
    trees.push_back(build());
    built_at = core::registry_additions();
  }
  return trees.back();
}

const Node* child(const Node& n, std::string_view key) {
  for (const auto& c : n.children)
    if (c.key == key) return &c;
  return nullptr;
}

std::string applies(const Node& n) {
  std::string out;
  for (const auto& w : n.when) {
    out += out.empty() ? "" : ", ";
    switch (w.test) {
      case When::Test::present: out += w.key + " is given"; break;
      case When::Test::absent: out += w.key + " is not given"; break;
      case When::Test::one_of: {
        out += w.key + " is ";
        for (std::size_t i = 0; i < w.values.size(); ++i)
          out += (i == 0 ? "" : i + 1 == w.values.size() ? " or " : ", ") + w.values[i];
      }
    }
  }
  return out;
}

json json_schema() {
  json s = Generator().mapping(scenario().children, "");
  s["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  s["title"] = "teleop scenario file";
  s["description"] =
      "A scenario of the teleoperation project (docs/scenario.md), generated from common/config/schema.cpp by "
      "teleop_launch --schema. Keys of one service kind, control law or reference space are conditioned on "
      "their discriminator (if/then); the loader checks more (ranges, joint counts, links between services).";
  return s;
}

}  // namespace teleop::config::schema
