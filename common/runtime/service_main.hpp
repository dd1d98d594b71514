#pragma once
/// The process every service shares, so each main() is a few lines. Its steps, each in its own
/// function with its own failure report:
///
///   load       parse the command line, load and validate the scenario (exit 2 on a configuration
///              error, naming file, field and value)
///   configure  create the participant, the node (its DDS entities and core; exit 2 on bad
///              configuration) and the probe responder; the node declares what must be matched
///   ready      wait until every reader has matched a writer (in lockstep also every writer its
///              readers and the lockstep clocks of every service), print "READY <name>" (exit 1 on timeout)
///   start      wait for the launcher's RunControl START (or start at once with --autostart)
///   run        activate the node, tick it until the duration ends, RUN_STOP, SIGINT/SIGTERM or a
///              DEACTIVATE tick, deactivate it (runtime/lifecycle.hpp). Ticks come from the host
///              clock (PeriodicLoop) or, in lockstep, from simulated time (LockstepLoop, docs/time.md)
///   finish     flush the CSV log, write <name>.loop.json, print "DONE <name>", exit 0; exit 1 if a
///              write to the CSV log failed (it names the file and the error; the node ended the run
///              at its next tick, status_after_logging())
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "config/scenario.hpp"
#include "dds/participant.hpp"
#include "dds/wait.hpp"
#include "runfolder/service_columns.hpp"
#include "runtime/csv_recorder.hpp"
#include "runtime/lifecycle.hpp"
#include "runtime/lockstep_loop.hpp"
#include "runtime/periodic_loop.hpp"

namespace teleop::runtime {

/// What a service's node is built from.
struct ServiceContext {
  const config::Scenario& scenario;
  const config::ServiceConfig& service;
  dds::Participant& participant;
  std::filesystem::path log_dir;  ///< where <name>.csv goes
  std::string run_id;
  /// Where the node registers every reader whose samples its tick needs (used in lockstep mode).
  LockstepInputs& lockstep_inputs;
  /// Started again during a running run (--rejoin): its CSV log is appended to.
  bool rejoin = false;
  /// How far the writer's and this service's run clocks may disagree [s] (--clock-uncertainty; 0 on
  /// one host and in lockstep): the age limits of received samples are widened by it.
  double clock_uncertainty_s = 0;

  /// The log open_log() opened (owned by the node): the process reports its write failure.
  const CsvRecorder* log = nullptr;

  /// The node's CSV log, <log_dir>/<service name>.csv (appended to when rejoining), with the columns
  /// the run-folder schema gives this service (runfolder/service_columns.hpp).
  std::unique_ptr<CsvRecorder> open_log() {
    auto recorder = std::make_unique<CsvRecorder>(
        log_dir / (service.name + ".csv"), recorder_columns(runfolder::service_columns(scenario, service)),
        CsvRecorder::rows_per_chunk_for_rate(service.rate_hz),
        rejoin ? CsvRecorder::Open::append : CsvRecorder::Open::truncate, service.log_writer_cpu_affinity,
        // Lockstep outruns the writer; waiting for it costs wall time, never simulated time.
        scenario.time.mode == config::TimeMode::lockstep ? CsvRecorder::WhenBehind::wait : CsvRecorder::WhenBehind::grow);
    log = recorder.get();
    return recorder;
  }
};

/// What a tick that has recorded its row returns: ok while `log` records, deactivate once a write
/// to it failed (disk full, I/O error), since a run must not go on unrecorded; service_main then
/// names the file and the error and exits 1. Allocation-free.
inline TickStatus status_after_logging(const CsvRecorder& log) {
  return log.failed() ? TickStatus::deactivate : TickStatus::ok;
}

using NodeFactory = std::function<std::unique_ptr<ServiceNode>(ServiceContext&)>;

/// Runs a service of `kind` as described in this file's header. Returns the process exit code.
int service_main(int argc, char** argv, config::ServiceKind kind, const std::string& description,
                 const NodeFactory& make_node);

/// Moves the calling thread to SCHED_FIFO at `priority`. Threads it creates afterwards (the DDS
/// layer's, the CSV writer) inherit the policy. Returns what failed, or nothing.
std::optional<std::string> use_realtime_scheduling(int priority);

/// Restricts the calling thread, and the threads it creates afterwards, to `cpus`. Returns what
/// failed (a CPU this host does not have, or sched_setaffinity's error), or nothing.
std::optional<std::string> pin_to_cpus(const std::vector<int>& cpus);

/// "CPU 3 does not exist on this host (CPUs 0-1)" for the first of `cpus` beyond the host's, or nothing.
std::optional<std::string> check_cpus_exist(const std::vector<int>& cpus);

/// Period of `rate_hz` [s].
inline double period_s(double rate_hz) { return 1.0 / rate_hz; }

}  // namespace teleop::runtime
