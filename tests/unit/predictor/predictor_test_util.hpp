#pragma once
// Shared pieces of the predictor tests: a plant behind an n-tick input delay, configurations, inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <stdexcept>
#include <vector>

#include "control/pd_gravity.hpp"
#include "control/predictor.hpp"
#include "robots/robot_model.hpp"
#include "robots/simulated_robot.hpp"

namespace teleop::control::predictor_fixtures {

inline constexpr double kTs = 1e-3;
inline constexpr double kPi = 3.14159265358979323846;

/// A plant whose input reaches it n ticks late: u_k acts over [t_{k+n}, t_{k+n+1}).
class DelayedPlant {
 public:
  DelayedPlant(const robots::RobotModel& model, int n, const JointVector& u_hold, const JointVector& q0)
      : robot_(model), fifo_(static_cast<size_t>(n), u_hold) {
    robot_.set_state(q0, JointVector::Zero(model.dof()));
    robot_.set_end_stops(true);
  }
  /// Sends u at this tick and advances the plant by one sample.
  void step(const JointVector& u) {
    fifo_.push_back(u);
    const JointVector applied = fifo_.front();
    fifo_.pop_front();
    robot_.step(applied, kTs);
  }
  JointState state() const { return robot_.state(); }
  int64_t end_stop_hits() const { return robot_.end_stop_hits(); }

 private:
  robots::SimulatedRobot robot_;
  std::deque<JointVector> fifo_;
};

inline double max_abs(const JointVector& v) { return v.cwiseAbs().maxCoeff(); }
inline double state_error(const JointState& a, const JointState& b) {
  return std::max(max_abs(a.q - b.q), max_abs(a.dq - b.dq));
}

inline PredictorConfig config(PredictorMode mode, double h, double max_h = 1.0, bool guard = true) {
  PredictorConfig c;
  c.sample_time_s = kTs;
  c.horizon_s = h;
  c.max_horizon_s = max_h;
  c.mode = mode;
  c.drift_guard = guard;
  return c;
}

inline const PredictorMode kModes[] = {PredictorMode::incremental_rectangle, PredictorMode::incremental_trapezoid,
                                PredictorMode::forward_integration};

inline JointVector omni_q0() { return (JointVector(3) << 0.0, 0.1, 0.0).finished(); }

/// Open-loop input: gravity hold at q0 plus small cosines (the Omni oscillates around q0).
inline JointVector open_loop_input(const robots::RobotModel& m, int64_t k) {
  const double t = k * kTs;
  JointVector u = m.gravity(omni_q0());
  u(0) += 0.004 * std::cos(2 * kPi * 0.7 * t);
  u(1) += 0.006 * std::cos(2 * kPi * 1.3 * t);
  u(2) += 0.005 * std::cos(2 * kPi * 0.9 * t + 0.4);
  return u;
}

}  // namespace teleop::control::predictor_fixtures
