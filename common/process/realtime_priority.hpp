#pragma once
/// The supervisors' own scheduling: while services run under SCHED_FIFO, the launcher and the host
/// agents must outrank them, or a host whose cores the services fill starves the supervisors'
/// heartbeats and the run is given up (seen with 24 FIFO services on two cores: "agent lost: no
/// word from host 'h2' for 2.0 s"). Their own work is a few packets per 100 ms, so running it above
/// the services costs the loops nothing measurable. Children never inherit it: Supervisor::spawn
/// resets every child to SCHED_OTHER before exec, and a service then takes its own
/// realtime_priority.
#include <optional>
#include <string>

namespace teleop::process {

/// The SCHED_FIFO priority a supervisor takes while services with `highest_service_priority` run:
/// one above them (at most 99), or 0 (normal scheduling) when no service asks for one.
int supervisor_priority(int highest_service_priority);

/// While it lives, every thread of this process runs SCHED_FIFO at `priority` (1..99): the threads
/// that exist when it is made (the DDS layer's included, found in /proc/self/task) and, by
/// inheritance, those made later. Its destructor returns every thread to SCHED_OTHER. Priority 0
/// does nothing. Not granted (no CAP_SYS_NICE, or RLIMIT_RTPRIO too low) is not an error of the
/// run: problem() says why, and the supervisor carries on at normal priority.
class ScopedRealtimePriority {
 public:
  explicit ScopedRealtimePriority(int priority);
  ~ScopedRealtimePriority();
  ScopedRealtimePriority(const ScopedRealtimePriority&) = delete;
  ScopedRealtimePriority& operator=(const ScopedRealtimePriority&) = delete;

  /// What could not be set ("sched_setscheduler(thread 123, SCHED_FIFO, 51): Operation not
  /// permitted"), or nothing.
  [[nodiscard]] const std::optional<std::string>& problem() const { return problem_; }
  /// The priority every thread got [1..99], 0 if none (priority 0, or not granted).
  [[nodiscard]] int priority() const { return granted_ ? priority_ : 0; }

 private:
  int priority_;
  bool granted_ = false;
  std::optional<std::string> problem_;
};

}  // namespace teleop::process
