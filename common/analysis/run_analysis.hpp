#pragma once
/// Analysis of one run folder: the registered analysers (analysis/analyser.hpp) each compute their
/// group of figures — tracking error per robot, injected versus measured delay per impaired link,
/// tick latency, step response, loop timing, sample counts, foreign writers, host load — from the
/// typed scenario and the folder the services wrote (`<service>.csv`, `<service>.loop.json`).
/// Output: a Summary, serialised to summary.json by to_json() and printed by format_summary().
/// File formats and the summary.json schema: docs/summary.md.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/analyser.hpp"
#include "analysis/csv_table.hpp"
#include "analysis/delay.hpp"
#include "analysis/host_load.hpp"
#include "analysis/log_extent.hpp"
#include "analysis/step_response.hpp"
#include "analysis/tick_latency.hpp"
#include "analysis/tracking.hpp"
#include "config/scenario.hpp"

namespace teleop::analysis {

/// Identification of the run (filled by the launcher; copied to summary.json "run").
struct RunInfo {
  std::string run_id;
  int domain = 0;
  std::string partition;
  std::int64_t start_time_ns = 0;  ///< common loop start (CLOCK_REALTIME) [ns]
  double duration_s = 0.0;         ///< run length from start_time_ns [s]
  nlohmann::json extra = nlohmann::json::object();  ///< launcher additions (e.g. service exit status)
};

/// Everything summary.json holds: each built-in analyser's figures in its member, a lab's in `added`.
struct Summary {
  /// The analysers that fill, write and print it, in order: those of the registry analyse_run was
  /// given, which must outlive the Summary; by default every one of analyser_registry(), so that
  /// the summary of a run that could not be analysed still has every key.
  std::vector<const AnalyserEntry*> analysers = analyser_registry().entries();
  RunInfo run;                                      ///< analyser "run"
  std::filesystem::path scenario_file;              ///< analyser "run"
  nlohmann::json scenario;                          ///< analyser "run": config::Scenario::document
  std::map<std::string, TrackingResult> tracking;   ///< analyser "tracking": by robot
  std::map<std::string, DelayEntry> delay;          ///< analyser "delay": by "<service>:<topic>"
  /// Analyser "tick_latency": by plant service, station sample -> command applied (tick_latency.hpp).
  std::map<std::string, TickLatency> latency;
  std::map<std::string, LogExtent> logs;            ///< analyser "log_extents": by service whose CSV could be read
  /// Analyser "step_response": by robot, the response to a joint-space step of its station.
  std::map<std::string, StepResponse> step_response;
  std::map<std::string, nlohmann::json> loops;      ///< analyser "loops": by service, the loop json minus received/rejected
  std::map<std::string, nlohmann::json> samples;    ///< analyser "samples": by service, {received, rejected, csv_rows}
  /// Analyser "foreign_writers": by topic, the writers its readers rejected (foreign_writers.hpp).
  std::map<std::string, nlohmann::json> rejected_writers;
  std::optional<HostLoad> host_load;                ///< analyser "host_load": empty for lockstep runs
  std::vector<std::string> errors;                  ///< analyser "errors": files that were missing or unusable
  /// By analyser name: the figures of an analyser this struct has no member for (a lab's), which
  /// its write() and print() read back.
  std::map<std::string, nlohmann::json> added;
};

/// Reads every scenario service's `<service>.csv` and `<service>.loop.json` in `run_dir` once.
/// Missing or malformed files do not throw: they are appended to `errors` (CSV then loop.json, per
/// service in scenario order) and left out.
RunData read_run_folder(const config::Scenario& scenario, const std::filesystem::path& run_dir,
                        std::int64_t start_time_ns, std::vector<std::string>& errors);

/// Analyses `run_dir` for `scenario`: reads the folder (read_run_folder), then runs every analyser
/// of `analysers` in order. Missing or malformed service files do not throw: they are listed in
/// Summary::errors and explained in the affected figures. Delay estimates are taken from any
/// `*.loop.json` in `run_dir` whose "kind" is "delay_estimator".
/// Throws AnalysisError if `run_dir` is not a folder.
Summary analyse_run(const config::Scenario& scenario, const std::filesystem::path& run_dir,
                    std::int64_t start_time_ns,
                    const core::Registry<AnalyserEntry>& analysers = analyser_registry());

/// summary.json contents (schema: docs/summary.md): every analyser's keys. Throws std::logic_error
/// naming the analyser if one writes a top-level key it does not declare.
nlohmann::json to_json(const Summary& summary);

/// A few human-readable lines, each analyser's in turn: tracking per robot [mm] (and its lag error
/// when the path is delayed; "truncated: <service> log ends at .. s" instead when a log ends
/// early), injected/measured/estimated delay per impaired link, tick latency, the logs that end
/// early, have gaps or a cut last line, step responses, loop rate/jitter/overruns per service,
/// rejected samples, foreign writers, host load, and the unusable files.
std::string format_summary(const Summary& summary);

}  // namespace teleop::analysis
