#pragma once
/// End-to-end latency of a teleoperation tick: from the station's sample to the plant applying the
/// command computed from it, per applied command, from the stamps the plant logs (cmd_t_ns,
/// cmd_ref_t_ns), beside the budget the services' rates, phases and injected delays allow.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "analysis/csv_table.hpp"
#include "config/scenario.hpp"

namespace teleop::analysis {

/// Percentiles of one latency distribution [ms].
struct LatencyStats {
  std::size_t samples = 0;
  double p50_ms = 0.0, p99_ms = 0.0, max_ms = 0.0, min_ms = 0.0;
};

/// One hop from a writer loop to a reader loop: where the writer's ticks and the reader's ticks lie.
struct HopTiming {
  double writer_rate_hz = 1000.0;
  double writer_phase_s = 0.0;
  double reader_rate_hz = 1000.0;
  double reader_phase_s = 0.0;
  double delay_s = 0.0;  ///< the link's injected constant delay (its `latency.delay_s`)
};

/// The latency a hop's schedule allows with instantaneous transport [s]: from a writer tick to the
/// first reader tick strictly after the sample's release (writer tick + delay), over the ticks of
/// one second (the median of that wait, which is exact when both loops share a rate). A sample
/// that transport makes later than its reader's tick waits one more reader period.
double hop_budget_s(const HopTiming& hop);

/// The tick latency of one plant: its commands, the controller that wrote them, the station whose
/// sample that controller followed.
struct TickLatency {
  std::string plant, controller, station;  ///< service names ("" if the scenario has none)
  LatencyStats e2e;             ///< plant applies the command - station sampled the reference
  LatencyStats reference_hop;   ///< controller computed the command - station sampled the reference
  LatencyStats command_hop;     ///< plant applies the command - controller computed it
  std::optional<double> budget_e2e_s, budget_reference_hop_s, budget_command_hop_s;
  /// Commands whose end-to-end latency exceeded the budget by more than half a plant period: a sample
  /// that transport, jitter or a late loop made miss the tick the phases planned for it [%].
  double over_budget_pct = 0.0;
  std::string error;  ///< why there are no figures (older log without the columns, no command, ...)
};

/// Per command the plant applied after `settle_s` (the first plant row of each new cmd_seq whose
/// cmd_ref_t_ns is set): the three latencies, and the budget from `scenario`. `plant_csv` is the
/// plant's CSV; a log without the cmd_t_ns / cmd_ref_t_ns columns (an older run) gives an error.
TickLatency analyse_tick_latency(const config::Scenario& scenario, const config::ServiceConfig& plant,
                                 const CsvTable& plant_csv, std::int64_t start_time_ns, double settle_s);

/// summary.json's `latency.<plant>` entry (docs/summary.md).
nlohmann::json to_json(const TickLatency& latency);

}  // namespace teleop::analysis
