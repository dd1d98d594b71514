// Step experiments of seed 000 chapter 4, offline (common/control/step_experiment.hpp): step_metrics()
// on analytic responses, then the seed's four nonlinear 4B-SPM experiments (plus the exact-settling
// design) under the discrete state feedback designed on the linearisation at theta = 0.
// Each test prints its figures; StepSeedExperiments.Table prints them all as one Markdown table.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/model_linearization.hpp"
#include "control/state_feedback_design.hpp"
#include "control/state_space.hpp"
#include "control/step_experiment.hpp"

namespace teleop::control {
namespace {

using cd = std::complex<double>;

VectorXd vec(std::initializer_list<double> v) {
  VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

// ------------------------------------------------------------------------------- step_metrics

TEST(StepMetrics, FirstOrderBothSigns) {
  // Joint 1: 0 -> 1 with y = 1 - e^(-t/tau); joint 2: 1 -> -1, the mirror. 5 % settling at tau ln 20.
  const double tau = 0.5, dt = 1e-4, t0 = 2.0;  // the step is applied at t0 = t.front()
  std::vector<double> t;
  std::vector<VectorXd> q;
  for (int k = 0; k <= 50000; ++k) {
    const double s = k * dt, y = 1.0 - std::exp(-s / tau);
    t.push_back(t0 + s);
    q.push_back(vec({y, 1.0 - 2.0 * y}));
  }
  const StepMetrics m = step_metrics(t, q, vec({0.0, 1.0}), vec({1.0, -1.0}));
  const double ts = tau * std::log(20.0);
  std::printf("first order tau = %.2f s: settling %.9f / %.9f s (exact %.9f), overshoot %.3g / %.3g, e_ss %.3g, %s\n",
              tau, m.settling_time_s[0], m.settling_time_s[1], ts, m.overshoot[0], m.overshoot[1],
              m.steady_state_error_rad[0], m.outcome.c_str());
  EXPECT_NEAR(m.settling_time_s[0], ts, 1e-6);  // linear interpolation: O(dt^2) error
  EXPECT_NEAR(m.settling_time_s[1], ts, 1e-6);
  EXPECT_EQ(m.overshoot[0], 0.0);
  EXPECT_EQ(m.overshoot[1], 0.0);
  EXPECT_NEAR(m.steady_state_error_rad[0], std::exp(-10.0), 1e-12);
  EXPECT_NEAR(m.steady_state_error_rad[1], 2.0 * std::exp(-10.0), 1e-12);
  EXPECT_TRUE(m.stable);
  EXPECT_EQ(m.outcome, "settled");
}

TEST(StepMetrics, SecondOrderUnderdampedSettlingAndOvershoot) {
  // y = 1 - e^(-zeta wn t) (cos wd t + zeta / sqrt(1 - zeta^2) sin wd t): overshoot exp(-pi zeta / sqrt(1 - zeta^2));
  // the 5 % settling time of the same poles from settling_time() (exact, matrix exponential + bisection).
  const double zeta = 0.3, wn = 2.0, dt = 1e-4;
  const double sigma = zeta * wn, wd = wn * std::sqrt(1.0 - zeta * zeta);
  std::vector<double> t;
  std::vector<VectorXd> q;
  for (int k = 0; k <= 150000; ++k) {
    const double s = k * dt;
    const double y = 1.0 - std::exp(-sigma * s) * (std::cos(wd * s) + sigma / wd * std::sin(wd * s));
    t.push_back(s);
    q.push_back(vec({0.2 * y}));  // a step of 0.2 rad
  }
  VectorXcd poles(2);
  poles << cd(-sigma, wd), cd(-sigma, -wd);
  const double ts = settling_time(poles), mp = std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));
  const StepMetrics m = step_metrics(t, q, vec({0.0}), vec({0.2}));
  std::printf("second order zeta = %.1f wn = %.1f: settling %.9f s (exact %.9f), overshoot %.9f (exact %.9f)\n", zeta,
              wn, m.settling_time_s[0], ts, m.overshoot[0], mp);
  EXPECT_NEAR(m.settling_time_s[0], ts, 1e-6);
  EXPECT_NEAR(m.overshoot[0], mp, 1e-7);  // the sampled peak is within O(dt^2) of the true one
  EXPECT_NEAR(m.overshoot[0], overshoot(poles), 1e-7);
  EXPECT_TRUE(m.stable);
}

TEST(StepMetrics, NeverSettlingZeroStepAndErrors) {
  std::vector<double> t;
  std::vector<VectorXd> q;
  for (int k = 0; k <= 1000; ++k) {
    t.push_back(k * 0.01);
    q.push_back(vec({1.0 - std::cos(t.back()), 0.0}));  // undamped, and a joint with no step
  }
  const StepMetrics m = step_metrics(t, q, vec({0.0, 0.0}), vec({1.0, 0.0}));
  EXPECT_TRUE(std::isinf(m.settling_time_s[0]));
  EXPECT_NEAR(m.overshoot[0], 1.0, 1e-4);
  EXPECT_EQ(m.settling_time_s[1], 0.0);
  EXPECT_FALSE(m.stable);
  EXPECT_EQ(m.outcome, "not settled (joint 1 outside the band at the end)");
  EXPECT_THROW(step_metrics(t, q, vec({0.0}), vec({1.0, 0.0})), std::invalid_argument);
  EXPECT_THROW(step_metrics(t, q, vec({0.0, 0.0}), vec({1.0, 0.0}), 1.5), std::invalid_argument);
  EXPECT_THROW(step_metrics({0.0, 0.0}, {vec({0.0}), vec({0.0})}, vec({0.0}), vec({1.0})), std::invalid_argument);
  q.back()(0) = std::numeric_limits<double>::quiet_NaN();
  const StepMetrics n = step_metrics(t, q, vec({0.0, 0.0}), vec({1.0, 0.0}));
  EXPECT_FALSE(n.stable);
  EXPECT_EQ(n.outcome, "non-finite response");
}

// ------------------------------------------------------------------------------- seed experiments

constexpr double kTs = 2.5;

struct Experiment {
  const char* id;
  Spm4bDesign design;
  Eigen::Vector3d step;
};

Experiment experiment(int i) {
  const Eigen::Vector3d small(0.1, 0.1, -0.1), large(0.7, 0.7, -0.7);
  const Spm4bDesign crit{PoleSetKind::critically_damped, kTs, 0.0, 0.05};
  const Spm4bDesign under{PoleSetKind::underdamped, kTs, 0.4, 0.05};
  const Spm4bDesign exact{PoleSetKind::exact_settling, kTs, 0.0, 0.05};
  switch (i) {
    case 1: return {"1", crit, small};
    case 2: return {"2", crit, large};
    case 3: return {"3", under, small};
    case 4: return {"4", under, large};
    default: return {"5", exact, small};
  }
}

/// Each experiment runs once per process (the table test reuses the results of the others).
const Spm4bStepResult& result(int i) {
  static std::map<int, Spm4bStepResult> cache;
  auto it = cache.find(i);
  if (it == cache.end()) {
    const Experiment e = experiment(i);
    it = cache.emplace(i, run_spm4b_step(e.design, e.step)).first;
  }
  return it->second;
}

std::string seconds(double v) {
  if (std::isinf(v)) return "never";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

void print_header() {
  std::printf("| # | design | step (rad) | joint | t_s (s) | overshoot | e_ss (rad) | linear t_s (s) | linear overshoot | "
              "outcome |\n|---|---|---|---|---|---|---|---|---|---|\n");
}

void print_rows(int i) {
  const Experiment e = experiment(i);
  const Spm4bStepResult& r = result(i);
  for (std::size_t j = 0; j < 3; ++j) {
    std::printf("| %s | %s | (%.1f, %.1f, %.1f) | theta%zu | %s | %.4f | %.2e | %s | %.4f | %s |\n", e.id,
                describe(r.design).c_str(), r.step(0), r.step(1), r.step(2), j + 1,
                seconds(r.metrics.settling_time_s[j]).c_str(), r.metrics.overshoot[j],
                r.metrics.steady_state_error_rad[j], seconds(r.linear.settling_time_s[j]).c_str(),
                r.linear.overshoot[j], j == 0 ? r.metrics.outcome.c_str() : "");
  }
}

void print_summary(int i) {
  const Spm4bStepResult& r = result(i);
  std::printf("experiment %d, %s: block prediction t_s = %.4f s, overshoot %.4f; min inverse condition of A %.3e; "
              "%zu samples; final theta (%.5f, %.5f, %.5f)\n",
              i, describe(r.design).c_str(), r.predicted_settling_time_s, r.predicted_overshoot,
              r.min_inverse_condition, r.t.size(), r.theta.back()(0), r.theta.back()(1), r.theta.back()(2));
  print_header();
  print_rows(i);
}

TEST(LinearStepResponse, DesignThroughJsonPredictsTheSameAsTheOfflineExperiment) {
  // What the analysis does with a controller's loop.json: design -> json -> design -> linear loop.
  const Spm4bStepResult& r = result(3);
  std::vector<double> tau0;
  const LinearModel lin = linearize_named("spm4b", {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, tau0);
  StateFeedbackDesignSpec spec;
  spec.poles = r.design;
  const StateFeedbackDesign d = design_state_feedback(lin, spec, 1e-3);
  const StateFeedbackDesign back = design_from_json(nlohmann::json::parse(to_json(d).dump()));
  EXPECT_LT((back.K - d.K).cwiseAbs().maxCoeff(), 1e-12 * d.K.cwiseAbs().maxCoeff());
  const StepMetrics m = linear_step_response(back, 1e-3, VectorXd::Zero(3), r.step, 10.0, 0.05);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(m.settling_time_s[j], r.linear.settling_time_s[j], 1e-9) << j;
    EXPECT_NEAR(m.overshoot[j], r.linear.overshoot[j], 1e-9) << j;
  }
  for (std::size_t j = 0; j < 3; ++j) EXPECT_LT(m.steady_state_error_rad[j], 1e-6) << j;  // integral action
  EXPECT_THROW((void)design_from_json(nlohmann::json::object()), std::invalid_argument);
  nlohmann::json bad = to_json(d);
  bad["K"] = nlohmann::json::array({nlohmann::json::array({1.0, 2.0})});
  EXPECT_THROW((void)design_from_json(bad), std::invalid_argument);
}

TEST(StepSeedExperiments, Exp1CriticallyDampedSmallStepSettlesAsPredicted) {
  const Spm4bStepResult& r = result(1);
  print_summary(1);
  ASSERT_EQ(r.status, robots::spm4b::StepStatus::kOk);
  EXPECT_TRUE(r.metrics.stable) << r.metrics.outcome;
  EXPECT_NEAR(r.predicted_settling_time_s, 2.55, 0.02);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(r.metrics.settling_time_s[j], r.predicted_settling_time_s, 0.03 * r.predicted_settling_time_s) << j;
    EXPECT_LT(r.metrics.steady_state_error_rad[j], 1e-4) << j;
  }
}

TEST(StepSeedExperiments, Exp2CriticallyDampedLargeStep) {
  const Spm4bStepResult& r = result(2);
  print_summary(2);
  // The seed reports theta2 too slow (~3.5 s). This model settles (about 2.49-2.55 s here); what is robust is
  // that the path runs much closer to the Type-II singularity (near 0.797 rad along (1, 1, -1)) than exp. 1.
  ASSERT_EQ(r.status, robots::spm4b::StepStatus::kOk) << r.metrics.outcome;
  EXPECT_TRUE(r.metrics.stable) << r.metrics.outcome;
  EXPECT_LT(r.min_inverse_condition, 0.5 * result(1).min_inverse_condition);
  for (std::size_t j = 0; j < 3; ++j)
    EXPECT_NEAR(r.metrics.settling_time_s[j], r.predicted_settling_time_s, 0.1 * r.predicted_settling_time_s) << j;
}

TEST(StepSeedExperiments, Exp3UnderdampedSmallStepMeetsOvershoot) {
  const Spm4bStepResult& r = result(3);
  print_summary(3);
  ASSERT_EQ(r.status, robots::spm4b::StepStatus::kOk);
  EXPECT_TRUE(r.metrics.stable) << r.metrics.outcome;
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(r.metrics.overshoot[j], r.predicted_overshoot, 0.03) << j;
    EXPECT_LT(r.metrics.steady_state_error_rad[j], 1e-4) << j;
  }
}

TEST(StepSeedExperiments, Exp4UnderdampedLargeStep) {
  const Spm4bStepResult& r = result(4);
  print_summary(4);
  // The seed: never stabilises. Here the overshoot carries theta3 past the Type-II singularity, which the
  // simulator flags (at about 0.74 s): the run stops there, unsettled.
  EXPECT_EQ(r.status, robots::spm4b::StepStatus::kTypeIISingularity) << r.metrics.outcome;
  EXPECT_FALSE(r.metrics.stable);
  EXPECT_GT(r.stop_time_s, 0.0);
  EXPECT_LT(r.stop_time_s, 5.0);
  EXPECT_EQ(r.metrics.outcome.rfind("singularity at t = ", 0), 0u) << r.metrics.outcome;
}

TEST(StepSeedExperiments, Exp5ExactSettlingSmallStep) {
  const Spm4bStepResult& r = result(5);
  print_summary(5);
  ASSERT_EQ(r.status, robots::spm4b::StepStatus::kOk);
  EXPECT_TRUE(r.metrics.stable) << r.metrics.outcome;
  for (std::size_t j = 0; j < 3; ++j) EXPECT_NEAR(r.metrics.settling_time_s[j], kTs, 0.03 * kTs) << j;
}

TEST(StepSeedExperiments, Table) {
  std::printf("\nSeed 000 step experiments, nonlinear 4B-SPM, 1 kHz discrete state feedback with integral action, "
              "10 s, +/-5 %% band\n");
  print_header();
  for (int i = 1; i <= 5; ++i) print_rows(i);
  // What the table claims holds row by row: a run called stable settled every joint within the
  // run, and one that did not names why (unsettled or a singularity).
  for (int i = 1; i <= 5; ++i) {
    const Spm4bStepResult& r = result(i);
    bool all_settled = true;
    for (std::size_t j = 0; j < 3; ++j) all_settled = all_settled && std::isfinite(r.metrics.settling_time_s[j]);
    EXPECT_EQ(r.metrics.stable, all_settled && r.status == robots::spm4b::StepStatus::kOk)
        << "experiment " << i << ": " << r.metrics.outcome;
    EXPECT_FALSE(r.metrics.outcome.empty()) << "experiment " << i;
  }
}

TEST(StepSeedExperiments, BadArgumentsAreRefused) {
  EXPECT_THROW(run_spm4b_step(Spm4bDesign{}, Eigen::Vector3d(0.1, 0.1, -0.1), 0.0), std::invalid_argument);
  EXPECT_THROW(run_spm4b_step(Spm4bDesign{}, Eigen::Vector3d(0.1, 0.1, -0.1), 1.0, -1e-3), std::invalid_argument);
}

}  // namespace
}  // namespace teleop::control
