#pragma once
/// Stops a run's services when the launcher falls silent, on its own thread (docs/hosts.md#failures).
/// The agent's loop checks the launcher's silence between its DDS sends, and on a host cut off from
/// the others a send blocks in the kernel for seconds: the socket's send buffer fills with datagrams
/// queued for the unreachable peers' address resolution (ARP), freed only when it fails (3 x 1 s).
/// Measured on namespace hosts, that made the services stop 3.1-3.5 s after a cut instead of 2 s.
/// This thread does not send, so it keeps the bound: SIGTERM to every service of the run once the
/// launcher has been silent for `timeout`; SIGKILL to a service as soon as it has written its last
/// file (after that, on a cut-off host, its DDS teardown blocks the same way), and `grace` after the
/// SIGTERM to any that is left.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace teleop::agent {

class LauncherWatchdog {
 public:
  using Clock = std::chrono::steady_clock;
  LauncherWatchdog(Clock::duration timeout, Clock::duration grace);
  ~LauncherWatchdog();
  LauncherWatchdog(const LauncherWatchdog&) = delete;
  LauncherWatchdog& operator=(const LauncherWatchdog&) = delete;

  /// A run begins: the launcher counts as heard now.
  void arm();
  /// A packet of the launcher arrived.
  void heard();
  /// A service of the run: signalled through a pidfd, so that a pid reused after its exit never is.
  /// `last_file`: what it writes last when it stops (its loop.json, written just before DONE).
  void watch(pid_t pid, std::filesystem::path last_file);
  /// Whether SIGTERM went out during this run: the run is over, whatever arrives later.
  [[nodiscard]] bool fired();
  /// The run ends: its services are forgotten. Returns the launcher's silence at which this watchdog
  /// sent SIGTERM, if it did.
  std::optional<Clock::duration> disarm();

 private:
  void loop();
  void signal_all(int sig);
  /// SIGKILL to the services whose last file is written since the SIGTERM.
  void kill_finished();

  const Clock::duration timeout_, grace_;
  std::mutex m_;
  std::condition_variable cv_;
  bool armed_ = false;
  bool quit_ = false;
  Clock::time_point last_heard_{};
  std::optional<Clock::time_point> fired_at_;  ///< when SIGTERM went out
  Clock::duration fired_silence_{};             ///< the launcher's silence then
  struct Service {
    int pidfd = -1;
    std::filesystem::path last_file;
    bool killed = false;
  };
  std::vector<Service> services_;
  std::filesystem::file_time_type fired_file_time_{};  ///< fired_at_ on the file system's clock
  std::thread thread_;  // last: starts once the rest is set up
};

}  // namespace teleop::agent
