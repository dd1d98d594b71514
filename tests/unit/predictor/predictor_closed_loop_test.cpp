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
