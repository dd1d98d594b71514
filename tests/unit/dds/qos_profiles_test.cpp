// The named QoS profiles of teleop_dds, read back from real Cyclone entities.
// This file (with common/dds) may include <dds/dds.h>: reading QoS back needs the C API.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "dds/all.hpp"
#include "dds_fixtures.hpp"

using namespace std::chrono_literals;
using namespace teleop::dds::test;
namespace td = teleop::dds;

// ---- QoS profiles ---------------------------------------------------------------------------

TEST(QosProfiles, UnknownProfileThrowsListingKnownOnes) {
  try {
    (void)td::qos_profile("contrl");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'contrl'"), std::string::npos) << msg;
    for (const auto& name : td::qos_profile_names()) EXPECT_NE(msg.find(name), std::string::npos) << msg;
  }
}

TEST(QosProfiles, NamesAreTheEightProfiles) {
  EXPECT_EQ(td::qos_profile_names(),
            (std::vector<std::string>{"control", "control_reliable", "telemetry", "probe", "run_control",
                                      "lockstep_clock", "agent", "agent_heartbeat"}));
  for (const auto& name : td::qos_profile_names()) EXPECT_EQ(td::qos_profile(name).name, name);
}

namespace {

struct ExpectedQos {
  dds_reliability_kind_t reliability;
  int32_t depth;
  dds_durability_kind_t durability;
  dds_duration_t deadline;
};

void expect_entity_qos(dds_entity_t entity, const ExpectedQos& want, const std::string& what) {
  SCOPED_TRACE(what);
  dds_qos_t* qos = dds_create_qos();
  ASSERT_EQ(dds_get_qos(entity, qos), DDS_RETCODE_OK);
  dds_reliability_kind_t rel{};
  dds_duration_t max_blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(qos, &rel, &max_blocking));
  EXPECT_EQ(rel, want.reliability);
  dds_history_kind_t hist{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(qos, &hist, &depth));
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, want.depth);
  dds_durability_kind_t dur{};
  ASSERT_TRUE(dds_qget_durability(qos, &dur));
  EXPECT_EQ(dur, want.durability);
  dds_duration_t deadline = 0;
  ASSERT_TRUE(dds_qget_deadline(qos, &deadline));
  EXPECT_EQ(deadline, want.deadline);
  dds_delete_qos(qos);
}

}  // namespace

TEST(QosProfiles, PoliciesReadBackFromWriterAndReader) {
  td::Participant p(test_domain(), unique_partition());
  const std::vector<std::pair<std::string, ExpectedQos>> cases = {
      {"control", {DDS_RELIABILITY_BEST_EFFORT, 1, DDS_DURABILITY_VOLATILE, DDS_MSECS(10)}},
      {"control_reliable", {DDS_RELIABILITY_RELIABLE, 1, DDS_DURABILITY_VOLATILE, DDS_INFINITY}},
      {"telemetry", {DDS_RELIABILITY_RELIABLE, 100, DDS_DURABILITY_VOLATILE, DDS_INFINITY}},
      {"probe", {DDS_RELIABILITY_BEST_EFFORT, 64, DDS_DURABILITY_VOLATILE, DDS_INFINITY}},
      {"run_control", {DDS_RELIABILITY_RELIABLE, 1, DDS_DURABILITY_TRANSIENT_LOCAL, DDS_INFINITY}},
  };
  for (const auto& [name, want] : cases) {
    td::Topic<teleop_msg_TaskState> topic(p, "qos_" + name);
    td::Writer<teleop_msg_TaskState> w(p, topic, td::qos_profile(name));
    td::Reader<teleop_msg_TaskState> r(p, topic, td::qos_profile(name));
    expect_entity_qos(w.handle(), want, name + " writer");
    expect_entity_qos(r.handle(), want, name + " reader");
  }
}

TEST(QosProfiles, PartitionIsOnPublisherAndSubscriber) {
  const std::string part = unique_partition();
  td::Participant p(test_domain(), part);
  for (dds_entity_t e : {p.publisher(), p.subscriber()}) {
    dds_qos_t* qos = dds_create_qos();
    ASSERT_EQ(dds_get_qos(e, qos), DDS_RETCODE_OK);
    uint32_t n = 0;
    char** names = nullptr;
    ASSERT_TRUE(dds_qget_partition(qos, &n, &names));
    ASSERT_EQ(n, 1u);
    EXPECT_EQ(std::string(names[0]), part);
    for (uint32_t i = 0; i < n; ++i) dds_free(names[i]);
    dds_free(names);
    dds_delete_qos(qos);
  }
}
