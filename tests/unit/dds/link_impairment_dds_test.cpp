// ImpairedReader against real Cyclone DDS (writer and reader in one process, loopback): the delay it
// really adds, measured from each sample's source time stamp to its release, against the
// configured one (1 ms .. 1 s). Robust statistics only: the median within max(0.5 ms, 5 %), and no
// sample released before its configured delay (causality, not timing). Linked into test_dds (its
// main sets the loopback configuration).
//
// The table of configured vs measured delays is printed to stdout:
//   ./test_dds --gtest_filter='ImpairedReader.*'
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "dds/all.hpp"
#include "dds_test_util.hpp"  // tests/unit/common
#include "dds/impaired_reader.hpp"

using namespace std::chrono_literals;
namespace td = teleop::dds;

namespace {

using teleop::test::test_domain;
using teleop::test::unique_partition;

struct Stats {
  double median_ms = 0, p99_ms = 0, min_ms = 0, max_ms = 0;
  std::size_t n = 0;
};

Stats stats(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  Stats s;
  s.n = ms.size();
  if (ms.empty()) return s;
  s.median_ms = ms.size() % 2 ? ms[ms.size() / 2] : 0.5 * (ms[ms.size() / 2 - 1] + ms[ms.size() / 2]);
  s.p99_ms = ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(ms.size())))];
  s.min_ms = ms.front();
  s.max_ms = ms.back();
  return s;
}

/// Writes `count` samples every `period`, polling the reader every 100 us; returns the added delay of
/// each released sample [ms]: CLOCK_REALTIME at the callback minus the sample's source time stamp.
std::vector<double> measure(td::Participant& p, const std::string& topic_name,
                            const std::optional<td::LinkImpairment>& imp, int count,
                            std::chrono::nanoseconds period, std::chrono::nanoseconds timeout) {
  td::Topic<teleop_msg_JointState> topic(p, topic_name);
  td::Writer<teleop_msg_JointState> writer(p, topic, td::qos_profile("telemetry"));
  td::ImpairedReader<teleop_msg_JointState> reader(p, topic, td::qos_profile("telemetry"), imp);
  EXPECT_TRUE(reader.wait_for_writers(1, 10s));
  EXPECT_TRUE(writer.wait_for_readers(1, 10s));
  std::vector<double> added;
  added.reserve(static_cast<std::size_t>(count));
  teleop_msg_JointState s{};
  td::set_string(s.robot_id, "master");
  s.joint_count = 3;
  const auto start = std::chrono::steady_clock::now();
  int written = 0;
  while (static_cast<int>(added.size()) < count && std::chrono::steady_clock::now() - start < timeout) {
    if (written < count && std::chrono::steady_clock::now() >= start + written * period) {
      s.sequence_number = static_cast<uint64_t>(written++);
      s.source_time_ns = td::realtime_now_ns();
      writer.write(s, s.source_time_ns);
    }
    reader.take_each([&](const teleop_msg_JointState& got, const td::SampleMeta& m) {
      const int64_t now = td::realtime_now_ns();
      EXPECT_EQ(m.source_timestamp_ns, got.source_time_ns);
      added.push_back(static_cast<double>(now - m.source_timestamp_ns) * 1e-6);
    });
    std::this_thread::sleep_for(100us);
  }
  const auto c = reader.counters();
  EXPECT_EQ(c.offered, static_cast<uint64_t>(count));
  EXPECT_EQ(c.released, static_cast<uint64_t>(count));
  EXPECT_EQ(c.dropped, 0u);
  EXPECT_EQ(c.overflow, 0u);
  EXPECT_EQ(reader.impaired(), imp.has_value());
  return added;
}

void print_row(const std::string& label, const Stats& s) {
  std::printf("| %-22s | %4zu | %10.3f | %10.3f | %10.3f | %10.3f |\n", label.c_str(), s.n, s.median_ms, s.p99_ms,
              s.min_ms, s.max_ms);
  std::fflush(stdout);
}

void print_header() {
  std::printf("| %-22s | %4s | %10s | %10s | %10s | %10s |\n", "configured", "n", "median ms", "p99 ms", "min ms",
              "max ms");
  std::printf("|%s|------|------------|------------|------------|------------|\n", std::string(24, '-').c_str());
}

}  // namespace

TEST(ImpairedReader, AddedDelayMatchesConfiguredFrom1msTo1s) {
  td::Participant p(test_domain(), unique_partition());
  struct Case {
    double delay_s;
    int count;
    std::chrono::nanoseconds period;
  };
  const Case cases[] = {{0.001, 60, 2ms}, {0.010, 60, 2ms}, {0.100, 30, 10ms}, {1.0, 7, 50ms}};
  print_header();
  int k = 0;
  for (const auto& c : cases) {
    const auto added = measure(p, "lat/" + std::to_string(k++), td::LinkImpairment{.delay_s = c.delay_s}, c.count,
                               c.period, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                             std::chrono::duration<double>(c.delay_s) + 10s));
    ASSERT_EQ(added.size(), static_cast<std::size_t>(c.count)) << "delay " << c.delay_s;
    const auto s = stats(added);
    print_row(std::to_string(c.delay_s * 1e3).substr(0, 7) + " ms", s);
    const double d_ms = c.delay_s * 1e3;
    EXPECT_NEAR(s.median_ms, d_ms, std::max(0.5, 0.05 * d_ms)) << "configured " << d_ms << " ms";
    // Causality: nothing is released before source time + configured delay.
    EXPECT_GE(s.min_ms, d_ms) << "configured " << d_ms << " ms";
  }
}

TEST(ImpairedReader, ZeroImpairmentAddsNothingNoticeable) {
  td::Participant p(test_domain(), unique_partition());
  print_header();
  const auto plain = stats(measure(p, "lat/plain", std::nullopt, 200, 1ms, 10s));
  print_row("none (pass-through)", plain);
  const auto zero = stats(measure(p, "lat/zero", td::LinkImpairment{}, 200, 1ms, 10s));
  print_row("0 (delay line)", zero);
  // Both are the plain transport + polling latency (~0.1 ms on loopback); the zero delay line
  // must not add to it noticeably.
  EXPECT_LT(plain.median_ms, 0.5);
  EXPECT_LT(zero.median_ms, 0.5);
}

// The delay the reader injected, per sample (what the cores leave out of a sample's age): the drawn
// delay plus any wait to keep order; 0 without an impairment, whenever the sample arrives.
TEST(ImpairedReader, EachSampleCarriesTheDelayItInjected) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> topic(p, "lat/injected");
  td::Writer<teleop_msg_JointState> writer(p, topic, td::qos_profile("telemetry"));
  td::ImpairedReader<teleop_msg_JointState> impaired(p, topic, td::qos_profile("telemetry"),
                                                     td::LinkImpairment{.delay_s = 0.2});
  td::ImpairedReader<teleop_msg_JointState> plain(p, topic, td::qos_profile("telemetry"));
  ASSERT_TRUE(writer.wait_for_readers(2, 10s));
  const int64_t t0 = td::realtime_now_ns() - 5'000'000'000LL;  // written "5 s ago": arrives long after its release
  teleop_msg_JointState s{};
  for (int i = 0; i < 10; ++i) writer.write(s, t0 + i * 1'000'000LL);
  ASSERT_TRUE(writer.wait_for_acks(5s));
  std::vector<int64_t> injected, passed;
  for (int i = 0; i < 100 && (injected.size() < 10 || passed.size() < 10); ++i) {
    impaired.take_each(t0 + 10'000'000'000LL, [&](const teleop_msg_JointState&, const td::SampleMeta& m) {
      injected.push_back(m.injected_delay_ns);
      EXPECT_EQ(m.available_time_ns, m.source_timestamp_ns + m.injected_delay_ns);
    });
    plain.take_each([&](const teleop_msg_JointState&, const td::SampleMeta& m) { passed.push_back(m.injected_delay_ns); });
    std::this_thread::sleep_for(2ms);
  }
  EXPECT_EQ(injected, std::vector<int64_t>(10, 200'000'000));
  EXPECT_EQ(passed, std::vector<int64_t>(10, 0));
}

TEST(ImpairedReader, LossAndCountersOverDds) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> topic(p, "lat/loss");
  td::Writer<teleop_msg_JointState> writer(p, topic, td::qos_profile("telemetry"));
  td::ImpairedReader<teleop_msg_JointState> reader(p, topic, td::qos_profile("telemetry"),
                                                   td::LinkImpairment{.loss_probability = 1.0});
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  teleop_msg_JointState s{};
  for (int i = 0; i < 20; ++i) writer.write(s);
  ASSERT_TRUE(writer.wait_for_acks(5s));
  std::size_t got = 0;
  for (int i = 0; i < 50 && reader.counters().offered < 20; ++i) {
    got += reader.take_each([](const teleop_msg_JointState&, const td::SampleMeta&) {});
    std::this_thread::sleep_for(2ms);
  }
  EXPECT_EQ(got, 0u);
  EXPECT_EQ(reader.counters().offered, 20u);
  EXPECT_EQ(reader.counters().dropped, 20u);
}

long operator_new_calls();  // tests/unit/common/alloc_counter.cpp

TEST(ImpairedReader, HotPathDoesNotAllocate) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> topic(p, "lat/alloc");
  td::Writer<teleop_msg_JointState> writer(p, topic, td::qos_profile("control"));
  td::ImpairedReader<teleop_msg_JointState> reader(
      p, topic, td::qos_profile("control"),
      td::LinkImpairment{.delay_s = 0.002, .jitter = td::LinkImpairment::Jitter::normal, .jitter_s = 0.001,
                         .loss_probability = 0.1, .preserve_order = false});
  ASSERT_TRUE(reader.wait_for_writers(1, 10s));
  teleop_msg_JointState s{};
  std::size_t seen = 0;
  const long before = operator_new_calls();
  for (int i = 0; i < 200; ++i) {
    writer.write(s);
    seen += reader.take_each([](const teleop_msg_JointState&, const td::SampleMeta&) {});
    teleop_msg_JointState latest{};
    (void)reader.take_latest(latest);
    std::this_thread::sleep_for(200us);
  }
  EXPECT_EQ(operator_new_calls() - before, 0);
  EXPECT_GT(reader.counters().released, 0u);
  (void)seen;
}
