#pragma once
/// The named QoS profiles of the project, defined in one place (src/qos_profiles.cpp), the single-
/// policy overrides a scenario link may apply to one, and the DDS request-vs-offered matching rule.
///
/// | profile            | reliability | history       | durability      | deadline | liveliness | latency budget |
/// |--------------------|-------------|---------------|-----------------|----------|------------|----------------|
/// | "control"          | best effort | keep last 1   | volatile        | 10 ms    | automatic  | 0              |
/// | "control_reliable" | reliable    | keep last 1   | volatile        | -        | automatic  | 0              |
/// | "telemetry"        | reliable    | keep last 100 | volatile        | -        | automatic  | 0              |
/// | "probe"            | best effort | keep last 64  | volatile        | -        | automatic  | 0              |
/// | "run_control"      | reliable    | keep last 1   | transient local | -        | automatic  | 0              |
/// | "lockstep_clock"   | reliable    | keep last 1   | transient local | -        | automatic  | 0              |
/// | "agent"            | reliable    | keep all      | volatile        | -        | automatic  | 0              |
/// | "agent_heartbeat"  | best effort | keep last 8   | volatile        | -        | automatic  | 0              |
///
/// (- = infinite; every profile's liveliness lease is infinite and its max blocking time 100 ms, 1 s for
/// "lockstep_clock", 2 s for "agent".)
///
/// Matching rule (qos_incompatibility): a reader only matches a writer whose offered QoS is at least
/// as strong as requested: reliable >= best effort, transient local >= volatile, offered deadline <=
/// requested deadline, offered liveliness kind >= requested (automatic < manual by participant <
/// manual by topic) with offered lease <= requested lease, offered latency budget <= requested.
/// Writer and reader of one topic should therefore use the same profile; in particular a "control"
/// reader (10 ms deadline) does not match a writer without a deadline.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/enum_names.hpp"

namespace teleop::dds {

/// DDS RELIABILITY policy kind (best_effort < reliable in the matching rule).
enum class Reliability { best_effort, reliable };
constexpr auto enum_names(Reliability) {
  return std::array{EnumName{Reliability::best_effort, "best_effort"},
                    EnumName{Reliability::reliable, "reliable"}};
}

/// DDS HISTORY policy kind: keep the newest `history_depth` samples per instance, or all of them
/// (bounded only by the resource limits). Not part of the matching rule.
enum class HistoryKind { keep_last, keep_all };
constexpr auto enum_names(HistoryKind) {
  return std::array{EnumName{HistoryKind::keep_last, "keep_last"}, EnumName{HistoryKind::keep_all, "keep_all"}};
}

/// DDS DURABILITY policy kind, the subset this project uses (volatile < transient_local).
/// `volatile_kind` because `volatile` is a C++ keyword; its name is "volatile".
enum class Durability { volatile_kind, transient_local };
constexpr auto enum_names(Durability) {
  return std::array{EnumName{Durability::volatile_kind, "volatile"},
                    EnumName{Durability::transient_local, "transient_local"}};
}

/// DDS LIVELINESS policy kind: who asserts that a writer is alive (automatic < manual_by_participant
/// < manual_by_topic in the matching rule). automatic: the DDS implementation, while the process
/// runs; manual_by_participant: any write (or assertion) of the writer's participant; manual_by_topic:
/// a write (or assertion) of that writer.
enum class LivelinessKind { automatic, manual_by_participant, manual_by_topic };
constexpr auto enum_names(LivelinessKind) {
  return std::array{EnumName{LivelinessKind::automatic, "automatic"},
                    EnumName{LivelinessKind::manual_by_participant, "manual_by_participant"},
                    EnumName{LivelinessKind::manual_by_topic, "manual_by_topic"}};
}

/// One set of QoS policies applied to a writer or reader: a named profile, possibly with overrides.
struct QosProfile {
  std::string name = {};         ///< registry key, e.g. "control" (kept by with_overrides)
  std::string description = {};  ///< what the profile is for
  Reliability reliability = Reliability::reliable;
  HistoryKind history_kind = HistoryKind::keep_last;
  int history_depth = 1;  ///< KEEP_LAST depth [samples per instance], >= 1; unused with keep_all
  Durability durability = Durability::volatile_kind;
  /// DEADLINE period [s]; empty = infinite. A writer that does not write within it raises
  /// offered-deadline-missed, a reader that receives nothing raises requested-deadline-missed.
  std::optional<double> deadline_s = std::nullopt;
  LivelinessKind liveliness = LivelinessKind::automatic;
  /// LIVELINESS lease duration [s]; empty = infinite. A writer not asserted alive within it is
  /// considered not alive by its readers.
  std::optional<double> liveliness_lease_s = std::nullopt;
  /// LATENCY_BUDGET duration [s], >= 0: a hint of the acceptable delay from write to delivery.
  double latency_budget_s = 0.0;
  /// Longest a reliable write blocks when the history is full [s] (RELIABILITY max_blocking_time).
  double max_blocking_time_s = 0.1;
};

/// Single-policy overrides of a named profile (every field optional; +infinity in deadline_s or
/// liveliness_lease_s means "remove it / infinite"). Values are taken as given: the scenario reader
/// checks their ranges and names the field; Reader/Writer creation rejects what DDS cannot take.
struct QosOverrides {
  std::optional<Reliability> reliability = std::nullopt;
  std::optional<HistoryKind> history_kind = std::nullopt;
  std::optional<int> history_depth = std::nullopt;  ///< [samples per instance]
  std::optional<Durability> durability = std::nullopt;
  std::optional<double> deadline_s = std::nullopt;  ///< [s]; +infinity = no deadline
  std::optional<LivelinessKind> liveliness = std::nullopt;
  std::optional<double> liveliness_lease_s = std::nullopt;  ///< [s]; +infinity = infinite lease
  std::optional<double> latency_budget_s = std::nullopt;    ///< [s]
  /// True if no policy is overridden.
  [[nodiscard]] bool empty() const;
};

/// Looks up a profile by name. Throws std::invalid_argument naming the unknown profile and listing
/// the known ones.
const QosProfile& qos_profile(std::string_view name);

/// Names of every defined profile, in definition order.
std::vector<std::string> qos_profile_names();

/// `base` with the overrides applied; the result's name is base.name (overrides are listed by
/// describe()).
QosProfile with_overrides(const QosProfile& base, const QosOverrides& overrides);

/// Why a reader requesting `requested` would not match a writer offering `offered` (DDS
/// request-vs-offered rules: reliability, durability, deadline, liveliness kind and lease,
/// latency budget), or nothing if it would match. Every reason names the policy and both values,
/// e.g. "deadline: the reader requests 0.01 s, the writer offers none (infinite)"; several reasons
/// are joined with "; ".
std::optional<std::string> qos_incompatibility(const QosProfile& offered, const QosProfile& requested);

/// One line naming every policy of a profile, for logs and summary.json, e.g. "control: reliability
/// best_effort, history keep_last 1, durability volatile, deadline 0.01 s, liveliness automatic,
/// lease infinite, latency_budget 0 s, max_blocking_time 0.1 s"; when `profile.name` is a defined
/// profile and some policies differ from it, ends with " (overrides: deadline, ...)".
std::string describe(const QosProfile& profile);

}  // namespace teleop::dds
