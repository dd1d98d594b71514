// The sections of a bilateral run, read through the interaction registries
// (interaction/interaction_registry.hpp): a plant's `environment`, a station's `operator` and
// `feedback` (docs/bilateral.md). Their schema nodes are built here too, beside their readers.
#include <string>
#include <vector>

#include "config/fields.hpp"
#include "config/sections.hpp"
#include "interaction/interaction_registry.hpp"
#include "robots/model_registry.hpp"

namespace teleop::config {

namespace {

using schema::Node;
using schema::Type;
using schema::When;

/// `variant` naming the registry's entries (required), then each entry's own keys conditioned on it.
template <class Entry>
Node component_node(std::string key, const core::Registry<Entry>& registry, const std::string& variant,
                    std::string meaning, std::vector<When> when, std::string default_note) {
  Node n{.key = std::move(key), .type = Type::mapping, .default_note = std::move(default_note),
         .meaning = std::move(meaning), .when = std::move(when)};
  n.children.push_back({.key = variant, .type = Type::enumeration, .required = true,
                        .meaning = "the " + registry.kind() + " (docs/bilateral.md)", .names = registry.names()});
  for (const auto* entry : registry.entries())
    for (Node c : entry->schema()) {
      c.when.insert(c.when.begin(), When{variant, {std::string(entry->name)}});
      schema::add_variant_node(n.children, std::move(c), variant);
    }
  return n;
}

/// Reads `variant` among the registry's names and the chosen entry's keys; refuses the section for a
/// robot whose simulated device cannot take a tip force.
template <class Entry>
ComponentConfig parse_component(Fields f, const core::Registry<Entry>& registry, const std::string& variant,
                                const interaction::SectionContext& ctx) {
  ComponentConfig c;
  const auto names = registry.names();
  c.type = names[choice(f, variant, names, registry.kind())];
  c.settings = registry.find(c.type)->parse(f, ctx);
  f.finish();
  return c;
}

}  // namespace

namespace schema {

Node environment_node(const When& plant) {
  return component_node("environment", interaction::environment_registry(), "type",
                        "what the slave's tip touches: a contact whose force acts on it and is published as measured_cf",
                        {plant}, "absent: free space");
}

Node operator_node(std::vector<When> station_in_task) {
  return component_node("operator", interaction::operator_registry(), "model",
                        "the person holding the master's handle, pulling it along the reference (the intended path)",
                        std::move(station_in_task), "absent: the master's local law tracks the reference");
}

Node feedback_node(std::vector<When> with_operator) {
  Node n = component_node("feedback", interaction::bilateral_registry(), "law",
                          "the master's half of a bilateral architecture: the force it renders to the operator",
                          std::move(with_operator), "absent: the master renders nothing");
  auto remote_link = [](std::string key, std::string topic_note, std::string meaning) {
    return Node{.key = std::move(key), .type = Type::mapping, .default_note = "the defaults below",
                .meaning = std::move(meaning),
                .children = {{.key = "topic", .type = Type::string, .default_note = std::move(topic_note),
                              .meaning = "the topic read"},
                             qos_node("qos", "control"), latency_node(), max_age_node()}};
  };
  n.children.push_back({.key = "slave", .type = Type::string,
                        .default_note = "the robot of the controller that follows this station's measured_cp",
                        .meaning = "the robot at the other end"});
  n.children.push_back(remote_link("state", "<slave>/measured_cp", "the slave's tip state (laws that read it)"));
  n.children.push_back(remote_link("force", "<slave>/measured_cf", "the slave's contact force (laws that read it)"));
  n.children.push_back(remote_link("channel", "<slave>/channel",
                                   "the slave's ChannelPort (two_port_tdpa, wave_variables); absent: the feedback "
                                   "link the law reads, on <slave>/channel (docs/bilateral.md)"));
  return n;
}

Node console_node(std::vector<When> with_operator) {
  const ConsoleConfig d;
  return {.key = "console", .type = Type::mapping, .default_note = "the operator present, no clutch, scale 1",
          .meaning = "the operator's console: dead-man, clutch and force-feedback scale over the run (docs/bilateral.md#console)",
          .when = std::move(with_operator),
          .children = {
              {.key = "events", .type = Type::list, .default_note = "none",
               .meaning = "changes of the console, in time order",
               .children = {{.key = "at_s", .type = Type::number, .required = true, .unit = "s",
                             .range = "[0, 86400], increasing", .meaning = "from this time of the run on"},
                            {.key = "operator_present", .type = Type::boolean, .default_note = "unchanged",
                             .meaning = "dead-man: false = the operator let go (the slave holds, feedback fades out)"},
                            {.key = "clutch", .type = Type::boolean, .default_note = "unchanged",
                             .meaning = "true = pressed: the master moves, the slave holds; release re-indexes"},
                            {.key = "force_feedback_scale", .type = Type::number, .default_note = "unchanged",
                             .range = "[0, 1]", .meaning = "factor on the rendered force"}}},
              {.key = "fade_s", .type = Type::number, .fallback = d.fade_s, .unit = "s", .range = "(0, 10]",
               .meaning = "the rendered force moves to a new gain over this long (no kick when letting go)"},
              {.key = "topic", .type = Type::string, .default_note = "<robot>/console", .meaning = "topic written"}}};
}

}  // namespace schema

ConsoleConfig parse_console(Fields& station, const std::string& robot) {
  ConsoleConfig c;
  c.topic = robot + "/console";
  if (!station.has("console")) {
    station.raw("console");
    return c;
  }
  auto f = station.map("console");
  c.fade_s = f.number("fade_s", c.fade_s);
  c.topic = f.topic("topic", c.topic);
  if (f.has("events")) {
    const auto n = f.raw("events").size();
    for (std::size_t i = 0; i < n; ++i) {
      auto e = f.item("events", i);
      ConsoleEvent ev;
      ev.at_s = e.number("at_s");
      require(c.events.empty() || ev.at_s > c.events.back().at_s, e, "at_s", "must be later than the event before",
              fmt_num(ev.at_s));
      if (e.has("operator_present")) ev.operator_present = e.boolean("operator_present", true);
      else e.raw("operator_present");
      if (e.has("clutch")) ev.clutch = e.boolean("clutch", false);
      else e.raw("clutch");
      if (e.has("force_feedback_scale")) ev.force_feedback_scale = e.number("force_feedback_scale");
      else e.raw("force_feedback_scale");
      require(ev.operator_present || ev.clutch || ev.force_feedback_scale, e, "at_s",
              "an event changes at least one of operator_present, clutch, force_feedback_scale", fmt_num(ev.at_s));
      e.finish();
      c.events.push_back(ev);
    }
  } else {
    f.raw("events");
  }
  f.finish();
  return c;
}

std::optional<ComponentConfig> parse_environment(Fields& plant, const RobotConfig& robot, int dof,
                                                 double sample_time_s) {
  if (!plant.has("environment")) {
    plant.raw("environment");
    return std::nullopt;
  }
  require_tip_load(plant, "environment", robot);
  return parse_component(plant.map("environment"), interaction::environment_registry(), "type",
                         {robot, dof, sample_time_s});
}

std::optional<ComponentConfig> parse_operator(Fields& station, const RobotConfig& robot, int dof, double sample_time_s) {
  if (!station.has("operator")) {
    station.raw("operator");
    return std::nullopt;
  }
  require_tip_load(station, "operator", robot);
  return parse_component(station.map("operator"), interaction::operator_registry(), "model",
                         {robot, dof, sample_time_s});
}

FeedbackConfig parse_feedback(Fields f, const RobotConfig& robot, int dof, double sample_time_s) {
  FeedbackConfig fb;
  const auto names = interaction::bilateral_registry().names();
  fb.law.type = names[choice(f, "law", names, interaction::bilateral_registry().kind())];
  const auto& entry = *interaction::bilateral_registry().find(fb.law.type);
  fb.law.settings = entry.parse(f, {robot, dof, sample_time_s});
  fb.reads_state = entry.needs_slave_state;
  fb.reads_force = entry.needs_slave_force;
  if (const auto* common = dynamic_cast<const interaction::BilateralSettings*>(fb.law.settings.get()))
    fb.passivity = common->passivity;
  fb.slave = f.string("slave", "");
  // The topics' defaults name the slave, known once every service is read (resolve_feedback).
  fb.state_in = parse_link(f, "state", "", true);
  fb.force_in = parse_link(f, "force", "", true);
  fb.slave_half = static_cast<bool>(entry.build_slave);
  if (f.has("channel")) fb.channel_from_file = parse_link(f, "channel", "", true);
  else f.raw("channel");
  const auto unused = [&](const char* key, bool read) {
    require(read || !f.has(key), f, key, "law '" + fb.law.type + "' does not read it; remove the block", "");
  };
  unused("state", fb.reads_state);
  unused("force", fb.reads_force);
  f.finish();
  return fb;
}

void require_tip_load(Fields& f, const std::string& key, const RobotConfig& robot) {
  const auto* model = robots::robot_model_registry().find(robot.model);
  const auto* device = model ? robots::simulated_device_registry().find(model->device) : nullptr;
  if (device && !device->refuses_tip_load.empty())
    f.fail(f.child_path(key), "robot '" + robot.name + "' (model " + robot.model + ") is simulated by device '" +
                                  device->name + "', which cannot apply a force at its tip: " + device->refuses_tip_load,
           "");
}

}  // namespace teleop::config
