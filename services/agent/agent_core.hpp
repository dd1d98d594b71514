#pragma once
/// The host agent's core (docs/hosts.md), without DDS: it answers the launcher's commands for one
/// run at a time through a Transport and supervises the run's services on this host with a
/// process::Supervisor, so that it can be tested with an in-memory transport and fake services.
///
/// A run on an agent: BEGIN (the host's artificial clock error for tests) -> SYNC rounds (the
/// launcher measures this host's clock offset) -> FILE parts (the scenario and its files) -> SPAWN
/// (start the services: SPAWNED, then LINE for their READY and DONE, EXITED with a log tail) ->
/// STOP (SIGTERM, SIGKILL after the grace) -> FETCH (every file of the run folder back as FILE
/// parts, then FETCHED) -> END (stop what is left; delete the run folder if a FETCH of it completed
/// and the launcher says it has every file). If the launcher falls silent for launcher_timeout_s during
/// a run, the agent stops the run's services and forgets the run but keeps its folder: a later FETCH
/// and END for that run id (`teleop_launch --fetch`) send it and then delete it.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "agent_packet.hpp"
#include "launcher_watchdog.hpp"
#include "process/supervisor.hpp"

namespace teleop::agent {

struct AgentOptions {
  std::string host;                  ///< this agent's host: the name of a scenario host
  std::filesystem::path work_dir;    ///< run folders are <work_dir>/<run id>
  std::filesystem::path bin_dir;     ///< where teleop_<kind> are
  double heartbeat_s = 0.2;          ///< [s] between HELLOs
  double launcher_timeout_s = 2.0;   ///< [s] without a launcher HEARTBEAT before a run is stopped
  std::string build;                 ///< announced in HELLO (the message types' hash)
  bool keep_run_folders = false;     ///< END leaves the run folder even once fetched (for debugging)
  /// [days] a run folder no launcher fetched is deleted this long after its last change (checked at
  /// start and after each run); 0: kept until fetched.
  double unfetched_max_age_days = 0.0;
  /// DDS Security: credentials folder (docs/security.md); the services get base_uri + their fragment.
  std::optional<std::filesystem::path> security_dir;
  std::string base_uri;              ///< CYCLONEDDS_URI without the agent's own credentials
};

class AgentCore {
 public:
  AgentCore(AgentOptions options, Transport& transport, std::ostream& log);
  ~AgentCore();
  AgentCore(const AgentCore&) = delete;
  AgentCore& operator=(const AgentCore&) = delete;

  /// One step: handles the commands that arrive within `timeout_ms`, supervises the services,
  /// sends the due HELLO. Never throws for a bad command: it answers with an ERROR packet.
  void step(int timeout_ms);
  /// Stops every service of the current run (SIGTERM, then SIGKILL after `grace`); the agent's exit.
  void shutdown(std::chrono::milliseconds grace);

  /// The current run's id, "" if none (safe to call from another thread).
  [[nodiscard]] std::string run_id() const;

 private:
  using Clock = std::chrono::steady_clock;
  struct Run;
  void handle(const Packet& p, int64_t received_ns);
  void on_begin(const Packet& p);
  void on_spawn(const Packet& p);
  void on_fetch(const Packet& p);
  /// FETCH or END of a run this agent no longer holds: its folder kept after a lost launcher.
  void on_kept_run(const Packet& p);
  /// Sends every file of `dir` but the launcher's scenario/ as FILE parts of run `run_id`, then FETCHED.
  void send_folder(const std::string& run_id, const std::filesystem::path& dir);
  /// Ends the current run. `launcher_has_files`: END from a launcher that received every file of the
  /// FETCH this agent completed; only then is the folder deleted, else it is kept and the log says where.
  void end_run(const std::string& why, bool launcher_has_files = false);
  /// Deletes kept run folders older than unfetched_max_age_days (if set).
  void expire_kept_runs();
  [[nodiscard]] std::string tag() const { return "teleop_agent[" + opt_.host + "]"; }
  void supervise();
  void send(Packet p);
  void error(const Packet& cause, const std::string& what);
  void set_run_id(const std::string& id);

  AgentOptions opt_;
  Transport& transport_;
  std::ostream& log_;
  std::unique_ptr<Run> run_;
  /// Stops the run's services on time even while this agent's loop is blocked in a send.
  LauncherWatchdog watchdog_;
  /// Kept run folders (by run id) whose FETCH completed since: an END for them deletes them.
  std::vector<std::string> kept_fetched_;
  Clock::time_point next_hello_{};
  mutable std::mutex run_id_mutex_;
  std::string run_id_;  ///< run_'s id, for run_id() from other threads
};

}  // namespace teleop::agent
