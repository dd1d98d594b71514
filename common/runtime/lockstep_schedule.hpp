#pragma once
/// The DDS-free core of lockstep (docs/time.md): what one service knows of the others' progress and
/// of the samples it received, and whether its tick at simulated time t may run.
///
/// Tick t of this service may run when, for every input link (writer W, topic, lookahead L):
///   - W has reported (LockstepClock) its last tick at or before t - L, or has finished, and
///   - this service has received every sample W counted on the topic in that report;
/// and no other service is more than max_lead behind t (so samples in flight stay bounded).
/// Times are run-clock nanoseconds (start + phase + k * period).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace teleop::runtime {

class LockstepSchedule {
 public:
  /// Another service of the run and its tick grid.
  struct Peer {
    std::string name;
    int64_t period_ns;  ///< > 0
    int64_t phase_ns;   ///< in [0, period)
  };
  /// A link this service waits on.
  struct Input {
    std::string writer;    ///< a Peer's name
    std::string topic;
    int64_t min_delay_ns;  ///< the link's lookahead: its smallest injected delay
  };
  /// One entry of a clock report: samples written on `topic` so far.
  struct TopicCount {
    std::string_view topic;
    uint64_t written;
  };

  /// Throws std::invalid_argument if an input names no peer or a peer's grid is invalid.
  LockstepSchedule(int64_t start_ns, std::vector<Peer> peers, std::vector<Input> inputs, int64_t max_lead_ns);

  /// A peer's clock report: its last tick, whether it has finished, and its write counts. Reports of
  /// services that are no peer are ignored; an older report than one already held changes nothing.
  void on_clock(std::string_view peer, int64_t tick_time_ns, bool finished, std::span<const TopicCount> counts);
  /// One sample arrived on `topic` from `writer` (empty: the topic's only writer). Samples of
  /// writers this service does not wait on are ignored. Does not allocate.
  void on_arrival(std::string_view topic, std::string_view writer);

  /// Whether the tick at `t_ns` may run.
  [[nodiscard]] bool ready(int64_t t_ns) const;
  /// What the tick at `t_ns` waits for, e.g. "plant (last tick at 3.2 s; 'slave/measured_js': 3200
  /// of 3201 samples)"; empty if ready.
  [[nodiscard]] std::string waiting_for(int64_t t_ns) const;
  /// True once every peer has reported that it finished.
  [[nodiscard]] bool all_finished() const;
  /// True once every sample the peers' latest reports count has arrived.
  [[nodiscard]] bool all_received() const;
  /// Peers that have not finished yet, comma-separated.
  [[nodiscard]] std::string unfinished() const;

 private:
  struct PeerState {
    Peer spec;
    int64_t tick_time_ns;  // last tick reported (before any: one period before the first tick)
    bool finished = false;
  };
  struct InputState {
    Input spec;
    std::size_t peer;
    uint64_t received = 0;
    uint64_t expected = 0;  // the count in the peer's latest report
  };
  [[nodiscard]] bool input_ready(const InputState& in, int64_t t_ns) const;
  [[nodiscard]] bool peer_within_lead(const PeerState& p, int64_t t_ns) const;

  int64_t start_ns_;
  int64_t max_lead_ns_;
  std::vector<PeerState> peers_;
  std::vector<InputState> inputs_;
};

}  // namespace teleop::runtime
