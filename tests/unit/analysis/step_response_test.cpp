// analysis::analyse_step_response on synthetic plant logs: a first-order approach with a known
// settling time, a response that never settles, a faulted plant, and unusable tables.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/step_response.hpp"
#include "runfolder/schema.hpp"

namespace teleop::analysis {
namespace {
namespace csv = runfolder::csv;

constexpr std::int64_t kStart = 1'000'000'000'000LL;

/// q_i(t) = target_i (1 - exp(-t / tau)) after the step at step_s, 0 before; 1 kHz rows.
CsvTable first_order_log(double step_s, double tau, const std::vector<double>& target, double duration_s) {
  std::vector<std::vector<double>> rows;
  for (int k = 0; k <= static_cast<int>(duration_s * 1000); ++k) {
    const double t = k * 1e-3;
    std::vector<double> row = {static_cast<double>(kStart + static_cast<std::int64_t>(k) * 1'000'000)};
    for (double x : target) row.push_back(t < step_s ? 0.0 : x * (1 - std::exp(-(t - step_s) / tau)));
    rows.push_back(row);
  }
  return CsvTable({csv::t_ns, csv::joint(csv::q, 0), csv::joint(csv::q, 1), csv::joint(csv::q, 2)}, rows);
}

TEST(StepResponse, FirstOrderSettlesAtTauLn20) {
  const double tau = 0.5;
  const JointStep step{1.0, {0, 0, 0}, {0.1, 0.1, -0.1}};
  const auto r = analyse_step_response(first_order_log(1.0, tau, step.target, 6.0), step, kStart);
  ASSERT_TRUE(r.metrics.has_value()) << r.error;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.metrics->settling_time_s[i], tau * std::log(20.0), 2e-3);  // sampled at 1 ms
    EXPECT_EQ(r.metrics->overshoot[i], 0.0);
    EXPECT_NEAR(r.metrics->steady_state_error_rad[i], 0.1 * std::exp(-5.0 / tau), 1e-6);
  }
  EXPECT_TRUE(r.metrics->stable);
  EXPECT_EQ(r.samples, 5001u);
  const auto j = to_json(r);
  EXPECT_TRUE(j["stable"].get<bool>());
  EXPECT_EQ(j["settling_time_s"].size(), 3u);
  EXPECT_NE(format_step_response(r).find("settling [s]"), std::string::npos);
}

TEST(StepResponse, SlowResponseIsNotSettledAndSaysSo) {
  const JointStep step{1.0, {0, 0, 0}, {0.1, 0.1, -0.1}};
  const auto r = analyse_step_response(first_order_log(1.0, 5.0, step.target, 3.0), step, kStart);
  ASSERT_TRUE(r.metrics.has_value());
  EXPECT_FALSE(r.metrics->stable);
  EXPECT_TRUE(std::isinf(r.metrics->settling_time_s[0]));
  const auto j = to_json(r);
  EXPECT_TRUE(j["settling_time_s"][0].is_null());
  EXPECT_FALSE(j["stable"].get<bool>());
}

TEST(StepResponse, PlantFaultNamesTheFaultAndIsNeverStable) {
  const JointStep step{1.0, {0, 0, 0}, {0.1, 0.1, -0.1}};
  auto r = analyse_step_response(first_order_log(1.0, 0.3, step.target, 6.0), step, kStart);
  r.fault = {{"kind", "type_ii_singularity"}, {"time_s", 2.5}};
  const auto j = to_json(r);
  EXPECT_FALSE(j["stable"].get<bool>());
  EXPECT_NE(j["outcome"].get<std::string>().find("type_ii_singularity at t = 1.5"), std::string::npos) << j["outcome"];
}

TEST(StepResponse, UnusableTablesGiveAnErrorNotAnException) {
  const JointStep step{1.0, {0, 0, 0}, {0.1, 0.1, -0.1}};
  const CsvTable no_q({csv::t_ns, "x"}, {{static_cast<double>(kStart), 0.0}});
  const auto r = analyse_step_response(no_q, step, kStart);
  EXPECT_FALSE(r.metrics.has_value());
  EXPECT_NE(r.error.find(csv::joint(csv::q, 0)), std::string::npos) << r.error;
  // Nothing after the step time.
  const auto early = analyse_step_response(first_order_log(1.0, 0.3, step.target, 0.5), step, kStart);
  EXPECT_FALSE(early.metrics.has_value());
  EXPECT_NE(early.error.find("after the step"), std::string::npos) << early.error;
  EXPECT_EQ(to_json(early)["outcome"], "n/a");
}

}  // namespace
}  // namespace teleop::analysis
