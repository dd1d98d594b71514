// The mechanism analyser (seed 003): for each plant whose device is driven through a virtual chain
// (its CSV has the chain_plant columns), how far the mechanism's platform strayed from where the
// chain put it (the integration's drift), how far the chain's tip was from the station's path, how
// near the legs came to their workspace boundary, and when and where the plant faulted.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include "analysis/builtin_analysers.hpp"
#include "analysis/run_analysis.hpp"
#include "robots/robot_model.hpp"
#include "runfolder/schema.hpp"

namespace teleop::analysis {
namespace {
namespace rf = runfolder;
namespace csv = runfolder::csv;
using nlohmann::json;

constexpr double kModeFault = 2;  // the plant's `mode` column (plant::Mode::fault)

/// rms and max of a series, null for an empty one.
struct Spread {
  double sum2 = 0, max = 0;
  std::size_t n = 0;
  void add(double v) {
    sum2 += v * v, max = std::max(max, v);
    ++n;
  }
  json to_json(double scale) const {
    if (n == 0) return {{"rms", nullptr}, {"max", nullptr}};
    return {{"rms", std::sqrt(sum2 / static_cast<double>(n)) * scale}, {"max", max * scale}};
  }
};

/// The station publishing the setpoint `robot`'s controller follows: its CSV has qd columns.
const config::ServiceConfig* joint_station_of(const config::Scenario& s, const std::string& robot) {
  for (const auto& svc : s.services)
    if (svc.robot == robot && svc.kind() == config::ServiceKind::station && svc.station().joint_reference) return &svc;
  return nullptr;
}

json analyse_plant(const RunData& run, const config::ServiceConfig& plant, const CsvTable& t) {
  json out = json::object();
  const std::size_t n = t.rows();
  out["rows"] = n;
  if (n == 0) return out;
  const auto model = robots::make_robot_model(run.scenario.robot(plant.robot).model);
  const int dof = model->dof();
  const auto& mode = t.col(csv::mode);
  const auto& t_ns = t.col(csv::t_ns);
  // Up to the fault: after it the plant holds the posture it faulted in.
  std::size_t end = 0;
  while (end < n && mode[end] != kModeFault) ++end;
  Spread drift, chain_vs_path;
  double residual_max = 0, measure_min = 1, measure_min_at_s = 0;
  // The station's setpoint through the model's forward kinematics: the path the chain was asked to
  // follow, row by row (the services' ticks coincide in lockstep; in real time this is the nearest
  // earlier tick of the station's log).
  const auto* station = joint_station_of(run.scenario, plant.robot);
  const CsvTable* ts = station ? run.table(station->name) : nullptr;
  std::size_t k = 0;
  for (std::size_t i = 0; i < end; ++i) {
    drift.add(t.col(csv::platform_error_m)[i]);
    residual_max = std::max(residual_max, t.col(csv::loop_residual_m)[i]);
    if (t.col(csv::singularity_measure)[i] < measure_min) {
      measure_min = t.col(csv::singularity_measure)[i];
      measure_min_at_s = (t_ns[i] - static_cast<double>(run.start_time_ns)) * 1e-9;
    }
    if (!ts || ts->rows() == 0) continue;
    while (k + 1 < ts->rows() && ts->col(csv::t_ns)[k + 1] <= t_ns[i]) ++k;
    JointVector qd(dof);
    for (int j = 0; j < dof; ++j) qd(j) = ts->col(csv::joint(csv::qd, j))[k];
    const Vector3 chain(t.col(csv::chain_x)[i], t.col(csv::chain_y)[i], t.col(csv::chain_z)[i]);
    chain_vs_path.add((model->forward_kinematics(qd) - chain).norm());
  }
  out["assembled_rows"] = end;
  out["platform_error_mm"] = drift.to_json(1e3);
  out["chain_path_error_mm"] = ts ? chain_vs_path.to_json(1e3) : json();
  out["loop_residual_max_m"] = residual_max;
  out["singularity_measure_min"] = measure_min;
  out["singularity_measure_min_at_s"] = measure_min_at_s;
  const std::size_t last = end > 0 ? end - 1 : 0;
  out["last_assembled_s"] = end > 0 ? json((t_ns[last] - static_cast<double>(run.start_time_ns)) * 1e-9) : json();
  out["platform_at_end_m"] = {t.col(csv::tip_x)[last], t.col(csv::tip_y)[last], t.col(csv::tip_z)[last]};
  const auto loop = run.loops.find(plant.name);
  out["fault"] = loop == run.loops.end() ? json() : member(loop->second, rf::loop::fault);
  return out;
}

std::string figure_text(const json& j, int digits = 3) {
  if (!j.is_number()) return "n/a";
  std::ostringstream o;
  o << std::setprecision(digits) << j.get<double>();
  return o.str();
}

}  // namespace

AnalyserEntry mechanism_analyser() {
  return {"mechanism", builtin_keys("mechanism"),
          [](const RunData& run, Summary& s) {
            json all = json::object();
            for (const auto& svc : run.scenario.services)
              if (svc.kind() == config::ServiceKind::plant)
                if (const CsvTable* t = run.table(svc.name); t && t->has(csv::platform_error_m))
                  all[svc.name] = analyse_plant(run, svc, *t);
            if (!all.empty()) s.added["mechanism"] = all;
          },
          [](const Summary& s, json& out) {
            const auto it = s.added.find("mechanism");
            if (it != s.added.end()) out[rf::summary::mechanism] = it->second;  // only runs with a chain plant
          },
          [](const Summary& s, std::ostream& o) {
            const auto it = s.added.find("mechanism");
            if (it == s.added.end()) return;
            for (const auto& [plant, m] : it->second.items()) {
              if (!m.contains("platform_error_mm")) continue;
              o << "mechanism " << plant << ": platform vs chain rms " << figure_text(m["platform_error_mm"]["rms"]) << " max "
                << figure_text(m["platform_error_mm"]["max"]) << " mm, chain vs path max "
                << (m["chain_path_error_mm"].is_object() ? figure_text(m["chain_path_error_mm"]["max"]) : "n/a")
                << " mm, loop residual max " << figure_text(m["loop_residual_max_m"]) << " m, singularity measure min "
                << figure_text(m["singularity_measure_min"]) << " at " << figure_text(m["singularity_measure_min_at_s"], 6) << " s";
              if (m["fault"].is_object())
                o << ", FAULT " << m["fault"].value("kind", std::string("?")) << " at "
                  << figure_text(m["fault"]["time_s"], 6) << " s";
              o << "\n";
            }
          }};
}

}  // namespace teleop::analysis
