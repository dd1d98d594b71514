#include "config/fields.hpp"

#include <algorithm>
#include <cctype>
#include <limits>

#include "dds/qos_profiles.hpp"
#include "robots/robot_model.hpp"

namespace teleop::config {

void require(bool ok, const Fields& f, const std::string& key, const std::string& problem,
             const std::string& value) {
  if (!ok) f.fail(f.child_path(key), problem, value);
}

std::string message_text(const std::string& text, std::size_t max_bytes) { return printable(text, max_bytes); }

std::string Fields::topic(const std::string& key, std::optional<std::string> fallback) {
  const bool given = has(key);
  auto name = string(key, std::move(fallback));
  const bool ok = !name.empty() && name.size() <= kMaxTopicBytes && std::isalnum(static_cast<unsigned char>(name.front())) &&
                  std::all_of(name.begin(), name.end(),
                              [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-' || c == '/'; });
  if (!ok)
    fail(child_path(key),
         std::string(given ? "" : "(its default, from the robot's name) ") + "a topic name is 1.." +
             std::to_string(kMaxTopicBytes) + " characters of A-Z a-z 0-9 _ - /, starting with a letter or digit",
         name);
  return name;
}

namespace {
/// The node at dotted `path` below `node` (undefined if any part is missing). By value and through
/// const lookups only: yaml-cpp inserts on a non-const lookup and writes through Node assignment.
YAML::Node lookup(const YAML::Node& node, std::string_view path) {
  if (!node.IsDefined() || !node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const auto dot = path.find('.');
  const YAML::Node child = node[std::string(path.substr(0, dot))];
  return dot == std::string_view::npos ? child : lookup(child, path.substr(dot + 1));
}
}  // namespace

bool Fields::applies_here(const schema::Node& n) const {
  for (const auto& w : n.when) {
    // The discriminator's schema node, for its default when the file leaves it out.
    const schema::Node* declared = nullptr;
    Schema at = schema_;
    for (std::string_view rest = w.key; !rest.empty();) {
      const auto dot = rest.find('.');
      const std::string_view part = rest.substr(0, dot);
      rest = dot == std::string_view::npos ? std::string_view() : rest.substr(dot + 1);
      declared = nullptr;
      for (const auto* s : at)
        for (const auto& c : s->children)
          if (c.key == part && declared == nullptr) declared = &c;
      if (declared == nullptr) return false;
      at = {declared};
    }
    const YAML::Node value = lookup(node_, w.key);
    const bool given = value.IsDefined() && !value.IsNull();
    switch (w.test) {
      case schema::When::Test::present: if (!given) return false; break;
      case schema::When::Test::absent: if (given) return false; break;
      case schema::When::Test::one_of: {
        std::string word;
        if (given && value.IsScalar()) word = value.Scalar();
        else if (const auto* d = std::get_if<std::string>(&declared->fallback); !given && d != nullptr) word = *d;
        else return false;
        if (std::find(w.values.begin(), w.values.end(), word) == w.values.end()) return false;
      }
    }
  }
  return true;
}

void Fields::check_in_range(const std::string& key, const std::string& field, double v) const {
  const Schema nodes = nodes_of(key);
  for (const auto* n : nodes) {
    if (nodes.size() > 1 && !applies_here(*n)) continue;
    const auto interval = schema::numeric_interval(n->range);
    if (interval && !interval->contains(v))
      fail(field,
           std::string(n->type == schema::Type::integer ? "must be an integer in " : "must be in ") +
               n->range.substr(0, n->range.find_first_of(")]") + 1) + (n->unit.empty() ? "" : " " + n->unit),
           fmt_num(v));
    return;  // the first variant that applies decides
  }
}

std::string location(const YAML::Node& node) {
  if (!node.IsDefined()) return "";
  const auto mark = node.Mark();
  if (mark.is_null()) return "";
  return " at line " + std::to_string(mark.line + 1) + ", column " + std::to_string(mark.column + 1);
}

std::string fmt_num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string join(const std::vector<double>& v) {
  std::ostringstream s;
  s << "[";
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  s << "]";
  return s.str();
}

/// Joint count of a model known to robots::make_robot_model, or nothing.
std::optional<int> model_dof(const std::string& model) {
  for (const auto& name : robots::known_robot_models())
    if (name == model) return robots::make_robot_model(model)->dof();
  return std::nullopt;
}

std::string list(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

namespace {

/// A duration in seconds >= 0, or "none" (infinite: +infinity in dds::QosOverrides).
double seconds_or_none(Fields& f, const std::string& key) {
  const auto n = f.node()[key];
  if (n.IsScalar() && n.as<std::string>() == "none") {
    f.raw(key);
    return std::numeric_limits<double>::infinity();
  }
  const double v = f.number(key);
  require(v >= 0, f, key, "must be >= 0 s or \"none\"", fmt_num(v));
  return v;
}

/// A per-joint list longer than any robot's joint count is refused by its length, before its
/// entries are read or printed.
void refuse_long_joint_list(Fields& f, const std::string& key, int dof) {
  if (!f.has(key)) return;
  const auto n = f.node()[key];
  if (n.IsSequence() && n.size() > static_cast<std::size_t>(kMaxJoints))
    f.fail_at(n, f.child_path(key), "must have one entry per joint (" + std::to_string(dof) + ")",
              std::to_string(n.size()) + " entries");
}

}  // namespace

QosChoice qos(Fields& f, const std::string& key, const std::string& fallback) {
  const auto known = dds::qos_profile_names();
  auto profile_name = [&](Fields& m, const std::string& k, std::optional<std::string> dflt) {
    auto name = m.string(k, std::move(dflt));
    if (std::find(known.begin(), known.end(), name) == known.end())
      m.fail(m.child_path(k), "unknown QoS profile (known: " + list(known) + ")", name);
    return name;
  };
  if (!f.has(key) || f.node()[key].IsScalar()) {
    const auto name = profile_name(f, key, fallback);
    return {name, dds::qos_profile(name)};
  }
  // A mapping: a profile and single-policy overrides of it (docs/topics.md, "Per-link overrides").
  auto m = f.map(key);
  const auto name = profile_name(m, "profile", std::nullopt);
  dds::QosOverrides o;
  if (m.has("reliability")) o.reliability = enum_field<dds::Reliability>(m, "reliability", "reliability");
  else m.raw("reliability");
  if (m.has("durability")) o.durability = enum_field<dds::Durability>(m, "durability", "durability");
  else m.raw("durability");
  if (m.has("history")) {
    if (m.node()["history"].IsScalar()) {
      o.history_kind = enum_field<dds::HistoryKind>(m, "history", "history kind");
      require(*o.history_kind == dds::HistoryKind::keep_all, m, "history",
              "must be keep_all or {kind: keep_last, depth: <n>}", "keep_last");
    } else {
      auto h = m.map("history");
      o.history_kind = enum_field<dds::HistoryKind>(h, "kind", "history kind");
      if (*o.history_kind == dds::HistoryKind::keep_last) {
        const double depth = h.number("depth");
        require(depth >= 1 && depth <= 10000 && depth == std::floor(depth), h, "depth",
                "must be an integer in [1, 10000] (samples)", fmt_num(depth));
        o.history_depth = static_cast<int>(depth);
      } else {
        reject_keys(h, {"depth"}, "applies to kind: keep_last only");
      }
      h.finish();
    }
  } else {
    m.raw("history");
  }
  if (m.has("deadline_s")) o.deadline_s = seconds_or_none(m, "deadline_s");
  else m.raw("deadline_s");
  if (m.has("liveliness")) {
    auto l = m.map("liveliness");
    if (l.has("kind")) o.liveliness = enum_field<dds::LivelinessKind>(l, "kind", "liveliness kind");
    else l.raw("kind");
    if (l.has("lease_s")) o.liveliness_lease_s = seconds_or_none(l, "lease_s");
    else l.raw("lease_s");
    l.finish();
  } else {
    m.raw("liveliness");
  }
  if (m.has("latency_budget_s")) {
    o.latency_budget_s = m.number("latency_budget_s");
    require(*o.latency_budget_s >= 0, m, "latency_budget_s", "must be >= 0 s", fmt_num(*o.latency_budget_s));
  } else {
    m.raw("latency_budget_s");
  }
  m.finish();
  return {name, dds::with_overrides(dds::qos_profile(name), o)};
}

std::vector<double> per_joint(Fields& f, const std::string& key, int dof, double min_value,
                              bool strictly_greater, std::optional<std::vector<double>> fallback) {
  refuse_long_joint_list(f, key, dof);
  auto v = f.numbers(key, fallback);
  if (static_cast<int>(v.size()) != dof)
    f.fail(f.child_path(key), "must have one entry per joint (" + std::to_string(dof) + ")", join(v));
  for (std::size_t i = 0; i < v.size(); ++i) {
    const bool ok = strictly_greater ? v[i] > min_value : v[i] >= min_value;
    if (!ok)
      f.fail(f.child_path(key) + "[" + std::to_string(i) + "]",
             std::string("must be ") + (strictly_greater ? "> " : ">= ") + fmt_num(min_value), fmt_num(v[i]));
  }
  return v;
}

/// The index of `key`'s value in `names`; otherwise fails naming them as `what` (known: ...).
std::size_t choice(Fields& f, const std::string& key, const std::vector<std::string>& names, const std::string& what,
                   std::optional<std::string> fallback) {
  const auto value = f.string(key, std::move(fallback));
  const auto it = std::find(names.begin(), names.end(), value);
  if (it == names.end()) f.fail(f.child_path(key), "unknown " + what + " (known: " + list(names) + ")", value);
  return static_cast<std::size_t>(it - names.begin());
}

/// Fails if `f` has any of `keys`: they do not apply, and silently ignoring them would mislead.
void reject_keys(Fields& f, const std::vector<std::string>& keys, const std::string& why) {
  for (const auto& key : keys)
    if (f.has(key)) f.fail(f.child_path(key), why, Fields::describe(f.raw(key)));
}

/// `key` as one position per joint of `model` [rad], each inside the model's joint limits.
std::vector<double> joint_positions(Fields& f, const std::string& key, const std::string& model,
                                    std::optional<std::vector<double>> fallback) {
  const auto m = robots::make_robot_model(model);
  refuse_long_joint_list(f, key, m->dof());
  auto q = f.numbers(key, std::move(fallback));
  if (static_cast<int>(q.size()) != m->dof())
    f.fail(f.child_path(key), "must have one entry per joint (" + std::to_string(m->dof()) + ")", join(q));
  const auto& lim = m->limits();
  for (int i = 0; i < m->dof(); ++i)
    if (q[i] < lim.q_min(i) || q[i] > lim.q_max(i))
      f.fail(f.child_path(key) + "[" + std::to_string(i) + "]",
             "outside the " + model + " joint limits [" + fmt_num(lim.q_min(i)) + ", " + fmt_num(lim.q_max(i)) +
                 "] rad (docs/models.md)",
             fmt_num(q[i]));
  // A parallel mechanism has no model where it does not assemble (robots/spm4b_model.hpp).
  if (!m->mass_matrix(Eigen::Map<const Eigen::VectorXd>(q.data(), m->dof())).allFinite())
    f.fail(f.child_path(key), "the " + model + " does not assemble there, or is singular", join(q));
  return q;
}

double in_unit_interval(Fields& f, const std::string& key, std::optional<double> fallback) {
  const double v = f.number(key, fallback);
  require(v > 0 && v < 1, f, key, "must be in (0, 1)", fmt_num(v));
  return v;
}

}  // namespace teleop::config
