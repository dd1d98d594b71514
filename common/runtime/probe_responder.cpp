#include "runtime/probe_responder.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>

#include "dds/impaired_reader.hpp"
#include "dds/qos_profiles.hpp"
#include "runtime/lockstep_loop.hpp"
#include "runtime/messages.hpp"

namespace teleop::runtime {

namespace {
/// Longest the thread sleeps without checking the stop flag and new probes [ns].
constexpr int64_t kMaxWaitNs = 5'000'000;
/// Probes in flight per link: 10 s at 100 Hz.
constexpr std::size_t kLineCapacity = 1024;
}  // namespace

bool ProbeResponder::needed(const config::Scenario& scenario, const config::ServiceConfig& self) {
  for (const auto& svc : scenario.services) {
    const auto* estimator = std::get_if<config::DelayEstimatorConfig>(&svc.role);
    if (!estimator) continue;
    for (const auto& link : estimator->links)
      if (link.responder == self.name) return true;
  }
  return false;
}

ProbeResponder::ProbeResponder(dds::Participant& participant, const config::Scenario& scenario,
                               const config::ServiceConfig& self)
    : self_(self.name),
      clock_offset_ns_(static_cast<int64_t>(self.clock_offset_s * 1e9)),
      probe_topic_(participant, kProbeTopic),
      reply_topic_(participant, kReplyTopic),
      probe_reader_(participant, probe_topic_, scenario.qos_profile("probe"), lockstep_hold(scenario)),
      reply_writer_(participant, reply_topic_, scenario.qos_profile("probe")) {
  for (const auto& svc : scenario.services) {
    const auto* estimator = std::get_if<config::DelayEstimatorConfig>(&svc.role);
    if (!estimator) continue;
    for (const auto& link : estimator->links) {
      if (link.responder != self.name || lines_.count(link.topic)) continue;
      dds::LinkImpairment imp = link.forward_latency.value_or(dds::LinkImpairment{});
      imp.seed += 1;  // an own random stream: the data link's draws stay as they are without probes
      lines_.emplace(link.topic, std::make_unique<dds::DelayLine<teleop_msg_DelayProbe>>(imp, kLineCapacity));
    }
  }
}

ProbeResponder::~ProbeResponder() { stop(); }

void ProbeResponder::require_matches(dds::MatchWaiter& waiter) const { waiter.add(probe_reader_.reader()); }

void ProbeResponder::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void ProbeResponder::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void ProbeResponder::reply(const teleop_msg_DelayProbe& probe, int64_t t2_ns, int64_t now_ns) {
  teleop_msg_DelayReply r{};
  set_bounded_string(r.estimator, probe.estimator);
  set_bounded_string(r.responder, self_);
  set_bounded_string(r.link, probe.link);
  r.clock_probe = probe.clock_probe;
  r.sequence_number = probe.sequence_number;
  r.t1_ns = probe.t1_ns;
  r.t2_ns = t2_ns;
  r.t3_ns = now_ns + clock_offset_ns_;
  reply_writer_.write(r, now_ns);
  ++(probe.clock_probe ? answered_clock_ : answered_);
}

void ProbeResponder::take(const teleop_msg_DelayProbe& probe, const dds::SampleMeta& meta, int64_t now_ns) {
  if (self_ != probe.responder) {
    ++ignored_;
    return;
  }
  if (probe.clock_probe) {
    // Received when it became available (real time: now; lockstep: its simulated arrival).
    reply(probe, meta.available_time_ns + clock_offset_ns_, now_ns);
    return;
  }
  auto it = lines_.find(probe.topic);
  if (it == lines_.end()) {
    ++unknown_topic_;
    return;
  }
  it->second->offer(probe, meta.source_timestamp_ns, now_ns);
}

void ProbeResponder::release_due(int64_t now_ns) {
  for (auto& [topic, line] : lines_)
    line->release_due(now_ns, [&](const teleop_msg_DelayProbe& probe, int64_t, int64_t release_ns) {
      // Received when the simulated network delivered it; the wait until this reply (the thread's
      // wake-up, or the next lockstep tick) is the responder's processing time (t3 - t2), which
      // the round trip excludes.
      reply(probe, release_ns + clock_offset_ns_, now_ns);
    });
}

void ProbeResponder::answer(int64_t now_ns) {
  probe_reader_.take_each(now_ns, [&](const teleop_msg_DelayProbe& probe, const dds::SampleMeta& meta) {
    take(probe, meta, now_ns);
  });
  release_due(now_ns);
}

void ProbeResponder::run() {
  while (!stop_.load()) {
    // Sleep until the next probe is due, new probes arrive, or kMaxWaitNs.
    int64_t wait_ns = kMaxWaitNs;
    const int64_t now = dds::realtime_now_ns();
    for (const auto& [topic, line] : lines_) {
      int64_t next = 0;
      if (line->next_release_ns(next)) wait_ns = std::min(wait_ns, std::max<int64_t>(0, next - now));
    }
    if (wait_ns > 0) probe_reader_.wait_for_data(std::chrono::nanoseconds(wait_ns));
    probe_reader_.take_each([&](const teleop_msg_DelayProbe& probe, const dds::SampleMeta& meta) {
      take(probe, meta, dds::realtime_now_ns());
    });
    release_due(dds::realtime_now_ns());
  }
}

nlohmann::json ProbeResponder::report() const {
  uint64_t dropped = 0, overflow = 0;
  for (const auto& [topic, line] : lines_) {
    dropped += line->counters().dropped;
    overflow += line->counters().overflow;
  }
  return {{"answered", answered_.load()}, {"answered_clock", answered_clock_.load()}, {"ignored", ignored_.load()},
          {"unknown_topic", unknown_topic_.load()}, {"dropped", dropped}, {"overflow", overflow}};
}

}  // namespace teleop::runtime
