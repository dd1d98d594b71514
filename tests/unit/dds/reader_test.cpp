// Reader semantics (take_latest, take_each, wait_for_data, DataWaiter) and the allocation-free hot path.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <cstring>
#include <ctime>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "dds/all.hpp"
#include "dds_fixtures.hpp"

using namespace std::chrono_literals;
using namespace teleop::dds::test;
namespace td = teleop::dds;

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

// wait_for_data() wakes through a signal that the reader's DATA_AVAILABLE listener raises
// (detail::DataSignal); these pin down what a stale or consumed raise must not change.

/// A matched link on which sample 1 has been written (not yet known to have arrived).
class SampleWritten : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
    link.writer.write(make_joint_state(1));
  }
  td::Participant p{test_domain(), unique_partition()};
  Link<teleop_msg_JointState> link{p, "master/measured_js"};
};

TEST_F(SampleWritten, WaitForDataReturnsAtOnceWhileSamplesStayUntaken) {
  ASSERT_TRUE(link.reader.wait_for_data(5s));  // woke (or found the sample) and consumed the raise
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(link.reader.wait_for_data(5s)) << "the sample is still in the cache";
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s) << "returned only after waiting";
  teleop_msg_JointState got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_EQ(got.sequence_number, 1u);
}

TEST_F(SampleWritten, WaitForDataIgnoresTheWakeUpOfASampleAlreadyTaken) {
  // Polling finds the sample without waiting, so its wake-up is still pending when it is taken.
  ASSERT_TRUE(td::wait_until([&] { return link.reader.wait_for_data(0ns); }, 5s));
  teleop_msg_JointState got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  const auto timeout = 200ms;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(link.reader.wait_for_data(timeout)) << "nothing is in the cache";
  EXPECT_GE(std::chrono::steady_clock::now() - t0, timeout * 0.9);
  link.writer.write(make_joint_state(2));
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_EQ(got.sequence_number, 2u);
}

TEST_F(SampleWritten, WaitForDataWithoutTimeoutReturnsTheSample) {
  ASSERT_TRUE(link.reader.wait_for_data(std::chrono::nanoseconds::max()));
  teleop_msg_JointState got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_EQ(got.sequence_number, 1u);
}

TEST_F(SampleWritten, DataLeftInTheCacheDoesNotWakeAMatchWait) {
  ASSERT_TRUE(link.reader.wait_for_data(5s));  // and left untaken
  // Waiting for a second writer that never comes: the reader's status condition must not stay
  // triggered by the untaken data, or this wait would spin on the CPU until its timeout.
  td::MatchWaiter waiter;
  waiter.add(link.reader, 2);
  timespec cpu0{}, cpu1{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu0);
  EXPECT_FALSE(waiter.wait(300ms));
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu1);
  const double cpu_s = static_cast<double>(cpu1.tv_sec - cpu0.tv_sec) + 1e-9 * static_cast<double>(cpu1.tv_nsec - cpu0.tv_nsec);
  EXPECT_LT(cpu_s, 0.15) << "the match wait spun for " << cpu_s << " s of CPU";
  EXPECT_TRUE(link.reader.wait_for_data(0ns)) << "the sample is still there";
}

// ---- DataWaiter: several readers, the same wake-up as wait_for_data() ------------------------

TEST(DataWaiter, WakesForASampleOfAnyAddedReaderAndNotForOneAlreadyTaken) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointState> a(p, "master/measured_js"), b(p, "puppet/measured_js");
  td::DataWaiter waiter;
  EXPECT_FALSE(waiter.wait(5s)) << "no reader added: returns at once, false";
  waiter.add(a.reader.handle(), a.reader.topic_name());
  waiter.add(b.reader.handle(), b.reader.topic_name());
  waiter.add(b.reader.handle(), b.reader.topic_name());  // twice: still one reader to wait on
  ASSERT_TRUE(a.reader.wait_for_writers(1, kDiscoveryTimeout));
  ASSERT_TRUE(b.reader.wait_for_writers(1, kDiscoveryTimeout));
  EXPECT_FALSE(waiter.wait(0ns)) << "nothing written yet";
  b.writer.write(make_joint_state(3));
  ASSERT_TRUE(waiter.wait(5s));
  EXPECT_TRUE(waiter.wait(0ns)) << "the sample is still in b's cache";
  teleop_msg_JointState got{};
  EXPECT_FALSE(a.reader.take_latest(got));
  ASSERT_TRUE(b.reader.take_latest(got));
  EXPECT_EQ(got.sequence_number, 3u);
  // The raise of that sample may still be pending: it must not make the wait report data.
  EXPECT_FALSE(waiter.wait(200ms)) << "every cache is empty";
  a.writer.write(make_joint_state(4));
  ASSERT_TRUE(waiter.wait(5s));
  ASSERT_TRUE(a.reader.take_latest(got));
  EXPECT_EQ(got.sequence_number, 4u);
}

TEST(DataWaiter, AndTheReadersOwnWaitBothWake) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointState> link(p, "master/measured_js");
  td::DataWaiter waiter;
  waiter.add(link.reader.handle(), link.reader.topic_name());
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  std::atomic<bool> reader_woke{false};
  std::thread other([&] { reader_woke = link.reader.wait_for_data(5s); });
  link.writer.write(make_joint_state(1));
  EXPECT_TRUE(waiter.wait(5s));
  other.join();
  EXPECT_TRUE(reader_woke.load()) << "the reader's own wait woke as well";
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

// ---- listener delivery ------------------------------------------------------------------------

/// Sequence numbers taken by an on_data_available callback (which runs on Cyclone's thread).
struct TakenInCallback {
  std::mutex mutex;
  std::vector<uint64_t> sequence_numbers;
  std::size_t count() {
    std::lock_guard lock(mutex);
    return sequence_numbers.size();
  }
};

TEST(Reader, OnDataAvailableTakesEachSampleOnArrivalUntilCleared) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointState> link(p, "master/measured_js", "telemetry");
  TakenInCallback taken;
  link.reader.on_data_available([&] {
    link.reader.take_each([&](const teleop_msg_JointState& s, const td::SampleMeta&) {
      std::lock_guard lock(taken.mutex);
      taken.sequence_numbers.push_back(s.sequence_number);
    });
  });
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  for (uint64_t seq = 1; seq <= 5; ++seq) link.writer.write(make_joint_state(seq));
  ASSERT_TRUE(td::wait_until([&] { return taken.count() == 5; }, 5s)) << "taken: " << taken.count();
  EXPECT_EQ(taken.sequence_numbers, (std::vector<uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_FALSE(link.reader.wait_for_data(0ns)) << "the callback took everything";

  link.reader.clear_data_available();
  link.writer.write(make_joint_state(6));
  ASSERT_TRUE(link.reader.wait_for_data(5s)) << "without the callback the sample stays in the cache";
  teleop_msg_JointState got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_EQ(got.sequence_number, 6u);
  EXPECT_EQ(taken.count(), 5u);
}

TEST(Reader, OnDataAvailableSurvivesMovingTheReader) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> t(p, "master/measured_js");
  td::Writer<teleop_msg_JointState> w(p, t, td::qos_profile("control_reliable"));
  std::vector<td::Reader<teleop_msg_JointState>> readers;
  std::atomic<int> calls{0};
  readers.emplace_back(p, t, td::qos_profile("control_reliable"));
  readers[0].on_data_available([&] { calls.fetch_add(1); });
  readers.emplace_back(p, t, td::qos_profile("control_reliable"));  // reallocation moves readers[0]
  ASSERT_TRUE(w.wait_for_readers(2, kDiscoveryTimeout));
  w.write(make_joint_state(1));
  EXPECT_TRUE(td::wait_until([&] { return calls.load() >= 1; }, 5s));
}
