#pragma once
// Shared pieces of the predictor tests: a plant behind an n-tick input delay, configurations, inputs,
// the closed loop.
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
  DelayedPlant(const robots::RobotModel& model, int n, const JointVector& u_hold, const JointVector& q0,
               const robots::JointFriction& friction = {})
      : robot_(model, friction), fifo_(static_cast<size_t>(n), u_hold) {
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

// Closed loop: PD+G on the Omni behind an n-tick input delay, with or without the predictor.

struct ClosedLoopResult {
  double lag_err_max = 0;  ///< max_j |q_j(t) - qd_j(t - h)| over t in [3, 10] s [rad]
  double raw_err_max = 0;  ///< max_j |q_j(t) - qd_j(t)| over the same span [rad]
  int64_t end_stop_hits = 0;
  bool finite = true;
};

inline JointVector ref_q(double t) {
  const double w = 2 * kPi / 6.0;
  JointVector q = omni_q0();
  q(0) += 0.3 * std::sin(w * t);
  q(1) += 0.15 * std::sin(w * t + 0.5);
  q(2) += 0.2 * std::sin(w * t + 1.0);
  return q;
}
inline JointVector ref_dq(double t) {
  const double w = 2 * kPi / 6.0;
  JointVector dq(3);
  dq << 0.3 * w * std::cos(w * t), 0.15 * w * std::cos(w * t + 0.5), 0.2 * w * std::cos(w * t + 1.0);
  return dq;
}

/// Omni, PD+G tracking form Kp 2.5 Kd 0.05, 500 ms input delay; with_predictor = false sends
/// k(x(t)) uncompensated.
inline ClosedLoopResult closed_loop(bool with_predictor, PredictorMode mode, double h = 0.5, double t_end = 10.0) {
  const auto model = robots::make_robot_model("phantom_omni");
  const int n = static_cast<int>(std::lround(h / kTs));
  const PdGains gains{JointVector::Constant(3, 2.5), JointVector::Constant(3, 0.05)};
  PdGravityLaw law(*model, PdForm::tracking, gains);
  const JointVector u_hold = model->gravity(omni_q0());
  PredictiveController ctrl(*model, config(mode, h), std::ref(law));
  ctrl.predictor().reset(u_hold);
  DelayedPlant plant(*model, n, u_hold, omni_q0());
  ClosedLoopResult r;
  const auto ticks = static_cast<int64_t>(std::lround(t_end / kTs));
  for (int64_t k = 0; k < ticks; ++k) {
    const double t = k * kTs;
    const JointState x = plant.state();
    if (!x.q.allFinite() || !x.dq.allFinite()) {
      r.finite = false;
      break;
    }
    if (t >= 3.0) {
      r.lag_err_max = std::max(r.lag_err_max, max_abs(x.q - ref_q(t - h)));
      r.raw_err_max = std::max(r.raw_err_max, max_abs(x.q - ref_q(t)));
    }
    law.set_reference(ref_q(t), ref_dq(t));
    JointVector u;
    if (with_predictor) {
      u = ctrl.update(x);
    } else {
      u = model->saturate(law(x));
    }
    plant.step(u);
  }
  r.end_stop_hits = plant.end_stop_hits();
  return r;
}

inline void print(const char* name, const ClosedLoopResult& r, double h = 0.5) {
  std::printf("[closed loop Omni, h = %3.0f ms] %-22s lag error max %.3e rad  raw error max %.3e rad  "
              "end-stop hits %lld%s\n", h * 1e3, name, r.lag_err_max, r.raw_err_max, static_cast<long long>(r.end_stop_hits),
              r.finite ? "" : "  (diverged)");
}

}  // namespace teleop::control::predictor_fixtures
