// Krstic input-delay predictor (seed 002 eqs. 3.1-3.17) in open loop against an in-process delayed
// plant: h = 0, accuracy of the modes, forward_amortized, set_horizon, drift, the API contract.
// Deterministic: no timing, no randomness. Figures are printed so docs/predictor.md can quote them.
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

// ------------------------------------------------------------------------------- (a) h = 0

TEST(KrsticPredictor, ZeroHorizonReturnsTheState) {
  const auto model = robots::make_robot_model("phantom_omni");
  for (const auto mode : kModes) {
    KrsticPredictor p(*model, config(mode, 0.0));
    p.reset(model->gravity(omni_q0()));
    DelayedPlant plant(*model, 0, model->gravity(omni_q0()), omni_q0());
    for (int64_t k = 0; k < 500; ++k) {
      const JointState x = plant.state();
      const JointState rho = p.predict(x);
      ASSERT_EQ(rho.q, x.q) << to_string(mode);
      ASSERT_EQ(rho.dq, x.dq) << to_string(mode);
      const JointVector u = open_loop_input(*model, k);
      p.commit_input(u);
      plant.step(u);
    }
    EXPECT_EQ(p.horizon_samples(), 0);
  }
}

// ------------------------------------------------------------------------------- (b) accuracy

/// Runs the open-loop input through a plant delayed by n and returns max |rho_k - x_{k+n}|.
double open_loop_prediction_error(PredictorMode mode, double h, int age_samples = 0) {
  const auto model = robots::make_robot_model("phantom_omni");
  const int n = static_cast<int>(std::lround(h / kTs));
  const JointVector u_hold = model->gravity(omni_q0());
  DelayedPlant plant(*model, n, u_hold, omni_q0());
  KrsticPredictor p(*model, config(mode, h));
  p.reset(u_hold);
  const int64_t ticks = 3000;
  std::vector<JointState> x(ticks + n + 1), rho(ticks);
  for (int64_t k = 0; k < ticks + n + 1; ++k) {
    x[k] = plant.state();
    if (k < ticks) {
      // The predictor sees a state age_samples old (the start holds still, so x_{<0} = x_0).
      const JointState& seen = x[static_cast<size_t>(std::max<int64_t>(0, k - age_samples))];
      rho[k] = p.predict(seen, k >= age_samples ? age_samples * kTs : k * kTs);
      p.commit_input(open_loop_input(*model, k));
    }
    plant.step(open_loop_input(*model, k));
  }
  double err = 0.0;
  for (int64_t k = 0; k < ticks; ++k) err = std::max(err, state_error(rho[k], x[k + n]));
  return err;
}

TEST(KrsticPredictor, OpenLoopAccuracyOrderingOfTheModes) {
  // Short horizons (the seed's characterised bound was 5 ms): forward < trapezoid << rectangle.
  for (const double h : {0.005, 0.05}) {
    const double e_rect = open_loop_prediction_error(PredictorMode::incremental_rectangle, h);
    const double e_trap = open_loop_prediction_error(PredictorMode::incremental_trapezoid, h);
    const double e_fwd = open_loop_prediction_error(PredictorMode::forward_integration, h);
    std::printf("[open loop h = %3.0f ms] max |rho_k - x_{k+n}| (rad, rad/s): forward %.3e  trapezoid %.3e  "
                "rectangle %.3e\n", h * 1e3, e_fwd, e_trap, e_rect);
    EXPECT_LT(e_fwd, 1e-10) << h;  // the same RK4 as the plant: equal to rounding
    EXPECT_LT(e_trap, 1e-4) << h;
    EXPECT_LE(e_fwd, e_trap) << h;
    EXPECT_LT(5 * e_trap, e_rect) << h;  // rectangle is first order, trapezoid second
  }
}

TEST(KrsticPredictor, LongHorizonIncrementalModesAreNotInternallyStableOnTheUndampedOmni) {
  // The incremental modes feed past predictions rho_i back into the sum: their error obeys
  // e'(t) = A (e(t) - e(t - h)) with A the OPEN-LOOP Jacobian (the committed u_i do not react to e).
  // The Omni has a free joint 1 and undamped gravity/spring oscillations on joints 2-3, so quadrature
  // errors are not damped out: the rectangle rule diverges, the trapezoid rule grows more slowly.
  // Forward integration does not reuse predictions and stays exact. Documented in docs/predictor.md.
  for (const double h : {0.2, 0.5}) {
    const double e_rect = open_loop_prediction_error(PredictorMode::incremental_rectangle, h);
    const double e_trap = open_loop_prediction_error(PredictorMode::incremental_trapezoid, h);
    const double e_fwd = open_loop_prediction_error(PredictorMode::forward_integration, h);
    std::printf("[open loop h = %3.0f ms] max |rho_k - x_{k+n}| (rad, rad/s): forward %.3e  trapezoid %.3e  "
                "rectangle %.3e\n", h * 1e3, e_fwd, e_trap, e_rect);
    EXPECT_LT(e_fwd, 1e-10) << h;
    EXPECT_LT(e_trap, e_rect) << h;
    EXPECT_GT(e_rect, 1.0) << h;  // the thesis's rule: unbounded growth (asserted so a change is noticed)
  }
}

TEST(KrsticPredictor, StateAgeExtendsTheHorizon) {
  const int age = 20;  // the state sample is 20 ms old
  const double e_fwd = open_loop_prediction_error(PredictorMode::forward_integration, 0.05, age);
  const double e_trap = open_loop_prediction_error(PredictorMode::incremental_trapezoid, 0.05, age);
  std::printf("[age 20 ms, h = 50 ms] forward %.3e  trapezoid %.3e\n", e_fwd, e_trap);
  EXPECT_LT(e_fwd, 1e-10);
  EXPECT_LT(e_trap, 1e-4);
}

// ------------------------------------------------------------------------------- (c') forward_amortized

TEST(KrsticPredictor, AmortizedForwardModeIsExactOpenLoopAtEveryHorizon) {
  // Its open-loop chain and its re-anchored integrations use the plant's own RK4 with the
  // inputs the plant will get: with an exact model it is as exact as forward integration.
  for (const double h : {0.005, 0.05, 0.5}) {
    const double e = open_loop_prediction_error(PredictorMode::forward_amortized, h);
    std::printf("[open loop h = %3.0f ms] forward_amortized max |rho_k - x_{k+n}| %.3e\n", h * 1e3, e);
    EXPECT_LT(e, 1e-9) << h;
  }
  EXPECT_LT(open_loop_prediction_error(PredictorMode::forward_amortized, 0.05, 20), 1e-9);  // with state age
}

TEST(KrsticPredictor, AmortizedForwardModeTracksWith500msDelayAndReanchorsEveryFewTicks) {
  const ClosedLoopResult amortized = closed_loop(true, PredictorMode::forward_amortized);
  const ClosedLoopResult fwd = closed_loop(true, PredictorMode::forward_integration);
  print("forward_amortized", amortized);
  ASSERT_TRUE(amortized.finite);
  EXPECT_LT(amortized.lag_err_max, 1e-3);
  EXPECT_EQ(amortized.end_stop_hits, 0);
  EXPECT_NEAR(amortized.lag_err_max, fwd.lag_err_max, 1e-6);  // the same prediction, cheaper

  // With s steps per tick a 500-sample window is caught up in ceil(500 / (s - 1)) ticks (default
  // s = 5: 125 ticks; s = 20: 27 ticks).
  const auto model = robots::make_robot_model("phantom_omni");
  const PredictorConfig c = config(PredictorMode::forward_amortized, 0.5);
  const int catch_up = (500 + c.amortized_steps_per_tick - 2) / (c.amortized_steps_per_tick - 1);
  KrsticPredictor p(*model, c);
  p.reset(model->gravity(omni_q0()));
  const JointState x{omni_q0(), JointVector::Zero(3)};
  for (int k = 0; k < 1 + catch_up * 10; ++k) {
    p.predict(x);
    p.commit_input(model->gravity(omni_q0()));
  }
  EXPECT_EQ(p.rebuilds(), 1);
  EXPECT_EQ(p.reanchors(), 10);
}

TEST(KrsticPredictor, HeldInputsOfSkippedTicksKeepThePredictionExact) {
  // An overrunning controller skips deadlines; the plant holds the last input over them. Recording
  // them with hold_input() keeps every mode's prediction equal to the plant's future state.
  const auto model = robots::make_robot_model("phantom_omni");
  const double h = 0.05;
  const int n = 50;
  for (const auto mode : {PredictorMode::forward_integration, PredictorMode::forward_amortized,
                          PredictorMode::incremental_trapezoid}) {
    const JointVector u_hold = model->gravity(omni_q0());
    DelayedPlant plant(*model, n, u_hold, omni_q0());
    KrsticPredictor p(*model, config(mode, h));
    p.reset(u_hold);
    std::vector<JointState> x, rho;
    std::vector<int64_t> predicted_at;
    JointVector u = u_hold;
    for (int64_t k = 0; k < 2000 + n; ++k) {
      x.push_back(plant.state());
      const bool skipped = k % 97 == 50 || k % 97 == 51;  // two deadlines missed now and then
      if (k < 2000) {
        if (skipped) {
          p.hold_input(1);
        } else {
          rho.push_back(p.predict(x.back()));
          predicted_at.push_back(k);
          u = open_loop_input(*model, k);
          p.commit_input(u);
        }
      }
      plant.step(u);  // skipped ticks: the plant gets the previous command again
    }
    double err = 0;
    for (std::size_t i = 0; i < rho.size(); ++i) err = std::max(err, state_error(rho[i], x[predicted_at[i] + n]));
    std::printf("[held inputs, h = 50 ms] %-22s max |rho_k - x_{k+n}| %.3e, held %lld\n",
                std::string(to_string(mode)).c_str(), err, static_cast<long long>(p.held_ticks()));
    EXPECT_GT(p.held_ticks(), 30);
    EXPECT_LT(err, mode == PredictorMode::incremental_trapezoid ? 1e-4 : 1e-9) << to_string(mode);
  }
}

// ------------------------------------------------------------------------------- (d) set_horizon

TEST(KrsticPredictor, SetHorizonChangesNAndKeepsPredicting) {
  const auto model = robots::make_robot_model("phantom_omni");
  const JointVector u_hold = model->gravity(omni_q0());
  KrsticPredictor trap(*model, config(PredictorMode::incremental_trapezoid, 0.05));
  KrsticPredictor rect(*model, config(PredictorMode::incremental_rectangle, 0.05));
  KrsticPredictor fwd(*model, config(PredictorMode::forward_integration, 0.05));
  for (auto* p : {&trap, &rect, &fwd}) p->reset(u_hold);
  DelayedPlant plant(*model, 50, u_hold, omni_q0());
  double worst = 0.0;
  for (int64_t k = 0; k < 4000; ++k) {
    if (k == 1000 || k == 2000 || k == 3000) {
      const double h = k == 1000 ? 0.08 : k == 2000 ? 0.02 : 0.0;
      for (auto* p : {&trap, &rect, &fwd}) p->set_horizon(h);
      EXPECT_EQ(trap.horizon_samples(), static_cast<int>(std::lround(h / kTs)));
    }
    const JointState x = plant.state();
    const JointState r_fwd = fwd.predict(x);
    const JointState r_trap = trap.predict(x);
    const JointState r_rect = rect.predict(x);
    EXPECT_EQ(trap.window_samples(), fwd.window_samples());
    worst = std::max(worst, state_error(r_trap, r_fwd));
    // Both see the same history; the plant keeps its 50 ms delay, so after a change the stored
    // terms no longer match the plant and the trapezoid departs from the exact integral (tens of
    // mrad over 1 s at 80 ms: the internal-instability mechanism of the long-horizon test).
    ASSERT_LT(state_error(r_trap, r_fwd), 0.1) << k;
    ASSERT_TRUE(r_rect.q.allFinite());
    const JointVector u = open_loop_input(*model, k);
    for (auto* p : {&trap, &rect, &fwd}) p->commit_input(u);
    plant.step(u);
    for (auto* p : {&trap, &rect}) {
      ASSERT_LT(state_error(p->window_sum(), p->window_sum_exact()), 1e-12) << k;
    }
  }
  EXPECT_EQ(trap.rebuilds(), 4);  // start + three changes
  EXPECT_EQ(trap.horizon_samples(), 0);
  std::printf("[set_horizon 50 -> 80 -> 20 -> 0 ms] max |rho_trap - rho_forward| %.3e\n", worst);
  EXPECT_THROW(trap.set_horizon(1.5), std::invalid_argument);
  EXPECT_THROW(trap.set_horizon(-0.1), std::invalid_argument);
}

// ------------------------------------------------------------------------------- (e) drift

TEST(KrsticPredictor, RunningSumStaysEqualToExactSumOverAMillionTicks) {
  const auto model = robots::make_robot_model("phantom_omni");
  const double h = 0.5;
  const PdGains gains{JointVector::Constant(3, 2.5), JointVector::Constant(3, 0.05)};
  PdGravityLaw law(*model, PdForm::tracking, gains);
  const JointVector u_hold = model->gravity(omni_q0());
  PredictiveController ctrl(*model, config(PredictorMode::incremental_trapezoid, h), std::ref(law));
  ctrl.predictor().reset(u_hold);
  // Observers fed the same states and inputs.
  KrsticPredictor rect(*model, config(PredictorMode::incremental_rectangle, h));
  KrsticPredictor rect_raw(*model, config(PredictorMode::incremental_rectangle, h, 1.0, false));
  KrsticPredictor trap_raw(*model, config(PredictorMode::incremental_trapezoid, h, 1.0, false));
  for (auto* p : {&rect, &rect_raw, &trap_raw}) p->reset(u_hold);
  DelayedPlant plant(*model, 500, u_hold, omni_q0());
  double d_trap = 0, d_rect = 0, d_rect_raw = 0, d_trap_raw = 0;
  const int64_t ticks = 1'000'000;
  for (int64_t k = 0; k < ticks; ++k) {
    const double t = k * kTs;
    const JointState x = plant.state();
    law.set_reference(ref_q(t), ref_dq(t));
    const JointVector u = ctrl.update(x);
    for (auto* p : {&rect, &rect_raw, &trap_raw}) {
      p->predict(x);
      p->commit_input(u);
    }
    plant.step(u);
    if (k % 997 == 0 || k == ticks - 1) {
      const auto& tp = ctrl.predictor();
      d_trap = std::max(d_trap, state_error(tp.window_sum(), tp.window_sum_exact()));
      d_rect = std::max(d_rect, state_error(rect.window_sum(), rect.window_sum_exact()));
      d_rect_raw = std::max(d_rect_raw, state_error(rect_raw.window_sum(), rect_raw.window_sum_exact()));
      d_trap_raw = std::max(d_trap_raw, state_error(trap_raw.window_sum(), trap_raw.window_sum_exact()));
    }
  }
  std::printf("[1e6 ticks, h = 500 ms] max |running - exact sum|: trapezoid %.3e rectangle %.3e (guarded); "
              "without guard: trapezoid %.3e rectangle %.3e; resyncs %lld\n", d_trap, d_rect, d_trap_raw,
              d_rect_raw, static_cast<long long>(ctrl.predictor().resyncs()));
  EXPECT_LT(d_trap, 1e-9);
  EXPECT_LT(d_rect, 1e-9);
  EXPECT_GE(ctrl.predictor().resyncs(), ticks / 500 - 2);  // once per window length
  EXPECT_EQ(ctrl.predictor().ticks(), ticks);
}

// ------------------------------------------------------------------------------- API contract

TEST(KrsticPredictor, ValidatesConfigurationAndCallOrder) {
  const auto model = robots::make_robot_model("phantom_omni");
  EXPECT_THROW(KrsticPredictor(*model, config(PredictorMode::incremental_trapezoid, 0.1, 0.05)),
               std::invalid_argument);
  PredictorConfig bad = config(PredictorMode::incremental_trapezoid, 0.1);
  bad.sample_time_s = 0.0;
  EXPECT_THROW(KrsticPredictor(*model, bad), std::invalid_argument);
  KrsticPredictor p(*model, config(PredictorMode::incremental_trapezoid, 0.1, 0.2));
  EXPECT_EQ(p.horizon_samples(), 100);
  EXPECT_THROW(p.commit_input(JointVector::Zero(3)), std::logic_error);
  const JointState x{omni_q0(), JointVector::Zero(3)};
  p.predict(x);
  EXPECT_THROW(p.commit_input(JointVector::Zero(2)), std::invalid_argument);
  p.predict(x);  // a missed commit holds the last input
  EXPECT_EQ(p.ticks(), 1);
  p.predict(x, 0.5);  // h + age beyond max_horizon_s: clamped and counted
  EXPECT_EQ(p.clamped_ticks(), 1);
  EXPECT_EQ(p.window_samples(), 200);
}

}  // namespace
}  // namespace teleop::control
