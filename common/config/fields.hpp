#pragma once
/// The one reader of scenario fields: a strict YAML mapping reader (every key consumed or reported
/// as unknown) and the typed readers every section uses (numbers, per-joint lists, joint positions,
/// matrices, enums by their name table). Every error is "<file>: <field.path>: <problem> (got
/// '<value>')". Used by the section modules of common/config and by the control laws' own sections
/// (control/laws/law_registry.hpp); yaml-cpp stays out of every other header. Part of
/// teleop_config_base, the floor below the components.
#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "config/scenario.hpp"
#include "config/schema_node.hpp"
#include "core/enum_names.hpp"
#include "core/printable.hpp"
#include "dds/qos_profiles.hpp"

namespace teleop::config {

/// Reads one YAML mapping strictly: every key must be consumed or it is reported as unknown.
/// Field paths ("services.plant.rate_hz") travel along so every error names where it happened.
/// It knows the mapping's node of the scenario schema (config/schema.hpp): reading, or asking for,
/// a key the schema does not declare there is a programming error (std::logic_error).
/// `text` as it may appear in a message (core/printable.hpp: control bytes and bytes >= 0x80 as \xNN,
/// at most `max_bytes` of it).
std::string message_text(const std::string& text, std::size_t max_bytes = 200);

/// Longest string value a scenario may hold [bytes]: names, topics and file names are short, and a
/// description is one line.
inline constexpr std::size_t kMaxStringBytes = 4096;
/// Longest topic name [bytes]: the IDL's string<63> of TopicCount.topic and DelayProbe.topic.
inline constexpr std::size_t kMaxTopicBytes = 63;
/// Longest list of numbers [entries] (per-joint lists are further held to kMaxJoints, matrices to
/// their shape).
inline constexpr std::size_t kMaxListEntries = 1000;
/// Most entries of a map of named entries (robots, services, hosts, an estimator's links).
inline constexpr std::size_t kMaxNamedEntries = 64;

/// " at line L, column C" of `node` in its file (1-based, as yaml-cpp's own messages count), or ""
/// for a node that has no position.
std::string location(const YAML::Node& node);

class Fields {
 public:
  /// `schema`: the mapping's node (schema::scenario() for a file's top level).
  Fields(const YAML::Node& node, std::string path, const std::string& file, const schema::Node& schema)
      : Fields(node, std::move(path), file, Schema{&schema}) {}

  /// Throws ScenarioError "<file>: <field>: <problem> (got '<value>')", the file, field and value
  /// made printable (message_text) so that no byte of the file reaches a terminal as a control code.
  [[noreturn]] void fail(const std::string& field, const std::string& problem,
                         const std::string& value) const {
    std::ostringstream msg;
    msg << message_text(file_) << ": " << (field.empty() ? "<top level>" : message_text(field)) << ": " << problem;
    if (!value.empty()) msg << " (got '" << message_text(value) << "')";
    throw ScenarioError(msg.str());
  }

  /// As fail(), with the position of `node` in the file (" at line L, column C") after `problem`.
  [[noreturn]] void fail_at(const YAML::Node& node, const std::string& field, const std::string& problem,
                            const std::string& value) const {
    fail(field, problem + location(node), value);
  }

  std::string child_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  bool has(const std::string& key) const {
    check_declared(key);
    return static_cast<bool>(node_[key]);
  }

  YAML::Node raw(const std::string& key) {
    check_declared(key);
    seen_.insert(key);
    return node_[key];
  }

  Fields map(const std::string& key) {
    auto n = raw(key);
    if (!n) fail(child_path(key), "is required", "");
    return Fields(n, child_path(key), file_, nodes_of(key));
  }

  /// The entry `name` of a map of named entries (`robots.<name>`, `services.<name>`, ...).
  Fields entry(const std::string& name) {
    Schema entry;
    for (const auto* s : schema_)
      if (s->type == schema::Type::entries) entry.push_back(&s->children.front());
    if (entry.empty()) undeclared("<name>");
    seen_.insert(name);
    auto n = node_[name];
    if (!n) fail(child_path(name), "is required", "");
    return Fields(n, child_path(name), file_, std::move(entry));
  }

  /// Item `i` of the list of mappings `key` (which must be a sequence), as "key[i]".
  Fields item(const std::string& key, std::size_t i) {
    return Fields(raw(key)[i], child_path(key) + "[" + std::to_string(i) + "]", file_, nodes_of(key));
  }

  std::string string(const std::string& key, std::optional<std::string> fallback = {}) {
    auto n = raw(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(child_path(key), "is required", "");
    }
    if (!n.IsScalar()) fail_at(n, child_path(key), "must be a string, not " + kind_of(n), describe(n));
    auto text = n.as<std::string>();
    if (text.size() > kMaxStringBytes)
      fail_at(n, child_path(key), "must be at most " + std::to_string(kMaxStringBytes) + " bytes long",
              std::to_string(text.size()) + " bytes");
    return text;
  }

  /// A list of strings (each as string() reads one), at most kMaxListEntries of them; absent: empty.
  std::vector<std::string> strings(const std::string& key) {
    auto n = raw(key);
    if (!n) return {};
    if (!n.IsSequence()) fail_at(n, child_path(key), "must be a list of strings, not " + kind_of(n), describe(n));
    if (n.size() > kMaxListEntries)
      fail_at(n, child_path(key), "must have at most " + std::to_string(kMaxListEntries) + " entries",
              std::to_string(n.size()) + " entries");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string field = child_path(key) + "[" + std::to_string(i) + "]";
      if (!n[i].IsScalar()) fail_at(n[i], field, "must be a string, not " + kind_of(n[i]), describe(n[i]));
      out.push_back(n[i].as<std::string>());
      if (out.back().size() > kMaxStringBytes)
        fail_at(n[i], field, "must be at most " + std::to_string(kMaxStringBytes) + " bytes long",
                std::to_string(out.back().size()) + " bytes");
    }
    return out;
  }

  /// A DDS topic name: 1..kMaxTopicBytes characters of A-Z a-z 0-9 _ - /, starting with a letter or
  /// digit (it travels in fixed IDL strings, names CSV columns and is printed as it is).
  std::string topic(const std::string& key, std::optional<std::string> fallback = {});

  /// `true` or `false` (YAML's other spellings are refused: one way to write it).
  bool boolean(const std::string& key, bool fallback) {
    if (!has(key)) {
      raw(key);
      return fallback;
    }
    const auto word = string(key);
    if (word != "true" && word != "false") fail(child_path(key), "must be true or false", word);
    return word == "true";
  }

  double number(const std::string& key, std::optional<double> fallback = {}) {
    auto n = raw(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(child_path(key), "is required", "");
    }
    const double v = as_number(n, child_path(key));
    check_in_range(key, child_path(key), v);
    return v;
  }

  std::vector<double> numbers(const std::string& key, std::optional<std::vector<double>> fallback = {}) {
    auto n = raw(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(child_path(key), "is required", "");
    }
    if (!n.IsSequence()) fail_at(n, child_path(key), "must be a list of numbers, not " + kind_of(n), describe(n));
    if (n.size() > kMaxListEntries)
      fail_at(n, child_path(key), "must have at most " + std::to_string(kMaxListEntries) + " entries",
              std::to_string(n.size()) + " entries");
    std::vector<double> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string field = child_path(key) + "[" + std::to_string(i) + "]";
      out.push_back(as_number(n[i], field));
      check_in_range(key, field, out.back());
    }
    return out;
  }

  Vector3 vector3(const std::string& key, Vector3 fallback) {
    if (!has(key)) {
      raw(key);
      return fallback;
    }
    auto v = numbers(key);
    if (v.size() != 3) fail(child_path(key), "must have 3 entries [x, y, z]", std::to_string(v.size()) + " entries");
    return Vector3(v[0], v[1], v[2]);
  }

  /// A `rows` x `cols` matrix written as a list of rows, each a list of numbers.
  std::vector<std::vector<double>> matrix(const std::string& key, int rows, int cols) {
    auto n = raw(key);
    if (!n) fail(child_path(key), "is required", "");
    const std::string shape = " (a " + std::to_string(rows) + " x " + std::to_string(cols) + " matrix)";
    if (!n.IsSequence() || static_cast<int>(n.size()) != rows)
      fail_at(n, child_path(key), "must be a list of " + std::to_string(rows) + " rows" + shape, describe(n));
    std::vector<std::vector<double>> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string row_path = child_path(key) + "[" + std::to_string(i) + "]";
      if (!n[i].IsSequence() || static_cast<int>(n[i].size()) != cols)
        fail_at(n[i], row_path, "must be a list of " + std::to_string(cols) + " numbers" + shape, describe(n[i]));
      out.emplace_back();
      for (std::size_t j = 0; j < n[i].size(); ++j) {
        const std::string field = row_path + "[" + std::to_string(j) + "]";
        out.back().push_back(as_number(n[i][j], field));
        check_in_range(key, field, out.back().back());
      }
    }
    return out;
  }

  /// Rejects keys nobody asked for: a typo must not silently fall back to a default. The message
  /// names the key, its path and the keys that were read here (those that apply).
  void finish() const {
    for (std::size_t i = 0; i < keys_.size(); ++i) {
      const auto& key = keys_[i];
      if (seen_.count(key)) continue;
      std::string allowed;
      for (const auto& k : seen_) allowed += (allowed.empty() ? "" : ", ") + k;
      fail(child_path(key),
           std::string(key.empty() ? "unknown key '' (an empty key)" : "unknown key") + location(key_nodes_[i]) +
               (allowed.empty() ? std::string(" (none applies here)") : " (expected one of: " + allowed + ")"),
           key);
    }
  }

  /// The keys of this mapping in file order (each a plain scalar: the constructor refuses others).
  const std::vector<std::string>& keys() const { return keys_; }

  /// Fails unless this map of named entries has at most kMaxNamedEntries entries.
  void limit_entries(const std::string& what) const {
    if (keys_.size() > kMaxNamedEntries)
      fail_at(node_, path_.empty() ? "<top level>" : path_,
              "names at most " + std::to_string(kMaxNamedEntries) + " " + what, std::to_string(keys_.size()) + " entries");
  }

  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return file_; }

  /// `n` as a message shows it: a scalar's text, a small list or mapping in flow style, a large one
  /// by its size only (a message never grows with the file).
  static std::string describe(const YAML::Node& n) {
    if (!n) return "nothing";
    if (n.IsScalar()) return n.as<std::string>();
    if (n.IsNull()) return "null";
    if ((n.IsSequence() || n.IsMap()) && (n.size() > 16 || !small(n, 3)))
      return kind_of(n) + " of " + std::to_string(n.size()) + " entries";
    return flow(n);
  }

  /// "a mapping", "a list", "a string", "null".
  static std::string kind_of(const YAML::Node& n) {
    if (n.IsMap()) return "a mapping";
    if (n.IsSequence()) return "a list";
    if (n.IsScalar()) return "a string";
    return "null";
  }

 private:
  /// The schema nodes of this mapping: one, or one per variant of a key that has several
  /// (`services.<name>.reference` of a station and of a controller).
  using Schema = std::vector<const schema::Node*>;

  Fields(const YAML::Node& node, std::string path, const std::string& file, Schema schema)
      : node_(node), path_(std::move(path)), file_(file), schema_(std::move(schema)) {
    if (!node_.IsMap())
      fail_at(node_, path_.empty() ? "<top level>" : path_, "must be a mapping, not " + kind_of(node_), describe(node_));
    // yaml-cpp keeps repeated keys and lookups return the first: a second value would be ignored.
    std::set<std::string> keys;
    for (const auto& kv : node_) {
      // A mapping or a list as a key (`[a]: 1`, `? {a: 1}`) names no field.
      if (!kv.first.IsScalar())
        fail_at(kv.first, path_.empty() ? "<top level>" : path_, "keys must be plain names, not " + kind_of(kv.first),
                describe(kv.first));
      const auto key = kv.first.as<std::string>();
      if (!keys.insert(key).second) fail_at(kv.first, child_path(key), "duplicate key", key);
      keys_.push_back(key);
      key_nodes_.push_back(kv.first);
    }
  }

  /// A small node on one line, as YAML's flow style writes it: "[1, 2]", "{a: 1}".
  static std::string flow(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    if (!n.IsSequence() && !n.IsMap()) return "null";
    std::string out = n.IsMap() ? "{" : "[";
    for (const auto& c : n) {
      if (out.size() > 1) out += ", ";
      out += n.IsMap() ? flow(c.first) + ": " + flow(c.second) : flow(c);
    }
    return out + (n.IsMap() ? "}" : "]");
  }

  /// True if `n` nests no deeper than `depth` levels (describe() prints only shallow values).
  static bool small(const YAML::Node& n, int depth) {
    if (!n.IsSequence() && !n.IsMap()) return true;
    if (depth == 0) return false;
    for (const auto& c : n) {
      if (n.IsMap() ? !(small(c.first, depth - 1) && small(c.second, depth - 1)) : !small(c, depth - 1)) return false;
    }
    return true;
  }

  /// Throws std::logic_error unless the schema declares `key` here (a scan of a few keys).
  void check_declared(const std::string& key) const {
    for (const auto* s : schema_)
      if (s->type != schema::Type::entries)
        for (const auto& c : s->children)
          if (c.key == key) return;
    undeclared(key);
  }

  /// The schema nodes of `key` here (one per variant); throws std::logic_error if there are none.
  Schema nodes_of(const std::string& key) const {
    Schema found;
    for (const auto* s : schema_)
      if (s->type != schema::Type::entries)
        for (const auto& c : s->children)
          if (c.key == key) found.push_back(&c);
    if (found.empty()) undeclared(key);
    return found;
  }

  [[noreturn]] void undeclared(const std::string& key) const {
    const std::string& at = schema_.empty() ? path_ : schema_.front()->path;
    throw std::logic_error("scenario schema does not declare " + (at.empty() ? key : at + "." + key));
  }

  /// Fails naming `field` unless `v` lies in the numeric interval of `key`'s range in the schema
  /// (schema::numeric_interval; of the variant that applies here when the key has several). A range in
  /// words is checked by the section that reads the key.
  void check_in_range(const std::string& key, const std::string& field, double v) const;
  /// Whether schema node `n`'s conditions hold in this mapping (an absent discriminator counts with
  /// its default), as the JSON Schema's if/then decides it.
  bool applies_here(const schema::Node& n) const;

  double as_number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail_at(n, field, "must be a number, not " + kind_of(n), describe(n));
    double v = 0;
    if (!YAML::convert<double>::decode(n, v)) fail(field, "must be a number", n.as<std::string>());
    if (!std::isfinite(v)) fail(field, "must be finite", n.as<std::string>());
    return v;
  }

  YAML::Node node_;
  std::string path_;
  const std::string& file_;
  Schema schema_;
  std::set<std::string> seen_;
  std::vector<std::string> keys_;      ///< in file order
  std::vector<YAML::Node> key_nodes_;  ///< the key nodes of keys_ (their positions)
};

/// Fails naming `key` of `f` unless `ok`.
void require(bool ok, const Fields& f, const std::string& key, const std::string& problem, const std::string& value);

/// A number as the error messages print it (shortest round-trip-ish form of operator<<).
std::string fmt_num(double v);
/// "[a, b, c]".
std::string join(const std::vector<double>& v);
/// "a, b, c".
std::string list(const std::vector<std::string>& names);

/// Joint count of a model known to robots::make_robot_model, or nothing.
std::optional<int> model_dof(const std::string& model);

/// A `qos:` setting: its base profile's name and the resolved profile.
struct QosChoice {
  std::string name;         ///< one of dds::qos_profile_names()
  dds::QosProfile profile;  ///< that profile with the setting's overrides
};
/// `key` as a profile name (one of dds::qos_profile_names()) or a mapping {profile, reliability,
/// history, durability, deadline_s, liveliness {kind, lease_s}, latency_budget_s} overriding single
/// policies of it (docs/topics.md, "Per-link overrides"); absent: the profile `fallback`.
QosChoice qos(Fields& f, const std::string& key, const std::string& fallback);

/// `key` as one number per joint, each >= (or >, with strictly_greater) `min_value`.
std::vector<double> per_joint(Fields& f, const std::string& key, int dof, double min_value, bool strictly_greater,
                              std::optional<std::vector<double>> fallback = {});

/// The index of `key`'s value in `names`; otherwise fails naming them as `what` (known: ...).
std::size_t choice(Fields& f, const std::string& key, const std::vector<std::string>& names, const std::string& what,
                   std::optional<std::string> fallback = {});

/// The enumerator of E named by `key` (E's enum_names table, core/enum_names.hpp); otherwise fails
/// naming the table's names as `what` (known: ...).
template <typename E>
E enum_field(Fields& f, const std::string& key, const std::string& what, std::optional<E> fallback = {}) {
  std::vector<std::string> names;
  for (const auto& entry : enum_names(E{})) names.emplace_back(entry.name);
  std::optional<std::string> fallback_name;
  if (fallback) fallback_name = std::string(to_name(*fallback));
  return enum_names(E{})[choice(f, key, names, what, fallback_name)].value;
}

/// Fails if `f` has any of `keys`: they do not apply, and silently ignoring them would mislead.
void reject_keys(Fields& f, const std::vector<std::string>& keys, const std::string& why);

/// `key` as one position per joint of `model` [rad], each inside the model's joint limits.
std::vector<double> joint_positions(Fields& f, const std::string& key, const std::string& model,
                                    std::optional<std::vector<double>> fallback = {});

/// `key` in the open interval (0, 1).
double in_unit_interval(Fields& f, const std::string& key, std::optional<double> fallback = {});

}  // namespace teleop::config
