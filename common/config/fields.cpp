#include "config/fields.hpp"

#include <algorithm>
#include <limits>

#include "dds/qos_profiles.hpp"
#include "robots/robot_model.hpp"

namespace teleop::config {

void require(bool ok, const Fields& f, const std::string& key, const std::string& problem,
             const std::string& value) {
  if (!ok) f.fail(f.child_path(key), problem, value);
}

std::string message_text(const std::string& text, std::size_t max_bytes) {
  std::string out;
  const std::size_t n = std::min(text.size(), max_bytes);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out.push_back(static_cast<char>(c));
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
  }
  if (text.size() > n) out += "... (" + std::to_string(text.size() - n) + " more bytes)";
  return out;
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
