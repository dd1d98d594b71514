#include "dds/qos_profiles.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dds/error.hpp"
#include "qos_internal.hpp"

namespace teleop::dds {
namespace {

// The single definition of every profile; every policy is spelled out so this table is the one to
// read (docs/topics.md and the table in qos_profiles.hpp copy it).
const std::vector<QosProfile>& registry() {
  static const std::vector<QosProfile> profiles = {
      {.name = "control",
       .description = "1 kHz state/command streams: only the newest sample matters, a lost one is "
                      "superseded 1 ms later, so never retransmit",
       .reliability = Reliability::best_effort,
       .history_kind = HistoryKind::keep_last,
       .history_depth = 1,
       .durability = Durability::volatile_kind,
       .deadline_s = 0.010,
       .liveliness = LivelinessKind::automatic,
       .liveliness_lease_s = std::nullopt,
       .latency_budget_s = 0.0,
       .max_blocking_time_s = 0.1},
      {.name = "control_reliable",
       .description = "newest-sample streams that must not silently drop a sample",
       .reliability = Reliability::reliable,
       .history_kind = HistoryKind::keep_last,
       .history_depth = 1,
       .durability = Durability::volatile_kind,
       .deadline_s = std::nullopt,
       .liveliness = LivelinessKind::automatic,
       .liveliness_lease_s = std::nullopt,
       .latency_budget_s = 0.0,
       .max_blocking_time_s = 0.1},
      {.name = "telemetry",
       .description = "recorders and monitors: every sample, buffered against short stalls",
       .reliability = Reliability::reliable,
       .history_kind = HistoryKind::keep_last,
       .history_depth = 100,
       .durability = Durability::volatile_kind,
       .deadline_s = std::nullopt,
       .liveliness = LivelinessKind::automatic,
       .liveliness_lease_s = std::nullopt,
       .latency_budget_s = 0.0,
       .max_blocking_time_s = 0.1},
      {.name = "probe",
       .description = "delay-estimator probes and replies: a few per second per link, each one "
                      "counts (a lost probe is counted, never retransmitted: a retransmission "
                      "would measure the retry, not the link)",
       .reliability = Reliability::best_effort,
       .history_kind = HistoryKind::keep_last,
       .history_depth = 64,
       .durability = Durability::volatile_kind,
       .deadline_s = std::nullopt,
       .liveliness = LivelinessKind::automatic,
       .liveliness_lease_s = std::nullopt,
       .latency_budget_s = 0.0,
       .max_blocking_time_s = 0.1},
      {.name = "run_control",
       .description = "launcher commands: late joiners receive the latest command",
       .reliability = Reliability::reliable,
       .history_kind = HistoryKind::keep_last,
       .history_depth = 1,
       .durability = Durability::transient_local,
       .deadline_s = std::nullopt,
       .liveliness = LivelinessKind::automatic,
       .liveliness_lease_s = std::nullopt,
       .latency_budget_s = 0.0,
       .max_blocking_time_s = 0.1},
  };
  return profiles;
}

}  // namespace

const QosProfile& qos_profile(std::string_view name) {
  for (const auto& p : registry()) {
    if (p.name == name) return p;
  }
  std::string known;
  for (const auto& p : registry()) known += (known.empty() ? "" : ", ") + p.name;
  throw std::invalid_argument("unknown QoS profile '" + std::string(name) + "' (known: " + known + ")");
}

std::vector<std::string> qos_profile_names() {
  std::vector<std::string> names;
  for (const auto& p : registry()) names.push_back(p.name);
  return names;
}

namespace detail {

dds_duration_t to_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds * 1e9 >= static_cast<double>(DDS_INFINITY)) return DDS_INFINITY;
  return static_cast<dds_duration_t>(std::llround(seconds * 1e9));
}

dds_duration_t to_duration(const std::optional<double>& seconds) {
  return seconds ? to_duration(*seconds) : DDS_INFINITY;
}

QosPtr make_empty_qos() {
  QosPtr qos(dds_create_qos());
  if (!qos) throw DdsError(DDS_RETCODE_OUT_OF_RESOURCES, "dds_create_qos()");
  return qos;
}

namespace {

// Cyclone rejects a bad policy only with DDS_RETCODE_BAD_PARAMETER at entity creation; say which.
void require(bool ok, const QosProfile& profile, const std::string& field, const std::string& problem,
             double value) {
  if (!ok) {
    std::ostringstream got;
    got << value;
    throw std::invalid_argument("QoS profile '" + profile.name + "': " + field + ": " + problem + " (got '" +
                                got.str() + "')");
  }
}

void require_duration(const std::optional<double>& seconds, const QosProfile& profile, const std::string& field) {
  if (seconds) require(*seconds >= 0.0, profile, field, "must be >= 0 s", *seconds);  // false for NaN too
}

}  // namespace

QosPtr make_qos(const QosProfile& profile) {
  if (profile.history_kind == HistoryKind::keep_last)
    require(profile.history_depth >= 1, profile, "history_depth", "must be >= 1", profile.history_depth);
  require_duration(profile.deadline_s, profile, "deadline_s");
  require_duration(profile.liveliness_lease_s, profile, "liveliness_lease_s");
  require_duration(profile.latency_budget_s, profile, "latency_budget_s");
  require_duration(profile.max_blocking_time_s, profile, "max_blocking_time_s");

  QosPtr qos = make_empty_qos();
  dds_qset_reliability(qos.get(),
                       profile.reliability == Reliability::reliable ? DDS_RELIABILITY_RELIABLE
                                                                    : DDS_RELIABILITY_BEST_EFFORT,
                       to_duration(profile.max_blocking_time_s));
  if (profile.history_kind == HistoryKind::keep_all)
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);  // depth is ignored for keep_all
  else
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, profile.history_depth);
  dds_qset_durability(qos.get(), profile.durability == Durability::transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                                   : DDS_DURABILITY_VOLATILE);
  dds_qset_deadline(qos.get(), to_duration(profile.deadline_s));
  dds_liveliness_kind_t liveliness = DDS_LIVELINESS_AUTOMATIC;
  switch (profile.liveliness) {
    case LivelinessKind::automatic: liveliness = DDS_LIVELINESS_AUTOMATIC; break;
    case LivelinessKind::manual_by_participant: liveliness = DDS_LIVELINESS_MANUAL_BY_PARTICIPANT; break;
    case LivelinessKind::manual_by_topic: liveliness = DDS_LIVELINESS_MANUAL_BY_TOPIC; break;
  }
  dds_qset_liveliness(qos.get(), liveliness, to_duration(profile.liveliness_lease_s));
  dds_qset_latency_budget(qos.get(), to_duration(profile.latency_budget_s));
  return qos;
}

}  // namespace detail
}  // namespace teleop::dds
