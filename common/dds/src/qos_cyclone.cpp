// The Cyclone side of QoS profiles: a QosProfile as a dds_qos_t (the profiles themselves and the
// matching rule are plain C++, in qos_profiles.cpp and qos_match.cpp).
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dds/error.hpp"
#include "duration_ns.hpp"
#include "qos_internal.hpp"

namespace teleop::dds {

namespace detail {

static_assert(kInfiniteNs == DDS_INFINITY, "duration_ns.hpp's infinity must be Cyclone's");

dds_duration_t to_duration(double seconds) { return duration_ns(seconds); }

dds_duration_t to_duration(const std::optional<double>& seconds) { return duration_ns(seconds); }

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

std::string incompatible_policy(dds_qos_policy_id_t policy) {
  switch (policy) {
    case DDS_RELIABILITY_QOS_POLICY_ID: return "reliability";
    case DDS_DURABILITY_QOS_POLICY_ID: return "durability";
    case DDS_DEADLINE_QOS_POLICY_ID: return "deadline";
    case DDS_LIVELINESS_QOS_POLICY_ID: return "liveliness";
    case DDS_LATENCYBUDGET_QOS_POLICY_ID: return "latency budget";
    case DDS_PARTITION_QOS_POLICY_ID: return "partition";
    case DDS_OWNERSHIP_QOS_POLICY_ID: return "ownership";
    case DDS_DESTINATIONORDER_QOS_POLICY_ID: return "destination order";
    case DDS_PRESENTATION_QOS_POLICY_ID: return "presentation";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID: return "message type (a build with another idl/teleop.idl?)";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID:
      return "data representation (our @appendable types travel as XCDR2 only; a peer that reads or writes only "
             "XCDR1, as Fast DDS 2.x and ROS 2 do, cannot match: docs/topics.md#interop)";
    default: return "QoS";
  }
}

}  // namespace detail

}  // namespace teleop::dds
