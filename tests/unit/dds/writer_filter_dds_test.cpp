// ImpairedReader's writer filter over real Cyclone DDS (several participants of one process,
// loopback): each writer's USER_DATA identity is read at its first sample, samples of any writer
// but the expected one never reach the caller, the delay line or the arrival count, and samples of
// the expected writer whose sequence number goes back are dropped. Linked into test_dds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "dds_fixtures.hpp"
#include "dds/impaired_reader.hpp"

namespace {

using namespace teleop::dds::test;


td::WriterIdentity identity(const std::string& run, const std::string& service) {
  return td::WriterIdentity{run, service, "testhost", static_cast<int64_t>(::getpid())};
}

/// A participant of the test's domain and partition carrying `id` (none: a stray tool).
td::Participant participant(const std::optional<td::WriterIdentity>& id) {
  td::Participant p(test_domain(), unique_partition());
  if (id) p.set_writer_identity(*id);
  return p;
}

/// Takes from `reader` until `want` samples arrived (accepted or not) or 5 s pass; returns the
/// sequence numbers handed out.
template <class R>
std::vector<uint64_t> take_until(R& reader, uint64_t want) {
  std::vector<uint64_t> seqs;
  const auto until = std::chrono::steady_clock::now() + 5s;
  auto seen = [&] {
    const auto& f = reader.writer_filter();
    return reader.counters().offered + f.foreign_samples() + f.sequence_regressions();
  };
  while (seen() < want && std::chrono::steady_clock::now() < until) {
    reader.wait_for_data(10ms);
    reader.take_each([&](const teleop_msg_JointState& s, const td::SampleMeta&) { seqs.push_back(s.sequence_number); });
  }
  return seqs;
}

}  // namespace

TEST(WriterFilterDds, OnlyTheExpectedWriterCountsAndForeignOnesAreNamed) {
  auto own = participant(identity("run-a", "plant"));
  auto peer = participant(identity("run-a", "station"));        // the expected writer
  auto other_run = participant(identity("run-b", "station"));   // a second launcher's
  auto other_service = participant(identity("run-a", "plant2"));
  auto stray = participant(std::nullopt);                        // a tool without an identity
  td::Topic<teleop_msg_JointState> topic(own, "wf/state");
  // Four writers of one instance: a zero impairment gives the reader a deep history, so none
  // overwrites another's sample in the cache.
  td::ImpairedReader<teleop_msg_JointState> reader(own, topic, td::qos_profile("control_reliable"), td::LinkImpairment{},
                                                   "station");
  std::vector<td::Topic<teleop_msg_JointState>> topics;
  std::vector<td::Writer<teleop_msg_JointState>> writers;
  topics.reserve(4);
  writers.reserve(4);
  for (auto* p : {&peer, &other_run, &other_service, &stray}) {
    topics.emplace_back(*p, "wf/state");
    writers.emplace_back(*p, topics.back(), td::qos_profile("control_reliable"));
  }
  ASSERT_TRUE(reader.wait_for_writers(4, kDiscoveryTimeout));
  for (auto& w : writers) ASSERT_TRUE(w.wait_for_readers(1, kDiscoveryTimeout));
  for (uint64_t seq = 1; seq <= 10; ++seq)
    for (auto& w : writers) w.write(make_joint_state(seq));
  const auto seqs = take_until(reader, 40);
  EXPECT_EQ(seqs, (std::vector<uint64_t>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  const auto& f = reader.writer_filter();
  EXPECT_EQ(f.foreign_samples(), 30u);
  ASSERT_EQ(f.foreign_writers().size(), 3u);
  std::vector<std::string> reasons;
  for (const auto& w : f.foreign_writers()) {
    EXPECT_EQ(w.samples, 10u);
    // What the participant announces of itself (Cyclone's properties): this process.
    EXPECT_EQ(w.announced.pid, static_cast<int64_t>(::getpid()));
    EXPECT_EQ(w.announced.process, "test_dds");
    EXPECT_FALSE(w.announced.host.empty());
    reasons.push_back(w.reason);
  }
  std::sort(reasons.begin(), reasons.end());
  EXPECT_EQ(reasons, (std::vector<std::string>{"announces no teleop identity",
                                               "of another run ('run-b', expected 'run-a')",
                                               "of another service ('plant2', expected 'station')"}));
}

TEST(WriterFilterDds, SequenceNumbersThatGoBackAreDroppedBeforeTheDelayLine) {
  auto own = participant(identity("run-a", "controller"));
  auto peer = participant(identity("run-a", "plant"));
  td::Topic<teleop_msg_JointState> topic(own, "wf/seq");
  td::Topic<teleop_msg_JointState> peer_topic(peer, "wf/seq");
  // With a delay line: the regressions never enter it (offered counts only accepted samples).
  td::ImpairedReader<teleop_msg_JointState> reader(own, topic, td::qos_profile("control_reliable"),
                                                   td::LinkImpairment{.delay_s = 0.001}, "plant");
  td::Writer<teleop_msg_JointState> writer(peer, peer_topic, td::qos_profile("control_reliable"));
  ASSERT_TRUE(writer.wait_for_readers(1, kDiscoveryTimeout));
  for (uint64_t seq : {1, 2, 3, 2, 3, 4, 1, 5}) writer.write(make_joint_state(seq));
  ASSERT_TRUE(writer.wait_for_acks(5s));
  auto seqs = take_until(reader, 8);
  std::this_thread::sleep_for(20ms);  // the last ones' 1 ms delay
  reader.take_each([&](const teleop_msg_JointState& s, const td::SampleMeta&) { seqs.push_back(s.sequence_number); });
  EXPECT_EQ(seqs, (std::vector<uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(reader.writer_filter().sequence_regressions(), 3u);
  EXPECT_EQ(reader.counters().offered, 5u);
  EXPECT_EQ(reader.writer_filter().foreign_samples(), 0u);
}

long operator_new_calls();  // tests/unit/common/alloc_counter.cpp

TEST(WriterFilterDds, AKnownWriterCostsNoAllocationPerSample) {
  auto own = participant(identity("run-a", "plant"));
  auto peer = participant(identity("run-a", "controller"));
  td::Topic<teleop_msg_JointState> topic(own, "wf/alloc");
  td::Topic<teleop_msg_JointState> peer_topic(peer, "wf/alloc");
  td::ImpairedReader<teleop_msg_JointState> reader(own, topic, td::qos_profile("control_reliable"), std::nullopt,
                                                   "controller");
  td::Writer<teleop_msg_JointState> writer(peer, peer_topic, td::qos_profile("control_reliable"));
  ASSERT_TRUE(writer.wait_for_readers(1, kDiscoveryTimeout));
  writer.write(make_joint_state(1));
  ASSERT_EQ(take_until(reader, 1).size(), 1u);  // the writer's one resolution
  uint64_t taken = 0;
  const long before = operator_new_calls();
  for (uint64_t seq = 2; seq <= 200; ++seq) {
    writer.write(make_joint_state(seq));
    taken += reader.take_each([](const teleop_msg_JointState&, const td::SampleMeta&) {});
  }
  const long after = operator_new_calls();
  EXPECT_GT(taken, 0u);
  EXPECT_EQ(after - before, 0) << "allocations on the take path of a known writer";
}
