// QoS over real Cyclone DDS, in-process on the loopback configuration (own domain per process, own
// partition per test): every policy of a profile is on the created writer and reader (read back
// with dds_get_qos / dds_qget_*), and qos_incompatibility() agrees with Cyclone's own matching for
// a representative set of offered/requested pairs: the pair matches (publication and subscription
// matched) exactly when the rule says so, and otherwise Cyclone raises requested-incompatible-qos
// (and offered-incompatible-qos) naming a policy the rule names too.
//
// This file (with common/dds) may include <dds/dds.h>: reading QoS and statuses back needs the C API.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dds/all.hpp"
#include "dds_test_util.hpp"  // tests/unit/common

using namespace std::chrono_literals;
namespace td = teleop::dds;
using teleop::test::test_domain;
using teleop::test::unique_partition;

namespace {

constexpr dds_duration_t kDiscoveryTimeout = DDS_SECS(10);

std::optional<double> seconds_or_infinite(dds_duration_t d) {
  if (d == DDS_INFINITY) return std::nullopt;
  return static_cast<double>(d) / 1e9;
}

// The policies Cyclone holds for `entity`, as a profile named `name` (so describe() compares them).
td::QosProfile applied(dds_entity_t entity, const std::string& name) {
  dds_qos_t* qos = dds_create_qos();
  if (dds_get_qos(entity, qos) != DDS_RETCODE_OK) throw std::runtime_error("dds_get_qos failed");
  td::QosProfile p;
  p.name = name;
  dds_reliability_kind_t rel{};
  dds_duration_t max_blocking = 0;
  dds_history_kind_t hist{};
  int32_t depth = 0;
  dds_durability_kind_t dur{};
  dds_duration_t deadline = 0, lease = 0, budget = 0;
  dds_liveliness_kind_t live{};
  const bool all = dds_qget_reliability(qos, &rel, &max_blocking) && dds_qget_history(qos, &hist, &depth) &&
                   dds_qget_durability(qos, &dur) && dds_qget_deadline(qos, &deadline) &&
                   dds_qget_liveliness(qos, &live, &lease) && dds_qget_latency_budget(qos, &budget);
  dds_delete_qos(qos);
  if (!all) throw std::runtime_error("a policy is missing from the entity's QoS");
  p.reliability = rel == DDS_RELIABILITY_RELIABLE ? td::Reliability::reliable : td::Reliability::best_effort;
  p.max_blocking_time_s = static_cast<double>(max_blocking) / 1e9;
  p.history_kind = hist == DDS_HISTORY_KEEP_ALL ? td::HistoryKind::keep_all : td::HistoryKind::keep_last;
  p.history_depth = depth;
  if (dur == DDS_DURABILITY_TRANSIENT_LOCAL)
    p.durability = td::Durability::transient_local;
  else if (dur == DDS_DURABILITY_VOLATILE)
    p.durability = td::Durability::volatile_kind;
  else
    throw std::runtime_error("durability kind outside the project's subset");
  p.deadline_s = seconds_or_infinite(deadline);
  p.liveliness = live == DDS_LIVELINESS_MANUAL_BY_TOPIC         ? td::LivelinessKind::manual_by_topic
                 : live == DDS_LIVELINESS_MANUAL_BY_PARTICIPANT ? td::LivelinessKind::manual_by_participant
                                                                : td::LivelinessKind::automatic;
  p.liveliness_lease_s = seconds_or_infinite(lease);
  p.latency_budget_s = static_cast<double>(budget) / 1e9;
  return p;
}

// What Cyclone decided for one writer/reader pair.
struct Outcome {
  bool matched = false;
  bool incompatible = false;
  dds_qos_policy_id_t requested_policy = DDS_INVALID_QOS_POLICY_ID;  // reader side, last reported
  dds_qos_policy_id_t offered_policy = DDS_INVALID_QOS_POLICY_ID;    // writer side
};

// Waits (on a waitset, not polling) until the reader is matched or told the QoS is incompatible.
Outcome match_outcome(const td::Participant& p, dds_entity_t writer, dds_entity_t reader) {
  // The Reader only enables the matched status; the test also wants the incompatible one.
  EXPECT_EQ(dds_set_status_mask(reader, DDS_SUBSCRIPTION_MATCHED_STATUS | DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS),
            DDS_RETCODE_OK);
  const dds_entity_t ws = dds_create_waitset(p.handle());
  EXPECT_GT(ws, 0);
  EXPECT_EQ(dds_waitset_attach(ws, reader, 0), DDS_RETCODE_OK);
  Outcome out;
  const dds_time_t give_up = dds_time() + kDiscoveryTimeout;
  for (;;) {
    // Reading a status resets it, so read first: in-process endpoints may be decided already.
    dds_subscription_matched_status_t m{};
    dds_requested_incompatible_qos_status_t ri{};
    EXPECT_EQ(dds_get_subscription_matched_status(reader, &m), DDS_RETCODE_OK);
    EXPECT_EQ(dds_get_requested_incompatible_qos_status(reader, &ri), DDS_RETCODE_OK);
    out.matched = m.current_count > 0;
    out.incompatible = ri.total_count > 0;
    out.requested_policy = static_cast<dds_qos_policy_id_t>(ri.last_policy_id);
    if (out.matched || out.incompatible || dds_time() >= give_up) break;
    (void)dds_waitset_wait_until(ws, nullptr, 0, give_up);
  }
  dds_offered_incompatible_qos_status_t oi{};
  EXPECT_EQ(dds_get_offered_incompatible_qos_status(writer, &oi), DDS_RETCODE_OK);
  out.offered_policy = static_cast<dds_qos_policy_id_t>(oi.last_policy_id);
  dds_publication_matched_status_t pm{};
  EXPECT_EQ(dds_get_publication_matched_status(writer, &pm), DDS_RETCODE_OK);
  EXPECT_EQ(pm.current_count, out.matched ? 1u : 0u);
  (void)dds_delete(ws);
  return out;
}

// The policy word qos_incompatibility() uses for a Cyclone policy id.
std::string policy_word(dds_qos_policy_id_t id) {
  switch (id) {
    case DDS_RELIABILITY_QOS_POLICY_ID: return "reliability";
    case DDS_DURABILITY_QOS_POLICY_ID: return "durability";
    case DDS_DEADLINE_QOS_POLICY_ID: return "deadline";
    case DDS_LIVELINESS_QOS_POLICY_ID: return "liveliness";
    case DDS_LATENCYBUDGET_QOS_POLICY_ID: return "latency_budget";
    default: return "policy id " + std::to_string(static_cast<int>(id));
  }
}

struct Pair {
  std::string what;
  td::QosProfile offered, requested;
};

// One-policy variants of the "telemetry" profile, named after the policy and the value.
td::QosProfile variant(const std::string& label, const td::QosOverrides& o) {
  td::QosProfile p = td::with_overrides(td::qos_profile("telemetry"), o);
  p.name = label;
  return p;
}

// Every offered x requested combination of a few values of each policy (others left equal), every
// pair of named profiles, and two pairs violating several policies at once.
std::vector<Pair> representative_pairs() {
  using O = td::QosOverrides;
  const std::vector<std::vector<td::QosProfile>> per_policy = {
      {variant("best_effort", O{.reliability = td::Reliability::best_effort}),
       variant("reliable", O{.reliability = td::Reliability::reliable})},
      {variant("volatile", O{.durability = td::Durability::volatile_kind}),
       variant("transient_local", O{.durability = td::Durability::transient_local})},
      {variant("deadline none", O{}), variant("deadline 10 ms", O{.deadline_s = 0.010}),
       variant("deadline 20 ms", O{.deadline_s = 0.020})},
      {variant("automatic", O{.liveliness = td::LivelinessKind::automatic}),
       variant("manual_by_participant", O{.liveliness = td::LivelinessKind::manual_by_participant}),
       variant("manual_by_topic", O{.liveliness = td::LivelinessKind::manual_by_topic})},
      {variant("lease infinite", O{}), variant("lease 1 s", O{.liveliness_lease_s = 1.0}),
       variant("lease 2 s", O{.liveliness_lease_s = 2.0})},
      {variant("budget 0", O{}), variant("budget 5 ms", O{.latency_budget_s = 0.005})},
  };
  std::vector<Pair> pairs;
  for (const auto& values : per_policy)
    for (const auto& offered : values)
      for (const auto& requested : values) pairs.push_back({offered.name + " -> " + requested.name, offered, requested});
  for (const auto& w : td::qos_profile_names())
    for (const auto& r : td::qos_profile_names()) pairs.push_back({w + " -> " + r, td::qos_profile(w), td::qos_profile(r)});
  const td::QosProfile weak = variant("weak", O{.reliability = td::Reliability::best_effort, .latency_budget_s = 0.002});
  const td::QosProfile strong =
      variant("strong", O{.durability = td::Durability::transient_local, .deadline_s = 0.05,
                          .liveliness = td::LivelinessKind::manual_by_topic, .liveliness_lease_s = 1.0});
  pairs.push_back({"weak -> strong", weak, strong});
  pairs.push_back({"strong -> weak", strong, weak});
  return pairs;
}

}  // namespace

TEST(QosApplied, EveryPolicyOfEveryProfileIsOnWriterAndReader) {
  td::Participant p(test_domain(), unique_partition());
  for (const auto& name : td::qos_profile_names()) {
    const td::QosProfile& want = td::qos_profile(name);
    td::Topic<teleop_msg_TaskState> topic(p, "qos_applied_" + name);
    td::Writer<teleop_msg_TaskState> w(p, topic, want);
    td::Reader<teleop_msg_TaskState> r(p, topic, want);
    EXPECT_EQ(td::describe(applied(w.handle(), name)), td::describe(want)) << "writer";
    EXPECT_EQ(td::describe(applied(r.handle(), name)), td::describe(want)) << "reader";
  }
}

TEST(QosApplied, OverriddenPoliciesReachDds) {
  td::Participant p(test_domain(), unique_partition());
  td::QosProfile want = td::with_overrides(
      td::qos_profile("control"),
      {.reliability = td::Reliability::reliable, .history_depth = 17, .durability = td::Durability::transient_local,
       .deadline_s = 0.25, .liveliness = td::LivelinessKind::manual_by_topic, .liveliness_lease_s = 3.0,
       .latency_budget_s = 0.004});
  want.name = "overridden";  // describe() then lists no overrides: compares the policies only
  td::Topic<teleop_msg_TaskState> topic(p, "qos_overridden");
  td::Writer<teleop_msg_TaskState> w(p, topic, want);
  td::Reader<teleop_msg_TaskState> r(p, topic, want);
  EXPECT_EQ(td::describe(applied(w.handle(), want.name)), td::describe(want));
  EXPECT_EQ(td::describe(applied(r.handle(), want.name)), td::describe(want));

  // keep_all: Cyclone holds the kind (the depth is not used).
  td::QosOverrides all;
  all.history_kind = td::HistoryKind::keep_all;
  const td::QosProfile keep_all = td::with_overrides(td::qos_profile("telemetry"), all);
  td::Topic<teleop_msg_TaskState> topic_all(p, "qos_keep_all");
  td::Reader<teleop_msg_TaskState> r_all(p, topic_all, keep_all);
  EXPECT_EQ(applied(r_all.handle(), "telemetry").history_kind, td::HistoryKind::keep_all);
}

TEST(QosApplied, BadPolicyIsRefusedNamingProfileFieldAndValue) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_TaskState> topic(p, "qos_bad");
  auto message_of = [&](const td::QosProfile& profile) -> std::string {
    try {
      td::Writer<teleop_msg_TaskState> w(p, topic, profile);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(accepted)";
  };
  td::QosProfile depth = td::qos_profile("control");
  depth.history_depth = 0;
  EXPECT_EQ(message_of(depth), "QoS profile 'control': history_depth: must be >= 1 (got '0')");
  td::QosProfile deadline = td::qos_profile("telemetry");
  deadline.deadline_s = -0.5;
  EXPECT_EQ(message_of(deadline), "QoS profile 'telemetry': deadline_s: must be >= 0 s (got '-0.5')");
  td::QosProfile lease = td::qos_profile("telemetry");
  lease.liveliness_lease_s = NAN;
  EXPECT_EQ(message_of(lease), "QoS profile 'telemetry': liveliness_lease_s: must be >= 0 s (got 'nan')");
  td::QosProfile all = td::qos_profile("control");
  all.history_kind = td::HistoryKind::keep_all;
  all.history_depth = 0;  // unused with keep_all
  EXPECT_EQ(message_of(all), "(accepted)");
}

TEST(QosCyclone, RuleAgreesWithCycloneMatching) {
  td::Participant p(test_domain(), unique_partition());
  const auto pairs = representative_pairs();
  int matched = 0, refused = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Pair& c = pairs[i];
    SCOPED_TRACE(c.what + ": offered {" + td::describe(c.offered) + "}, requested {" + td::describe(c.requested) + "}");
    td::Topic<teleop_msg_TaskState> topic(p, "qos_pair_" + std::to_string(i));  // one topic per pair
    td::Writer<teleop_msg_TaskState> w(p, topic, c.offered);
    td::Reader<teleop_msg_TaskState> r(p, topic, c.requested);
    const Outcome got = match_outcome(p, w.handle(), r.handle());
    const auto why = td::qos_incompatibility(c.offered, c.requested);
    ASSERT_NE(got.matched, got.incompatible) << "Cyclone decided nothing within the timeout";
    EXPECT_EQ(got.incompatible, why.has_value()) << (why ? *why : std::string("rule: compatible"));
    if (got.incompatible && why) {
      // Cyclone reports one policy (its first failing check); the rule names every failing one.
      EXPECT_NE(why->find(policy_word(got.requested_policy)), std::string::npos)
          << "Cyclone: " << policy_word(got.requested_policy) << "; rule: " << *why;
      EXPECT_EQ(got.offered_policy, got.requested_policy);
    }
    (got.matched ? matched : refused) += 1;
  }
  // The set exercises both outcomes (and so is representative, not all-compatible).
  EXPECT_GT(matched, 10);
  EXPECT_GT(refused, 10);
}

int main(int argc, char** argv) {
  td::use_default_config_if_unset();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
