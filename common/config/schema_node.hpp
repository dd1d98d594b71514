#pragma once
/// The nodes of the scenario schema (config/schema.hpp): one key of a scenario file with its type,
/// default, unit, range, meaning and conditions, and the helpers for writing them. This header is on
/// the floor below the components (teleop_config_base): a component's own section (a control law's,
/// control/laws/law_registry.hpp) declares its keys with it, and the loader's tree (schema.hpp)
/// gathers them.
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/enum_names.hpp"

namespace teleop::config::schema {

enum class Type {
  string,
  number,
  integer,
  boolean,
  enumeration,  ///< one of `names`
  numbers,      ///< a list of numbers; `size` of them when size > 0 (e.g. [x, y, z])
  strings,      ///< a list of strings (file names)
  per_joint,    ///< a list of one number per joint of the service's robot
  matrix,       ///< a list of rows, each a list of numbers
  mapping,      ///< fixed keys: `children`
  entries,      ///< a map of named entries (`robots.<name>`): each key a name, each value `children[0]`
  list,         ///< a list of mappings, each with the keys `children`
  qos,          ///< a QoS profile name (`names`) or a mapping overriding single policies (`children`)
};

/// A condition for a key to apply. `key` is a key of the same mapping, or dotted a key of a mapping
/// inside it (`reference.space` seen from a service). one_of: it has one of `values` (an absent key
/// counts with its default); present / absent: the key is given / not given.
struct When {
  enum class Test { one_of, present, absent };
  std::string key = {};
  std::vector<std::string> values = {};
  Test test = Test::one_of;
  bool operator==(const When&) const = default;
};

/// A default the reader uses when the key is absent, when it is one value.
using Value = std::variant<std::monostate, double, bool, std::string, std::vector<double>>;

/// One key of a scenario file. Written with designated initialisers, in this order.
struct Node {
  std::string key = {};                 ///< "<name>" for the entry of an entries node
  Type type = Type::string;             ///< what its value is
  bool required = false;                ///< where it applies (see `when`)
  Value fallback = {};                  ///< the default, when it is one value
  std::string default_note = {};        ///< the default in words when it is none ("the robot's initial_q")
  std::string unit = {};                ///< "s", "Hz", "N m/rad", ...
  std::string range = {};               ///< "(0, 20000]", "> 0", ...
  std::string meaning = {};             ///< one line
  std::vector<std::string> names = {};  ///< enumeration, qos: the accepted names
  std::vector<std::string> words = {};  ///< words accepted in place of the type ("home", "none", "keep_all")
  int size = 0;                         ///< numbers: the fixed count (0: any)
  std::vector<When> when = {};          ///< all must hold for the key to apply (none: always)
  std::vector<Node> children = {};      ///< mapping, list, qos: the keys; entries: the one entry
  std::string path = {};                ///< set by the tree: "services.<name>.rate_hz", "...steps[].at_s"
  bool operator==(const Node&) const = default;
};

/// A numeric interval, as a node's `range` writes it ("(0, 20000]").
struct Interval {
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
  [[nodiscard]] bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};

/// The interval a `range` text states: "[a, b]", "(a, b]", "[a, b)" or "(a, b)" with a <= b plain
/// numbers (or 2^N), optionally followed by ", <words>" ("[0, 86400], increasing"). Nothing for a
/// range in words or one bounded by another key ("inside the joint limits", "[0, 1/rate_hz)",
/// "[horizon_s, 10]"): the loader checks those by hand. The loader enforces every numeric interval of
/// a number, list of numbers or matrix it reads (config::Fields), so the range a key's docs show is
/// the one the loader applies.
std::optional<Interval> numeric_interval(std::string_view range);

// ---- helpers for writing nodes (used by the tree and by the law files)

/// The names of E's enum_names table, in its order.
template <typename E>
std::vector<std::string> names_of() {
  std::vector<std::string> out;
  for (const auto& entry : enum_names(E{})) out.emplace_back(entry.name);
  return out;
}
/// One enumerator's name, as a Value or a condition's value.
template <typename E>
std::string name(E value) {
  return std::string(to_name(value));
}
/// The condition "`key` is one of `values`" with the values named by E's table.
template <typename E>
When is(std::string key, std::initializer_list<E> values) {
  When w{std::move(key), {}, When::Test::one_of};
  for (auto v : values) w.values.push_back(name(v));
  return w;
}
inline When present(std::string key) { return {std::move(key), {}, When::Test::present}; }
inline When absent(std::string key) { return {std::move(key), {}, When::Test::absent}; }

}  // namespace teleop::config::schema
