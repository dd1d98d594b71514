#pragma once
/// Every service process of a run, wherever it runs: the launcher's own children (a
/// process::Supervisor) and those the host agents run (RemoteHosts). The run session sees one list.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "process/supervisor.hpp"
#include "remote_hosts.hpp"

namespace teleop::launcher {

using process::ChildInfo;
using process::ExitStatus;
using process::ProcessSpec;
using process::SupervisorError;

class Fleet {
 public:
  Fleet() = default;
  Fleet(const Fleet&) = delete;
  Fleet& operator=(const Fleet&) = delete;

  /// Starts a service on this host (see process::Supervisor::spawn).
  const ChildInfo& spawn(const ProcessSpec& spec);
  /// Starts the local service `spec.name` again after it failed: its current entry is marked
  /// replaced, the new one (log appended to) follows it in children().
  const ChildInfo& restart_local(ProcessSpec spec);
  /// The services on other hosts (the run session owns the RemoteHosts; may stay unset).
  void set_remote(RemoteHosts* remote) { remote_ = remote; refresh(); }
  [[nodiscard]] RemoteHosts* remote() const { return remote_; }

  /// Local children's output and exits, and the agents' events, for up to `timeout`.
  void poll(std::chrono::milliseconds timeout);
  /// Every service: this host's first, then the remote ones, each in start order.
  [[nodiscard]] const std::vector<ChildInfo>& children() const { return all_; }
  [[nodiscard]] bool all_ready() const { return process::all_ready(all_); }
  [[nodiscard]] bool all_exited() const { return process::all_exited(all_); }
  [[nodiscard]] std::size_t alive_count() const { return process::alive_count(all_); }
  [[nodiscard]] std::vector<std::string> not_ready() const { return process::not_ready(all_); }
  /// Polls until every service has exited or `timeout` passes (see process::Supervisor).
  bool wait_all_exited(std::chrono::milliseconds timeout, const std::function<bool()>& keep_going = {});
  /// Stops everything: SIGTERM, `grace`, SIGKILL, here and on every host (agents do the same).
  void terminate_all(std::chrono::milliseconds grace);

 private:
  void refresh();
  process::Supervisor local_;
  RemoteHosts* remote_ = nullptr;
  std::vector<ChildInfo> all_;
};

}  // namespace teleop::launcher
