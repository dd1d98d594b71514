// One DDS hop of this project's layer, round trip, as ddsperf ping/pong measures Cyclone's own
// (benchmarks/hop_latency runs both side by side and prints the ratios).
//
//   hop_benchmark pong --seconds S [--domain D] [--partition P] [options]
//       Serves for S seconds (or until SIGTERM/SIGINT): takes each JointState from "hop/ping" the
//       way a service takes an input (ImpairedReader without impairment, its wait_for_data, the
//       received-sample check runtime::check_joint_state) and writes it back on "hop/pong". Prints
//       at exit where its time went per hop (median, p99), as text and as one JSON line
//       "HOP_PONG {"answered", "rejected", "stages": {NAME: {"median_us", "p99_us"}}}", stages:
//         arrival      ping's write (its source time stamp) to the pong reader's DATA_AVAILABLE
//                      listener (Reader::last_arrival_ns; run clock: one host, or its offset)
//         wake         that listener to the waiting thread running (wait_for_data's return; with
//                      --listener to the callback's start)
//         take         to the sample in hand (dds_take, the copy, the ImpairedReader pass-through)
//         check        the received-sample check
//         reply_write  the reply's write
//   hop_benchmark ping --seconds S [--rate-hz R] [--warmup-s W] [--domain D] [--partition P] [options]
//       Writes JointState on "hop/ping" at R Hz (default 1000; a late write resets the schedule, as
//       ddsperf's does) for S seconds, after the pong has matched; takes the replies the same way
//       and records each round trip (steady clock, from just before the write to just after the
//       reply's check). Prints per second of the run one line in ddsperf's format ("... size B mean
//       Xus min Xus 50% Xus 90% Xus 99% Xus max Xus cnt N"), then the exact figures of the whole
//       run after the first W seconds (default 1), its own stages, and the figures as one JSON line
//       "HOP_RESULT {...}" with keys: samples, sent, rejected, median_us, p99_us, p999_us, max_us,
//       size_bytes, rate_hz, profile, no_deadline, type, plain, listener, windows (list of [second,
//       min, p50, p90, p99, max in us, count] per second of the run, from 1, warm-up included),
//       stages (as HOP_PONG's, after the warm-up): write (its own write of a ping), reply_arrival
//       (pong's reply write to ping's listener), wake (as pong's), take_check (to the reply in hand
//       and checked). arrival + wake + take + check (pong) + reply_arrival + wake + take_check
//       (ping) is the round trip, stage by stage; their medians add up to about its median.
//   hop_benchmark size
//       Prints the serialised size [bytes] of the JointState sample ping sends (what ddsperf's
//       "size" must be to move as many bytes).
// Options of both roles:
//   --listener  take each sample in a listener on Cyclone's receive thread
//               (Reader::on_data_available) instead of a thread waking from wait_for_data(), as
//               ddsperf's default "listener" mode does.
//   --plain     diagnosis: take from the bare Reader<T> under the ImpairedReader, without the
//               check; the difference to the default is what the service path adds to the reader.
//   --profile NAME  QoS profile of both topics (default "control", see below).
//   --no-deadline   diagnosis: the profile without its deadline (then "control" has ddsperf's QoS:
//               best effort, keep last 1, volatile, no deadline, automatic liveliness).
//   --type NAME  diagnosis: the sample type, "JointState" (default, string key robot_id),
//               "unkeyed" or "int_keyed" (hop_probe_types.idl: JointState's fields without a key,
//               or with an integer key as ddsperf's KeyedSeq); pong checks a copy as a JointState.
//
// Both sides use the QoS profile "control" (best effort, keep last 1, 10 ms deadline): the profile
// of the 1 kHz state and command links. The sample is a 7-joint JointState of robot "puppet".
// This program's code allocates nothing between the first write and the last reply (the round
// trips go into storage reserved for the whole run); Cyclone's own C-heap use inside write and
// take is what tests/unit/nodes/node_alloc_test.cpp measures.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include "core/run_clock.hpp"
#include "dds/env.hpp"
#include "dds/impaired_reader.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/serialized_size.hpp"
#include "dds/wait.hpp"
#include "dds/writer.hpp"
#include "hop_probe_types.h"
#include "hop_stages.hpp"
#include "runtime/messages.hpp"

namespace teleop::dds {
template <>
struct TopicTraits<teleop_bench_UnkeyedJointState> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_bench_UnkeyedJointState_desc; }
  static constexpr const char* type_name = "teleop_bench::UnkeyedJointState";
};
template <>
struct TopicTraits<teleop_bench_IntKeyedJointState> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_bench_IntKeyedJointState_desc; }
  static constexpr const char* type_name = "teleop_bench::IntKeyedJointState";
};
}  // namespace teleop::dds

namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kRobot = "puppet";
constexpr int kJoints = 7;
constexpr const char* kPingTopic = "hop/ping";
constexpr const char* kPongTopic = "hop/pong";

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

struct Options {
  std::string role;
  double seconds = 5;
  double rate_hz = 1000;
  double warmup_s = 1;
  uint32_t domain = 0;
  std::string partition = "hop";
  /// Diagnostic variant: the bare Reader<T> under the ImpairedReader, no received-sample check (what
  /// the service path costs on top of the DDS layer's own reader).
  bool plain = false;
  /// Handle each sample in a listener on Cyclone's receive thread (Reader::on_data_available)
  /// instead of a thread waking from wait_for_data().
  bool listener = false;
  /// QoS profile of both topics (qos_profiles.hpp); "control" is the 1 kHz links' profile.
  std::string profile = "control";
  /// Diagnostic variant: the profile without its deadline.
  bool no_deadline = false;
  /// Sample type: "JointState", "unkeyed" or "int_keyed" (see the header).
  std::string type = "JointState";
};

[[noreturn]] void usage_error(const std::string& message) {
  std::fprintf(stderr,
               "hop_benchmark: %s\nusage: hop_benchmark ping|pong|size [--seconds S] [--rate-hz R] [--warmup-s W] "
               "[--domain D] [--partition P] [--profile NAME] [--no-deadline] [--type NAME] [--plain] [--listener]\n",
               message.c_str());
  std::exit(2);
}

double positive_number(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v) || v < 0) usage_error(flag + ": expected a number >= 0, got '" + text + "'");
  return v;
}

Options parse(int argc, char** argv) {
  if (argc < 2) usage_error("missing role");
  Options o;
  o.role = argv[1];
  if (o.role != "ping" && o.role != "pong" && o.role != "size") usage_error("unknown role '" + o.role + "'");
  for (int i = 2; i < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--plain" || flag == "--listener" || flag == "--no-deadline") {
      (flag == "--plain" ? o.plain : flag == "--listener" ? o.listener : o.no_deadline) = true;
      --i;
      continue;
    }
    if (i + 1 >= argc) usage_error(flag + ": missing value");
    const std::string value = argv[i + 1];
    if (flag == "--seconds") o.seconds = positive_number(flag, value);
    else if (flag == "--rate-hz") o.rate_hz = positive_number(flag, value);
    else if (flag == "--warmup-s") o.warmup_s = positive_number(flag, value);
    else if (flag == "--domain") {
      const double d = positive_number(flag, value);
      if (d != std::floor(d) || d > 232) usage_error("--domain: expected an integer 0..232, got '" + value + "'");
      o.domain = static_cast<uint32_t>(d);
    } else if (flag == "--partition") o.partition = value;
    else if (flag == "--profile") o.profile = value;
    else if (flag == "--type") {
      if (value != "JointState" && value != "unkeyed" && value != "int_keyed")
        usage_error("--type: expected JointState, unkeyed or int_keyed, got '" + value + "'");
      o.type = value;
    } else usage_error("unknown option '" + flag + "'");
  }
  if (o.rate_hz <= 0) usage_error("--rate-hz must be > 0");
  return o;
}

/// The sample ping sends, of JointState or one of its diagnostic twins (same field names).
template <class T>
T make_sample() {
  T s{};
  if constexpr (std::is_same_v<T, teleop_bench_IntKeyedJointState>) s.robot_index = 1;
  teleop::runtime::set_robot_id(s.robot_id, kRobot);
  s.joint_count = kJoints;
  for (int i = 0; i < kJoints; ++i) {
    s.position[i] = 0.1 * i;
    s.velocity[i] = 0.01 * i;
    s.effort[i] = 0.5 * i;
  }
  return s;
}

teleop::runtime::JointBounds make_bounds() {
  teleop::runtime::JointBounds b;
  b.q_min = teleop::JointVector::Constant(kJoints, -M_PI);
  b.q_max = teleop::JointVector::Constant(kJoints, M_PI);
  return b;
}

/// `s` as the JointState the received-sample check takes: itself, or for a diagnostic twin a copy
/// in `scratch` (a field-by-field copy, ~0.1 us).
const teleop_msg_JointState& as_joint_state(const teleop_msg_JointState& s, teleop_msg_JointState&) { return s; }
template <class T>
const teleop_msg_JointState& as_joint_state(const T& s, teleop_msg_JointState& scratch) {
  std::copy(std::begin(s.robot_id), std::end(s.robot_id), std::begin(scratch.robot_id));
  scratch.sequence_number = s.sequence_number;
  scratch.source_time_ns = s.source_time_ns;
  scratch.joint_count = s.joint_count;
  std::copy(std::begin(s.position), std::end(s.position), std::begin(scratch.position));
  std::copy(std::begin(s.velocity), std::end(s.velocity), std::begin(scratch.velocity));
  std::copy(std::begin(s.effort), std::end(s.effort), std::begin(scratch.effort));
  return scratch;
}

/// The QoS of both topics: the named profile, without its deadline with --no-deadline.
teleop::dds::QosProfile topic_qos(const Options& o) {
  if (!o.no_deadline) return teleop::dds::qos_profile(o.profile);
  teleop::dds::QosOverrides no_deadline;
  no_deadline.deadline_s = std::numeric_limits<double>::infinity();
  return teleop::dds::with_overrides(teleop::dds::qos_profile(o.profile), no_deadline);
}

/// The endpoints of one side: a writer on `out_topic` and a pass-through ImpairedReader on `in_topic`.
template <class T>
struct Endpoints {
  Endpoints(const Options& o, const char* out_topic, const char* in_topic)
      : participant(o.domain, o.partition),
        out(participant, out_topic),
        in(participant, in_topic),
        writer(participant, out, topic_qos(o)),
        reader(participant, in, topic_qos(o), std::nullopt) {}
  teleop::dds::Participant participant;
  teleop::dds::Topic<T> out;
  teleop::dds::Topic<T> in;
  teleop::dds::Writer<T> writer;
  teleop::dds::ImpairedReader<T> reader;
};

/// Takes the samples waiting for `e` the service way (ImpairedReader pass-through, then
/// runtime::check_joint_state) or, with --plain, from the bare Reader<T> without the check; calls
/// `on_taken(meta)` as each sample is in hand and `on_sample(sample)` for each accepted one, and counts
/// the rejected ones in `rejected`.
template <class T, class Taken, class F>
void take_samples(Endpoints<T>& e, const Options& o, const teleop::runtime::JointBounds& bounds, int64_t& rejected,
                  Taken&& on_taken, F&& on_sample) {
  if (o.plain) {
    e.reader.reader().take_each([&](const T& s, const teleop::dds::SampleMeta& meta) {
      on_taken(meta);
      on_sample(s);
    });
    return;
  }
  e.reader.take_each([&](const T& s, const teleop::dds::SampleMeta& meta) {
    on_taken(meta);
    teleop_msg_JointState scratch;
    if (teleop::runtime::check_joint_state(as_joint_state(s, scratch), kRobot, kJoints, bounds) !=
        teleop::runtime::Rejection::none) {
      ++rejected;
      return;
    }
    on_sample(s);
  });
}

using teleop::bench::percentile;
using teleop::bench::StageLog;

double us(int64_t ns) { return static_cast<double>(ns) / 1000.0; }

template <class T>
int run_pong(const Options& o) {
  Endpoints<T> e(o, kPongTopic, kPingTopic);
  const auto bounds = make_bounds();
  int64_t answered = 0, rejected = 0;
  StageLog stages({"arrival", "wake", "take", "check", "reply_write"}, static_cast<std::size_t>(o.seconds * 2000) + 16);
  // `woke`: the wait's return (or the callback's start), steady clock and run clock.
  const auto answer = [&](Clock::time_point woke, int64_t woke_run_ns) {
    const int64_t arrived = e.reader.reader().last_arrival_ns();
    auto taken = woke;
    int64_t arrival = 0;
    const auto on_taken = [&](const teleop::dds::SampleMeta& meta) {
      taken = Clock::now();
      arrival = arrived - meta.source_timestamp_ns;
    };
    take_samples(e, o, bounds, rejected, on_taken, [&](const T& s) {
      const auto checked = Clock::now();
      e.writer.write(s);
      const auto written = Clock::now();
      ++answered;
      stages.add({arrival, woke_run_ns - arrived, (taken - woke).count(), (checked - taken).count(), (written - checked).count()});
      woke = written;  // the next sample of the batch was taken before this one's write
    });
  };
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  if (o.listener) {
    // Answered on Cyclone's receive thread; this one only waits for the end.
    e.reader.on_data_available([&] { answer(Clock::now(), teleop::run_clock_now_ns()); });
    while (!g_stop.load(std::memory_order_relaxed) && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    e.reader.clear_data_available();
  }
  while (!o.listener && !g_stop.load(std::memory_order_relaxed) && Clock::now() < end) {
    if (e.reader.wait_for_data(std::chrono::milliseconds(100))) answer(Clock::now(), teleop::run_clock_now_ns());
  }
  std::printf("pong: answered %lld, rejected %lld; per hop: %s\n", static_cast<long long>(answered),
              static_cast<long long>(rejected), stages.text().c_str());
  std::printf("HOP_PONG {\"answered\": %lld, \"rejected\": %lld, \"stages\": %s}\n", static_cast<long long>(answered),
              static_cast<long long>(rejected), stages.json().c_str());
  return rejected == 0 ? 0 : 1;
}

struct RoundTrip {
  int64_t sent_ns;  // since the start of the run, steady clock
  int64_t rtt_ns;
};

template <class T>
int run_ping(const Options& o) {
  Endpoints<T> e(o, kPingTopic, kPongTopic);
  teleop::dds::MatchWaiter waiter;
  waiter.add(e.writer).add(e.reader.reader());
  if (!waiter.wait(std::chrono::seconds(20))) {
    std::fprintf(stderr, "hop_benchmark ping: no pong within 20 s: %s\n", waiter.describe_unmatched().c_str());
    return 1;
  }
  const auto bounds = make_bounds();
  T sample = make_sample<T>();
  const std::size_t size = teleop::dds::serialized_size(e.participant, sample);
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
  const auto expected = static_cast<std::size_t>(o.seconds * o.rate_hz) + 16;
  std::vector<RoundTrip> trips;
  trips.reserve(expected);
  int64_t rejected = 0, sent = 0;
  const auto warmup_ns = static_cast<int64_t>(o.warmup_s * 1e9);
  StageLog writes({"write"}, expected);  // how long each ping's write took (part of its round trip)
  StageLog stages({"reply_arrival", "wake", "take_check"}, expected);

  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  auto next = start;
  // `woke`: the wait's return (or the callback's start), steady clock and run clock.
  const auto take_replies = [&](Clock::time_point woke, int64_t woke_run_ns) {
    const int64_t arrived = e.reader.reader().last_arrival_ns();
    int64_t reply_written = 0;  // the reply's source time stamp: pong's write, run clock
    const auto on_taken = [&](const teleop::dds::SampleMeta& meta) { reply_written = meta.source_timestamp_ns; };
    take_samples(e, o, bounds, rejected, on_taken, [&](const T& s) {
      const auto now = Clock::now();
      const int64_t since_start = (now - start).count();
      if (trips.size() < trips.capacity()) trips.push_back(RoundTrip{s.source_time_ns, since_start - s.source_time_ns});
      if (s.source_time_ns >= warmup_ns) stages.add({arrived - reply_written, woke_run_ns - arrived, (now - woke).count()});
    });
  };
  const auto take_now = [&] { take_replies(Clock::now(), teleop::run_clock_now_ns()); };
  // The replies are taken on Cyclone's receive thread (--listener) or, between the writes, by this
  // thread waking from wait_for_data().
  if (o.listener) e.reader.on_data_available(take_now);
  while (next < end && !g_stop.load(std::memory_order_relaxed)) {
    // Paced as ddsperf paces its pings (ddsperf.c, maybe_send_new_ping): a write more than half a
    // period behind its slot takes the present as its slot, and the next write is due one period
    // after this slot, so no write follows the previous one closer than half a period. (Advancing
    // the slot first and checking the next one let every write >= 1 period late be followed at once
    // by another, whose round trip then queued behind the previous reply in this one thread.)
    if (const auto now = Clock::now(); next < now - period / 2) next = now;
    sample.sequence_number = static_cast<uint64_t>(sent);
    sample.source_time_ns = (Clock::now() - start).count();  // the echo carries its own send time
    e.writer.write(sample);
    if (sample.source_time_ns >= warmup_ns) writes.add({(Clock::now() - start).count() - sample.source_time_ns});
    ++sent;
    next += period;
    if (o.listener) {
      std::this_thread::sleep_until(next);
      continue;
    }
    // Take replies until the next write is due (the reply to this ping is usually among them).
    for (auto left = next - Clock::now(); left.count() > 0; left = next - Clock::now()) {
      if (e.reader.wait_for_data(left)) take_now();
    }
  }
  // Replies still in flight.
  const auto drain_end = Clock::now() + std::chrono::milliseconds(50);
  if (o.listener) {
    std::this_thread::sleep_until(drain_end);
    e.reader.clear_data_available();  // returns after a running call: trips is this thread's again
  }
  while (Clock::now() < drain_end)
    if (e.reader.wait_for_data(std::chrono::milliseconds(10))) take_now();

  // Per second of the run (by send time), in ddsperf's line format.
  const int64_t second = 1'000'000'000;
  const auto seconds = static_cast<std::size_t>(std::ceil(o.seconds));
  std::vector<std::vector<int64_t>> windows(seconds + 1);
  std::vector<int64_t> measured;
  for (const auto& t : trips) {
    windows[std::min<std::size_t>(seconds, static_cast<std::size_t>(t.sent_ns / second))].push_back(t.rtt_ns);
    if (t.sent_ns >= warmup_ns) measured.push_back(t.rtt_ns);
  }
  std::string windows_json;
  for (std::size_t i = 0; i < windows.size(); ++i) {
    auto& w = windows[i];
    if (w.empty()) continue;
    std::sort(w.begin(), w.end());
    double mean = 0;
    for (const int64_t v : w) mean += us(v) / static_cast<double>(w.size());
    std::printf("%zu.000 hop size %zu mean %.3fus min %.3fus 50%% %.3fus 90%% %.3fus 99%% %.3fus max %.3fus cnt %zu\n",
                i + 1, size, mean, us(w.front()), us(percentile(w, 0.5)), us(percentile(w, 0.9)),
                us(percentile(w, 0.99)), us(w.back()), w.size());
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s[%zu, %.3f, %.3f, %.3f, %.3f, %.3f, %zu]", windows_json.empty() ? "" : ", ",
                  i + 1, us(w.front()), us(percentile(w, 0.5)), us(percentile(w, 0.9)), us(percentile(w, 0.99)),
                  us(w.back()), w.size());
    windows_json += buf;
  }
  std::sort(measured.begin(), measured.end());
  const double median = us(percentile(measured, 0.5)), p99 = us(percentile(measured, 0.99)),
               p999 = us(percentile(measured, 0.999)), max = measured.empty() ? 0 : us(measured.back());
  std::printf("ping: sent %lld, round trips %zu after %.1f s warm-up, rejected %lld; RTT median %.1f us, p99 %.1f us, "
              "p99.9 %.1f us, max %.1f us (profile %s%s, %zu-byte %s, %.0f Hz)\n",
              static_cast<long long>(sent), measured.size(), o.warmup_s, static_cast<long long>(rejected), median, p99,
              p999, max, o.profile.c_str(), o.no_deadline ? " without deadline" : "", size, o.type.c_str(), o.rate_hz);
  std::printf("ping: per round trip: own %s; %s\n", writes.text().c_str(), stages.text().c_str());
  const std::string stages_json = writes.json().substr(0, writes.json().size() - 1) + ", " + stages.json().substr(1);
  std::printf("HOP_RESULT {\"samples\": %zu, \"sent\": %lld, \"rejected\": %lld, \"median_us\": %.3f, \"p99_us\": %.3f, "
              "\"p999_us\": %.3f, \"max_us\": %.3f, \"size_bytes\": %zu, \"rate_hz\": %.1f, \"profile\": \"%s\", "
              "\"no_deadline\": %s, \"type\": \"%s\", \"plain\": %s, \"listener\": %s, \"windows\": [%s], \"stages\": %s}\n",
              measured.size(), static_cast<long long>(sent), static_cast<long long>(rejected), median, p99, p999, max,
              size, o.rate_hz, o.profile.c_str(), o.no_deadline ? "true" : "false", o.type.c_str(), o.plain ? "true" : "false", o.listener ? "true" : "false", windows_json.c_str(), stages_json.c_str());
  std::fflush(stdout);
  if (measured.empty()) {
    std::fprintf(stderr, "hop_benchmark ping: no round trip completed after the warm-up\n");
    return 1;
  }
  return rejected == 0 ? 0 : 1;
}

int run_size(const Options& o) {
  teleop::dds::Participant participant(o.domain, o.partition);
  std::printf("%zu\n", teleop::dds::serialized_size(participant, make_sample<teleop_msg_JointState>()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  try {
    teleop::dds::use_default_config_if_unset();
    const bool pong = options.role == "pong";
    if (options.role == "pong" || options.role == "ping") {
      if (options.type == "unkeyed")
        return pong ? run_pong<teleop_bench_UnkeyedJointState>(options) : run_ping<teleop_bench_UnkeyedJointState>(options);
      if (options.type == "int_keyed")
        return pong ? run_pong<teleop_bench_IntKeyedJointState>(options) : run_ping<teleop_bench_IntKeyedJointState>(options);
      return pong ? run_pong<teleop_msg_JointState>(options) : run_ping<teleop_msg_JointState>(options);
    }
    return run_size(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hop_benchmark %s: %s\n", options.role.c_str(), e.what());
    return 1;
  }
}
