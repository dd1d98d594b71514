#pragma once
/// The launcher's side of the RunControl topic, behind an interface so the launcher core can be
/// tested without DDS (dds_run_control.hpp has the real one).
#include <cstdint>
#include <string>
#include <vector>

namespace teleop::launcher {

/// DDS topic name of the RunControl samples (type teleop::msg::RunControl, QoS "run_control":
/// reliable, keep last 1, transient local, so a service that matches late still gets START).
inline constexpr const char* kRunControlTopic = "run_control";

/// Publishes run commands to the services of one run (one instance = one run id).
class RunControlPublisher {
 public:
  virtual ~RunControlPublisher() = default;
  /// RUN_START: every loop starts at `start_time_ns` (CLOCK_REALTIME [ns]) and runs `duration_s` [s].
  virtual void start(const std::string& run_id, std::int64_t start_time_ns, double duration_s) = 0;
  /// RUN_STOP: the services stop early, write their logs and exit.
  virtual void stop(const std::string& run_id) = 0;

  /// In lockstep: each service's last tick as its LockstepClock samples announce it.
  struct ServiceTick {
    std::string service;
    std::int64_t tick_time_ns = 0;  ///< simulated time of its last tick (run clock) [ns]
    bool finished = false;
  };
  /// The ticks announced so far (empty in real time, or before the first); never blocks.
  virtual std::vector<ServiceTick> lockstep_ticks() { return {}; }
};

}  // namespace teleop::launcher
