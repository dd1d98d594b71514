#pragma once
/// Analysis of one run folder: tracking error per robot, loop timing and sample counts per service.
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

#include "analysis/csv_table.hpp"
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

/// Error statistics of one tip series against its reference, after the settle time.
struct TrackingStats {
  double rms_mm = 0.0;      ///< root mean square of |tip - ref| [mm]
  double max_mm = 0.0;      ///< maximum of |tip - ref| [mm]
  double p99_mm = 0.0;      ///< 99th percentile of |tip - ref| [mm]: robust to a rare scheduling stall
  double mean_mm = 0.0;     ///< mean of |tip - ref| [mm]
  std::size_t samples = 0;  ///< tip samples used (after settle, inside the reference's time range)
};

/// Tracking result of one robot instance.
struct TrackingResult {
  std::string robot;
  double settle_s = 0.0;            ///< samples with t - start < settle_s are excluded [s]
  std::string tip_service;          ///< service whose CSV gave the tip series ("" if none)
  std::string reference_service;    ///< service whose CSV gave the reference ("" if none)
  std::string reference_source;     ///< "station.ref" (same rows) or "controller.ref" (interpolated)
  std::optional<TrackingStats> stats;  ///< empty when it could not be computed, see `error`
  std::string error;                ///< why there are no stats (names the missing file/column)
};

/// Everything summary.json holds.
struct Summary {
  RunInfo run;
  std::filesystem::path scenario_file;
  nlohmann::json scenario;                          ///< the scenario file's text as JSON
  std::map<std::string, TrackingResult> tracking;   ///< by robot
  std::map<std::string, nlohmann::json> loops;      ///< by service: the loop json minus received/rejected
  std::map<std::string, nlohmann::json> samples;    ///< by service: {received, rejected, csv_rows}
  std::vector<std::string> errors;                  ///< files that were missing or unusable
};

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

/// Tracking error of a tip series against an interpolated reference: samples outside the
/// reference's time range and those before start + settle are skipped.
TrackingStats tracking_error_interpolated(const std::vector<std::int64_t>& t_ns,
                                          const std::vector<Vector3>& tip, const ReferenceSeries& ref,
                                          std::int64_t start_time_ns, double settle_s);

/// Analyses `run_dir` for `scenario`. Missing or malformed service files do not throw: they are
/// listed in Summary::errors and explained in the affected tracking entries.
/// Throws AnalysisError if `run_dir` is not a folder.
Summary analyse_run(const config::Scenario& scenario, const std::filesystem::path& run_dir,
                    std::int64_t start_time_ns);

/// summary.json contents (schema: docs/summary.md).
nlohmann::json to_json(const Summary& summary);

/// A few human-readable lines: tracking per robot [mm], loop rate/jitter/overruns per service,
/// rejected samples.
std::string format_summary(const Summary& summary);

}  // namespace teleop::analysis
