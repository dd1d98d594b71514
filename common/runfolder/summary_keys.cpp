#include "runfolder/summary_keys.hpp"

#include <stdexcept>
#include <string>

namespace teleop::runfolder {
namespace {
namespace k = summary;

constexpr SummaryKeySpec kRun[] = {
    {k::run, "object", "run identification (run_id, domain, partition, start_time_ns, duration_s) and the launcher's additions"},
    {k::scenario_file, "text", "absolute path of the scenario file"},
    {k::scenario, "object", "the scenario file's document as JSON (config::Scenario::document)"},
};
constexpr SummaryKeySpec kTracking[] = {
    {k::tracking, "object", "per robot: tip error against its reference after settle_s [mm], its lag error and window"},
};
constexpr SummaryKeySpec kDelay[] = {
    {k::delay, "object", "per impaired reader link <service>:<topic>: injected, measured and estimated delay [ms]"},
};
constexpr SummaryKeySpec kTickLatency[] = {
    {k::latency, "object", "per plant: station sample -> command applied, per hop, against the phases' budget [ms]"},
};
constexpr SummaryKeySpec kLogExtents[] = {
    {k::services, "object", "per service whose CSV could be read: `log`, how much of the run it covers [s]"},
};
constexpr SummaryKeySpec kStepResponse[] = {
    {k::step_response, "object", "only with a joint-space step station: per robot, the plant's response to the step"},
};
constexpr SummaryKeySpec kLoops[] = {
    {k::loops, "object", "per service: its loop.json without received/rejected"},
};
constexpr SummaryKeySpec kSamples[] = {
    {k::samples, "object", "per service: received/rejected per topic, csv_rows, csv_skipped_rows"},
};
constexpr SummaryKeySpec kForeignWriters[] = {
    {k::foreign_writers, "object", "per topic whose readers rejected samples: the foreign writers and regressions"},
};
constexpr SummaryKeySpec kHostLoad[] = {
    {k::host_load, "object", "real-time runs: whether the host's load spoiled the figures; null in lockstep"},
    {"host_load.too_loaded", "bool", "some loop skipped too many deadlines or woke up too late"},
    {"host_load.limits.skipped_deadlines_pct", "%", "a loop skipping more of its deadlines is too loaded (1)"},
    {"host_load.limits.wake_latency_p99_fraction_of_period", "1", "a loop whose wake-up p99 exceeds this part of its period is too loaded (0.1)"},
    {"host_load.loops.<service>.skipped_deadlines_pct", "%", "skipped_deadlines / (ticks + skipped_deadlines) of its loop.json"},
    {"host_load.loops.<service>.wake_latency_p99_us", "us", "its loop.json's wake_latency_p99_us"},
    {"host_load.loops.<service>.period_us", "us", "1e6 / nominal_rate_hz"},
    {"host_load.loops.<service>.too_loaded", "bool", "over one of the limits"},
};
constexpr SummaryKeySpec kBilateral[] = {
    {k::bilateral, "object", "per station with an operator and a feedback law: position and force tracking, contact, "
                             "felt stiffness and the energy the bilateral channel generated (docs/bilateral.md#metrics)"},
};
constexpr SummaryKeySpec kMechanism[] = {
    {k::mechanism, "object",
     "only with a plant driven through a virtual chain (seed 003): per plant, up to its fault, the platform's drift from "
     "the chain, the chain's distance from the station's path, the loop residual, the singularity measure's minimum, "
     "the fault"},
    {"mechanism.<plant>.platform_error_mm", "mm", "rms and max of |platform - chain| (the integration's drift)"},
    {"mechanism.<plant>.chain_path_error_mm", "mm", "rms and max of |chain tip - FK(station's setpoint)|"},
    {"mechanism.<plant>.loop_residual_max_m", "m", "max |Phi(q)| of the loop-closure equations"},
    {"mechanism.<plant>.singularity_measure_min", "1", "its minimum, and singularity_measure_min_at_s when [s]"},
    {"mechanism.<plant>.last_assembled_s", "s", "time of the last row before the fault (the end of the run without one)"},
    {"mechanism.<plant>.platform_at_end_m", "m", "the platform's position at that row"},
    {"mechanism.<plant>.fault", "object", "the plant's loop.json fault (kind, time_s, ...), null without one"},
};
constexpr SummaryKeySpec kErrors[] = {
    {k::errors, "list", "every file that was missing or unusable, with its path"},
};

constexpr AnalyserKeys kAnalysers[] = {
    {"run", kRun},           {"tracking", kTracking},
    {"delay", kDelay},       {"tick_latency", kTickLatency},
    {"log_extents", kLogExtents}, {"step_response", kStepResponse},
    {"loops", kLoops},       {"samples", kSamples},
    {"foreign_writers", kForeignWriters}, {"host_load", kHostLoad},
    {"bilateral", kBilateral}, {"mechanism", kMechanism},
    {"errors", kErrors},
};
}  // namespace

std::span<const AnalyserKeys> summary_keys() { return kAnalysers; }

std::span<const SummaryKeySpec> summary_keys(std::string_view analyser) {
  for (const auto& a : kAnalysers)
    if (a.analyser == analyser) return a.keys;
  throw std::out_of_range("run-folder schema: no summary.json keys declared for analyser '" + std::string(analyser) + "'");
}

}  // namespace teleop::runfolder
