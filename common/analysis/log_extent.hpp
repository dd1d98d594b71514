#pragma once
/// How much of the run each service's log covers (summary.json `services.<name>.log`), and the run
/// time a figure is computed over (`tracking.<robot>.window`, `step_response.<robot>.window`).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/csv_table.hpp"

namespace teleop::analysis {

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

/// The window [from_s, expected_to_s] over the logs of `services` (those without an extent in
/// `logs` are left out): where their data ends, whether one ends early and which, their gaps in it.
DataWindow data_window(double from_s, double expected_to_s, const std::vector<std::string>& services,
                       const std::map<std::string, LogExtent>& logs);

/// "truncated: plant log ends at 3.003 s (run 10 s)": why a figure over the truncated `w` is not given.
std::string truncation_text(const DataWindow& w, const std::map<std::string, LogExtent>& logs);

nlohmann::json to_json(const DataWindow& window);
/// summary.json's `services.<name>.log`.
nlohmann::json to_json(const LogExtent& extent);

}  // namespace teleop::analysis
