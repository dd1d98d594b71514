#pragma once
/// The settings of the built-in station inputs (task_inputs.cpp, joint_inputs.cpp), for the code
/// that reads a run's reference back (the step-response analysis) and for tests.
#include <filesystem>
#include <string>
#include <vector>

#include "config/scenario.hpp"
#include "core/types.hpp"

namespace teleop::control::inputs {

/// `type: circle` (seed 002 eq. 4.1): p(t) = center + radius (cos wt e1 + sin wt e2), w = 2 pi / period.
struct CircleSettings : config::InputSettings {
  Vector3 center_m = Vector3::Zero();  ///< [m] in the robot's base frame
  double radius_m = 0.035;             ///< [m] > 0
  double period_s = 6.0;               ///< [s] > 0
  std::string plane = "xz";            ///< "xz", "xy" or "yz": the (e1, e2) axes
};

/// Task-space `type: step`: p(t) = start for t < time_s, target afterwards.
struct TaskStepSettings : config::InputSettings {
  Vector3 start_m = Vector3::Zero();   ///< [m]
  Vector3 target_m = Vector3::Zero();  ///< [m]
  double time_s = 0.0;                 ///< [s] >= 0
};

/// `type: csv` in either space: rows t_s,x,y,z (task) or t_s,q0,...,q{n-1} (joint), a header row,
/// linear interpolation, held at the ends.
struct CsvSettings : config::InputSettings {
  std::filesystem::path file;  ///< resolved relative to the scenario's folder
};

/// Joint-space `type: step` and `type: ramp`: qd = start for t < time_s, then target (step) or
/// linear to target over [time_s, time_s + duration_s) (ramp; dqd = the slope).
struct JointStepSettings : config::InputSettings {
  std::vector<double> start_rad;   ///< [rad], size = dof; default the robot's initial_q
  std::vector<double> target_rad;  ///< [rad], size = dof
  double time_s = 0.0;             ///< step time / ramp start [s] >= 0
  double duration_s = 0.0;         ///< ramp length [s] > 0 (0 for a step)
};

}  // namespace teleop::control::inputs
