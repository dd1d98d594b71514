// Krstic input-delay predictor (seed 002) in closed loop: PD+G on the Omni behind 50 and 500 ms of
// input delay, with and without the predictor. Deterministic: no timing, no randomness. Figures are
// printed so docs/predictor.md can quote them.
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
#include "predictor_test_util.hpp"

namespace teleop::control {
namespace {

using namespace teleop::control::predictor_fixtures;

// ------------------------------------------------------------------------------- (c) closed loop

struct ClosedLoopResult {
  double lag_err_max = 0;  ///< max_j |q_j(t) - qd_j(t - h)| over t in [3, 10] s [rad]
  double raw_err_max = 0;  ///< max_j |q_j(t) - qd_j(t)| over the same span [rad]
  int64_t end_stop_hits = 0;
  bool finite = true;
};

JointVector ref_q(double t) {
  const double w = 2 * kPi / 6.0;
  JointVector q = omni_q0();
  q(0) += 0.3 * std::sin(w * t);
  q(1) += 0.15 * std::sin(w * t + 0.5);
  q(2) += 0.2 * std::sin(w * t + 1.0);
  return q;
}
JointVector ref_dq(double t) {
  const double w = 2 * kPi / 6.0;
  JointVector dq(3);
  dq << 0.3 * w * std::cos(w * t), 0.15 * w * std::cos(w * t + 0.5), 0.2 * w * std::cos(w * t + 1.0);
  return dq;
}

/// Omni, PD+G tracking form Kp 2.5 Kd 0.05, 500 ms input delay; with_predictor = false sends
/// k(x(t)) uncompensated.
ClosedLoopResult closed_loop(bool with_predictor, PredictorMode mode, double h = 0.5, double t_end = 10.0) {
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

void print(const char* name, const ClosedLoopResult& r, double h = 0.5) {
  std::printf("[closed loop Omni, h = %3.0f ms] %-22s lag error max %.3e rad  raw error max %.3e rad  "
              "end-stop hits %lld%s\n", h * 1e3, name, r.lag_err_max, r.raw_err_max, static_cast<long long>(r.end_stop_hits),
              r.finite ? "" : "  (diverged)");
}

TEST(KrsticPredictor, ClosedLoopOmniWith500msDelay) {
  const ClosedLoopResult none = closed_loop(false, PredictorMode::forward_integration);
  const ClosedLoopResult fwd = closed_loop(true, PredictorMode::forward_integration);
  const ClosedLoopResult trap = closed_loop(true, PredictorMode::incremental_trapezoid);
  const ClosedLoopResult rect = closed_loop(true, PredictorMode::incremental_rectangle);
  print("no prediction", none);
  print("forward_integration", fwd);
  print("incremental_trapezoid", trap);
  print("incremental_rectangle", rect);
  // Without prediction the 500 ms delay destroys tracking (the loop limit-cycles on the end stops).
  EXPECT_TRUE(!none.finite || none.lag_err_max > 0.1);
  // With the exact-model forward predictor the lag-compensated error after 3 s is small.
  ASSERT_TRUE(fwd.finite);
  EXPECT_LT(fwd.lag_err_max, 1e-3);
  EXPECT_EQ(fwd.end_stop_hits, 0);
  // Outcome of the incremental modes at 500 ms (see the open-loop test for why): both lose the
  // plant. Asserted as observed so that an improvement or regression is noticed.
  EXPECT_TRUE(!trap.finite || trap.lag_err_max > 0.1);
  EXPECT_TRUE(!rect.finite || rect.lag_err_max > 0.1);
}

TEST(KrsticPredictor, ClosedLoopOmniWith50msDelay) {
  const ClosedLoopResult none = closed_loop(false, PredictorMode::forward_integration, 0.05);
  const ClosedLoopResult fwd = closed_loop(true, PredictorMode::forward_integration, 0.05);
  const ClosedLoopResult trap = closed_loop(true, PredictorMode::incremental_trapezoid, 0.05);
  const ClosedLoopResult rect = closed_loop(true, PredictorMode::incremental_rectangle, 0.05);
  print("no prediction", none, 0.05);
  print("forward_integration", fwd, 0.05);
  print("incremental_trapezoid", trap, 0.05);
  print("incremental_rectangle", rect, 0.05);
  ASSERT_TRUE(fwd.finite);
  ASSERT_TRUE(trap.finite);
  EXPECT_LT(fwd.lag_err_max, 1e-3);
  EXPECT_LT(trap.lag_err_max, 1e-3);
  EXPECT_LT(10 * fwd.lag_err_max, none.lag_err_max);
}

}  // namespace
}  // namespace teleop::control
