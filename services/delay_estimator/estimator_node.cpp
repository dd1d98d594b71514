#include "delay_estimator/estimator_node.hpp"
#include "delay_estimator/estimator_setup.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <set>

#include "dds/impaired_reader.hpp"
#include "dds/qos_profiles.hpp"
#include "runfolder/schema.hpp"
#include "runtime/messages.hpp"
#include "runtime/probe_responder.hpp"

namespace teleop::delay_estimator {

namespace {
constexpr int64_t kMaxWaitNs = 5'000'000;     // reply thread: longest sleep between stop checks
constexpr std::size_t kReturnCapacity = 1024; // replies in flight on an impaired return path


void to_idl(const DelayStatistics& s, teleop_msg_DelayStatistics& out) {
  out.mean_s = s.mean_s;
  out.p50_s = s.p50_s;
  out.p99_s = s.p99_s;
  out.max_s = s.max_s;
  out.min_s = s.min_s;
  out.jitter_s = s.jitter_s;
  out.samples = static_cast<uint32_t>(s.samples);
}

nlohmann::json stats_ms(const DelayStatistics& s, bool with_jitter) {
  nlohmann::json j = {{"mean", s.mean_s * 1e3}, {"p50", s.p50_s * 1e3}, {"p99", s.p99_s * 1e3},
                      {"max", s.max_s * 1e3},   {"min", s.min_s * 1e3}, {"samples", s.samples}};
  if (with_jitter) j["jitter"] = s.jitter_s * 1e3;
  return j;
}

}  // namespace

EstimatorNode::EstimatorNode(runtime::ServiceContext& ctx)
    : cfg_(ctx.service),
      clock_offset_ns_(static_cast<int64_t>(cfg_.clock_offset_s * 1e9)),
      probe_topic_(ctx.participant, runtime::kProbeTopic),
      reply_topic_(ctx.participant, runtime::kReplyTopic),
      estimate_topic_(ctx.participant, runtime::kEstimateTopic),
      probe_writer_(ctx.participant, probe_topic_, ctx.scenario.qos_profile("probe")),
      reply_reader_(ctx.participant, reply_topic_, ctx.scenario.qos_profile("probe"), runtime::lockstep_hold(ctx.scenario)),
      estimate_writer_(ctx.participant, estimate_topic_, cfg_.publish_qos_profile),
      lockstep_(ctx.scenario.time.mode == config::TimeMode::lockstep) {
  const auto& settings = cfg_.delay_estimator();
  const EstimatorSettings core_settings = make_estimator_settings(settings);
  std::set<std::string> responders;
  links_.reserve(settings.links.size());
  for (const auto& l : settings.links) {
    Link link;
    link.cfg = &l;
    link.core = std::make_unique<LinkDelayEstimator>(core_settings);
    if (l.return_latency) {
      dds::LinkImpairment imp = *l.return_latency;
      imp.seed += 2;  // own random stream, distinct from the data link's and the forward probes'
      link.return_line = std::make_unique<dds::DelayLine<teleop_msg_DelayReply>>(imp, kReturnCapacity);
    }
    runtime::set_bounded_string(link.probe.estimator, cfg_.name);
    runtime::set_bounded_string(link.probe.responder, l.responder);
    runtime::set_bounded_string(link.probe.link, l.name);
    runtime::set_bounded_string(link.probe.topic, l.topic);
    runtime::set_bounded_string(link.estimate.link, l.name);
    runtime::set_bounded_string(link.estimate.estimator, cfg_.name);
    runtime::set_bounded_string(link.estimate.responder, l.responder);
    responders.insert(l.responder);
    links_.push_back(std::move(link));
  }
  responders_ = static_cast<int>(responders.size());
  log_ = ctx.open_log();
  ctx.lockstep_inputs.add(reply_reader_);
  // Real time: replies are taken on their own thread as they come. Lockstep: at each tick (take_replies).
  if (!lockstep_) receiver_ = std::thread([this] { receive(); });
}

EstimatorNode::~EstimatorNode() {
  stop_.store(true);
  if (receiver_.joinable()) receiver_.join();
}

void EstimatorNode::require_matches(dds::MatchWaiter& waiter) {
  // Every responder's probe reader and reply writer, so no probe of the run goes unanswered.
  waiter.add(probe_writer_, responders_).add(reply_reader_.reader(), responders_);
}

int64_t EstimatorNode::app_now_ns() const { return dds::realtime_now_ns() + clock_offset_ns_; }

EstimatorNode::Link* EstimatorNode::find(const char* link_name) {
  for (auto& l : links_)
    if (l.cfg->name == link_name) return &l;
  return nullptr;
}

void EstimatorNode::on_reply(const teleop_msg_DelayReply& reply, int64_t t4_ns) {
  Link* link = find(reply.link);
  if (link == nullptr) {
    ++unknown_link_replies_;
    return;
  }
  std::lock_guard lock(mutex_);
  link->core->on_reply(reply.sequence_number, reply.t1_ns, reply.t2_ns, reply.t3_ns, t4_ns);
}

void EstimatorNode::take_reply(const teleop_msg_DelayReply& reply, const dds::SampleMeta& meta, int64_t now_ns) {
  if (cfg_.name != reply.estimator) {
    ++foreign_replies_;
    return;
  }
  Link* link = find(reply.link);
  // Clock probes take the raw path; link replies take the return reader's latency if any.
  if (link != nullptr && link->return_line && !reply.clock_probe)
    link->return_line->offer(reply, meta.source_timestamp_ns, now_ns);
  else
    on_reply(reply, meta.available_time_ns + clock_offset_ns_);
}

void EstimatorNode::release_replies(int64_t now_ns) {
  for (auto& l : links_)
    if (l.return_line)
      l.return_line->release_due(now_ns, [&](const teleop_msg_DelayReply& r, int64_t, int64_t release_ns) {
        on_reply(r, release_ns + clock_offset_ns_);
      });
}

void EstimatorNode::receive() {
  while (!stop_.load()) {
    int64_t wait_ns = kMaxWaitNs;
    const int64_t now = dds::realtime_now_ns();
    for (const auto& l : links_) {
      int64_t next = 0;
      if (l.return_line && l.return_line->next_release_ns(next))
        wait_ns = std::min(wait_ns, std::max<int64_t>(0, next - now));
    }
    if (wait_ns > 0) reply_reader_.wait_for_data(std::chrono::nanoseconds(wait_ns));
    reply_reader_.take_each([&](const teleop_msg_DelayReply& reply, const dds::SampleMeta& meta) {
      take_reply(reply, meta, dds::realtime_now_ns());
    });
    release_replies(dds::realtime_now_ns());
  }
}

runtime::TickStatus EstimatorNode::tick(const runtime::Tick& tick) {
  if (lockstep_) {
    // The replies that reached this service by the tick's simulated time, received then.
    const int64_t now = tick.wall_time_ns;
    reply_reader_.take_each(now, [&](const teleop_msg_DelayReply& reply, const dds::SampleMeta& meta) {
      take_reply(reply, meta, now);
    });
    release_replies(now);
  }
  // Real time: the application clock now, and the DDS stamp now; lockstep: the tick's simulated time.
  auto app_now = [&] { return lockstep_ ? tick.stamp_ns : app_now_ns(); };
  auto dds_now = [&] { return lockstep_ ? tick.wall_time_ns : dds::realtime_now_ns(); };
  const bool clock_tick = tick.index % cfg_.delay_estimator().clock_probe_every == 0;
  log_->begin_row();
  log_->push_int(tick.wall_time_ns);
  log_->push_int(tick.index);
  for (auto& l : links_) {
    {
      std::lock_guard lock(mutex_);
      l.core->expire(app_now());
      l.probe.clock_probe = false;
      l.probe.t1_ns = app_now();
      l.probe.sequence_number = l.core->make_probe(ProbeKind::link, l.probe.t1_ns);
    }
    probe_writer_.write(l.probe, dds_now());
    if (clock_tick) {
      {
        std::lock_guard lock(mutex_);
        l.probe.clock_probe = true;
        l.probe.t1_ns = app_now();
        l.probe.sequence_number = l.core->make_probe(ProbeKind::clock, l.probe.t1_ns);
      }
      probe_writer_.write(l.probe, dds_now());
    }
    {
      std::lock_guard lock(mutex_);
      l.last = l.core->estimate(app_now());
    }
    const DelayEstimate& e = l.last;
    auto& m = l.estimate;
    ++m.sequence_number;
    m.source_time_ns = tick.stamp_ns;
    m.valid = e.valid;
    to_idl(e.rtt, m.rtt);
    to_idl(e.forward, m.forward);
    to_idl(e.backward, m.backward);
    m.offset_s = e.offset_s;
    m.offset_measured = e.offset_measured;
    m.one_way_bound_s = e.one_way_bound_s;
    m.sent = e.sent;
    m.received = e.received;
    m.lost = e.lost;
    m.rejected = e.rejected;
    estimate_writer_.try_write(m);  // a slow monitor must not stall the probes
    log_->push(e.rtt.p50_s * 1e3);
    log_->push(e.forward.p50_s * 1e3);
    log_->push(e.forward.p99_s * 1e3);
    log_->push(e.forward.max_s * 1e3);
    log_->push(e.one_way_bound_s * 1e3);
    log_->push(e.offset_s * 1e3);
    log_->push_int(static_cast<int64_t>(e.forward.samples));
  }
  log_->commit_row();
  return runtime::status_after_logging(*log_);
}

nlohmann::json EstimatorNode::finish() {
  stop_.store(true);
  if (receiver_.joinable()) receiver_.join();
  log_->close();
  nlohmann::json j;
  j["estimates"] = nlohmann::json::object();
  for (auto& l : links_) {
    const DelayEstimate& e = l.last;
    j["estimates"][l.cfg->name] = {
        {"link", l.cfg->name},          {"responder", l.cfg->responder},
        {"topic", l.cfg->topic},        {"valid", e.valid},
        {"samples", e.forward.samples}, {"rtt_ms", stats_ms(e.rtt, true)},
        {"forward_ms", stats_ms(e.forward, true)},   {"backward_ms", stats_ms(e.backward, true)},
        {"offset_ms", e.offset_s * 1e3},             {"offset_measured", e.offset_measured},
        {"one_way_bound_ms", e.one_way_bound_s * 1e3}, {"sent", e.sent},
        {"received", e.received},       {"lost", e.lost},
        {"rejected", e.rejected}};
  }
  j["foreign_replies"] = foreign_replies_.load();
  j["unknown_link_replies"] = unknown_link_replies_.load();
  return j;
}

}  // namespace teleop::delay_estimator
