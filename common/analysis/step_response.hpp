#pragma once
/// Step-response figures of a run whose station commands a joint-space step (seed 000 chapter 4):
/// per joint, the settling time into the +/-band of the step, the overshoot and the steady-state
/// error, measured on the plant's logged joint positions from the step time on; beside them the
/// linear prediction the controller reported at start-up and the plant's fault, if any.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/csv_table.hpp"
#include "control/step_experiment.hpp"

namespace teleop::analysis {

/// A joint-space step: start for t < time_s, target from then on.
struct JointStep {
  double time_s = 0.0;        ///< step time since the run start [s]
  std::vector<double> start;  ///< [rad]
  std::vector<double> target; ///< [rad]
};

/// The step response of one robot.
struct StepResponse {
  std::string robot;
  std::string plant_service;       ///< whose CSV (t_ns, q0..) gave the response
  std::string station_service;     ///< whose reference defined the step
  std::string controller_service;  ///< whose loop json gave `design` ("" if none)
  JointStep step;
  double band = 0.05;
  std::optional<control::StepMetrics> metrics;  ///< empty if it could not be computed, see `error`
  std::size_t samples = 0;          ///< plant samples from the step time on
  /// The controller's `design` entry (poles, gains, predicted settling time and overshoot); null if none.
  nlohmann::json design;
  /// The design's own linear closed loop run on this step (control::linear_step_response, at the
  /// controller's loop rate, over the same time after the step): the per-joint prediction the
  /// measured figures are compared with. Empty if the design has no linear plant (computed torque,
  /// PD+G), see `linear_error`.
  std::optional<control::StepMetrics> linear;
  std::string linear_error;
  /// The plant's `fault` entry (kind, time_s, q_rad, ...); null if the device never faulted.
  nlohmann::json fault;
  /// The window of the plant log the figures come from (to_json(DataWindow): from the step time);
  /// null if not known. A truncated window leaves `metrics` empty and `error` set.
  nlohmann::json window;
  std::string error;
};

/// Metrics of the plant's response (columns t_ns, q0..q{n-1}) to `step`, with times measured from
/// start_time_ns + step.time_s. A plant fault ends the response: its outcome names the fault and
/// the time after the step. Does not throw: an unusable table gives `error`.
StepResponse analyse_step_response(const CsvTable& plant, const JointStep& step, std::int64_t start_time_ns,
                                   double band = 0.05);

/// Fills r.linear from r.design (a state-feedback design with A, B, K, q0, tau0) at sample time Ts [s],
/// over the response's duration; otherwise sets r.linear_error.
void predict_linear_response(StepResponse& r, double Ts, double duration_s);

nlohmann::json to_json(const StepResponse& r);
/// One or two lines: per-joint settling time, overshoot, steady-state error; prediction; fault.
std::string format_step_response(const StepResponse& r);

}  // namespace teleop::analysis
