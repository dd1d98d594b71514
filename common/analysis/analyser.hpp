#pragma once
/// The analysis's extension point: an analyser computes one group of summary.json's figures from
/// the typed scenario and the run folder, writes the keys it declares and prints its lines of the
/// human summary. analyse_run() runs the registered analysers in registration order; the built-in
/// ones (tracking, delay, tick latency, ...) register exactly as a lab's would, through
/// add_analyser() on analyser_registry() (docs/extending.md).
///
/// Stable for components: RunData, AnalyserEntry, analyser_registry(), add_analyser().
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/csv_table.hpp"
#include "analysis/log_extent.hpp"
#include "config/scenario.hpp"
#include "core/registry.hpp"
#include "runfolder/summary_keys.hpp"

namespace teleop::analysis {

struct Summary;

/// What every analyser reads: the scenario as run and each of its services' files, read once.
struct RunData {
  const config::Scenario& scenario;
  std::filesystem::path dir;        ///< the run folder
  std::int64_t start_time_ns = 0;   ///< the run's common start (CLOCK_REALTIME) [ns]
  std::map<std::string, CsvTable> csv;           ///< by service whose `<service>.csv` could be read
  std::map<std::string, std::string> csv_error;  ///< by service whose CSV could not: why (names the file)
  std::map<std::string, nlohmann::json> loops;   ///< by service: its loop.json without received/rejected
  /// By service: {received, rejected} from its loop.json, csv_rows (and csv_skipped_rows) of its CSV.
  std::map<std::string, nlohmann::json> samples;
  std::map<std::string, LogExtent> logs;         ///< by service whose CSV could be read

  /// The CSV of `service`, or nullptr (then csv_error says why, if it is a scenario's service).
  const CsvTable* table(const std::string& service) const;
};

/// One analyser. Its functions run in this order: analyse() for every analyser, then write() (by
/// to_json) and print() (by format_summary) for every analyser, each in registration order.
struct AnalyserEntry {
  std::string name;  ///< the registry key, e.g. "tracking"
  /// The summary.json keys it writes: its top-level keys (no other analyser may declare them) and,
  /// optionally, their fields (dotted paths). write() may set no other top-level key.
  std::vector<runfolder::SummaryKeySpec> keys;
  /// Computes its figures into its part of the Summary (a built-in's member, or a lab's
  /// Summary::added[name]); may append to Summary::errors. Must not throw for a bad run folder:
  /// a missing or malformed file is an error entry or an `error` field.
  std::function<void(const RunData&, Summary&)> analyse;
  /// Sets its top-level keys of summary.json in `out` (a JSON object).
  std::function<void(const Summary&, nlohmann::json& out)> write;
  /// Appends its lines of the printed summary (the stream is std::fixed; set a precision before
  /// printing a number).
  std::function<void(const Summary&, std::ostream&)> print;
};

/// The process's analysers: the built-ins (registered on first use), then those of the plugins.
core::Registry<AnalyserEntry>& analyser_registry();

/// Adds `entry` to `registry` (origin: "built-in" or the plugin's file). Throws core::RegistryError
/// if its name is taken or malformed, if it declares no top-level key, or if another entry declares
/// one of its top-level keys (naming both analysers and the key); or std::invalid_argument if a
/// function is missing.
const AnalyserEntry& add_analyser(core::Registry<AnalyserEntry>& registry, AnalyserEntry entry,
                                  std::string origin = std::string(core::kBuiltIn));

/// Registers the built-in analysers in `registry`, in the order of the printed summary: run,
/// tracking, delay, tick_latency, log_extents, step_response, loops, samples, foreign_writers,
/// host_load, bilateral, mechanism, errors. analyser_registry() starts with them; a test builds a registry of its own.
void add_builtin_analysers(core::Registry<AnalyserEntry>& registry);

/// True if `entry` declares the top-level key `key`.
bool declares(const AnalyserEntry& entry, std::string_view key);

}  // namespace teleop::analysis
