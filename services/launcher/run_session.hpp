#pragma once
/// One run of a validated scenario as a session of named steps, each with its own failure report
/// (which step, which service, what happened):
///
///   prepare     run id, domain, run folder, the command line of every service, the placement of
///               the services on the scenario's hosts; nothing started yet
///   spawn       start every service process: this host's, and through the host agents those of the
///               other hosts (find the agents, measure their clocks, send the scenario, spawn)
///   await_ready wait until every service printed READY (or one exited, or the timeout passed)
///   start       publish RUN_START with the run's start time and duration
///   supervise   watch the services until all are DONE, one fails, the launcher is interrupted or
///               the run overstays its end by stop_grace_s; a failed service whose `restart:`
///               policy allows it is started again instead and rejoins the running run
///   stop        RUN_STOP (if the run started), a moment to write logs, then SIGTERM and SIGKILL
///   summarise   fetch the other hosts' run-folder files, analyse the run folder and write
///               summary.json (only if the run started)
///
/// DDS stays behind RunControlPublisher, processes behind Supervisor, so every step is testable with
/// fake services (tests/unit/launcher/test_child.cpp behind teleop_<kind> symlinks).
#include <array>
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/scenario.hpp"
#include "core/enum_names.hpp"
#include "launcher.hpp"
#include "fleet.hpp"
#include "process/realtime_priority.hpp"
#include "remote_hosts.hpp"
#include "traffic_recording.hpp"

namespace teleop::launcher {

/// The steps of a run session, in order.
enum class Step { prepare, spawn, await_ready, start, supervise, stop, summarise };
constexpr auto enum_names(Step) {
  return std::array{EnumName{Step::prepare, "prepare"},         EnumName{Step::spawn, "spawn"},
                    EnumName{Step::await_ready, "await_ready"}, EnumName{Step::start, "start"},
                    EnumName{Step::supervise, "supervise"},     EnumName{Step::stop, "stop"},
                    EnumName{Step::summarise, "summarise"}};
}

/// Why a step ended the run early.
struct StepFailure {
  Step step = Step::prepare;
  std::string service;     ///< the service concerned, "" if none (e.g. a DDS error)
  std::string what;        ///< one line: what happened
  int exit_code = kExitFailure;
  /// "<step>: service '<service>' <what>" or "<step>: <what>".
  [[nodiscard]] std::string describe() const;
};

class RunSession {
 public:
  RunSession(const config::Scenario& scenario, const LaunchOptions& options, PublisherFactory make_publisher,
             std::ostream& out, std::ostream& err, AgentTransportFactory make_transport = {});
  /// Never leaves a child process running.
  ~RunSession();
  RunSession(const RunSession&) = delete;
  RunSession& operator=(const RunSession&) = delete;

  /// Runs every step in order; returns an ExitCode.
  int run();

  // The steps (see the file header). Each returns what ended the run, or nothing; a failing step has
  // printed its report to `err`. Call them in order.
  std::optional<StepFailure> prepare();
  std::optional<StepFailure> spawn();
  std::optional<StepFailure> await_ready();
  std::optional<StepFailure> start();
  std::optional<StepFailure> supervise();
  /// `forward`: SIGTERM at once (the launcher itself was interrupted), else RUN_STOP and stop_wait_s first.
  void stop(bool forward);
  /// Writes summary.json with `failure` (from supervise) as the run's status; returns the exit code.
  int summarise(const std::optional<StepFailure>& failure);

  [[nodiscard]] const RunSetup& setup() const { return setup_; }
  [[nodiscard]] const Fleet& supervisor() const { return sup_; }
  [[nodiscard]] bool started() const { return started_; }
  [[nodiscard]] std::int64_t start_time_ns() const { return start_ns_; }

 private:
  using Clock = std::chrono::steady_clock;
  StepFailure fail(Step step, const std::string& service, const std::string& what, int code = kExitFailure) const;
  StepFailure service_failure(Step step, const ChildInfo& c, const char* when) const;
  void announce_ready(std::vector<bool>& announced) const;
  /// Connects to the remote hosts' agents, sends them the scenario and measures their clocks.
  std::optional<StepFailure> sync_remote();
  /// Has each remote host's agent start its services (after sync_remote).
  void spawn_remote();
  void fetch_remote();
  /// In lockstep with a progress line: each service's last tick (RunControlPublisher::lockstep_ticks).
  [[nodiscard]] std::vector<RunControlPublisher::ServiceTick> lockstep_ticks(bool lockstep) const;
  /// summary.json's run.services: per service its pid, readiness, exit, usage, host and restarts.
  [[nodiscard]] nlohmann::json services_report() const;
  /// summary.json's run.hosts: per remote host its clock measurement and what was fetched from it.
  [[nodiscard]] nlohmann::json hosts_report() const;
  /// Starts failed service `c` again if its restart policy allows it and the run has time left
  /// (t_start..t_end: the run's window); returns whether it did.
  bool restart(const ChildInfo& c, Clock::time_point t_start, Clock::time_point t_end);

  /// The services one remote host runs.
  struct RemotePlacement {
    std::string host;
    std::vector<RemoteService> services;
  };

  const config::Scenario& scenario_;
  const LaunchOptions& options_;
  PublisherFactory make_publisher_;
  AgentTransportFactory make_transport_;
  std::ostream& out_;
  std::ostream& err_;
  RunSetup setup_;
  std::vector<ProcessSpec> specs_;
  std::unique_ptr<RunControlPublisher> publisher_;
  std::string host_;                          ///< this host's name in a scenario with hosts, else ""
  std::vector<RemotePlacement> remote_placement_;
  std::unique_ptr<agent::Transport> transport_;
  std::unique_ptr<RemoteHosts> remote_;
  std::map<std::string, ClockSync> clock_sync_;
  int64_t clock_uncertainty_ns_ = 0;    ///< run_clock_uncertainty_ns of clock_sync_ (--clock-uncertainty)
  std::string remote_bundle_scenario_;  ///< the scenario's name in the files sent to the agents
  std::map<std::string, nlohmann::json> fetched_;  ///< per host: run.hosts.<h>'s fetched and missing (fetch_run.hpp)
  std::map<std::string, std::string> remote_spawn_json_;  ///< per host: its SPAWN (restarts reuse it)
  std::map<std::string, std::vector<nlohmann::json>> restarts_;  ///< per service: {at_s, exit, pid}
  /// This launcher above its FIFO services from the first start to the end of the run (realtime_priority.hpp).
  std::unique_ptr<process::ScopedRealtimePriority> priority_;
  Fleet sup_;
  /// With `record: true`: teleop_record beside the services, and what it reported when stopped.
  std::unique_ptr<TrafficRecording> recording_;
  nlohmann::json recording_report_;
  Clock::time_point t_launch_{};  ///< when prepare() began
  Clock::time_point t_spawn_{};
  bool started_ = false;
  std::int64_t start_ns_ = 0;
};

}  // namespace teleop::launcher
