#pragma once
/// The launcher core: runs one scenario end to end (validate, then the run session's steps: prepare,
/// spawn, await ready, start, supervise, stop, summarise; see run_session.hpp).
///
/// DDS stays behind RunControlPublisher (made by a factory once the domain and partition are
/// known), processes behind Supervisor, so the whole flow is testable with fake services.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "config/scenario.hpp"
#include "agent_packet.hpp"
#include "run_control.hpp"

namespace teleop::launcher {

/// Process exit codes of teleop_launch.
enum ExitCode : int {
  kExitOk = 0,             ///< run completed, summary written
  kExitFailure = 1,        ///< runtime failure: a service crashed, failed or did not get ready; DDS error
  kExitConfigError = 2,    ///< bad scenario or command line, or no disk space for the run; nothing was started
  /// The run completed and its summary was written, but its readers rejected samples of writers
  /// other than the expected ones (or out of sequence) on a control link: the figures are the
  /// expected writers', yet someone else wrote on the run's topics (docs/security.md).
  kExitForeignWriters = 3,
  kExitInterrupted = 130,  ///< SIGINT/SIGTERM to the launcher; services stopped
};

/// Command-line options of teleop_launch (and test knobs).
/// `seconds` [s] as a timeout in whole milliseconds (the options' durations are in seconds).
inline std::chrono::milliseconds ms(double seconds) {
  return std::chrono::milliseconds(static_cast<long long>(seconds * 1000.0));
}

struct LaunchOptions {
  std::filesystem::path scenario_file;
  std::filesystem::path runs_root = "runs";          ///< run folder = runs_root / run_id ...
  std::optional<std::filesystem::path> run_dir;      ///< ... unless given explicitly
  std::optional<int> domain;                         ///< overrides the scenario's domain_id
  bool check_only = false;                           ///< validate, print "scenario OK", exit
  std::optional<config::TimeMode> time_mode;         ///< --time: overrides the scenario's time.mode
  bool progress = true;                              ///< progress display while running
  double ready_timeout_s = 20.0;                     ///< [s] to wait for every READY
  std::filesystem::path bin_dir;                     ///< where teleop_<kind> live (default: next to us)
  double start_delay_s = 0.3;                        ///< start_time = now + this after the last READY [s]
  double stop_grace_s = 3.0;                         ///< wait this long after start + duration [s]
  double stop_wait_s = 1.0;                          ///< after RUN_STOP, before SIGTERM [s]
  double kill_grace_s = 2.0;                         ///< after SIGTERM, before SIGKILL [s]
  /// A scenario with hosts: which of them this machine is (default: the one whose address is one
  /// of this machine's, docs/hosts.md).
  std::optional<std::string> host;
  double agent_timeout_s = 2.0;                      ///< [s] of silence after which an agent is lost
  int clock_sync_rounds = 16;                        ///< clock probes per remote host
  bool clock_sync = true;                            ///< false: measure the offsets, do not correct them
  double fetch_timeout_s = 60.0;                     ///< [s] to fetch the remote hosts' run-folder files
  /// [s] the fetch step waits for a lost host to come back (its link restored) to fetch its files too.
  double lost_host_wait_s = 5.0;
  /// DDS Security: the credentials folder (deploy/security/make-credentials); unset: no security.
  std::optional<std::filesystem::path> security_dir;
  /// Refuse a run whose run folder's filesystem lacks the bytes it may write (runfolder/disk_budget.hpp);
  /// false: --no-disk-check.
  bool disk_check = true;
};

/// Where and as what one run happens (known before any process starts).
struct RunSetup {
  std::string run_id;           ///< "<scenario>-<UTC yyyymmddThhmmss>-<pid>", <= 63 characters
  std::filesystem::path run_dir;
  int domain = 0;               ///< DDS domain id
  std::string partition;        ///< DDS partition (= run_id)
};

/// Makes the RunControl publisher of a run (called before the services start, so they can match it).
using PublisherFactory = std::function<std::unique_ptr<RunControlPublisher>(const RunSetup&)>;
/// Makes the transport to the host agents (only for a run with services on other hosts).
using AgentTransportFactory = std::function<std::unique_ptr<agent::Transport>(const RunSetup&)>;

/// The run id for `scenario_name` now: name (sanitised, shortened) + UTC time + pid.
std::string make_run_id(const std::string& scenario_name, int pid);

/// Default domain when neither the command line nor the scenario fixes one: 1 + pid % 200.
int default_domain(int pid);

/// Loads and validates options.scenario_file, then run_scenario(). A ScenarioError is printed to
/// `err` and returns kExitConfigError before anything is started.
int launch(const LaunchOptions& options, const PublisherFactory& make_publisher, std::ostream& out,
           std::ostream& err, const AgentTransportFactory& make_transport = {});

/// Runs a validated scenario as a RunSession (run_session.hpp); returns an ExitCode. Never leaves a
/// child process running. SIGINT/SIGTERM (runtime/signals.hpp) interrupt it.
int run_scenario(const config::Scenario& scenario, const LaunchOptions& options,
                 const PublisherFactory& make_publisher, std::ostream& out, std::ostream& err,
                 const AgentTransportFactory& make_transport = {});

/// The host of `scenario` this machine is: `requested` if given (it must be one), else the one whose
/// address is one of this machine's IPv4 addresses. Throws config::ScenarioError saying why not.
std::string launcher_host(const config::Scenario& scenario, const std::optional<std::string>& requested);

}  // namespace teleop::launcher
