#pragma once
/// The named QoS profiles of the project, defined in one place (src/qos_profiles.cpp).
///
/// | profile            | reliability | history     | durability      | deadline |
/// |--------------------|-------------|-------------|-----------------|----------|
/// | "control"          | best effort | keep last 1 | volatile        | 10 ms    |
/// | "control_reliable" | reliable    | keep last 1 | volatile        | -        |
/// | "telemetry"        | reliable    | keep last 100 | volatile      | -        |
/// | "probe"            | best effort | keep last 64 | volatile       | -        |
/// | "run_control"      | reliable    | keep last 1 | transient local | -        |
///
/// Matching rule to remember: a reader only matches a writer whose offered QoS is at least as strong
/// as requested (reliable >= best effort, transient local >= volatile, offered deadline <= requested
/// deadline). Writer and reader of one topic should therefore use the same profile; in particular a
/// "control" reader (10 ms deadline) does not match a writer without a deadline.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace teleop::dds {

/// DDS RELIABILITY policy kind.
enum class Reliability { kBestEffort, kReliable };
/// DDS DURABILITY policy kind (the subset this project uses).
enum class Durability { kVolatile, kTransientLocal };

/// One named set of QoS policies applied to a writer or reader.
struct QosProfile {
  std::string name;         ///< registry key, e.g. "control"
  std::string description;  ///< what the profile is for
  Reliability reliability = Reliability::kReliable;
  int history_depth = 1;  ///< KEEP_LAST depth [samples per instance], >= 1
  /// DEADLINE period [s]; empty = infinite. A writer that does not write within it raises
  /// offered-deadline-missed, a reader that receives nothing raises requested-deadline-missed.
  std::optional<double> deadline_s;
  Durability durability = Durability::kVolatile;
  /// Longest a reliable write blocks when the history is full [s] (RELIABILITY max_blocking_time).
  double max_blocking_time_s = 0.1;
};

/// Looks up a profile by name. Throws std::invalid_argument naming the unknown profile and listing
/// the known ones.
const QosProfile& qos_profile(std::string_view name);

/// Names of every defined profile, in definition order.
std::vector<std::string> qos_profile_names();

}  // namespace teleop::dds
