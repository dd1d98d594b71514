#pragma once
/// The launcher's side of the host agents (docs/hosts.md), without DDS: it finds the agents of the
/// hosts a run places services on, measures each host's clock offset, sends the scenario, has the
/// services started, follows them (READY, DONE, exits with their log tails), stops them, fetches
/// their run-folder files and ends the run on every agent. A host whose agent falls silent for
/// agent_timeout_s is lost: its services are marked lost, which fails the run.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "agent_packet.hpp"
#include "process/supervisor.hpp"

namespace teleop::launcher {

/// One host's clock offset to the launcher's, from the SYNC round with the shortest round trip.
struct ClockSync {
  int64_t offset_ns = 0;  ///< host clock - launcher clock [ns]
  int64_t rtt_ns = 0;     ///< that round's round trip minus the agent's turnaround [ns]
  int rounds = 0;
};

/// How far the run clocks of any two hosts of a run may disagree after the launcher's measurement
/// [ns]: per host, its best probe's half round trip (the true offset lies within the measured one
/// +- rtt/2, NTP's bound), plus the measured offset itself when it is not corrected (`corrected`
/// false: --no-clock-sync); the launcher's host (not in `syncs`) has none; between two hosts, their
/// two amounts add, so the run's is the sum of the two largest (docs/hosts.md#clocks).
int64_t run_clock_uncertainty_ns(const std::map<std::string, ClockSync>& syncs, bool corrected);

/// What a host's agent said of itself (its HELLO).
struct AgentInfo {
  int pid = 0;
  std::string build;
  std::string bin_dir;
};

/// What the fetch step got of one host's run-folder files.
struct HostFiles {
  std::string result;      ///< "<files> files, <bytes> bytes", or what went wrong ("not fetched: ...")
  bool complete = false;   ///< every file its agent sent arrived whole and was written
  std::string agent_dir;   ///< the agent's run folder on that host (where missing files wait); "" if unknown
};

/// A service to start on a remote host.
struct RemoteService {
  std::string name;
  std::string kind;  ///< "station", "plant", ...
};

class RemoteHosts {
 public:
  using Clock = std::chrono::steady_clock;
  RemoteHosts(agent::Transport& transport, std::string run_id, double agent_timeout_s);

  /// Waits until every host in `hosts` has announced itself (HELLO); on timeout returns the hosts
  /// still missing.
  std::vector<std::string> connect(const std::vector<std::string>& hosts, std::chrono::milliseconds timeout);
  [[nodiscard]] const AgentInfo& agent(const std::string& host) const { return agents_.at(host); }

  /// BEGIN on `host`; `clock_offset_ns` is its artificial clock error (tests). Throws
  /// std::runtime_error naming the host if it refuses or does not answer in `timeout`.
  void begin(const std::string& host, int64_t clock_offset_ns, std::chrono::milliseconds timeout);
  /// `rounds` SYNC exchanges with `host`. Throws std::runtime_error naming the host if none is answered.
  ClockSync sync(const std::string& host, int rounds, std::chrono::milliseconds timeout);
  /// Sends file `path` to `host` as `name` (relative to its run folder).
  void send_file(const std::string& host, const std::filesystem::path& path, const std::string& name);
  /// SPAWN: `spawn_json` holds everything but the services; the services become children.
  void spawn(const std::string& host, std::string spawn_json, const std::vector<RemoteService>& services);
  /// SPAWN of `service` again after it failed (a restart): its current child is marked replaced and
  /// a new one follows it; its log on `host` is appended to.
  void restart(const std::string& host, std::string spawn_json, const RemoteService& service);

  /// Reads the agents' events for up to `timeout`, sends the due heartbeats, marks lost hosts.
  void poll(std::chrono::milliseconds timeout);
  [[nodiscard]] const std::vector<process::ChildInfo>& children() const { return children_; }
  /// A lost host's name and why, if any host is lost.
  [[nodiscard]] std::optional<std::string> lost_host() const;
  /// Agent errors reported so far (host: message), e.g. a service that could not be started.
  [[nodiscard]] const std::vector<std::string>& errors() const { return errors_; }

  /// STOP on every host with a living service: SIGTERM, SIGKILL after `grace`.
  void stop(std::chrono::milliseconds grace);
  /// Fetches the run-folder files of every host that began the run into `run_dir`; waits up to
  /// `timeout`. A lost host heard
  /// again within `lost_wait` (its link came back) is asked too. Returns what came back per host.
  std::map<std::string, HostFiles> fetch(const std::filesystem::path& run_dir, std::chrono::milliseconds timeout,
                                         std::chrono::milliseconds lost_wait = std::chrono::milliseconds(0));
  /// END on every host of the run that can hear it, telling each whether its files all arrived (only
  /// then does its agent delete its run folder).
  void end();
  /// `host`'s agent kept this run's folder from an earlier launcher (`teleop_launch --fetch`): fetch()
  /// asks it without a BEGIN.
  void adopt_kept_run(const std::string& host);
  /// Marks `host` lost (e.g. its agent never answered), so that nothing waits for it.
  void give_up(const std::string& host, const std::string& why);
  [[nodiscard]] std::vector<std::string> hosts() const;

 private:
  struct Host {
    Clock::time_point last_seen;
    std::optional<std::string> lost;
    Clock::time_point lost_at;
    bool begun = false;
    std::string agent_dir;           ///< its agent's run folder (BEGIN's answer)
    bool fetch_sent = false;
    bool fetched = false;            ///< FETCHED arrived
    std::size_t files_announced = 0;  ///< files FETCHED says it sent
    std::size_t files_received = 0;   ///< files written whole
    std::optional<std::string> file_problem;  ///< the first file that could not be taken
    std::string fetch_result;
    bool complete = false;           ///< every file arrived (END tells its agent)
  };
  void mark_lost(const std::string& name, Host& h, const std::string& why);
  HostFiles fetch_report(const std::string& name, const Host& h, std::chrono::milliseconds timeout) const;
  void handle(const agent::Packet& p);
  void send(agent::Packet p);
  /// Handles what arrives within `timeout_ms`; a malformed event is recorded in errors_.
  void receive(int timeout_ms);
  agent::Packet command(const std::string& host, agent::Kind kind) const;
  process::ChildInfo* child(const std::string& host, const std::string& service);

  agent::Transport& transport_;
  std::string run_id_;
  double agent_timeout_s_;
  std::map<std::string, AgentInfo> agents_;  // every agent heard, by host
  std::map<std::string, Host> hosts_;        // the hosts of this run
  std::vector<process::ChildInfo> children_;
  std::vector<std::string> errors_;
  std::vector<agent::Packet> sync_replies_;
  std::map<std::string, agent::FileAssembler> files_;  ///< per host, during fetch()
  Clock::time_point next_heartbeat_{};
};

}  // namespace teleop::launcher
