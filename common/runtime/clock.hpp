#pragma once
/// Time sources. Wall-clock (CLOCK_REALTIME) stamps what crosses process boundaries (source time
/// stamps, run start); the monotonic clock drives the loop deadlines so clock steps cannot stall a loop.
#include <cerrno>
#include <cstdint>
#include <ctime>

#include "core/run_clock.hpp"

namespace teleop::runtime {

/// Nanoseconds since the Unix epoch on the run clock (core/run_clock.hpp: CLOCK_REALTIME on one host).
inline int64_t wall_time_ns() { return run_clock_now_ns(); }

/// Nanoseconds of CLOCK_MONOTONIC.
inline int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// Sleeps until CLOCK_MONOTONIC reaches `t_ns` (absolute; a signal does not cut it short).
inline void sleep_until_monotonic(int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = t_ns / 1'000'000'000;
  ts.tv_nsec = t_ns % 1'000'000'000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace teleop::runtime
