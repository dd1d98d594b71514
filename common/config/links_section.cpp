// The reader links of services: topic, QoS profile and the optional injected `latency`.
#include "config/fields.hpp"
#include "config/sections.hpp"

namespace teleop::config {

/// Optional `latency:` block of a link: delay_s, jitter {type, s}, loss_probability, seed,
/// preserve_order. Absent: nullopt.
std::optional<dds::LinkImpairment> parse_latency(Fields& parent, const std::string& key) {
  if (!parent.has(key)) {
    parent.raw(key);
    return std::nullopt;
  }
  auto f = parent.map(key);
  dds::LinkImpairment imp;
  imp.delay_s = f.number("delay_s", imp.delay_s);
  require(imp.delay_s >= 0, f, "delay_s", "must be >= 0 s", fmt_num(imp.delay_s));
  if (f.has("jitter")) {
    auto j = f.map("jitter");
    imp.jitter = enum_field<dds::LinkImpairment::Jitter>(j, "type", "jitter type", imp.jitter);
    imp.jitter_s = j.number("s", imp.jitter_s);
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
      Fields step = f.item("steps", i);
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
  imp.loss_probability = f.number("loss_probability", imp.loss_probability);
  require(imp.loss_probability >= 0 && imp.loss_probability <= 1, f, "loss_probability", "must be in [0, 1]",
          fmt_num(imp.loss_probability));
  const double seed = f.number("seed", static_cast<double>(imp.seed));
  require(seed >= 0 && seed <= 9007199254740992.0 && seed == std::floor(seed), f, "seed",
          "must be an integer in [0, 2^53]", fmt_num(seed));
  imp.seed = static_cast<uint64_t>(seed);
  imp.preserve_order = f.boolean("preserve_order", imp.preserve_order);
  f.finish();
  imp.validate();  // the checks above name the scenario field; this one guards the struct's own rules
  return imp;
}

LinkConfig parse_link(Fields& parent, const std::string& key, const std::string& default_topic) {
  LinkConfig link;
  link.topic = default_topic;
  if (!parent.has(key)) {
    parent.raw(key);
    return link;
  }
  auto f = parent.map(key);
  link.topic = f.string("topic", default_topic);
  require(!link.topic.empty(), f, "topic", "must not be empty", link.topic);
  {
    auto q = qos(f, "qos", "control");
    link.qos = q.name;
    link.qos_profile = q.profile;
  }
  link.latency = parse_latency(f, "latency");
  f.finish();
  return link;
}

}  // namespace teleop::config
