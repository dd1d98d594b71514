#include "runtime/lockstep_schedule.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace teleop::runtime {

namespace {
/// floor(a / b) for b > 0.
int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
double seconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }
}  // namespace

LockstepSchedule::LockstepSchedule(int64_t start_ns, std::vector<Peer> peers, std::vector<Input> inputs,
                                   int64_t max_lead_ns)
    : start_ns_(start_ns), max_lead_ns_(max_lead_ns) {
  for (auto& p : peers) {
    if (p.period_ns <= 0 || p.phase_ns < 0 || p.phase_ns >= p.period_ns)
      throw std::invalid_argument("LockstepSchedule: peer '" + p.name + "' has an invalid period or phase");
    const int64_t before_first = start_ns + p.phase_ns - p.period_ns;
    peers_.push_back({std::move(p), before_first});
  }
  for (auto& in : inputs) {
    const auto it = std::find_if(peers_.begin(), peers_.end(), [&](const PeerState& p) { return p.spec.name == in.writer; });
    if (it == peers_.end())
      throw std::invalid_argument("LockstepSchedule: input '" + in.topic + "' names no peer (got '" + in.writer + "')");
    inputs_.push_back({std::move(in), static_cast<std::size_t>(it - peers_.begin())});
  }
}

void LockstepSchedule::on_clock(std::string_view peer, int64_t tick_time_ns, bool finished,
                                std::span<const TopicCount> counts) {
  for (std::size_t i = 0; i < peers_.size(); ++i) {
    auto& p = peers_[i];
    if (p.spec.name != peer) continue;
    if (tick_time_ns < p.tick_time_ns && !finished) return;  // an older report (none should come)
    p.tick_time_ns = std::max(p.tick_time_ns, tick_time_ns);
    p.finished = p.finished || finished;
    for (auto& in : inputs_) {
      if (in.peer != i) continue;
      for (const auto& c : counts)
        if (c.topic == in.spec.topic) in.expected = std::max(in.expected, c.written);
    }
    return;
  }
}

void LockstepSchedule::on_arrival(std::string_view topic, std::string_view writer) {
  for (auto& in : inputs_)
    if (in.spec.topic == topic && (writer.empty() || in.spec.writer == writer)) {
      ++in.received;
      return;
    }
}

bool LockstepSchedule::input_ready(const InputState& in, int64_t t_ns) const {
  const PeerState& w = peers_[in.peer];
  if (!w.finished) {
    // The writer's last tick at or before t - L must have been reported.
    const int64_t need = t_ns - in.spec.min_delay_ns;
    const int64_t first = start_ns_ + w.spec.phase_ns;
    if (need >= first) {
      const int64_t last_needed = first + floor_div(need - first, w.spec.period_ns) * w.spec.period_ns;
      if (w.tick_time_ns < last_needed) return false;
    }
  }
  return in.received >= in.expected;
}

bool LockstepSchedule::peer_within_lead(const PeerState& p, int64_t t_ns) const {
  // The peer has covered simulated time up to just before its next tick.
  return p.finished || p.tick_time_ns + p.spec.period_ns > t_ns - max_lead_ns_;
}

bool LockstepSchedule::ready(int64_t t_ns) const {
  for (const auto& in : inputs_)
    if (!input_ready(in, t_ns)) return false;
  for (const auto& p : peers_)
    if (!peer_within_lead(p, t_ns)) return false;
  return true;
}

std::string LockstepSchedule::waiting_for(int64_t t_ns) const {
  std::ostringstream o;
  auto last_tick = [&](const PeerState& p) {
    std::ostringstream s;
    if (p.tick_time_ns < start_ns_ + p.spec.phase_ns) s << "no tick reported yet";
    else s << "last tick at " << seconds(p.tick_time_ns - start_ns_) << " s";
    return s.str();
  };
  for (const auto& in : inputs_) {
    if (input_ready(in, t_ns)) continue;
    const auto& p = peers_[in.peer];
    o << (o.tellp() > 0 ? "; " : "") << "service '" << p.spec.name << "' (" << last_tick(p) << "; topic '"
      << in.spec.topic << "': " << in.received << " of " << in.expected << " samples counted so far received)";
  }
  for (const auto& p : peers_) {
    if (peer_within_lead(p, t_ns)) continue;
    o << (o.tellp() > 0 ? "; " : "") << "service '" << p.spec.name << "' to catch up (" << last_tick(p) << ")";
  }
  return o.str();
}

bool LockstepSchedule::all_finished() const {
  return std::all_of(peers_.begin(), peers_.end(), [](const PeerState& p) { return p.finished; });
}

bool LockstepSchedule::all_received() const {
  return std::all_of(inputs_.begin(), inputs_.end(), [](const InputState& in) { return in.received >= in.expected; });
}

std::string LockstepSchedule::unfinished() const {
  std::string s;
  for (const auto& p : peers_)
    if (!p.finished) s += (s.empty() ? "'" : ", '") + p.spec.name + "'";
  return s;
}

}  // namespace teleop::runtime
