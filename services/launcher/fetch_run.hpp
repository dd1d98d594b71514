#pragma once
/// The run-folder files that did not come back from a host (its link was cut, its agent lost): what
/// summary.json and the printout say of them, and `teleop_launch --fetch RUN_FOLDER`, which fetches
/// them later from the agents that kept them (docs/hosts.md#files-that-did-not-come-back).
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "launcher.hpp"
#include "remote_hosts.hpp"

namespace teleop::launcher {

/// The command that fetches what `run_dir` misses.
std::string fetch_command(const std::filesystem::path& run_dir);

/// summary.json's `fetched` and, while files are missing, `missing` of run.hosts.<host>, set in
/// `entry`: `missing` = {services (those of `scenario` on `host`), files (their CSV, loop.json and log
/// not in `run_dir`), host, agent_folder, fetch_command}. `run_id` names the agent's folder when its
/// agent did not say where it is.
void set_host_files(nlohmann::json& entry, const config::Scenario& scenario, const std::string& host,
                    const HostFiles& files, const std::filesystem::path& run_dir, const std::string& run_id);

/// One line for the launcher's printout when `entry` (as set by set_host_files) lists missing files,
/// else "".
std::string describe_missing(const std::string& host, const nlohmann::json& entry);

/// teleop_launch --fetch RUN_FOLDER: reads the run's summary.json and scenario.yaml copy, finds the
/// agents of the hosts whose files are missing, fetches them into the run folder (each agent then
/// deletes its copy), analyses the run again and re-writes summary.json. Uses `options`' host,
/// security_dir (else the run's), ready_timeout_s (to find the agents), agent_timeout_s and
/// fetch_timeout_s. Returns kExitOk when nothing is missing any more, kExitFailure when something
/// still is, kExitConfigError for an unusable run folder (named).
int fetch_run(const std::filesystem::path& run_dir, const LaunchOptions& options,
              const AgentTransportFactory& make_transport, std::ostream& out, std::ostream& err);

}  // namespace teleop::launcher
