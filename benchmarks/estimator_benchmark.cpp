// Delay estimator costs, in two parts, each printing its figures and ratios against a baseline
// measured in the same invocation:
//
// 1. Core cost (Google Benchmark): ns for one make_probe + on_reply exchange of
//    teleop::delay_estimator::LinkDelayEstimator, and ns for one estimate() with 50 samples in the
//    window (window_s = 0.5 s at 100 Hz) and with 1000 samples (window_s = 10 s at 100 Hz).
// 2. Does probing disturb control traffic? (plain timing loop, after part 1): in this one process,
//    two Cyclone DDS participants (loopback configuration, domain 1 + pid % 200, a partition of
//    this pid) carry a 1 kHz JointEffortCommand stream (profile "control", absolute 1 ms deadlines)
//    for 5 s (a) alone, (b) with a real runtime::ProbeResponder on the reading side probed at
//    100 Hz and (c) at 1000 Hz, then (a') alone again, to show the run-to-run noise. Printed per case: control samples received, latency (take time -
//    source_time_ns, CLOCK_REALTIME) p50 / p99 / max, probe replies received / sent, the process's
//    CPU time per second (getrusage, all threads incl. Cyclone's), and ratios to case (a). The
//    estimator side mimics the estimator node: prober thread (expire + make_probe + estimate per
//    tick) and a reply thread (on_reply). Note: both participants are in one process, so Cyclone
//    delivers locally (no UDP round trip): this measures the DDS path and the threads' scheduling.
//
// Run: build/bin/estimator_benchmark [--benchmark_min_time=0.5 ...] [--control_seconds=5]
//   Flags --benchmark_* go to Google Benchmark (part 1); --benchmark_filter only selects part 1.
//   --control_seconds=S sets the length of each case of part 2 (default 5); --skip_control skips it.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "config/scenario.hpp"
#include "dds/env.hpp"
#include "dds/impaired_reader.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "dds/writer.hpp"
#include "delay_estimator/estimator_core.hpp"
#include "runtime/messages.hpp"
#include "runtime/probe_responder.hpp"
#include "teleop.h"

namespace {

using teleop::delay_estimator::EstimatorSettings;
using teleop::delay_estimator::LinkDelayEstimator;
using teleop::delay_estimator::ProbeKind;

// ---------------------------------------------------------------------------------------------
// Part 1: core cost
// ---------------------------------------------------------------------------------------------

constexpr int64_t kMs = 1'000'000;

/// Deterministic pseudo-random delay in [base, base + spread) [ns] (xorshift), so the window is not
/// already sorted and nothing is constant-folded.
struct DelayGen {
  uint64_t s = 0x9E3779B97F4A7C15ULL;
  int64_t next(int64_t base_ns, int64_t spread_ns) {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return base_ns + static_cast<int64_t>(s % static_cast<uint64_t>(spread_ns));
  }
};

/// One exchange as the estimator node does it per link and tick: make_probe, then the reply.
void BM_ProbeExchange(benchmark::State& st) {
  LinkDelayEstimator e(EstimatorSettings{});
  DelayGen g;
  int64_t t1 = 1'000'000'000'000LL;
  for (auto _ : st) {
    t1 += 10 * kMs;  // 100 Hz
    const uint64_t seq = e.make_probe(ProbeKind::link, t1);
    const int64_t t2 = t1 + g.next(5 * kMs, kMs);
    const int64_t t3 = t2 + 50'000;
    const int64_t t4 = t3 + g.next(5 * kMs, kMs);
    benchmark::DoNotOptimize(e.on_reply(seq, t1, t2, t3, t4));
  }
  st.SetItemsProcessed(st.iterations());
}

/// estimate() over a full window of `samples` link samples at 100 Hz (window_s = samples / 100).
void BM_Estimate(benchmark::State& st, std::size_t samples, double window_s) {
  EstimatorSettings s;
  s.window_s = window_s;
  s.max_window_samples = std::max<std::size_t>(1024, samples);
  LinkDelayEstimator e(s);
  DelayGen g;
  int64_t t1 = 1'000'000'000'000LL;
  int64_t last_t4 = 0;
  for (std::size_t i = 0; i < samples; ++i) {
    t1 += 10 * kMs;
    if (i % 10 == 0) {  // clock probes too, as the node sends them (every 10th tick)
      const uint64_t c = e.make_probe(ProbeKind::clock, t1);
      const int64_t c2 = t1 + g.next(50'000, 20'000);
      e.on_reply(c, t1, c2, c2 + 10'000, c2 + 10'000 + g.next(50'000, 20'000));
    }
    const uint64_t seq = e.make_probe(ProbeKind::link, t1);
    const int64_t t2 = t1 + g.next(5 * kMs, kMs);
    const int64_t t3 = t2 + 50'000;
    last_t4 = t3 + g.next(5 * kMs, kMs);
    e.on_reply(seq, t1, t2, t3, last_t4);
  }
  const auto check = e.estimate(last_t4);
  if (check.rtt.samples != samples) {
    st.SkipWithError(("window holds " + std::to_string(check.rtt.samples) + " samples, expected " +
                      std::to_string(samples))
                         .c_str());
    return;
  }
  for (auto _ : st) {
    auto est = e.estimate(last_t4);
    benchmark::DoNotOptimize(est);
  }
  st.SetItemsProcessed(st.iterations());
}

/// Console output plus a record of ns per operation, for the table printed at the end.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  /// Colours only on a terminal (a reporter passed to RunSpecifiedBenchmarks ignores --benchmark_color).
  RecordingReporter() : ConsoleReporter(::isatty(STDOUT_FILENO) ? OO_Defaults : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs) {
      if (r.run_type != Run::RT_Iteration) continue;
      ns_per_op[r.benchmark_name()] = r.real_accumulated_time * 1e9 / static_cast<double>(r.iterations);
      cpu_ns_per_op[r.benchmark_name()] = r.cpu_accumulated_time * 1e9 / static_cast<double>(r.iterations);
    }
  }
  std::map<std::string, double> ns_per_op;      // wall time (the figure the ratios use)
  std::map<std::string, double> cpu_ns_per_op;  // CPU time of the benchmark thread
};

const char* const kExchange = "estimator/probe_exchange";
const char* const kEstimate50 = "estimator/estimate/samples:50/window_s:0.5";
const char* const kEstimate1000 = "estimator/estimate/samples:1000/window_s:10";

void print_core_table(const RecordingReporter& rep) {
  const auto get = [&](const char* name) -> std::optional<double> {
    const auto it = rep.ns_per_op.find(name);
    if (it == rep.ns_per_op.end()) return std::nullopt;
    return it->second;
  };
  std::printf("\nPart 1: LinkDelayEstimator cost per operation:\n");
  std::printf("%-46s %12s %12s %22s\n", "operation", "ns/op", "CPU ns/op", "ratio to estimate(50)");
  const auto e50 = get(kEstimate50);
  for (const char* name : {kExchange, kEstimate50, kEstimate1000}) {
    const auto v = get(name);
    if (!v) continue;
    const double cpu = rep.cpu_ns_per_op.at(name);
    if (e50)
      std::printf("%-46s %12.1f %12.1f %22.2f\n", name, *v, cpu, *v / *e50);
    else
      std::printf("%-46s %12.1f %12.1f %22s\n", name, *v, cpu, "-");
  }
  const auto ex = get(kExchange);
  if (ex && e50)
    std::printf("per link at 100 Hz (exchange + estimate(50) each tick): %.2f us of CPU per second\n",
                (*ex + *e50) * 100 / 1e3);
}

// ---------------------------------------------------------------------------------------------
// Part 2: control traffic with and without probing
// ---------------------------------------------------------------------------------------------

using teleop::dds::realtime_now_ns;

int64_t monotonic_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

void sleep_until_monotonic(int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000LL);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000LL);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

/// Process CPU time (user + system, all threads) [ns].
int64_t process_cpu_ns() {
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  const auto tv = [](const timeval& t) { return static_cast<int64_t>(t.tv_sec) * 1'000'000'000LL + t.tv_usec * 1000LL; };
  return tv(ru.ru_utime) + tv(ru.ru_stime);
}

/// The scenario the ProbeResponder is built from (only the plant's section and the estimator's link
/// are used; station and controller are there because a scenario must be complete): service
/// "plant" reads the control topic with no injected latency, so probes are answered on arrival.
const char* const kScenarioYaml = R"(scenario: estimator_benchmark
duration_s: 10
robots:
  master:
    model: phantom_premium
  slave:
    model: phantom_omni
services:
  station:
    kind: station
    robot: master
    reference: {type: circle, center_m: [0, 0, 0], radius_m: 0.035, period_s: 6, plane: xz}
    control: {law: pd_gravity_tracking, kp: [1, 1, 1], kd: [0.02, 0.02, 0.02]}
  controller:
    kind: controller
    robot: slave
    control: {law: pd_gravity_tracking, kp: [1.5, 1.5, 1.5], kd: [0.04, 0.04, 0.04]}
    reference: {topic: master/measured_cp, offset_m: home}
    state: {topic: slave/measured_js}
  plant:
    kind: plant
    robot: slave
    command: {topic: slave/servo_jf, qos: control}
  delay_estimator:
    kind: delay_estimator
    rate_hz: 100
    window_s: 0.5
    links:
      command: {service: plant, topic: slave/servo_jf}
)";
const char* const kControlTopic = "slave/servo_jf";

struct CaseResult {
  std::string name;
  double probe_hz = 0;
  int64_t control_sent = 0, control_received = 0, latency_overflow = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
  int64_t probes_sent = 0, replies_received = 0, replies_accepted = 0;
  double rtt_p50_us = 0;
  double cpu_per_s = 0;  // CPU seconds per wall second
  double wall_s = 0;
};

/// Nearest-rank percentile of a sorted vector.
double percentile_us(const std::vector<int64_t>& sorted, double p) {
  if (sorted.empty()) return 0;
  std::size_t k = static_cast<std::size_t>(p * static_cast<double>(sorted.size()) + 0.999999);
  k = std::clamp<std::size_t>(k, 1, sorted.size());
  return static_cast<double>(sorted[k - 1]) / 1e3;
}

class ControlBench {
 public:
  ControlBench(uint32_t domain, const std::string& partition, const teleop::config::Scenario& scenario)
      : scenario_(scenario),
        a_(domain, partition),
        b_(domain, partition),
        topic_a_(a_, kControlTopic),
        topic_b_(b_, kControlTopic),
        writer_(a_, topic_a_, teleop::dds::qos_profile("control")),
        reader_(b_, topic_b_, teleop::dds::qos_profile("control")),
        probe_topic_(a_, teleop::runtime::kProbeTopic),
        reply_topic_(a_, teleop::runtime::kReplyTopic) {
    if (!writer_.wait_for_readers(1, std::chrono::seconds(10)) || !reader_.wait_for_writers(1, std::chrono::seconds(10)))
      throw std::runtime_error("control writer and reader did not match within 10 s");
  }

  CaseResult run(const std::string& name, double probe_hz, double seconds) {
    CaseResult res;
    res.name = name;
    res.probe_hz = probe_hz;
    constexpr int64_t kPeriodNs = 1'000'000;  // 1 kHz
    constexpr int64_t kWarmupTicks = 500;     // 0.5 s before the measured window
    const int64_t measured_ticks = static_cast<int64_t>(seconds * 1000.0 + 0.5);
    res.control_sent = measured_ticks;

    // Probing entities exist only in the probing cases: the baseline is the control stream alone.
    std::optional<teleop::runtime::ProbeResponder> responder;
    std::optional<teleop::dds::Writer<teleop_msg_DelayProbe>> probe_writer;
    std::optional<teleop::dds::Reader<teleop_msg_DelayReply>> reply_reader;
    if (probe_hz > 0) {
      responder.emplace(b_, scenario_, scenario_.service("plant"));
      probe_writer.emplace(a_, probe_topic_, teleop::dds::qos_profile("probe"));
      reply_reader.emplace(a_, reply_topic_, teleop::dds::qos_profile("probe"));
      if (!probe_writer->wait_for_readers(1, std::chrono::seconds(10)) ||
          !reply_reader->wait_for_writers(1, std::chrono::seconds(10)))
        throw std::runtime_error("probe writer / reply reader did not match the responder within 10 s");
      responder->start();
    }

    latencies_.clear();  // capacity kept: no allocation while recording
    if (latencies_.capacity() < static_cast<std::size_t>(measured_ticks) + 1000)
      latencies_.reserve(static_cast<std::size_t>(measured_ticks) + 1000);

    std::atomic<bool> stop_reader{false}, stop_prober{false};
    std::atomic<int64_t> received{0}, overflow{0};
    int64_t cpu0 = 0, cpu1 = 0, wall0 = 0, wall1 = 0;

    std::thread reader_thread([&] {
      while (!stop_reader.load(std::memory_order_relaxed)) {
        if (!reader_.wait_for_data(std::chrono::milliseconds(10))) continue;
        reader_.take_each([&](const teleop_msg_JointEffortCommand& m, const teleop::dds::SampleMeta&) {
          const int64_t lat = realtime_now_ns() - m.source_time_ns;
          if (m.sequence_number <= static_cast<uint64_t>(kWarmupTicks)) return;
          received.fetch_add(1, std::memory_order_relaxed);
          if (latencies_.size() < latencies_.capacity())
            latencies_.push_back(lat);
          else
            overflow.fetch_add(1, std::memory_order_relaxed);
        });
      }
    });

    // The estimator side, structured like the estimator node: a prober thread writes probes on
    // absolute deadlines (make_probe + estimate per tick), a receiver thread blocks on the reply
    // reader and feeds on_reply; a mutex guards the LinkDelayEstimator between them.
    EstimatorSettings es;
    es.window_s = 0.5;
    es.max_window_samples = 1024;
    LinkDelayEstimator est(es);
    std::mutex est_mutex;
    std::atomic<int64_t> probes_sent{0}, replies{0}, accepted{0};
    std::atomic<bool> stop_receiver{false};
    std::thread prober_thread, receiver_thread;
    if (probe_hz > 0) {
      receiver_thread = std::thread([&] {
        while (!stop_receiver.load(std::memory_order_relaxed)) {
          if (!reply_reader->wait_for_data(std::chrono::milliseconds(5))) continue;
          reply_reader->take_each([&](const teleop_msg_DelayReply& r, const teleop::dds::SampleMeta&) {
            const int64_t t4 = realtime_now_ns();
            replies.fetch_add(1, std::memory_order_relaxed);
            std::lock_guard lock(est_mutex);
            if (est.on_reply(r.sequence_number, r.t1_ns, r.t2_ns, r.t3_ns, t4) ==
                teleop::delay_estimator::ReplyVerdict::accepted)
              accepted.fetch_add(1, std::memory_order_relaxed);
          });
        }
      });
      prober_thread = std::thread([&] {
        teleop_msg_DelayProbe p{};
        teleop::runtime::set_bounded_string(p.estimator, "delay_estimator");
        teleop::runtime::set_bounded_string(p.responder, "plant");
        teleop::runtime::set_bounded_string(p.link, "command");
        teleop::runtime::set_bounded_string(p.topic, kControlTopic);
        p.clock_probe = false;
        const auto period = static_cast<int64_t>(1e9 / probe_hz);
        int64_t next = monotonic_now_ns() + period;
        while (!stop_prober.load(std::memory_order_relaxed)) {
          sleep_until_monotonic(next);
          next += period;
          {
            std::lock_guard lock(est_mutex);
            est.expire(realtime_now_ns());
            p.t1_ns = realtime_now_ns();
            p.sequence_number = est.make_probe(ProbeKind::link, p.t1_ns);
          }
          probe_writer->write(p, p.t1_ns);
          probes_sent.fetch_add(1, std::memory_order_relaxed);
          std::lock_guard lock(est_mutex);
          benchmark::DoNotOptimize(est.estimate(realtime_now_ns()));
        }
      });
    }

    // The control writer, on this thread: 1 kHz on absolute CLOCK_MONOTONIC deadlines.
    teleop_msg_JointEffortCommand cmd{};
    teleop::runtime::set_robot_id(cmd.robot_id, "slave");
    cmd.joint_count = 3;
    int64_t next = monotonic_now_ns() + kPeriodNs;
    for (int64_t k = 1; k <= kWarmupTicks + measured_ticks; ++k) {
      sleep_until_monotonic(next);
      next += kPeriodNs;
      if (k == kWarmupTicks + 1) {
        wall0 = monotonic_now_ns();
        cpu0 = process_cpu_ns();
      }
      cmd.sequence_number = static_cast<uint64_t>(k);
      cmd.source_time_ns = realtime_now_ns();
      cmd.effort[0] = 1e-3 * static_cast<double>(k % 1000);
      writer_.write(cmd, cmd.source_time_ns);
    }
    wall1 = monotonic_now_ns();
    cpu1 = process_cpu_ns();

    // Let the last control samples arrive, then stop everything.
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stop_reader.store(true);
    reader_thread.join();
    stop_prober.store(true);
    if (prober_thread.joinable()) prober_thread.join();
    if (receiver_thread.joinable()) {
      // The last replies: up to 200 ms for them.
      const int64_t give_up = monotonic_now_ns() + 200 * kMs;
      while (replies.load() < probes_sent.load() && monotonic_now_ns() < give_up)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      stop_receiver.store(true);
      receiver_thread.join();
      res.rtt_p50_us = est.estimate(realtime_now_ns()).rtt.p50_s * 1e6;
    }
    if (responder) responder->stop();

    res.wall_s = static_cast<double>(wall1 - wall0) / 1e9;
    res.cpu_per_s = static_cast<double>(cpu1 - cpu0) / static_cast<double>(wall1 - wall0);
    res.control_received = received.load();
    res.latency_overflow = overflow.load();
    std::sort(latencies_.begin(), latencies_.end());
    res.p50_us = percentile_us(latencies_, 0.50);
    res.p99_us = percentile_us(latencies_, 0.99);
    res.max_us = latencies_.empty() ? 0 : static_cast<double>(latencies_.back()) / 1e3;
    res.probes_sent = probes_sent.load();
    res.replies_received = replies.load();
    res.replies_accepted = accepted.load();
    return res;
  }

 private:
  const teleop::config::Scenario& scenario_;
  teleop::dds::Participant a_, b_;  // declared before every entity: deleted last
  teleop::dds::Topic<teleop_msg_JointEffortCommand> topic_a_, topic_b_;
  teleop::dds::Writer<teleop_msg_JointEffortCommand> writer_;
  teleop::dds::Reader<teleop_msg_JointEffortCommand> reader_;
  teleop::dds::Topic<teleop_msg_DelayProbe> probe_topic_;
  teleop::dds::Topic<teleop_msg_DelayReply> reply_topic_;
  std::vector<int64_t> latencies_;
};

void print_control_table(const std::vector<CaseResult>& cases) {
  if (cases.empty()) return;
  const CaseResult& a = cases.front();
  std::printf("\nPart 2: 1 kHz control stream (JointEffortCommand, profile \"control\") between two participants "
              "of one process, %.1f s per case:\n",
              a.wall_s);
  std::printf("%-16s %11s %9s %9s %9s %8s %8s %15s %9s %9s %8s\n", "case", "received", "p50[us]", "p99[us]",
              "max[us]", "p50/a", "p99/a", "replies/probes", "rtt50[us]", "CPU[%]", "CPU/a");
  for (const auto& c : cases) {
    char rec[32], rep[32], rtt[16];
    std::snprintf(rec, sizeof rec, "%lld/%lld", static_cast<long long>(c.control_received),
                  static_cast<long long>(c.control_sent));
    if (c.probe_hz > 0) {
      std::snprintf(rep, sizeof rep, "%lld/%lld", static_cast<long long>(c.replies_received),
                    static_cast<long long>(c.probes_sent));
      std::snprintf(rtt, sizeof rtt, "%.1f", c.rtt_p50_us);
    } else {
      std::snprintf(rep, sizeof rep, "-");
      std::snprintf(rtt, sizeof rtt, "-");
    }
    std::printf("%-16s %11s %9.1f %9.1f %9.1f %8.2f %8.2f %15s %9s %9.2f %8.2f\n", c.name.c_str(), rec, c.p50_us,
                c.p99_us, c.max_us, c.p50_us / a.p50_us, c.p99_us / a.p99_us, rep, rtt, c.cpu_per_s * 100,
                c.cpu_per_s / a.cpu_per_s);
    if (c.latency_overflow > 0)
      std::printf("  (%lld latencies not recorded: buffer full)\n", static_cast<long long>(c.latency_overflow));
    if (c.probe_hz > 0 && c.replies_accepted != c.replies_received)
      std::printf("  (%lld replies refused by the estimator core)\n",
                  static_cast<long long>(c.replies_received - c.replies_accepted));
  }
  for (const auto& c : cases)
    if (c.probe_hz > 0)
      std::printf("%s: extra process CPU per probe exchange vs a) = %.1f us\n", c.name.c_str(),
                  (c.cpu_per_s - a.cpu_per_s) * 1e6 / c.probe_hz);
  std::printf("latency = take time - source_time_ns (CLOCK_REALTIME, same host); CPU = process user+system time "
              "per wall second (100 %% = one core), all threads incl. Cyclone's\n");
}

int run_control_part(double seconds) {
  teleop::dds::use_default_config_if_unset();
  const auto pid = static_cast<uint32_t>(::getpid());
  const uint32_t domain = 1 + pid % 200;
  const std::string partition = "estimator_benchmark_" + std::to_string(pid);
  const auto yaml_path = std::filesystem::temp_directory_path() / ("estimator_benchmark_" + std::to_string(pid) + ".yaml");
  {
    std::ofstream f(yaml_path);
    f << kScenarioYaml;
  }
  std::optional<teleop::config::Scenario> scenario;
  try {
    scenario.emplace(teleop::config::load_scenario(yaml_path));
  } catch (...) {
    std::filesystem::remove(yaml_path);
    throw;
  }
  std::filesystem::remove(yaml_path);
  std::printf("\nPart 2: domain %u, partition %s, CYCLONEDDS_URI=%s\n", domain, partition.c_str(),
              std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI") : "(unset)");
  std::fflush(stdout);

  ControlBench bench(domain, partition, *scenario);
  std::vector<CaseResult> cases;
  cases.push_back(bench.run("a) baseline", 0, seconds));
  cases.push_back(bench.run("b) probe 100Hz", 100, seconds));
  cases.push_back(bench.run("c) probe 1000Hz", 1000, seconds));
  // The baseline once more: how much the figures move between runs without any change (noise).
  cases.push_back(bench.run("a') baseline", 0, seconds));
  print_control_table(cases);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Own flags first (Google Benchmark rejects unknown ones).
  double control_seconds = 5.0;
  bool skip_control = false;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--control_seconds=", 18) == 0) {
      control_seconds = std::atof(argv[i] + 18);
    } else if (std::strcmp(argv[i], "--skip_control") == 0) {
      skip_control = true;
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  if (!(control_seconds > 0)) {
    std::fprintf(stderr, "--control_seconds must be > 0\n");
    return 2;
  }

  benchmark::RegisterBenchmark(kExchange, BM_ProbeExchange)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark(kEstimate50, BM_Estimate, std::size_t{50}, 0.5)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark(kEstimate1000, BM_Estimate, std::size_t{1000}, 10.0)->Unit(benchmark::kNanosecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_core_table(reporter);
  benchmark::Shutdown();
  std::fflush(stdout);

  if (skip_control) return 0;
  try {
    return run_control_part(control_seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "estimator_benchmark: part 2 failed: %s\n", e.what());
    return 1;
  }
}
