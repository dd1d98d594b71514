// What the predictor learns about its plant (control/plant_adaptation.hpp) and its recovery from a
// non-finite prediction. Simulated Omni plants, deterministic; convergence asserted against the
// plant's true parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "control/plant_adaptation.hpp"
#include "control/predictor.hpp"
#include "poisonable_model.hpp"
#include "predictor_test_util.hpp"
#include "robots/robot_model.hpp"
#include "robots/scaled_mass_model.hpp"
#include "robots/simulated_robot.hpp"

namespace teleop::control {
namespace {

using namespace teleop::control::predictor_fixtures;

/// Persistent excitation: gravity hold at q0 plus three sinusoids per joint (amplitudes ~20 mN m).
JointVector excitation(const robots::RobotModel& m, int64_t k) {
  const double t = k * kTs;
  JointVector u = m.gravity(omni_q0());
  for (int j = 0; j < 3; ++j)
    u(j) += 0.008 * std::sin(2 * kPi * (0.4 + 0.3 * j) * t) + 0.006 * std::sin(2 * kPi * (1.7 + 0.5 * j) * t + j) +
            0.004 * std::sin(2 * kPi * 3.1 * t + 2 * j);
  return u;
}

robots::JointFriction plant_friction() {
  robots::JointFriction f;
  f.viscous = (JointVector(3) << 1e-3, 6e-4, 8e-4).finished();
  f.coulomb = (JointVector(3) << 4e-3, 2e-3, 3e-3).finished();
  f.coulomb_smoothing_velocity = 0.01;
  return f;
}

TEST(ParameterIdentifier, ConvergesToTheMassScaleAndFrictionOfTheSimulatedPlant) {
  const auto model = robots::make_robot_model("phantom_omni");
  const robots::ScaledMassModel true_model(robots::make_robot_model("phantom_omni"), 1.1);
  robots::SimulatedRobot plant(true_model, plant_friction());
  plant.set_state(omni_q0(), JointVector::Zero(3));
  ParameterIdentifier::Settings s;
  s.sample_time_s = kTs;
  ParameterIdentifier id(3, s, robots::JointFriction{});  // prior: s = 1, no friction
  ModelCorrection c;
  for (int64_t k = 0; k < 8000; ++k) {  // 8 s
    const JointState before = plant.state();
    const JointVector u = excitation(*model, k);
    plant.step(u, kTs);
    id.update(*model, c, before, plant.state(), u);
  }
  EXPECT_NEAR(c.mass_scale, 1.1, 2e-3);
  const auto f = plant_friction();
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(c.friction.viscous(j), f.viscous(j), 0.05 * f.viscous(j)) << "joint " << j;
    EXPECT_NEAR(c.friction.coulomb(j), f.coulomb(j), 0.05 * f.coulomb(j)) << "joint " << j;
  }
  EXPECT_GT(id.updates(), 7000);
}

TEST(ParameterIdentifier, IgnoresNonFiniteData) {
  const auto model = robots::make_robot_model("phantom_omni");
  ParameterIdentifier id(3, {}, robots::JointFriction{});
  ModelCorrection c;
  const JointState x{omni_q0(), JointVector::Zero(3)};
  JointState bad = x;
  bad.dq(1) = std::numeric_limits<double>::quiet_NaN();
  id.update(*model, c, x, bad, model->gravity(x.q));
  EXPECT_EQ(id.updates(), 0);
  EXPECT_DOUBLE_EQ(id.theta()(0), 1.0);
}

TEST(DisturbanceObserver, ConvergesToAConstantDisturbance) {
  const auto model = robots::make_robot_model("phantom_omni");
  robots::SimulatedRobot plant(*model);
  plant.set_state(omni_q0(), JointVector::Zero(3));
  const JointVector d = (JointVector(3) << 3e-3, -2e-3, 5e-3).finished();
  DisturbanceObserver obs(3, kTs, 0.05, model->limits().tau_max);
  ModelCorrection c;
  for (int64_t k = 0; k < 1000; ++k) {  // 1 s = 20 time constants
    const JointState before = plant.state();
    const JointVector u = excitation(*model, k);
    plant.step(u + d, kTs);
    obs.update(*model, c, before, plant.state(), u);
  }
  EXPECT_LT(max_abs(obs.estimate() - d), 1e-6) << obs.estimate().transpose();
  EXPECT_EQ(c.disturbance, obs.estimate());
}

using test::PoisonableOmni;

TEST(KrsticPredictor, RecoversFromANonFinitePredictionWithinOneHorizon) {
  for (const auto mode : {PredictorMode::forward_amortized, PredictorMode::incremental_trapezoid,
                          PredictorMode::forward_integration}) {
    PoisonableOmni model;
    const int n = 50;
    KrsticPredictor p(model, config(mode, n * kTs));
    KrsticPredictor reference(model, config(PredictorMode::forward_integration, n * kTs));
    const JointVector u_hold = model.gravity(omni_q0());
    p.reset(u_hold);
    reference.reset(u_hold);
    DelayedPlant plant(model, n, u_hold, omni_q0());
    int64_t non_finite = 0, last_off = -1;
    for (int64_t k = 0; k < 400; ++k) {
      model.poisoned = k >= 100 && k < 103;  // three ticks of a blown-up model
      const JointState rho = p.predict(plant.state());
      model.poisoned = false;
      const JointState exact = reference.predict(plant.state());
      if (!rho.q.allFinite() || !rho.dq.allFinite()) ++non_finite;
      if (state_error(rho, exact) > 1e-3) last_off = k;
      const JointVector u = open_loop_input(model, k);
      p.commit_input(u);
      reference.commit_input(u);
      plant.step(u);
    }
    EXPECT_EQ(non_finite, 0) << to_string(mode);  // the measured state stands in while it fails
    EXPECT_EQ(p.recoveries(), 1) << to_string(mode);  // one episode
    // Back on the exact prediction within one horizon of the last poisoned tick.
    EXPECT_LE(last_off, 102 + n) << to_string(mode);
  }
}

/// Omni behind a 500 ms input delay, plant masses off by `scale`, PD+G on the prediction; plant and
/// model with the Omni's nominal friction (as seed002_exp4).
double closed_loop_lag(PredictorAdaptation adaptation, double scale) {
  const auto model = robots::make_robot_model("phantom_omni");
  const robots::ScaledMassModel plant_model(robots::make_robot_model("phantom_omni"), scale);
  const int n = 500;
  PdGravityLaw law(*model, PdForm::tracking, {JointVector::Constant(3, 2.5), JointVector::Constant(3, 0.05)});
  auto c = config(PredictorMode::forward_amortized, n * kTs);
  c.adaptation = adaptation;
  c.friction = robots::nominal_friction("phantom_omni");
  PredictiveController ctrl(*model, c, std::ref(law));
  const JointVector u_hold = model->gravity(omni_q0());
  ctrl.predictor().reset(u_hold);
  // Until the first command arrives the plant holds itself (its own gravity), as the plant service's
  // safe stop does; the predictor assumes the model's gravity.
  DelayedPlant plant(plant_model, n, plant_model.gravity(omni_q0()), omni_q0(), c.friction);
  double lag = 0;
  for (int64_t k = 0; k < 12000; ++k) {
    const double t = k * kTs;
    const JointState x = plant.state();
    if (!x.q.allFinite()) return std::numeric_limits<double>::infinity();
    if (t >= 9.0) lag = std::max(lag, max_abs(x.q - ref_q(t - 0.5)));
    law.set_reference(ref_q(t), ref_dq(t));
    plant.step(ctrl.update(x));
  }
  return lag;
}

TEST(KrsticPredictor, IdentificationRemovesAMassErrorInClosedLoop) {
  const double none = closed_loop_lag(PredictorAdaptation::none, 1.1);
  const double identified = closed_loop_lag(PredictorAdaptation::identification, 1.1);
  std::printf("[closed loop Omni, h = 500 ms, masses +10 %%] lag error max: none %.3e rad, identification %.3e rad\n",
              none, identified);
  EXPECT_LT(identified, 3e-3);
  EXPECT_LT(10 * identified, none);
}

}  // namespace
}  // namespace teleop::control
