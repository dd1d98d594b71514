#include "runtime/periodic_loop.hpp"

#include <cmath>
#include <ctime>
#include <stdexcept>

#include "runtime/clock.hpp"

namespace teleop::runtime {

PeriodicLoop::PeriodicLoop(double rate_hz, double phase_s)
    : period_ns_(rate_hz > 0 ? static_cast<int64_t>(std::llround(1e9 / rate_hz)) : 0),
      phase_ns_(static_cast<int64_t>(std::llround(phase_s * 1e9))),
      stats_(period_ns_ > 0 ? period_ns_ : 1) {
  if (!(rate_hz > 0) || period_ns_ <= 0) throw std::invalid_argument("PeriodicLoop: rate_hz must be > 0");
  if (phase_ns_ < 0 || phase_ns_ >= period_ns_) throw std::invalid_argument("PeriodicLoop: phase_s must be in [0, period)");
}

int64_t PeriodicLoop::run(int64_t start_wall_ns, double duration_s, const std::atomic<bool>& stop,
                          const std::function<void(const Tick&)>& body) {
  // Map the shared wall-clock start onto this host's monotonic clock once.
  const int64_t start_mono = monotonic_ns() + (start_wall_ns - wall_time_ns()) + phase_ns_;
  const auto last_index = static_cast<int64_t>(std::floor(duration_s * 1e9 / static_cast<double>(period_ns_)));
  // A service started more than a period after the run began (restarted by the launcher) joins at
  // the next deadline instead of running the ones it missed.
  const int64_t late_ns = monotonic_ns() - start_mono;
  int64_t index = late_ns > period_ns_ ? (late_ns + period_ns_ - 1) / period_ns_ : 0;
  first_index_ = index;
  int64_t previous_index = -1;
  int64_t ran = 0;
  while (index <= last_index && !stop.load(std::memory_order_relaxed)) {
    const int64_t deadline = start_mono + index * period_ns_;
    sleep_until_monotonic(deadline);
    const int64_t wake = monotonic_ns();
    stats_.record_wake(wake, deadline);
    const int64_t wall = wall_time_ns();
    Tick tick{index, previous_index < 0 ? 0 : index - previous_index, wall,
              static_cast<double>(phase_ns_ + index * period_ns_) * 1e-9, wall + clock_offset_ns_};
    body(tick);
    ++ran;
    previous_index = index;
    // A tick that ends after the next deadline is an overrun. The next tick then runs at once,
    // unless whole periods have passed: those deadlines are skipped rather than run in a burst.
    const int64_t done = monotonic_ns();
    int64_t next = index + 1;
    const int64_t late_by = done - (start_mono + next * period_ns_);
    if (late_by > 0) {
      const int64_t skipped = late_by / period_ns_;
      stats_.record_overrun(skipped);
      next += skipped;
    }
    index = next;
  }
  return ran;
}

}  // namespace teleop::runtime
