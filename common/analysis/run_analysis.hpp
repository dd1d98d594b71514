#pragma once
/// Analysis of one run folder: tracking error per robot, loop timing and sample counts per service,
/// injected versus measured delay per impaired link.
///
/// Input: the scenario as run and the folder the services wrote (`<service>.csv`,
/// `<service>.loop.json`); output: a Summary, serialised to summary.json by to_json().
/// File formats and the summary.json schema: docs/summary.md.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/tick_latency.hpp"

#include "analysis/csv_table.hpp"
#include "analysis/step_response.hpp"
#include "config/scenario.hpp"
#include "dds/link_impairment.hpp"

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

/// Error statistics of one tip series against its reference, after the settle time.
struct TrackingStats {
  double rms_mm = 0.0;      ///< root mean square of |tip - ref| [mm]
  double max_mm = 0.0;      ///< maximum of |tip - ref| [mm]
  double p99_mm = 0.0;      ///< 99th percentile of |tip - ref| [mm]: robust to a rare scheduling stall
  double mean_mm = 0.0;     ///< mean of |tip - ref| [mm]
  std::size_t samples = 0;  ///< tip samples used (after settle, inside the reference's time range)
};

/// A stretch of run time with no row in a log: consecutive rows further apart than its gap limit.
struct LogGap {
  double from_s = 0.0;  ///< time of the row before the gap, since the run start [s]
  double to_s = 0.0;    ///< time of the row after it [s]
};

/// How much of the run one service's CSV covers (summary.json `services.<name>.log`).
struct LogExtent {
  std::size_t rows = 0;           ///< rows read (a cut last line not counted)
  std::optional<double> starts_at_s;  ///< first row's t_ns since the run start [s]; empty without rows
  std::optional<double> ends_at_s;    ///< last row's t_ns since the run start [s]; empty without rows
  double expected_end_s = 0.0;    ///< where a complete log ends: the run's duration [s]
  /// Rows further apart than this are a gap, and a log that ends more than this before
  /// expected_end_s is truncated: max(100 ms, 10 periods of the service's loop) [s].
  double gap_limit_s = 0.1;
  bool truncated = false;         ///< ends early (killed, crashed or stopped before the run's end)
  bool cut_last_line = false;     ///< the file ended inside a row (skipped by the reader)
  std::vector<LogGap> gaps;       ///< in time order
};

/// The extent of `table` (column t_ns [ns]) for a run that starts at start_time_ns [ns] and lasts
/// duration_s [s], written by a loop of period period_s [s]. A table without t_ns gives only rows.
LogExtent log_extent(const CsvTable& table, std::int64_t start_time_ns, double duration_s, double period_s);

/// The run time a figure was computed over, and whether its logs cover it.
struct DataWindow {
  double from_s = 0.0;         ///< start of the window since the run start [s] (e.g. settle_s)
  double to_s = 0.0;           ///< where the data of its logs ends [s] (the earliest end of them)
  double expected_to_s = 0.0;  ///< where it ends for a complete run: the run's duration [s]
  bool truncated = false;      ///< one of its logs ends early: the figure is not computed
  std::string truncated_by;    ///< the log (service) that ends first among the truncated ones
  std::vector<LogGap> gaps;    ///< gaps of its logs inside [from_s, to_s] (figures computed regardless)
};

/// Tracking result of one robot instance.
struct TrackingResult {
  std::string robot;
  double settle_s = 0.0;            ///< samples with t - start < settle_s are excluded [s]
  std::string tip_service;          ///< service whose CSV gave the tip series ("" if none)
  std::string reference_service;    ///< service whose CSV gave the reference ("" if none)
  std::string reference_source;     ///< "station.ref" (same rows) or "controller.ref" (interpolated)
  std::optional<TrackingStats> stats;  ///< empty when it could not be computed, see `error`
  /// Configured pure transport delay from the reference's time stamps to the tip [s]: for a plant,
  /// the constant `delay_s` of its controller's reference reader plus that of its own command
  /// reader (the logged reference is indexed by its source time stamp, so both delays lie between
  /// it and the tip); 0 for a station.
  double lag_shift_s = 0.0;
  /// Error against the reference shifted by the path's delay, |tip(t) - ref(t - lag_shift_s)|:
  /// what remains once the pure delay is taken out. Equal to `stats` when lag_shift_s is 0.
  std::optional<TrackingStats> lag_stats;
  /// The window of the figures; empty when a log could not be read. When it is truncated, stats
  /// and lag_stats are empty and `error` says which log ends where.
  std::optional<DataWindow> window;
  std::string error;                ///< why there are no stats (names the missing file/column)
};

/// Injected versus measured delay of one reader link that has a `latency:` block.
struct DelayEntry {
  std::string service;          ///< the reading service
  std::string topic;
  dds::LinkImpairment injected;  ///< the scenario's latency block
  /// `links.<topic>.measured_delay_ms` of the service's loop.json ({samples, mean, p50, p99, max}
  /// [ms]: release time minus DDS source time stamp); null if absent.
  nlohmann::json measured_ms;
  /// The delay estimator's estimate whose (responder, topic) is this link, plus "service" (the
  /// estimator's name); null if no delay_estimator loop.json in the run folder has one.
  nlohmann::json estimator;
};

/// Everything summary.json holds.
struct Summary {
  RunInfo run;
  std::filesystem::path scenario_file;
  nlohmann::json scenario;                          ///< the scenario file's text as JSON
  std::map<std::string, TrackingResult> tracking;   ///< by robot
  std::map<std::string, nlohmann::json> loops;      ///< by service: the loop json minus received/rejected
  std::map<std::string, nlohmann::json> samples;    ///< by service: {received, rejected, csv_rows}
  std::map<std::string, LogExtent> logs;            ///< by service whose CSV could be read
  std::map<std::string, DelayEntry> delay;          ///< by "<service>:<topic>"
  /// By topic: the writers its readers rejected, foreign or out of sequence (foreign_writers.hpp).
  std::map<std::string, nlohmann::json> rejected_writers;
  /// By plant service: station sample -> command applied, with the phases' budget (tick_latency.hpp).
  std::map<std::string, TickLatency> latency;
  /// By robot: the response to a joint-space step of its station (analysis/step_response.hpp).
  std::map<std::string, StepResponse> step_response;
  std::vector<std::string> errors;                  ///< files that were missing or unusable
  /// Whether the host spoiled a real-time run (host_load()); null for lockstep runs.
  nlohmann::json host_load;
};

/// Real-time loops that the host's load spoiled: a loop that skipped more than 1 % of its deadlines,
/// or whose wake-up latency p99 exceeded a tenth of its period, makes the run's figures not
/// representative. Returns {"too_loaded", "limits", "loops": {service: {"skipped_deadlines_pct",
/// "wake_latency_p99_us", "period_us", "too_loaded"}}}; null if no loop ran in real time.
nlohmann::json host_load(const std::map<std::string, nlohmann::json>& loops);

/// Tracking error of `tip` (t_ns [ns], positions [m]) against `ref` (positions [m]) at the same
/// indices. Samples with t_ns - start_time_ns < settle_s are skipped, as are non-finite ones.
/// Returns stats with samples == 0 if nothing remained.
TrackingStats tracking_error_same_rows(const std::vector<std::int64_t>& t_ns,
                                       const std::vector<Vector3>& tip, const std::vector<Vector3>& ref,
                                       std::int64_t start_time_ns, double settle_s);

/// A reference trajectory sampled at source time stamps, strictly increasing after construction.
struct ReferenceSeries {
  std::vector<std::int64_t> t_ns;
  std::vector<Vector3> p;  ///< [m]
};

/// Builds the reference a controller used from its CSV: rows (ref_seq, ref_t_ns, ref_x/y/z),
/// de-duplicated by ref_seq (by ref_t_ns if there is no ref_seq column), rows with ref_t_ns <= 0 or
/// non-finite values dropped, sorted by ref_t_ns, equal stamps collapsed.
ReferenceSeries reference_from_controller(const CsvTable& controller);

/// Linear interpolation of `ref` at `t_ns`; empty if outside [first, last] stamp.
std::optional<Vector3> interpolate(const ReferenceSeries& ref, std::int64_t t_ns);

/// Tracking error of a tip series against an interpolated reference, |tip(t) - ref(t - ref_shift_ns)|:
/// samples whose t - ref_shift_ns is outside the reference's time range and those with
/// t - start < settle_s are skipped.
TrackingStats tracking_error_interpolated(const std::vector<std::int64_t>& t_ns,
                                          const std::vector<Vector3>& tip, const ReferenceSeries& ref,
                                          std::int64_t start_time_ns, double settle_s,
                                          std::int64_t ref_shift_ns = 0);

/// Analyses `run_dir` for `scenario`. Missing or malformed service files do not throw: they are
/// listed in Summary::errors and explained in the affected tracking entries. Delay estimates are
/// taken from any `*.loop.json` in `run_dir` whose "kind" is "delay_estimator".
/// Throws AnalysisError if `run_dir` is not a folder.
Summary analyse_run(const config::Scenario& scenario, const std::filesystem::path& run_dir,
                    std::int64_t start_time_ns);

/// summary.json contents (schema: docs/summary.md).
nlohmann::json to_json(const Summary& summary);

nlohmann::json to_json(const DataWindow& window);

/// A few human-readable lines: tracking per robot [mm] (and its lag error when the path is
/// delayed; "truncated: <service> log ends at .. s" instead when a log ends early),
/// injected/measured/estimated delay per impaired link, loop rate/jitter/overruns per service,
/// rejected samples, and the logs that end early, have gaps or a cut last line.
std::string format_summary(const Summary& summary);

}  // namespace teleop::analysis
