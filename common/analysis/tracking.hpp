#pragma once
/// Tracking error of each robot's tip against its reference (summary.json `tracking.<robot>`).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/csv_table.hpp"
#include "analysis/log_extent.hpp"
#include "core/types.hpp"

namespace teleop::analysis {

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

}  // namespace teleop::analysis
