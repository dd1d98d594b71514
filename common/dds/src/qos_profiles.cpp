#include "dds/qos_profiles.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>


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
      {.name = "lockstep_clock",
       .description = "lockstep progress of each service: the latest reaches every peer, late joiners too",
       .reliability = Reliability::reliable,
       .history_kind = HistoryKind::keep_last,
       .history_depth = 1,
       .durability = Durability::transient_local,
       .deadline_s = std::nullopt,
       .liveliness = LivelinessKind::automatic,
       .liveliness_lease_s = std::nullopt,
       .latency_budget_s = 0.0,
       .max_blocking_time_s = 1.0},
      {.name = "agent",
       .description = "host agent protocol: commands, events and file parts; every one counts",
       .reliability = Reliability::reliable,
       .history_kind = HistoryKind::keep_all,
       .history_depth = 1,
       .durability = Durability::volatile_kind,
       .deadline_s = std::nullopt,
       .liveliness = LivelinessKind::automatic,
       .liveliness_lease_s = std::nullopt,
       .latency_budget_s = 0.0,
       .max_blocking_time_s = 2.0},
      {.name = "agent_heartbeat",
       .description = "host agent liveness: the newest heartbeat per host; never blocks on a dead peer",
       .reliability = Reliability::best_effort,
       .history_kind = HistoryKind::keep_last,
       .history_depth = 8,
       .durability = Durability::volatile_kind,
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

}  // namespace teleop::dds
