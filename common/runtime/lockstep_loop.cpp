#include "runtime/lockstep_loop.hpp"

#include <array>
#include <cmath>
#include <ctime>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "config/lockstep_graph.hpp"
#include "runtime/clock.hpp"
#include "runfolder/schema.hpp"
#include "runtime/messages.hpp"

namespace teleop::runtime {

namespace {
constexpr int64_t kMaxWaitSliceNs = 50'000'000;  // longest single wait before the stop flag is checked
constexpr std::size_t kMaxTopics = sizeof(teleop_msg_LockstepClock::topics) / sizeof(teleop_msg_TopicCount);
}  // namespace

LockstepLoop::LockstepLoop(dds::Participant& participant, const config::Scenario& scenario,
                           const config::ServiceConfig& self, LockstepInputs& inputs)
    : participant_(participant),
      scenario_(scenario),
      self_(self),
      inputs_(inputs),
      clock_topic_(participant, kLockstepClockTopic),
      clock_writer_(participant, clock_topic_, dds::qos_profile("lockstep_clock")),
      clock_reader_(participant, clock_topic_, dds::qos_profile("lockstep_clock")) {
  if (scenario.time.mode != config::TimeMode::lockstep)
    throw std::logic_error("LockstepLoop: the scenario's time mode is not lockstep");
  for (const auto& svc : scenario.services)
    if (svc.name != self.name) peers_.push_back({svc.name, config::period_ns(svc), config::phase_ns(svc)});
  for (const auto& in : config::lockstep_inputs(scenario))
    if (in.reader == self.name) links_.push_back({in.writer, in.topic, in.min_delay_ns});
  // Every link must have a registered reader: a tick must not run without the input it waits for.
  for (const auto& link : links_) {
    bool registered = false;
    for (const auto& e : inputs_.entries()) registered = registered || e.topic == link.topic;
    if (!registered)
      throw std::logic_error("lockstep: service '" + self.name + "' waits on topic '" + link.topic +
                             "' but registered no reader of it");
  }
  for (const auto& e : inputs_.entries()) waiter_.add(e.reader, e.topic);
  waiter_.add(clock_reader_.handle(), kLockstepClockTopic);
  set_bounded_string(clock_.service, self.name);
}

void LockstepLoop::require_matches(dds::MatchWaiter& waiter) const {
  const int services = static_cast<int>(scenario_.services.size());  // this one included: local peers match
  waiter.add(clock_reader_, services).add(clock_writer_, services);
  const auto inputs = config::lockstep_inputs(scenario_);
  for (const auto& [topic, writes] : participant_.writes()) {
    if (topic == kLockstepClockTopic) continue;
    std::set<std::string> readers;
    for (const auto& in : inputs)
      if (in.writer == self_.name && in.topic == topic) readers.insert(in.reader);
    if (readers.empty()) continue;
    for (const dds_entity_t w : writes.writers) waiter.add_writer(w, static_cast<int>(readers.size()), topic);
  }
}

void LockstepLoop::take_clocks() {
  clock_reader_.take_each([&](const teleop_msg_LockstepClock& c, const dds::SampleMeta&) {
    std::array<LockstepSchedule::TopicCount, kMaxTopics> counts{};
    const std::size_t n = std::min<std::size_t>(c.topic_count, kMaxTopics);
    for (std::size_t i = 0; i < n; ++i) counts[i] = {c.topics[i].topic, c.topics[i].written};
    schedule_->on_clock(c.service, c.tick_time_ns, c.finished, std::span(counts.data(), n));
  });
}

bool LockstepLoop::wait_ready(int64_t t_ns, const std::atomic<bool>& stop) {
  const int64_t begin = monotonic_ns();
  const auto stall_ns = static_cast<int64_t>(scenario_.time.stall_timeout_s * 1e9);
  bool waited = false;
  for (;;) {
    for (const auto& e : inputs_.entries()) e.drain();
    take_clocks();
    if (schedule_->ready(t_ns)) break;
    if (stop.load(std::memory_order_relaxed)) return false;
    const int64_t elapsed = monotonic_ns() - begin;
    if (elapsed > stall_ns) {
      std::ostringstream o;
      o << "lockstep: the tick at t = " << static_cast<double>(t_ns - start_ns_of_run_) * 1e-9 << " s waited " << scenario_.time.stall_timeout_s << " s (time.stall_timeout_s) for "
        << schedule_->waiting_for(t_ns);
      throw std::runtime_error(o.str());
    }
    waited = true;
    waiter_.wait(std::chrono::nanoseconds(std::min(kMaxWaitSliceNs, stall_ns - elapsed + 1)));
  }
  if (waited) {
    wait_ns_ += monotonic_ns() - begin;
    ++waits_;
  }
  return true;
}

void LockstepLoop::publish(int64_t t_ns, bool finished) {
  clock_.tick_time_ns = t_ns;
  clock_.finished = finished;
  std::size_t n = 0;
  for (const auto& [topic, writes] : participant_.writes()) {
    if (topic == kLockstepClockTopic || n == kMaxTopics) continue;
    set_bounded_string(clock_.topics[n].topic, topic);
    clock_.topics[n].written = writes.written.load(std::memory_order_relaxed);
    ++n;
  }
  clock_.topic_count = static_cast<uint8_t>(n);
  clock_writer_.write(clock_, t_ns);
}

void LockstepLoop::await_all_finished(const std::atomic<bool>& stop) {
  const int64_t deadline = monotonic_ns() + static_cast<int64_t>(scenario_.time.stall_timeout_s * 1e9);
  // Until every peer has finished and everything it wrote is here: the counters in loop.json
  // (samples offered, in flight) then do not depend on how far ahead a writer ran at the end.
  for (;;) {
    for (const auto& e : inputs_.entries()) e.drain();
    take_clocks();
    if ((schedule_->all_finished() && schedule_->all_received()) || stop.load(std::memory_order_relaxed)) return;
    if (monotonic_ns() > deadline)
      throw std::runtime_error("lockstep: finished, but after " + std::to_string(scenario_.time.stall_timeout_s) +
                               " s (time.stall_timeout_s) these services had not: " + schedule_->unfinished());
    waiter_.wait(std::chrono::nanoseconds(kMaxWaitSliceNs));
  }
}

int64_t LockstepLoop::run(int64_t start_wall_ns, double duration_s, const std::atomic<bool>& stop,
                          const std::function<void(const Tick&)>& body) {
  const int64_t period = config::period_ns(self_);
  const int64_t phase = config::phase_ns(self_);
  const auto offset = static_cast<int64_t>(std::llround(self_.clock_offset_s * 1e9));
  const auto last_index = static_cast<int64_t>(std::floor(duration_s * 1e9 / static_cast<double>(period)));
  start_ns_of_run_ = start_wall_ns;
  schedule_.emplace(start_wall_ns, peers_, links_, static_cast<int64_t>(std::llround(scenario_.time.max_lead_s * 1e9)));
  inputs_.bind(*schedule_);
  // Wall time of the start on this host's monotonic clock, for pacing and the speed figure.
  const int64_t start_mono = monotonic_ns() + (start_wall_ns - wall_time_ns());
  sleep_until_monotonic(start_mono);
  const int64_t begin = monotonic_ns();
  int64_t t = start_wall_ns + phase;
  for (int64_t k = 0; k <= last_index; ++k) {
    t = start_wall_ns + phase + k * period;
    if (stop.load(std::memory_order_relaxed) || !wait_ready(t, stop)) break;
    if (scenario_.time.paced) sleep_until_monotonic(start_mono + phase + k * period);
    const Tick tick{k, k == 0 ? 0 : 1, t, static_cast<double>(phase + k * period) * 1e-9, t + offset, true};
    body(tick);
    if (after_tick_) after_tick_(tick);
    publish(t, false);
    ++ticks_;
  }
  publish(t, true);
  simulated_ns_ = t - start_wall_ns;
  wall_ns_ = monotonic_ns() - begin;
  await_all_finished(stop);
  return ticks_;
}

nlohmann::json LockstepLoop::report() const {
  const double wall_s = static_cast<double>(wall_ns_) * 1e-9;
  namespace loop = runfolder::loop;
  return {{loop::time_mode, "lockstep"},
          {loop::paced, scenario_.time.paced},
          {loop::wall_time_s, wall_s},
          {loop::speed, wall_s > 0 ? static_cast<double>(simulated_ns_) * 1e-9 / wall_s : 0.0},
          {loop::lockstep_wait_s, static_cast<double>(wait_ns_) * 1e-9},
          {loop::lockstep_waits, waits_}};
}

}  // namespace teleop::runtime
