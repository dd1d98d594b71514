// Seed 000's step experiments on the 4B-SPM over real processes: a joint-space station, a 1 kHz
// controller (state feedback with integral action designed at start-up, or computed torque) and the
// plant simulating the closed-chain mechanism, talking over DDS. Assertions read summary.json's
// step_response (analysis/step_response.hpp) and the plant's log.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

#include "process.hpp"
#include "runfolder/schema.hpp"

namespace teleop::itest {
namespace {

const nlohmann::json& step_of(const Run& run) { return run.summary["step_response"]["spm"]; }

/// Launches, checks the run completed with every service exiting cleanly, and prints the figures
/// that go in the closing note.
Run run_experiment(const std::string& scenario) {
  Run run = launch_seed(scenario);
  EXPECT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  EXPECT_EQ(run.summary["run"]["status"], "completed") << run.summary["run"].dump(2);
  nlohmann::json shown = step_of(run);
  shown.erase("design");  // A, B, K: in the run folder's summary.json
  std::cout << scenario << ": " << shown.dump() << std::endl;
  return run;
}

double worst_settling(const nlohmann::json& step) {
  double worst = 0;
  for (const auto& ts : step["settling_time_s"]) worst = std::max(worst, ts.is_null() ? INFINITY : ts.get<double>());
  return worst;
}

double worst_overshoot(const nlohmann::json& step) {
  double worst = 0;
  for (const auto& os : step["overshoot"]) worst = std::max(worst, os.get<double>());
  return worst;
}

/// Every joint settled with no steady-state error, nothing rejected, no fault; the response as a
/// whole (its slowest joint) settled within `rel` of `expected_s`.
void expect_settled_near(const Run& run, double expected_s, double rel) {
  const auto& step = step_of(run);
  ASSERT_TRUE(step.is_object()) << run.summary.dump(2).substr(0, 2000);
  EXPECT_TRUE(step["stable"].get<bool>()) << step["outcome"];
  EXPECT_TRUE(step["fault"].is_null());
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_FALSE(step["settling_time_s"][i].is_null()) << "joint " << i << ": " << step["outcome"];
    // Integral action: no steady-state error beyond a small fraction of the band (0.05 x 0.1 rad = 5 mrad).
    EXPECT_LT(step["steady_state_error_rad"][i].get<double>(), 1e-3) << "joint " << i;
  }
  EXPECT_NEAR(worst_settling(step), expected_s, rel * expected_s);
  for (const auto& [svc, samples] : run.summary["samples"].items()) {
    const nlohmann::json rejected = samples.value("rejected", nlohmann::json::object());  // a copy: keep it alive
    for (const auto& [topic, n] : rejected.items()) EXPECT_EQ(n.get<int>(), 0) << svc << " " << topic;
  }
}

/// The design's own linear closed loop on this step (summary step_response.linear_prediction): its
/// slowest joint's settling time.
double linear_prediction(const Run& run) {
  const auto& lin = step_of(run)["linear_prediction"];
  EXPECT_TRUE(lin.contains("settling_time_s")) << lin.dump();
  return worst_settling(lin);
}

TEST(Seed000, Exp1CriticallyDampedSmallStepSettlesWhereItsLinearLoopPredicts) {
  const auto run = run_experiment("seed000_exp1");
  const auto& design = step_of(run)["design"];
  ASSERT_TRUE(design.is_object());
  // The seed's rule: sigma = 4.73/ts, third pole at 12 sigma -> about 2.55 s for ts = 2.5 s.
  EXPECT_NEAR(design["predicted_settling_time_s"].get<double>(), 2.55, 0.01);
  const double predicted = linear_prediction(run);
  EXPECT_NEAR(predicted, design["predicted_settling_time_s"].get<double>(), 0.01);
  expect_settled_near(run, predicted, 0.03);
  EXPECT_LT(worst_overshoot(step_of(run)), 0.01);
}

TEST(Seed000, Exp3UnderdampedSmallStepSettlesAndOvershootsAsDesigned) {
  const auto run = run_experiment("seed000_exp3");
  const auto& step = step_of(run);
  expect_settled_near(run, linear_prediction(run), 0.03);
  // The response's overshoot (its largest joint) within 3 points of the designed Mp = 0.4; each
  // joint within 3 points of what the linear loop predicts for it (the seed's rule gives 0.38).
  EXPECT_NEAR(worst_overshoot(step), 0.4, 0.03);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(step["overshoot"][i].get<double>(), step["linear_prediction"]["overshoot"][i].get<double>(), 0.03)
        << "joint " << i;
}

TEST(Seed000, Exp1ExactRuleSettlesAtTs) {
  const auto run = run_experiment("seed000_exp1_exact");
  EXPECT_NEAR(step_of(run)["design"]["predicted_settling_time_s"].get<double>(), 2.5, 1e-6);
  expect_settled_near(run, 2.5, 0.03);
}

TEST(Seed000, Exp3ExactRuleSettlesAtTsAndOvershootsAsDesigned) {
  const auto run = run_experiment("seed000_exp3_exact");
  const auto& step = step_of(run);
  EXPECT_NEAR(step["design"]["predicted_settling_time_s"].get<double>(), 2.5, 1e-6);
  expect_settled_near(run, 2.5, 0.03);
  EXPECT_NEAR(worst_overshoot(step), 0.4, 0.03);
}

TEST(Seed000, ComputedTorqueLargeStepSettlesWithin2_5s) {
  const auto run = run_experiment("seed000_computed_torque");
  const auto& step = step_of(run);
  EXPECT_TRUE(step["stable"].get<bool>()) << step["outcome"];
  EXPECT_LE(worst_settling(step), 2.5);
  EXPECT_GT(worst_settling(step), 2.0);  // it is a 2.4 s design, not an instant jump
  for (const auto& os : step["overshoot"]) EXPECT_LT(os.get<double>(), 0.01);
}

TEST(Seed000, Exp2CriticallyDampedLargeStepIsReported) {
  // The seed calls it "too slow"; offline our nonlinear model settles at ~2.55 s (docs/state_space.md).
  const auto run = run_experiment("seed000_exp2");
  const auto& step = step_of(run);
  ASSERT_TRUE(step.is_object());
  // Lockstep makes the outcome one outcome: it settles (2.546 s worst joint), no fault. The seed's
  // ~3.5 s for theta2 is not reproduced; README and docs/results.md say so.
  EXPECT_TRUE(step["stable"].get<bool>()) << step["outcome"];
  EXPECT_TRUE(step["fault"].is_null()) << step["outcome"];
  EXPECT_GT(worst_settling(step), 2.4);
  EXPECT_LT(worst_settling(step), 2.65);
}

TEST(Seed000, Exp4UnderdampedLargeStepReachesTheSingularityAndThePlantStopsSafely) {
  const auto run = run_experiment("seed000_exp4");
  const auto& step = step_of(run);
  ASSERT_TRUE(step["fault"].is_object()) << step["outcome"];
  EXPECT_EQ(step["fault"]["kind"], "type_ii_singularity");
  EXPECT_FALSE(step["stable"].get<bool>());
  const double fault_after_step = step["fault"]["time_s"].get<double>() - step["step_time_s"].get<double>();
  EXPECT_GT(fault_after_step, 0.3);
  EXPECT_LT(fault_after_step, 2.0);
  const auto plant = read_json(run.dir / "plant.loop.json");
  EXPECT_EQ(plant["final_mode"], "fault");
  EXPECT_GT(plant["fault"]["commands_ignored"].get<int>(), 1000);  // the controller kept sending
  // Motors off and the posture held from the fault on: every later row has tau = 0, q constant.
  std::ifstream csv(run.dir / "plant.csv");
  std::string header, line;
  std::getline(csv, header);
  // Columns by the schema's names (common/runfolder/schema.hpp), not by position.
  std::map<std::string, std::size_t> at;
  {
    std::stringstream cells(header);
    std::size_t k = 0;
    for (std::string cell; std::getline(cells, cell, ',');) at[cell] = k++;
  }
  namespace csv_col = runfolder::csv;
  ASSERT_TRUE(at.count(csv_col::mode)) << header;
  std::vector<std::size_t> q_at, tau_at;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(at.count(csv_col::joint(csv_col::q, i)) && at.count(csv_col::joint(csv_col::tau, i))) << header;
    q_at.push_back(at[csv_col::joint(csv_col::q, i)]);
    tau_at.push_back(at[csv_col::joint(csv_col::tau, i)]);
  }
  int faulted_rows = 0;
  std::string held_q;
  while (std::getline(csv, line)) {
    std::stringstream cells(line);
    std::vector<std::string> c;
    for (std::string cell; std::getline(cells, cell, ',');) c.push_back(cell);
    if (c.size() != at.size() || c[at[csv_col::mode]] != "2") continue;  // 2: fault
    const std::string q = c[q_at[0]] + "," + c[q_at[1]] + "," + c[q_at[2]];
    if (held_q.empty()) held_q = q;
    EXPECT_EQ(q, held_q);
    for (const std::size_t k : tau_at) EXPECT_EQ(std::stod(c[k]), 0.0) << line;
    ++faulted_rows;
  }
  EXPECT_GT(faulted_rows, 1000);
}

}  // namespace
}  // namespace teleop::itest
