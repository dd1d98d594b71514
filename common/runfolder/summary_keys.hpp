#pragma once
/// summary.json's keys, declared once per analyser (analysis/analyser.hpp): the key each built-in
/// analyser owns at the top level of summary.json and the fields that code reads or writes by name.
/// The analysis refuses to write a key its analyser did not declare; docs/summary.md's generated
/// table and runfolder_schema.json (`summary_json`) come from here. A lab's analyser declares its
/// own keys the same way (its AnalyserEntry::keys) and they join summary.json beside these.
///
/// DDS-free and dependency-free: only the standard library.
#include <span>
#include <string_view>

namespace teleop::runfolder {

/// One key of summary.json. `path` is dotted like FieldSpec::path (`<robot>`, `<service>`, ... stand
/// for keys); a path without a dot is a top-level key, which exactly one analyser owns.
struct SummaryKeySpec {
  std::string_view path;
  std::string_view unit;     ///< as FieldSpec::unit: an SI unit, "ms", "%", "text", "bool", "object", ...
  std::string_view meaning;  ///< one line for docs/summary.md (the details: its hand-written table)
};

/// The keys of one built-in analyser, by its name in the analyser registry.
struct AnalyserKeys {
  std::string_view analyser;
  std::span<const SummaryKeySpec> keys;
};

/// summary.json key names that code writes or reads directly.
namespace summary {
inline constexpr const char* run = "run";
inline constexpr const char* scenario_file = "scenario_file";
inline constexpr const char* scenario = "scenario";
inline constexpr const char* tracking = "tracking";
inline constexpr const char* delay = "delay";
inline constexpr const char* latency = "latency";
inline constexpr const char* services = "services";
inline constexpr const char* step_response = "step_response";
inline constexpr const char* loops = "loops";
inline constexpr const char* samples = "samples";
inline constexpr const char* foreign_writers = "foreign_writers";
inline constexpr const char* host_load = "host_load";
inline constexpr const char* bilateral = "bilateral";
inline constexpr const char* mechanism = "mechanism";
inline constexpr const char* errors = "errors";

/// Fields of `host_load` (and of each of its `loops.<service>`).
namespace load {
inline constexpr const char* too_loaded = "too_loaded";
inline constexpr const char* limits = "limits";
inline constexpr const char* loops = "loops";
inline constexpr const char* skipped_deadlines_pct = "skipped_deadlines_pct";  ///< also in limits
inline constexpr const char* wake_latency_p99_fraction_of_period = "wake_latency_p99_fraction_of_period";  ///< in limits
inline constexpr const char* wake_latency_p99_us = "wake_latency_p99_us";
inline constexpr const char* period_us = "period_us";
}  // namespace load
}  // namespace summary

/// The keys of every built-in analyser, in the order the analysis runs and prints them.
std::span<const AnalyserKeys> summary_keys();
/// The keys of built-in analyser `analyser`; throws std::out_of_range naming it if unknown.
std::span<const SummaryKeySpec> summary_keys(std::string_view analyser);

}  // namespace teleop::runfolder
