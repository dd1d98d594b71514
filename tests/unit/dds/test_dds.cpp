// Tests of teleop_dds against real Cyclone DDS. Every test binary uses its own domain id (from the
// pid) and every test its own partition, so parallel ctest runs do not see each other.
//
// This file (with common/dds) may include <dds/dds.h>: reading QoS back needs the C API.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "dds/all.hpp"
#include "dds_test_util.hpp"  // tests/unit/common

using namespace std::chrono_literals;
namespace td = teleop::dds;

namespace {

using teleop::test::test_domain;
using teleop::test::unique_partition;

constexpr auto kDiscoveryTimeout = 10s;

template <class T>
struct Link {
  td::Topic<T> topic;
  td::Writer<T> writer;
  td::Reader<T> reader;
  Link(td::Participant& p, const std::string& name, const std::string& profile = "control_reliable")
      : topic(p, name),
        writer(p, topic, td::qos_profile(profile)),
        reader(p, topic, td::qos_profile(profile)) {}
};

teleop_msg_JointState make_joint_state(uint64_t seq) {
  teleop_msg_JointState s{};
  std::strncpy(s.robot_id, "master", sizeof s.robot_id - 1);
  s.sequence_number = seq;
  s.source_time_ns = 1'700'000'000'000'000'000LL + static_cast<int64_t>(seq);
  s.joint_count = 3;
  for (int i = 0; i < 7; ++i) {
    s.position[i] = 0.1 * i + static_cast<double>(seq);
    s.velocity[i] = -0.2 * i;
    s.effort[i] = 1e-3 * i + 0.5;
  }
  return s;
}

}  // namespace

// ---- errors ---------------------------------------------------------------------------------

TEST(DdsError, MessageNamesOperationCodeAndLocation) {
  try {
    td::check(DDS_RETCODE_BAD_PARAMETER, "dds_create_writer(topic 'slave/servo_jf')");
    FAIL() << "no throw";
  } catch (const td::DdsError& e) {
    EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("dds_create_writer(topic 'slave/servo_jf') failed: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(dds_strretcode(DDS_RETCODE_BAD_PARAMETER)), std::string::npos) << msg;
    EXPECT_NE(msg.find("(rc=" + std::to_string(DDS_RETCODE_BAD_PARAMETER) + ")"), std::string::npos) << msg;
    EXPECT_NE(msg.find("test_dds.cpp:"), std::string::npos) << msg;
  }
  EXPECT_EQ(td::check(42, "positive passes through"), 42);
}

TEST(DdsError, BadDomainIdThrowsNamingTheOperation) {
  try {
    td::Participant p(999999);
    FAIL() << "participant on domain 999999 was created";
  } catch (const td::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("dds_create_participant(domain 999999"), std::string::npos)
        << e.what();
    EXPECT_LT(e.code(), 0);
  }
}

TEST(DdsError, TopicOnDeletedParticipantThrows) {
  td::Participant p(test_domain(), unique_partition());
  { td::Participant taken = std::move(p); }  // deletes the participant; p now holds no entity
  try {
    td::Topic<teleop_msg_JointState> t(p, "master/measured_js");
    FAIL() << "topic created on a deleted participant";
  } catch (const td::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("dds_create_topic('master/measured_js'"), std::string::npos)
        << e.what();
  }
}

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

TEST(QosProfiles, NamesAreTheFourProfiles) {
  EXPECT_EQ(td::qos_profile_names(),
            (std::vector<std::string>{"control", "control_reliable", "telemetry", "probe", "run_control"}));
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

// ---- round trips ----------------------------------------------------------------------------

TEST(RoundTrip, JointStatePreservesEveryField) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointState> link(p, "master/measured_js");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  const auto sent = make_joint_state(7);
  link.writer.write(sent);
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  teleop_msg_JointState got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_STREQ(got.robot_id, "master");
  EXPECT_EQ(got.sequence_number, sent.sequence_number);
  EXPECT_EQ(got.source_time_ns, sent.source_time_ns);
  EXPECT_EQ(got.joint_count, sent.joint_count);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(got.position[i], sent.position[i]);
    EXPECT_EQ(got.velocity[i], sent.velocity[i]);
    EXPECT_EQ(got.effort[i], sent.effort[i]);
  }
}

TEST(RoundTrip, TaskStatePreservesEveryField) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_TaskState> link(p, "master/measured_cp");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  teleop_msg_TaskState sent{};
  std::strncpy(sent.robot_id, "slave", sizeof sent.robot_id - 1);
  sent.sequence_number = 123456789012345ULL;
  sent.source_time_ns = -42;
  for (int i = 0; i < 3; ++i) {
    sent.position[i] = 0.01 * (i + 1);
    sent.velocity[i] = -0.5 * (i + 1);
  }
  link.writer.write(sent);
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  teleop_msg_TaskState got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_STREQ(got.robot_id, "slave");
  EXPECT_EQ(got.sequence_number, sent.sequence_number);
  EXPECT_EQ(got.source_time_ns, sent.source_time_ns);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(got.position[i], sent.position[i]);
    EXPECT_EQ(got.velocity[i], sent.velocity[i]);
  }
}

TEST(RoundTrip, JointEffortCommandPreservesEveryField) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointEffortCommand> link(p, "slave/servo_jf");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  teleop_msg_JointEffortCommand sent{};
  std::strncpy(sent.robot_id, "slave", sizeof sent.robot_id - 1);
  sent.sequence_number = 99;
  sent.source_time_ns = 1'000'000'123;
  sent.state_sequence_number = 98;
  sent.state_source_time_ns = 1'000'000'000;
  sent.joint_count = 7;
  for (int i = 0; i < 7; ++i) sent.effort[i] = 0.25 * i - 1.0;
  link.writer.write(sent);
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  teleop_msg_JointEffortCommand got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_STREQ(got.robot_id, "slave");
  EXPECT_EQ(got.sequence_number, sent.sequence_number);
  EXPECT_EQ(got.source_time_ns, sent.source_time_ns);
  EXPECT_EQ(got.state_sequence_number, sent.state_sequence_number);
  EXPECT_EQ(got.state_source_time_ns, sent.state_source_time_ns);
  EXPECT_EQ(got.joint_count, sent.joint_count);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(got.effort[i], sent.effort[i]);
}

TEST(RoundTrip, RunControlPreservesEveryField) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_RunControl> link(p, "run_control", "run_control");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  teleop_msg_RunControl sent{};
  std::strncpy(sent.run_id, "run-2026-12-14T00:00:00-abcdef", sizeof sent.run_id - 1);
  sent.command = teleop_msg_RUN_STOP;
  sent.start_time_ns = 1'765'000'000'000'000'000LL;
  sent.duration_s = 12.5;
  link.writer.write(sent);
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  teleop_msg_RunControl got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_STREQ(got.run_id, sent.run_id);
  EXPECT_EQ(got.command, teleop_msg_RUN_STOP);
  EXPECT_EQ(got.start_time_ns, sent.start_time_ns);
  EXPECT_EQ(got.duration_s, sent.duration_s);
}

// ---- reader semantics -----------------------------------------------------------------------

TEST(Reader, TakeLatestReturnsNewestOfSeveralAndEmptiesCache) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointState> link(p, "master/measured_js", "telemetry");  // keeps all 40
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  for (uint64_t seq = 1; seq <= 40; ++seq) link.writer.write(make_joint_state(seq));  // > one batch
  ASSERT_TRUE(td::wait_until([&] { return link.reader.wait_for_data(0ns); }, 5s));
  std::this_thread::sleep_for(50ms);  // let all 40 arrive (local delivery is synchronous anyway)
  teleop_msg_JointState got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_EQ(got.sequence_number, 40u);
  EXPECT_FALSE(link.reader.take_latest(got)) << "cache should be empty after take_latest";
  EXPECT_EQ(got.sequence_number, 40u) << "out untouched when nothing was taken";
}

TEST(Reader, TakeEachSeesEverySampleWithSourceTimestamp) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointState> link(p, "master/measured_js", "telemetry");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  for (uint64_t seq = 1; seq <= 20; ++seq) {
    const auto s = make_joint_state(seq);
    link.writer.write(s, s.source_time_ns);
  }
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  std::this_thread::sleep_for(50ms);
  uint64_t expected = 1;
  const std::size_t n = link.reader.take_each([&](const teleop_msg_JointState& s, const td::SampleMeta& m) {
    EXPECT_EQ(s.sequence_number, expected++);
    EXPECT_EQ(m.source_timestamp_ns, s.source_time_ns);
    EXPECT_GT(m.take_time_ns, 0);
  });
  EXPECT_EQ(n, 20u);
}

TEST(Reader, WaitForDataTimesOutWhenNothingComes) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointState> link(p, "master/measured_js");
  const auto timeout = 200ms;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(link.reader.wait_for_data(timeout));
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(elapsed, timeout * 0.9);
  EXPECT_LT(elapsed, timeout * 5);
}

TEST(Reader, WaitForDataWakesOnSampleFromAnotherThread) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointState> link(p, "master/measured_js");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  std::thread writer([&] {
    std::this_thread::sleep_for(50ms);
    link.writer.write(make_joint_state(5));
  });
  const auto t0 = std::chrono::steady_clock::now();
  const bool got_data = link.reader.wait_for_data(5s);
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  writer.join();
  ASSERT_TRUE(got_data);
  EXPECT_LT(elapsed, 2s);
  teleop_msg_JointState got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_EQ(got.sequence_number, 5u);
}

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

// ---- transient local and a second process (exercises deploy/cyclonedds/loopback.xml) ---------

namespace {

// Child mode: write one transient-local RunControl, wait for the parent's reader to acknowledge.
int run_child_writer(uint32_t domain, const std::string& partition) {
  try {
    td::Participant p(domain, partition);
    td::Topic<teleop_msg_RunControl> t(p, "run_control");
    td::Writer<teleop_msg_RunControl> w(p, t, td::qos_profile("run_control"));
    teleop_msg_RunControl rc{};
    std::strncpy(rc.run_id, "child-run", sizeof rc.run_id - 1);
    rc.command = teleop_msg_RUN_START;
    rc.start_time_ns = 111;
    rc.duration_s = 2.0;
    w.write(rc);  // before any reader exists: a late joiner must still get it
    if (!w.wait_for_readers(1, 20s)) return 3;
    if (!w.wait_for_acks(10s)) return 4;
    std::this_thread::sleep_for(200ms);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "child: %s\n", e.what());
    return 2;
  }
}

const char* g_self = nullptr;

}  // namespace

TEST(TransientLocal, LateJoinerGetsLatestRunControl) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_RunControl> t(p, "run_control");
  td::Writer<teleop_msg_RunControl> w(p, t, td::qos_profile("run_control"));
  teleop_msg_RunControl first{};
  first.command = teleop_msg_RUN_START;
  first.start_time_ns = 1;
  teleop_msg_RunControl second = first;
  second.start_time_ns = 2;
  w.write(first);
  w.write(second);
  td::Reader<teleop_msg_RunControl> late(p, t, td::qos_profile("run_control"));
  ASSERT_TRUE(late.wait_for_data(5s));
  teleop_msg_RunControl got{};
  ASSERT_TRUE(late.take_latest(got));
  EXPECT_EQ(got.start_time_ns, 2);
}

TEST(TransientLocal, SecondProcessOverLoopbackConfig) {
  ASSERT_NE(g_self, nullptr);
  const std::string partition = unique_partition();
  const std::string domain = std::to_string(test_domain());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::execl(g_self, g_self, "--child-writer", domain.c_str(), partition.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Give the child time to write before this reader exists: it must arrive as historical data.
  std::this_thread::sleep_for(300ms);
  td::Participant p(test_domain(), partition);
  td::Topic<teleop_msg_RunControl> t(p, "run_control");
  td::Reader<teleop_msg_RunControl> r(p, t, td::qos_profile("run_control"));
  const bool got_data = r.wait_for_data(15s);
  teleop_msg_RunControl got{};
  const bool taken = got_data && r.take_latest(got);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(taken) << "no RunControl from the child process (discovery over loopback failed?)";
  EXPECT_STREQ(got.run_id, "child-run");
  EXPECT_EQ(got.start_time_ns, 111);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(Env, UseDefaultConfigKeepsAnExistingValue) {
  const char* before = std::getenv("CYCLONEDDS_URI");
  ASSERT_NE(before, nullptr);  // main() set it
  const std::string saved = before;
  EXPECT_FALSE(td::use_default_config_if_unset("/nonexistent.xml"));
  EXPECT_EQ(std::string(std::getenv("CYCLONEDDS_URI")), saved);
}

TEST(Env, UseDefaultConfigSetsFileUriWhenUnset) {
  const std::string saved = std::getenv("CYCLONEDDS_URI");
  ::unsetenv("CYCLONEDDS_URI");
  const bool set = td::use_default_config_if_unset("/some/dir/cfg.xml");
  const char* now = std::getenv("CYCLONEDDS_URI");
  const std::string value = now != nullptr ? now : "";
  ::setenv("CYCLONEDDS_URI", saved.c_str(), 1);  // restore before any other test creates a domain
  EXPECT_TRUE(set);
  EXPECT_EQ(value, "file:///some/dir/cfg.xml");
  EXPECT_NE(td::default_config_path().find("deploy/cyclonedds/loopback.xml"), std::string::npos);
}

// ---- no C++ heap allocation on the hot path -------------------------------------------------

long operator_new_calls();  // tests/unit/common/alloc_counter.cpp replaces the global operator new to count calls

TEST(HotPath, WriteTakeLatestAndWaitDoNotAllocate) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointState> link(p, "master/measured_js", "control");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  auto sample = make_joint_state(1);
  teleop_msg_JointState got{};
  std::size_t seen = 0;
  const long before = operator_new_calls();
  for (uint64_t seq = 1; seq <= 100; ++seq) {
    sample.sequence_number = seq;
    link.writer.write(sample);
    link.writer.write(sample, sample.source_time_ns);
    (void)link.reader.wait_for_data(std::chrono::milliseconds(100));
    if (seq % 2 == 0) {
      (void)link.reader.take_latest(got);
    } else {
      seen += link.reader.take_each([&](const teleop_msg_JointState&, const td::SampleMeta&) {});
    }
    (void)link.reader.matched_writers();
    (void)link.writer.matched_readers();
  }
  const long allocations = operator_new_calls() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(got.sequence_number, 100u);
  EXPECT_GT(seen, 0u);
}

// ---- value semantics and helpers ------------------------------------------------------------

static_assert(!std::is_copy_constructible_v<td::Participant>);
static_assert(std::is_nothrow_move_constructible_v<td::Participant>);
static_assert(!std::is_copy_constructible_v<td::Writer<teleop_msg_JointState>>);
static_assert(std::is_move_constructible_v<td::Writer<teleop_msg_JointState>>);
static_assert(!std::is_copy_constructible_v<td::Reader<teleop_msg_JointState>>);
static_assert(std::is_move_constructible_v<td::Reader<teleop_msg_JointState>>);
static_assert(td::MessageType<teleop_msg_RunControl>);
static_assert(!td::MessageType<int>);

TEST(Entities, MovedReaderStillReceives) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> t(p, "master/measured_js");
  td::Writer<teleop_msg_JointState> w(p, t, td::qos_profile("control"));
  std::vector<td::Reader<teleop_msg_JointState>> readers;
  readers.emplace_back(p, t, td::qos_profile("control"));
  readers.emplace_back(p, t, td::qos_profile("control"));  // reallocation moves readers[0]
  ASSERT_TRUE(w.wait_for_readers(2, kDiscoveryTimeout));
  w.write(make_joint_state(3));
  for (auto& r : readers) {
    ASSERT_TRUE(r.wait_for_data(5s));
    teleop_msg_JointState got{};
    ASSERT_TRUE(r.take_latest(got));
    EXPECT_EQ(got.sequence_number, 3u);
  }
}

TEST(MessageUtil, SetStringFitsOrThrows) {
  teleop_msg_JointState s{};
  td::set_string(s.robot_id, "master");
  EXPECT_EQ(td::get_string(s.robot_id), "master");
  EXPECT_THROW(td::set_string(s.robot_id, std::string(32, 'x')), std::invalid_argument);
  td::set_string(s.robot_id, std::string(31, 'y'));
  EXPECT_EQ(td::get_string(s.robot_id).size(), 31u);
}

int main(int argc, char** argv) {
  td::use_default_config_if_unset();
  g_self = "/proc/self/exe";
  if (argc == 4 && std::string(argv[1]) == "--child-writer") {
    return run_child_writer(static_cast<uint32_t>(std::stoul(argv[2])), argv[3]);
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
