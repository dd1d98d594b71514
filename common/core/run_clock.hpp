#pragma once
/// The run clock: the one clock of every time stamp that crosses a process or host boundary (DDS
/// source time stamps, message stamps, the run's start time, CSV t_ns). It is CLOCK_REALTIME plus
/// this process's shift, which is 0 on one host. A service of a run over several hosts gets
///   shift = its host's artificial clock error (hosts.<h>.clock_offset_s, tests only)
///         - its host's clock offset to the launcher's host, measured by the agent before the run,
/// so every service of the run keeps the launcher's time (docs/hosts.md#clocks).
#include <atomic>
#include <cstdint>
#include <ctime>

namespace teleop {

namespace detail {
inline std::atomic<int64_t> run_clock_shift_ns{0};
}  // namespace detail

/// Sets the shift [ns] of this process's run clock from CLOCK_REALTIME. Call once, before the
/// first DDS entity or loop is made.
inline void set_run_clock_shift_ns(int64_t shift_ns) noexcept {
  detail::run_clock_shift_ns.store(shift_ns, std::memory_order_relaxed);
}

/// The shift [ns] of this process's run clock from CLOCK_REALTIME.
inline int64_t run_clock_shift_ns() noexcept { return detail::run_clock_shift_ns.load(std::memory_order_relaxed); }

/// The run clock now [ns since the Unix epoch].
inline int64_t run_clock_now_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec + run_clock_shift_ns();
}

}  // namespace teleop
