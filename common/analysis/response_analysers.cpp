// The analysers of the responses of the closed loop: each robot's step response (seed 000) and
// each plant's tick latency, from station sample to applied command.
#include <iomanip>

#include "analysis/builtin_analysers.hpp"
#include "analysis/run_analysis.hpp"
#include "control/inputs/builtin_inputs.hpp"
#include "control/inputs/input_registry.hpp"
#include "runfolder/schema.hpp"

namespace teleop::analysis {
namespace {
namespace rf = runfolder;

/// The first service of `kind` on `robot`, or nullptr.
const config::ServiceConfig* first_of(const config::Scenario& scenario, const std::string& robot,
                                      config::ServiceKind kind) {
  for (const auto& svc : scenario.services)
    if (svc.robot == robot && svc.kind() == kind) return &svc;
  return nullptr;
}

/// The plant's measured response to the step, without the figures of a cut window.
StepResponse measured_response(const RunData& run, const config::ServiceConfig* plant, const JointStep& step,
                               const std::string& robot) {
  StepResponse r;
  const CsvTable* table = plant ? run.table(plant->name) : nullptr;
  if (!table) {
    r.step = step;
    const auto why = plant ? run.csv_error.find(plant->name) : run.csv_error.end();
    r.error = !plant ? "no plant simulates robot '" + robot + "'" : why == run.csv_error.end() ? "" : why->second;
    return r;
  }
  r = analyse_step_response(*table, step, run.start_time_ns);
  const DataWindow w = data_window(step.time_s, run.scenario.duration_s, {plant->name}, run.logs);
  r.window = to_json(w);
  if (w.truncated) {  // "not settled by the end of the run" would be wrong: the log ended first
    r.metrics.reset();
    r.linear.reset();
    r.error = truncation_text(w, run.logs) + ": no step-response figures from a cut window";
  }
  return r;
}

/// The response of the plant simulating a joint-step station's robot, with the controller's design
/// and its linear prediction, and the plant's fault.
StepResponse step_response_of(const RunData& run, const config::ServiceConfig& station,
                              const control::inputs::JointStepSettings& ref) {
  const config::ServiceConfig* plant = first_of(run.scenario, station.robot, config::ServiceKind::plant);
  const config::ServiceConfig* controller = first_of(run.scenario, station.robot, config::ServiceKind::controller);
  StepResponse r = measured_response(run, plant, JointStep{ref.time_s, ref.start_rad, ref.target_rad}, station.robot);
  r.robot = station.robot;
  r.station_service = station.name;
  r.plant_service = plant ? plant->name : "";
  r.controller_service = controller ? controller->name : "";
  if (plant)
    if (const auto l = run.loops.find(plant->name); l != run.loops.end()) r.fault = member(l->second, rf::loop::fault);
  if (controller)
    if (const auto l = run.loops.find(controller->name); l != run.loops.end()) {
      r.design = member(l->second, rf::loop::design);
      const nlohmann::json rate = member(l->second, rf::loop::nominal_rate_hz);
      if (r.metrics && rate.is_number() && rate.get<double>() > 0)
        predict_linear_response(r, 1.0 / rate.get<double>(), run.scenario.duration_s - r.step.time_s);
    }
  return r;
}

void print_latency(const std::string& plant, const TickLatency& l, std::ostream& o) {
  o << "latency " << (l.station.empty() ? "?" : l.station) << " -> " << plant << ":";
  if (l.e2e.samples == 0) {
    o << " n/a: " << l.error << "\n";
    return;
  }
  o << std::setprecision(3) << " e2e p50 " << l.e2e.p50_ms << " p99 " << l.e2e.p99_ms << " max " << l.e2e.max_ms << " ms";
  if (l.budget_e2e_s)
    o << " (phases allow " << *l.budget_e2e_s * 1e3 << " ms; " << std::setprecision(1) << l.over_budget_pct
      << " % over by more than half a period)";
  o << "\n";
}

}  // namespace

AnalyserEntry step_response_analyser() {
  return {"step_response", builtin_keys("step_response"),
          [](const RunData& run, Summary& s) {
            for (const auto& station : run.scenario.services) {
              const auto* st = std::get_if<config::StationConfig>(&station.role);
              if (st && st->joint_reference && st->joint_reference->type == "step")
                s.step_response[station.robot] = step_response_of(
                    run, station, control::settings_of<control::inputs::JointStepSettings>(*st->joint_reference));
            }
          },
          [](const Summary& s, nlohmann::json& out) {
            if (s.step_response.empty()) return;  // only runs with a joint-space step have the key
            auto& j = out[rf::summary::step_response] = nlohmann::json::object();
            for (const auto& [robot, r] : s.step_response) j[robot] = to_json(r);
          },
          [](const Summary& s, std::ostream& o) {
            if (!s.step_response.empty()) o << "step response (from the step time):\n";
            for (const auto& [robot, r] : s.step_response) o << format_step_response(r);
          }};
}

AnalyserEntry tick_latency_analyser() {
  return {"tick_latency", builtin_keys("tick_latency"),
          [](const RunData& run, Summary& s) {
            for (const auto& svc : run.scenario.services)
              if (svc.kind() == config::ServiceKind::plant)
                if (const CsvTable* t = run.table(svc.name))
                  s.latency[svc.name] =
                      analyse_tick_latency(run.scenario, svc, *t, run.start_time_ns, run.scenario.analysis.settle_s);
          },
          [](const Summary& s, nlohmann::json& out) {
            auto& j = out[rf::summary::latency] = nlohmann::json::object();
            for (const auto& [plant, l] : s.latency) j[plant] = to_json(l);
          },
          [](const Summary& s, std::ostream& o) {
            for (const auto& [plant, l] : s.latency) print_latency(plant, l, o);
          }};
}

}  // namespace teleop::analysis
