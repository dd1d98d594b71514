#pragma once
/// The lifecycle every service shares, so each main() is a few lines:
///
///   configure  parse the command line, load and validate the scenario, create the DDS entities and
///              the service's core (exit 2 on a configuration error, naming file, field and value)
///   ready      wait until every reader has matched a writer, print "READY <name>"
///   run        wait for the launcher's RunControl START (or start at once with --autostart), run the
///              loop on absolute deadlines until the duration ends, RUN_STOP, SIGINT or SIGTERM
///   finish     flush the CSV log, write <name>.loop.json, print "DONE <name>", exit 0
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "config/scenario.hpp"
#include "dds/participant.hpp"
#include "dds/wait.hpp"
#include "runtime/periodic_loop.hpp"

namespace teleop::runtime {

/// What a service's node is built from.
struct ServiceContext {
  const config::Scenario& scenario;
  const config::ServiceConfig& service;
  dds::Participant& participant;
  std::filesystem::path log_dir;  ///< where <name>.csv goes
  std::string run_id;
};

/// The DDS-facing part of a service: owns its readers, writers, core and CSV log.
class ServiceNode {
 public:
  virtual ~ServiceNode() = default;
  /// Adds every endpoint that must be matched before the run starts (readers need their writers).
  virtual void require_matches(dds::MatchWaiter& waiter) = 0;
  /// One loop tick: take inputs, step the core, publish, record a CSV row. Must not throw for bad
  /// input samples (they are rejected and counted) and must not allocate.
  virtual void tick(const Tick& tick) = 0;
  /// Closes the log and returns the service's counters for <name>.loop.json
  /// ("received", "rejected", and anything service-specific).
  virtual nlohmann::json finish() = 0;
};

using NodeFactory = std::function<std::unique_ptr<ServiceNode>(ServiceContext&)>;

/// Runs a service of `kind` as described in this file's header. Returns the process exit code.
int service_main(int argc, char** argv, config::ServiceKind kind, const std::string& description,
                 const NodeFactory& make_node);

/// Moves the calling thread to SCHED_FIFO at `priority` and locks the process's memory. Threads it
/// creates afterwards (the DDS layer's, the CSV writer) inherit the policy. Returns what failed, or nothing.
std::optional<std::string> use_realtime_scheduling(int priority);

/// Period of `rate_hz` [s].
inline double period_s(double rate_hz) { return 1.0 / rate_hz; }

}  // namespace teleop::runtime
