// DelayLine / LinkImpairment with an injected fake clock (plain int64 ns): deterministic, no DDS.
#include "dds/link_impairment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace td = teleop::dds;
using Jitter = td::LinkImpairment::Jitter;

namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kT0 = 1'700'000'000'000'000'000LL;  // a CLOCK_REALTIME-like epoch

struct Released {
  int value;
  int64_t source_ns;
  int64_t release_ns;  // scheduled
  int64_t now_ns;      // when release_due handed it out
};

/// Offers `n` samples written every `period_ns` (arriving at once), stepping the fake clock by
/// `step_ns` and releasing at every step until all are out.
std::vector<Released> run(td::DelayLine<int>& line, int n, int64_t period_ns, int64_t step_ns) {
  std::vector<Released> out;
  int64_t now = kT0;
  int next = 0;
  while (static_cast<int>(out.size()) + static_cast<int>(line.counters().dropped + line.counters().overflow) < n) {
    while (next < n && kT0 + next * period_ns <= now) {
      line.offer(next, kT0 + next * period_ns, now);
      ++next;
    }
    line.release_due(now, [&](const int& v, int64_t src, int64_t rel) { out.push_back({v, src, rel, now}); });
    now += step_ns;
  }
  return out;
}

std::vector<int64_t> draws(const td::LinkImpairment& imp, int n) {
  td::ImpairmentSampler s(imp);
  std::vector<int64_t> d(n);
  for (auto& x : d) x = s.draw_delay_ns();
  return d;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace

TEST(LinkImpairment, ValidateNamesTheField) {
  auto expect_field = [](td::LinkImpairment imp, const std::string& field) {
    try {
      imp.validate();
      FAIL() << "no throw for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_field({.delay_s = -0.001}, "delay_s");
  expect_field({.delay_s = NAN}, "delay_s");
  expect_field({.jitter = Jitter::uniform, .jitter_s = -1}, "jitter_s");
  expect_field({.loss_probability = 1.5}, "loss_probability");
  expect_field({.loss_probability = -0.1}, "loss_probability");
  EXPECT_NO_THROW((td::LinkImpairment{.delay_s = 1, .loss_probability = 1}).validate());
  EXPECT_THROW(td::DelayLine<int>({.delay_s = -1}, 8), std::invalid_argument);
  EXPECT_THROW(td::DelayLine<int>({}, 0), std::invalid_argument);
}

TEST(DelayLine, ConstantDelayIsExactFromTheSourceTimeStamp) {
  td::DelayLine<int> line({.delay_s = 0.010}, 64);
  // Written at kT0, arrives 3 ms later: released at kT0 + 10 ms, not arrival + 10 ms.
  line.offer(7, kT0, kT0 + 3 * kMs);
  int got = 0;
  EXPECT_EQ(line.release_due(kT0 + 10 * kMs - 1, [&](const int&, int64_t, int64_t) { ++got; }), 0u);
  int64_t next = 0;
  ASSERT_TRUE(line.next_release_ns(next));
  EXPECT_EQ(next, kT0 + 10 * kMs);
  EXPECT_EQ(line.release_due(kT0 + 10 * kMs, [&](const int& v, int64_t src, int64_t rel) {
    EXPECT_EQ(v, 7);
    EXPECT_EQ(src, kT0);
    EXPECT_EQ(rel, kT0 + 10 * kMs);
    ++got;
  }), 1u);
  EXPECT_EQ(got, 1);
  EXPECT_FALSE(line.next_release_ns(next));

  // A stream: every sample released exactly 10 ms after its source time (clock step 1 us).
  td::DelayLine<int> stream({.delay_s = 0.010}, 64);
  const auto out = run(stream, 200, kMs, 1000);
  ASSERT_EQ(out.size(), 200u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].value, static_cast<int>(i));
    EXPECT_EQ(out[i].release_ns - out[i].source_ns, 10 * kMs);
    EXPECT_EQ(out[i].now_ns, out[i].release_ns);  // the fake clock hits every release time exactly
  }
  EXPECT_EQ(stream.counters().offered, 200u);
  EXPECT_EQ(stream.counters().released, 200u);
  EXPECT_EQ(stream.counters().dropped, 0u);
}

TEST(DelayLine, LateArrivalIsReleasedAtOnce) {
  td::DelayLine<int> line({.delay_s = 0.001}, 8);
  line.offer(1, kT0, kT0 + 5 * kMs);  // transport took longer than the injected delay
  EXPECT_EQ(line.release_due(kT0 + 5 * kMs, [](const int&, int64_t, int64_t) {}), 1u);
}

TEST(DelayLine, ZeroImpairmentIsPassThrough) {
  td::DelayLine<int> line({}, 8);
  EXPECT_TRUE(line.impairment().is_pass_through());
  line.offer(1, kT0, kT0);
  EXPECT_EQ(line.release_due(kT0, [](const int&, int64_t, int64_t) {}), 1u);
}

TEST(ImpairmentSampler, UniformJitterStatistics) {
  const td::LinkImpairment imp{.delay_s = 0.050, .jitter = Jitter::uniform, .jitter_s = 0.010, .seed = 42};
  const auto d = draws(imp, 100'000);
  std::vector<double> s(d.begin(), d.end());
  for (auto& x : s) x *= 1e-9;
  const double sd_expected = 0.010 / std::sqrt(3.0);
  EXPECT_NEAR(mean(s), 0.050, 4 * sd_expected / std::sqrt(1e5));
  EXPECT_NEAR(stddev(s), sd_expected, 0.01 * sd_expected);
  EXPECT_GE(*std::min_element(s.begin(), s.end()), 0.040);
  EXPECT_LE(*std::max_element(s.begin(), s.end()), 0.060);
  EXPECT_LT(*std::min_element(s.begin(), s.end()), 0.0401);
  EXPECT_GT(*std::max_element(s.begin(), s.end()), 0.0599);
}

TEST(ImpairmentSampler, NormalJitterStatistics) {
  const td::LinkImpairment imp{.delay_s = 0.100, .jitter = Jitter::normal, .jitter_s = 0.005, .seed = 7};
  const auto d = draws(imp, 100'000);
  std::vector<double> s(d.begin(), d.end());
  for (auto& x : s) x *= 1e-9;
  EXPECT_NEAR(mean(s), 0.100, 4 * 0.005 / std::sqrt(1e5));
  EXPECT_NEAR(stddev(s), 0.005, 0.01 * 0.005);
  // About 68.3 % within one sigma (binomial sd ~0.15 %).
  const auto within = std::count_if(s.begin(), s.end(), [](double x) { return std::abs(x - 0.100) <= 0.005; });
  EXPECT_NEAR(static_cast<double>(within) / 1e5, 0.6827, 0.006);
}

TEST(ImpairmentSampler, ClippedAtZero) {
  // Mean 1 ms, sd 10 ms: about 46 % of raw draws are negative and must become 0.
  const auto n = draws({.delay_s = 0.001, .jitter = Jitter::normal, .jitter_s = 0.010, .seed = 3}, 100'000);
  EXPECT_GE(*std::min_element(n.begin(), n.end()), 0);
  const auto zeros = std::count(n.begin(), n.end(), 0);
  EXPECT_NEAR(static_cast<double>(zeros) / 1e5, 0.4602, 0.01);
  const auto u = draws({.delay_s = 0.0, .jitter = Jitter::uniform, .jitter_s = 0.010, .seed = 3}, 100'000);
  EXPECT_GE(*std::min_element(u.begin(), u.end()), 0);
  EXPECT_NEAR(static_cast<double>(std::count(u.begin(), u.end(), 0)) / 1e5, 0.5, 0.01);
}

TEST(ImpairmentSampler, SameSeedSameSequenceOtherSeedOther) {
  const td::LinkImpairment a{.delay_s = 0.02, .jitter = Jitter::normal, .jitter_s = 0.004, .loss_probability = 0.2, .seed = 99};
  auto b = a;
  b.seed = 100;
  EXPECT_EQ(draws(a, 1000), draws(a, 1000));
  EXPECT_NE(draws(a, 1000), draws(b, 1000));

  // Whole line: identical releases and losses for the same seed.
  auto trace = [](const td::LinkImpairment& imp) {
    td::DelayLine<int> line(imp, 1024);
    std::vector<std::pair<int, int64_t>> t;
    for (const auto& r : run(line, 500, kMs, 100'000)) t.emplace_back(r.value, r.release_ns);
    return std::make_pair(t, line.counters().dropped);
  };
  EXPECT_EQ(trace(a), trace(a));
  EXPECT_NE(trace(a).first, trace(b).first);
}

TEST(DelayLine, LossProbabilityWithinThreeSigma) {
  for (const double p : {0.01, 0.1, 0.5}) {
    td::DelayLine<int> line({.loss_probability = p, .seed = 5}, 4);
    const int n = 100'000;
    uint64_t released = 0;
    for (int i = 0; i < n; ++i) {
      line.offer(i, kT0 + i, kT0 + i);
      released += line.release_due(kT0 + i, [](const int&, int64_t, int64_t) {});
    }
    const auto& c = line.counters();
    EXPECT_EQ(c.offered, static_cast<uint64_t>(n));
    EXPECT_EQ(c.dropped + c.released, static_cast<uint64_t>(n));
    EXPECT_EQ(released, c.released);
    const double sigma = std::sqrt(n * p * (1 - p));
    EXPECT_NEAR(static_cast<double>(c.dropped), n * p, 3 * sigma) << "p=" << p;
  }
  td::DelayLine<int> all({.loss_probability = 1.0}, 4);
  for (int i = 0; i < 100; ++i) all.offer(i, kT0, kT0);
  EXPECT_EQ(all.counters().dropped, 100u);
  EXPECT_EQ(all.in_flight(), 0u);
}

TEST(DelayLine, PreserveOrderNeverReorders) {
  // Jitter (20 ms) much larger than the sample period (1 ms): raw release times cross often.
  td::DelayLine<int> line({.delay_s = 0.030, .jitter = Jitter::uniform, .jitter_s = 0.020, .seed = 11}, 1024);
  const auto out = run(line, 2000, kMs, 100'000);
  ASSERT_EQ(out.size(), 2000u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].value, static_cast<int>(i));
    EXPECT_GE(out[i].release_ns - out[i].source_ns, 10 * kMs);  // never below the smallest draw
    if (i > 0) {
      EXPECT_GE(out[i].release_ns, out[i - 1].release_ns);
    }
  }
}

TEST(DelayLine, WithoutPreserveOrderJitterReorders) {
  td::DelayLine<int> line(
      {.delay_s = 0.030, .jitter = Jitter::uniform, .jitter_s = 0.020, .seed = 11, .preserve_order = false}, 1024);
  const auto out = run(line, 2000, kMs, 100'000);
  ASSERT_EQ(out.size(), 2000u);
  int inversions = 0;
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (out[i].value < out[i - 1].value) ++inversions;
    EXPECT_GE(out[i].release_ns, out[i - 1].release_ns);  // handed out in release-time order
  }
  EXPECT_GT(inversions, 100);
  // Each sample still gets exactly its own drawn delay (the line draws loss, then delay, per sample).
  td::ImpairmentSampler sampler({.delay_s = 0.030, .jitter = Jitter::uniform, .jitter_s = 0.020, .seed = 11});
  std::vector<int64_t> d(2000);
  for (auto& x : d) {
    sampler.draw_loss();
    x = sampler.draw_delay_ns();
  }
  for (const auto& r : out) EXPECT_EQ(r.release_ns - r.source_ns, d[static_cast<std::size_t>(r.value)]);
}

TEST(DelayLine, OverflowDropsOldestAndCounts) {
  td::DelayLine<int> line({.delay_s = 1.0}, 4);
  for (int i = 0; i < 10; ++i) line.offer(i, kT0 + i * kMs, kT0 + i * kMs);
  EXPECT_EQ(line.in_flight(), 4u);
  EXPECT_EQ(line.counters().overflow, 6u);
  std::vector<int> got;
  line.release_due(kT0 + 2000 * kMs, [&](const int& v, int64_t, int64_t) { got.push_back(v); });
  EXPECT_EQ(got, (std::vector<int>{6, 7, 8, 9}));
  EXPECT_EQ(line.counters().released, 4u);
  EXPECT_EQ(line.counters().offered, 10u);

  // Without preserve_order the oldest offered (not the earliest due) is dropped.
  td::DelayLine<int> unordered({.delay_s = 1.0, .preserve_order = false}, 2);
  unordered.offer(0, kT0 + 500 * kMs, kT0);  // offered first, due last
  unordered.offer(1, kT0, kT0);
  unordered.offer(2, kT0 + 1 * kMs, kT0);
  got.clear();
  unordered.release_due(kT0 + 5000 * kMs, [&](const int& v, int64_t, int64_t) { got.push_back(v); });
  EXPECT_EQ(got, (std::vector<int>{1, 2}));
  EXPECT_EQ(unordered.counters().overflow, 1u);
}
