#include "analysis/step_response.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "runfolder/schema.hpp"

namespace teleop::analysis {

namespace {
Eigen::VectorXd to_eigen(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

nlohmann::json numbers_or_null(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
  return a;
}
}  // namespace

StepResponse analyse_step_response(const CsvTable& plant, const JointStep& step, std::int64_t start_time_ns,
                                   double band) {
  StepResponse r;
  r.step = step;
  r.band = band;
  const std::size_t n = step.target.size();
  try {
    if (n == 0 || step.start.size() != n) throw AnalysisError("the step needs start and target of the same size");
    const auto& t_ns = plant.col_i64(runfolder::csv::t_ns);
    std::vector<const std::vector<double>*> q_cols;
    for (std::size_t i = 0; i < n; ++i)
      q_cols.push_back(&plant.col(runfolder::csv::joint(runfolder::csv::q, static_cast<int>(i))));
    const auto step_ns = start_time_ns + std::llround(step.time_s * 1e9);
    std::vector<double> t;
    std::vector<Eigen::VectorXd> q;
    for (std::size_t k = 0; k < plant.rows(); ++k) {
      if (t_ns[k] < step_ns) continue;
      Eigen::VectorXd row(static_cast<Eigen::Index>(n));
      for (std::size_t i = 0; i < n; ++i) row(static_cast<Eigen::Index>(i)) = (*q_cols[i])[k];
      t.push_back(static_cast<double>(t_ns[k] - step_ns) * 1e-9);
      q.push_back(row);
    }
    r.samples = t.size();
    if (t.size() < 2)
      throw AnalysisError(plant.path().string() + ": fewer than 2 samples after the step time (" +
                          std::to_string(step.time_s) + " s)");
    r.metrics = control::step_metrics(t, q, to_eigen(step.start), to_eigen(step.target), band);
  } catch (const std::exception& e) {
    r.error = e.what();
    r.metrics.reset();
  }
  return r;
}

void predict_linear_response(StepResponse& r, double Ts, double duration_s) {
  r.linear.reset();
  if (!r.design.is_object() || !r.design.contains("A")) {
    r.linear_error = "the controller's design has no linear plant (only state feedback designs have one)";
    return;
  }
  try {
    const control::StateFeedbackDesign d = control::design_from_json(r.design);
    r.linear = control::linear_step_response(d, Ts, to_eigen(r.step.start), to_eigen(r.step.target), duration_s, r.band);
  } catch (const std::exception& e) {
    r.linear_error = e.what();
  }
}

nlohmann::json to_json(const StepResponse& r) {
  nlohmann::json j = {{"plant_service", r.plant_service},
                      {"station_service", r.station_service},
                      {"controller_service", r.controller_service},
                      {"step_time_s", r.step.time_s},
                      {"start_rad", r.step.start},
                      {"target_rad", r.step.target},
                      {"band", r.band},
                      {"samples", r.samples},
                      {"design", r.design},
                      {"fault", r.fault}};
  if (!r.window.is_null()) j["window"] = r.window;
  if (r.linear)
    j["linear_prediction"] = {{"settling_time_s", numbers_or_null(r.linear->settling_time_s)},
                              {"overshoot", r.linear->overshoot},
                              {"steady_state_error_rad", r.linear->steady_state_error_rad}};
  else
    j["linear_prediction"] = {{"error", r.linear_error}};
  if (r.metrics) {
    j["settling_time_s"] = numbers_or_null(r.metrics->settling_time_s);  // null: not settled
    j["overshoot"] = r.metrics->overshoot;
    j["steady_state_error_rad"] = r.metrics->steady_state_error_rad;
    j["stable"] = r.metrics->stable && r.fault.is_null();
    std::string outcome = r.metrics->outcome;
    if (r.fault.is_object())
      outcome = "plant fault: " + r.fault.value("kind", std::string("?")) + " at t = " +
                std::to_string(r.fault.value("time_s", -1.0) - r.step.time_s) + " s after the step";
    j["outcome"] = outcome;
  } else {
    j["settling_time_s"] = nullptr;
    j["overshoot"] = nullptr;
    j["steady_state_error_rad"] = nullptr;
    j["stable"] = false;
    j["outcome"] = "n/a";
    j["error"] = r.error;
  }
  return j;
}

std::string format_step_response(const StepResponse& r) {
  std::ostringstream o;
  o << std::fixed;
  o << "  " << std::left << std::setw(12) << r.robot << std::right;
  if (!r.metrics) {
    o << " n/a: " << r.error << "\n";
    return o.str();
  }
  const auto& m = *r.metrics;
  o << " settling [s]";
  for (double ts : m.settling_time_s) o << " " << std::setprecision(3) << ts;
  o << "  overshoot [%]";
  for (double os : m.overshoot) o << " " << std::setprecision(1) << os * 100;
  o << "  sse [mrad]";
  for (double e : m.steady_state_error_rad) o << " " << std::setprecision(2) << e * 1e3;
  o << "\n  " << std::string(12, ' ');
  if (r.linear) {
    o << " linear loop: settling [s]";
    for (double ts : r.linear->settling_time_s) o << " " << std::setprecision(3) << ts;
    o << "  overshoot [%]";
    for (double os : r.linear->overshoot) o << " " << std::setprecision(1) << os * 100;
    o << ";";
  } else if (r.design.is_object() && r.design.value("predicted_settling_time_s", nlohmann::json()).is_number()) {
    o << " designed settling " << std::setprecision(3) << r.design["predicted_settling_time_s"].get<double>() << " s;";
  }
  o << " " << to_json(r)["outcome"].get<std::string>() << "\n";
  return o.str();
}

}  // namespace teleop::analysis
