#pragma once
#include <atomic>
#include <cstdint>
#include <functional>

#include "runtime/clock.hpp"
#include "runtime/loop_stats.hpp"

namespace teleop::runtime {

/// What a loop body gets each tick.
struct Tick {
  int64_t index;         ///< deadline index since the start: t = start + index * period
  int64_t steps;         ///< periods elapsed since the previous tick: 0 for the first tick, 1 normally,
                         ///< more after an overrun (a simulator integrates this many periods)
  /// The run clock at the tick [ns since the Unix epoch]: CLOCK_REALTIME when the tick woke in
  /// real time; in lockstep the tick's simulated time, start + phase + index * period (docs/time.md).
  /// DDS source time stamps and CSV rows use it.
  int64_t wall_time_ns;
  double time_s;         ///< phase + index * period: the tick's nominal time since the run start [s]
  /// The service's application clock at the wake [ns]: wall_time_ns + the service's artificial
  /// clock offset (ServiceConfig::clock_offset_s). Message time stamps use it; DDS source time
  /// stamps and CSV rows keep wall_time_ns.
  int64_t stamp_ns = 0;
  /// True in lockstep: wall_time_ns is simulated time.
  bool simulated = false;

  /// The time at which readers release delayed samples in this tick [ns]: the simulated time in
  /// lockstep, the current CLOCK_REALTIME in real time.
  [[nodiscard]] int64_t release_time_ns() const { return simulated ? wall_time_ns : runtime::wall_time_ns(); }
};

/// What drives a node's ticks: the host clock (PeriodicLoop) or simulated time (LockstepLoop).
class TickLoop {
 public:
  virtual ~TickLoop() = default;
  /// Runs the ticks of the window that starts at `start_wall_ns` and lasts `duration_s`, until it
  /// ends or `stop` is set. Returns the number of ticks run.
  virtual int64_t run(int64_t start_wall_ns, double duration_s, const std::atomic<bool>& stop,
                      const std::function<void(const Tick&)>& body) = 0;
};

/// Runs a body on absolute deadlines (clock_nanosleep TIMER_ABSTIME on CLOCK_MONOTONIC), so
/// timing errors do not accumulate. When a tick runs past one or more later deadlines those are
/// counted as overruns and skipped (no burst of catch-up ticks); the body sees them in Tick::steps,
/// so a simulator can integrate the missed time.
class PeriodicLoop final : public TickLoop {
 public:
  /// @param rate_hz  ticks per second, > 0
  /// @param phase_s  offset of every deadline from the run start [s], in [0, period)
  explicit PeriodicLoop(double rate_hz, double phase_s = 0.0);

  /// Runs from wall-clock time `start_wall_ns` until `duration_s` has elapsed or `stop` is set.
  /// Sleeps until the start first; a loop started after it (a restarted service) begins at the next
  /// deadline (first_index()). Returns the number of ticks run.
  int64_t run(int64_t start_wall_ns, double duration_s, const std::atomic<bool>& stop,
              const std::function<void(const Tick&)>& body) override;

  const LoopStats& stats() const { return stats_; }
  /// Index of the first tick of the last run(): 0, or later for a loop that joined a running run.
  int64_t first_index() const { return first_index_; }
  int64_t period_ns() const { return period_ns_; }
  /// Offset of Tick::stamp_ns from Tick::wall_time_ns [ns] (default 0).
  void set_clock_offset_ns(int64_t offset_ns) { clock_offset_ns_ = offset_ns; }

 private:
  int64_t period_ns_;
  int64_t phase_ns_;
  int64_t clock_offset_ns_ = 0;
  int64_t first_index_ = 0;
  LoopStats stats_;
};

}  // namespace teleop::runtime
