// Partitions isolate runs; discovery matching and the MatchWaiter.
#include <gtest/gtest.h>

#include <algorithm>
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

// ---- partitions and matching ----------------------------------------------------------------

TEST(Partitions, ReaderInOtherPartitionGetsNothing) {
  const std::string base = unique_partition();
  td::Participant pa(test_domain(), base + "-A");
  td::Participant pb(test_domain(), base + "-B");
  td::Topic<teleop_msg_JointState> ta(pa, "master/measured_js");
  td::Topic<teleop_msg_JointState> tb(pb, "master/measured_js");
  td::Writer<teleop_msg_JointState> wa(pa, ta, td::qos_profile("control_reliable"));
  td::Reader<teleop_msg_JointState> ra(pa, ta, td::qos_profile("control_reliable"));  // control group
  td::Reader<teleop_msg_JointState> rb(pb, tb, td::qos_profile("control_reliable"));
  ASSERT_TRUE(ra.wait_for_writers(1, kDiscoveryTimeout));
  wa.write(make_joint_state(1));
  EXPECT_TRUE(ra.wait_for_data(5s));
  EXPECT_FALSE(rb.wait_for_data(300ms));
  teleop_msg_JointState got{};
  EXPECT_FALSE(rb.take_latest(got));
  EXPECT_EQ(rb.matched_writers(), 0);
  EXPECT_EQ(wa.matched_readers(), 1);
}

TEST(Matching, CountsGoToOneAfterDiscovery) {
  const std::string part = unique_partition();
  td::Participant pw(test_domain(), part);
  td::Participant pr(test_domain(), part);
  td::Topic<teleop_msg_JointEffortCommand> tw(pw, "slave/servo_jf");
  td::Topic<teleop_msg_JointEffortCommand> tr(pr, "slave/servo_jf");
  td::Writer<teleop_msg_JointEffortCommand> w(pw, tw, td::qos_profile("control"));
  EXPECT_EQ(w.matched_readers(), 0);
  EXPECT_FALSE(w.wait_for_readers(1, 50ms));
  td::Reader<teleop_msg_JointEffortCommand> r(pr, tr, td::qos_profile("control"));
  td::MatchWaiter waiter;
  waiter.add(r).add(w);
  ASSERT_TRUE(waiter.wait(kDiscoveryTimeout)) << waiter.describe_unmatched();
  EXPECT_TRUE(waiter.unmatched().empty());
  EXPECT_EQ(w.matched_readers(), 1);
  EXPECT_EQ(r.matched_writers(), 1);
}

TEST(Matching, MatchWaiterTimesOutAndNamesTheUnmatchedEndpoint) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> t(p, "nobody/measured_js");
  td::Reader<teleop_msg_JointState> r(p, t, td::qos_profile("control"));
  td::MatchWaiter waiter;
  waiter.add(r);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(waiter.wait(100ms));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 90ms);
  EXPECT_EQ(waiter.describe_unmatched(), "reader 'nobody/measured_js' (0/1 writers)");
}

TEST(Matching, ControlReaderDoesNotMatchWriterWithoutDeadline) {
  // Documents the QoS rule in qos_profiles.hpp: offered deadline (infinite) > requested (10 ms).
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> t(p, "master/measured_js");
  td::Writer<teleop_msg_JointState> w(p, t, td::qos_profile("control_reliable"));
  td::Reader<teleop_msg_JointState> r(p, t, td::qos_profile("control"));
  EXPECT_FALSE(r.wait_for_writers(1, 300ms));
}

TEST(Matching, TheUnmatchedDescriptionSaysWhichPolicyRefusedAPeer) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> t(p, "master/measured_js");
  td::Writer<teleop_msg_JointState> w(p, t, td::qos_profile("control_reliable"));
  td::Reader<teleop_msg_JointState> r(p, t, td::qos_profile("control"));
  td::MatchWaiter waiter;
  waiter.add(r);
  EXPECT_FALSE(waiter.wait(300ms));
  EXPECT_EQ(waiter.describe_unmatched(),
            "reader 'master/measured_js' (0/1 writers; refused 1 peer: incompatible deadline (policy 4))");
}

// A match DDS refuses at any time, not only one a service waits for, is reported by the participant
// of each side, naming the endpoint's topic and the policy: here a reliable reader of a best-effort
// writer (reliability), as a tool with other QoS than the run's would be refused.
TEST(RefusedMatches, AreReportedByTheParticipantNamingTopicAndPolicy) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> topic(p, "refused/topic");
  td::Writer<teleop_msg_JointState> writer(p, topic, td::qos_profile("control"));  // best effort
  ASSERT_EQ(p.refused_match_count(), 0U);
  td::Reader<teleop_msg_JointState> reader(p, topic, td::qos_profile("control_reliable"));
  for (int i = 0; i < 200 && p.refused_match_count() < 2; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_EQ(p.refused_match_count(), 2U) << "one refusal on each side";
  const auto lines = p.refused_matches();
  ASSERT_EQ(lines.size(), 2U);
  const auto has = [&](const std::string& text) {
    return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(has("writer 'refused/topic' refused a reader: incompatible reliability")) << lines[0] << "\n" << lines[1];
  EXPECT_TRUE(has("reader 'refused/topic' refused a writer: incompatible reliability")) << lines[0] << "\n" << lines[1];
  EXPECT_EQ(writer.matched_readers(), 0);
}
