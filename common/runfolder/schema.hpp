#pragma once
/// The run folder's format, declared once: every `<service>.csv` column (name, unit, type, meaning)
/// per service kind, the columns a control law adds, and every `<service>.loop.json` field with its
/// unit. The nodes write their CSV headers from it, the analysis and the tests read columns by the
/// names below, docs/summary.md is generated from it (`teleop_runfolder_schema --update-doc`, checked
/// by a unit test), and `teleop_runfolder_schema --json` gives it to the Python results page.
///
/// DDS-free and dependency-free: only the standard library.
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace teleop::runfolder {

/// How a CSV cell is written: integers exactly (time stamps, sequence numbers), the rest as doubles.
enum class ColumnType { integer, real };

/// How many columns one declaration stands for.
enum class Repeat {
  once,       ///< one column named `name`
  per_joint,  ///< `name`0 .. `name`{n-1}, one per joint of the service's robot
  per_link,   ///< `<link>name` for every link of a delay_estimator (`name` starts with '.')
};

/// One declared CSV column (or one column per joint / per link).
struct ColumnSpec {
  std::string_view name;     ///< the column name, or the prefix (per joint) / suffix (per link)
  Repeat repeat;
  ColumnType type;
  std::string_view unit;     ///< SI unit ("ns", "m", "rad/s", "N m", ...), "ms", "1" (ratio) or "count"/"enum"
  std::string_view meaning;  ///< one line for docs/summary.md
};

/// The CSV columns of one kind of service, in the order the node writes them.
struct CsvLayout {
  /// "station", "operator_station", "joint_station", "plant", "contact_plant", "chain_plant", "controller",
  /// "bilateral_controller", "delay_estimator"
  std::string_view kind;
  std::string_view description;         ///< which service writes this layout
  std::span<const ColumnSpec> columns;
};

/// The columns a controller's law adds after the controller's own (e.g. the integrator state). Each
/// law declares its own in its registry entry (control/laws/law_registry.hpp, LawEntry::columns);
/// control::law_columns() lists them for the functions below that print the schema.
struct LawColumns {
  std::string_view law;  ///< the law's name in scenario files (`control.law`)
  std::span<const ColumnSpec> columns;
};

/// One field of `<service>.loop.json`. `path` is dotted; `<topic>`/`<link>` stand for keys.
struct FieldSpec {
  std::string_view path;
  std::string_view kinds;    ///< "all", or the service kinds that write it (comma-separated)
  std::string_view unit;     ///< as ColumnSpec::unit, plus "text", "bool", "object"
  std::string_view meaning;
};

/// Column names that code reads or writes directly. Per-joint names are prefixes: joint(q, 2) = "q2".
namespace csv {
inline constexpr const char* t_ns = "t_ns";
inline constexpr const char* tick = "tick";
inline constexpr const char* mode = "mode";
inline constexpr const char* cmd_seq = "cmd_seq";
inline constexpr const char* cmd_state_seq = "cmd_state_seq";
inline constexpr const char* cmd_t_ns = "cmd_t_ns";
inline constexpr const char* cmd_ref_t_ns = "cmd_ref_t_ns";
inline constexpr const char* state_seq = "state_seq";
inline constexpr const char* state_t_ns = "state_t_ns";
inline constexpr const char* ref_seq = "ref_seq";
inline constexpr const char* ref_t_ns = "ref_t_ns";
inline constexpr const char* ref_x = "ref_x";
inline constexpr const char* ref_y = "ref_y";
inline constexpr const char* ref_z = "ref_z";
inline constexpr const char* ref_vx = "ref_vx";
inline constexpr const char* ref_vy = "ref_vy";
inline constexpr const char* ref_vz = "ref_vz";
inline constexpr const char* tip_x = "tip_x";
inline constexpr const char* tip_y = "tip_y";
inline constexpr const char* tip_z = "tip_z";
inline constexpr const char* tip_vx = "tip_vx";
inline constexpr const char* tip_vy = "tip_vy";
inline constexpr const char* tip_vz = "tip_vz";
inline constexpr const char* singularity_measure = "singularity_measure";
// a plant driven through a virtual chain (seed 003, robots/virtual_chain_devices.hpp)
inline constexpr const char* chain_x = "chain_x";
inline constexpr const char* chain_y = "chain_y";
inline constexpr const char* chain_z = "chain_z";
inline constexpr const char* platform_error_m = "platform_error_m";
inline constexpr const char* loop_residual_m = "loop_residual_m";
/// The x, y, z columns of where the virtual chain puts the platform.
inline constexpr const char* chain_xyz[3] = {chain_x, chain_y, chain_z};
inline constexpr const char* horizon_ms = "horizon_ms";
// a plant with an environment, a station with an operator (docs/bilateral.md)
inline constexpr const char* env_fx = "env_fx";
inline constexpr const char* env_fy = "env_fy";
inline constexpr const char* env_fz = "env_fz";
inline constexpr const char* env_penetration_m = "env_penetration_m";
inline constexpr const char* hand_x = "hand_x";
inline constexpr const char* hand_y = "hand_y";
inline constexpr const char* hand_z = "hand_z";
inline constexpr const char* hand_fx = "hand_fx";
inline constexpr const char* hand_fy = "hand_fy";
inline constexpr const char* hand_fz = "hand_fz";
inline constexpr const char* fb_fx = "fb_fx";
inline constexpr const char* fb_fy = "fb_fy";
inline constexpr const char* fb_fz = "fb_fz";
inline constexpr const char* hand_energy_j = "hand_energy_j";
inline constexpr const char* fb_energy_j = "fb_energy_j";
inline constexpr const char* operator_present = "operator_present";
inline constexpr const char* clutch = "clutch";
inline constexpr const char* fb_gain = "fb_gain";
inline constexpr const char* po_energy_j = "po_energy_j";
inline constexpr const char* pc_dissipated_j = "pc_dissipated_j";
// a port of the bilateral channel, its energy kept apart (docs/bilateral.md, "Passivity")
inline constexpr const char* port_in_j = "port_in_j";
inline constexpr const char* port_out_j = "port_out_j";
inline constexpr const char* remote_in_j = "remote_in_j";
inline constexpr const char* pc_alpha = "pc_alpha";
/// The x, y, z columns of the environment's force, the hand's force and the rendered force.
inline constexpr const char* env_fxyz[3] = {env_fx, env_fy, env_fz};
inline constexpr const char* hand_fxyz[3] = {hand_fx, hand_fy, hand_fz};
inline constexpr const char* fb_fxyz[3] = {fb_fx, fb_fy, fb_fz};
// per joint (prefixes)
inline constexpr const char* q = "q";
inline constexpr const char* dq = "dq";
inline constexpr const char* tau = "tau";
inline constexpr const char* qd = "qd";
inline constexpr const char* dqd = "dqd";
inline constexpr const char* q_used = "q_used";
inline constexpr const char* dq_used = "dq_used";

/// The x, y, z columns of a reference position and of a tip position, in that order.
inline constexpr const char* ref_xyz[3] = {ref_x, ref_y, ref_z};
inline constexpr const char* tip_xyz[3] = {tip_x, tip_y, tip_z};

/// The column of joint `i` of a per-joint group: joint("q", 2) = "q2".
std::string joint(std::string_view prefix, int i);
/// The column `suffix` (e.g. ".fwd_p50_ms") of delay-estimator link `link`.
std::string link(std::string_view link_name, std::string_view suffix);
}  // namespace csv

/// loop.json field names that code writes or reads directly (top-level keys unless said otherwise).
namespace loop {
inline constexpr const char* service = "service";
inline constexpr const char* kind = "kind";
inline constexpr const char* robot = "robot";
inline constexpr const char* nominal_rate_hz = "nominal_rate_hz";
inline constexpr const char* rate_hz = "rate_hz";
inline constexpr const char* ticks = "ticks";
inline constexpr const char* jitter_p50_us = "jitter_p50_us";
inline constexpr const char* jitter_p99_us = "jitter_p99_us";
inline constexpr const char* jitter_max_us = "jitter_max_us";
inline constexpr const char* overruns = "overruns";
inline constexpr const char* wake_latency_p50_us = "wake_latency_p50_us";
inline constexpr const char* wake_latency_p99_us = "wake_latency_p99_us";
inline constexpr const char* wake_latency_max_us = "wake_latency_max_us";
inline constexpr const char* skipped_deadlines = "skipped_deadlines";
inline constexpr const char* start_time_ns = "start_time_ns";
inline constexpr const char* duration_s = "duration_s";
inline constexpr const char* clock_offset_s = "clock_offset_s";
inline constexpr const char* host = "host";
inline constexpr const char* run_clock_shift_ms = "run_clock_shift_ms";
inline constexpr const char* clock_uncertainty_ms = "clock_uncertainty_ms";
inline constexpr const char* time_mode = "time_mode";
inline constexpr const char* paced = "paced";
inline constexpr const char* wall_time_s = "wall_time_s";
inline constexpr const char* speed = "speed";
inline constexpr const char* lockstep_wait_s = "lockstep_wait_s";
inline constexpr const char* lockstep_waits = "lockstep_waits";
inline constexpr const char* probe_responder = "probe_responder";
inline constexpr const char* refused_matches = "refused_matches";
inline constexpr const char* refused_match_count = "refused_match_count";
inline constexpr const char* memory = "memory";
inline constexpr const char* received = "received";
inline constexpr const char* rejected = "rejected";
inline constexpr const char* links = "links";
inline constexpr const char* measured_delay_ms = "measured_delay_ms";  ///< in links.<topic>
inline constexpr const char* expected_writer = "expected_writer";  ///< in links.<topic>
inline constexpr const char* foreign = "foreign";                  ///< in links.<topic>
inline constexpr const char* sequence_regressions = "sequence_regressions";  ///< in links.<topic>
inline constexpr const char* foreign_writers = "foreign_writers";  ///< in links.<topic>
inline constexpr const char* safe_stop_entries = "safe_stop_entries";
inline constexpr const char* final_mode = "final_mode";
inline constexpr const char* fault = "fault";
inline constexpr const char* design = "design";
inline constexpr const char* predictor = "predictor";
inline constexpr const char* estimates = "estimates";
inline constexpr const char* estimate_responder = "responder";  ///< in estimates.<link>
inline constexpr const char* estimate_topic = "topic";          ///< in estimates.<link>
inline constexpr const char* estimate_link = "link";            ///< in estimates.<link>
inline constexpr const char* estimate_forward_ms = "forward_ms";  ///< in estimates.<link>
inline constexpr const char* estimate_bound_ms = "one_way_bound_ms";  ///< in estimates.<link>
inline constexpr const char* estimate_offset_ms = "offset_ms";  ///< in estimates.<link>
inline constexpr const char* ticks_by_status = "ticks_by_status";
inline constexpr const char* first_error_tick = "first_error_tick";
inline constexpr const char* ended_by_node = "ended_by_node";
}  // namespace loop

/// Every service kind's CSV layout ("station" is a task-space station, "joint_station" a station with
/// a joint-space reference). Every layout starts with t_ns, tick.
std::span<const CsvLayout> csv_layouts();
/// The layout of `kind`; throws std::out_of_range naming it if unknown.
const CsvLayout& csv_layout(std::string_view kind);
/// Every loop.json field.
std::span<const FieldSpec> loop_fields();

/// A concrete CSV column of one service: its name and type.
struct Column {
  std::string name;
  ColumnType type;
};

/// How runtime::CsvRecorder writes a cell: integers in decimal, reals with this many significant
/// digits in printf's "%.10g" form (std::to_chars, general format); an unset cell is empty.
inline constexpr int kRealDigits = 10;
/// The most characters one cell of `type` takes in that format, without its separator: an int64
/// "-9223372036854775808" (20), a real "-1.234567891e-308" (17; "-nan", "-inf" are shorter).
constexpr std::size_t max_cell_chars(ColumnType type) { return type == ColumnType::integer ? 20 : 17; }
/// The most bytes one CSV row of `columns` takes: every cell at its longest, each followed by its
/// comma or, for the last, the newline [bytes].
std::size_t max_row_bytes(std::span<const Column> columns);
/// Bytes of the header row of `columns`: the names, commas and the newline [bytes].
std::size_t header_bytes(std::span<const Column> columns);

/// The columns of `specs` for a robot of `joints` joints and a delay estimator's `link_names`.
std::vector<Column> expand(std::span<const ColumnSpec> specs, int joints,
                           std::span<const std::string> link_names = {});
/// The columns of a service of `kind` (csv_layout(kind), expanded), followed by `extra`'s (a law's).
std::vector<Column> columns(std::string_view kind, int joints, std::span<const ColumnSpec> extra = {},
                            std::span<const std::string> link_names = {});

/// The schema as JSON text: {"csv": {kind: [{name, repeat, type, unit, meaning}]},
/// "laws": {law: [...]}, "loop_json": [{path, kinds, unit, meaning}]}; `laws` are the laws that add
/// columns (control::law_columns()).
std::string to_json_text(std::span<const LawColumns> laws);
/// The markdown tables of docs/summary.md's CSV and loop.json sections (what --update-doc writes
/// between the `<!-- runfolder-schema:begin -->` and `<!-- runfolder-schema:end -->` markers).
std::string markdown_tables(std::span<const LawColumns> laws);
/// `doc` with the text between the markers replaced by markdown_tables(); throws
/// std::invalid_argument if the markers are missing.
std::string with_markdown_tables(const std::string& doc, std::span<const LawColumns> laws);

}  // namespace teleop::runfolder
