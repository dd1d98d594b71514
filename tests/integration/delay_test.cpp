// Delay over real processes: the delay estimator against known injected latencies, and seed 002's
// experiments 3 (500 ms command delay, no compensation) and 4 (the same delay, Krstic predictor).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "process.hpp"
#include "runfolder/schema.hpp"

namespace teleop::itest {
namespace {

/// The tolerance for a one-way delay estimate: max(0.2 ms, 2 %).
double tolerance_ms(double delay_ms) { return std::max(0.2, 0.02 * delay_ms); }

/// Rows of a CSV file as maps column -> text.
std::vector<std::map<std::string, std::string>> read_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream s(l);
    std::string cell;
    while (std::getline(s, cell, ',')) out.push_back(cell);
    return out;
  };
  if (!std::getline(in, line)) return rows;
  header = split(line);
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (cells.size() != header.size()) continue;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

TEST(DelayEstimatorOverDds, ConstantDelaysClockOffsetAndAStep) {
  const auto run = launch(source_path("tests/integration/scenarios/delay_estimator_links.yaml"), "delay-estimator");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  ASSERT_EQ(run.summary["run"]["status"], "completed") << run.summary["run"].dump(2);
  const auto est = read_json(run.dir / "delay_estimator.loop.json")["estimates"];
  std::cout << "estimates: " << est.dump(2) << std::endl;

  // Constant one-way delays of 5 ms (command), 500 ms (state) and, after the step, 200 ms
  // (reference): the estimate (the windowed median) within max(0.2 ms, 2 %).
  for (const auto& [link, injected_ms] : std::vector<std::pair<std::string, double>>{
           {"command", 5.0}, {"state", 500.0}, {"reference", 200.0}}) {
    const auto& e = est[link];
    ASSERT_TRUE(e["valid"].get<bool>()) << link;
    EXPECT_GT(e["samples"].get<int>(), 20) << link;  // ~50 probes in the 0.5 s window
    EXPECT_NEAR(e["forward_ms"]["p50"].get<double>(), injected_ms, tolerance_ms(injected_ms)) << link;
    // The bound is the window's maximum: above the median, and above it only by the scheduling
    // noise of the (here not real-time) responder, a few milliseconds at most.
    EXPECT_GE(e["one_way_bound_ms"].get<double>(), e["forward_ms"]["p50"].get<double>()) << link;
    EXPECT_LT(e["one_way_bound_ms"].get<double>(), injected_ms + tolerance_ms(injected_ms) + 5.0) << link;
    // The round trip is the forward delay plus an uninjected way back over loopback (well under
    // a millisecond on this machine, even loaded).
    EXPECT_GE(e["rtt_ms"]["p50"].get<double>(), injected_ms - tolerance_ms(injected_ms)) << link;
    EXPECT_LT(e["rtt_ms"]["p50"].get<double>(), injected_ms + 1.0) << link;
    EXPECT_EQ(e["lost"].get<int>(), 0) << link;
    EXPECT_EQ(e["rejected"].get<int>(), 0) << link;
  }
  // The plant's clock runs 30 ms ahead: the NTP offset from the clock probes (raw path) finds it
  // within 0.2 ms; the other responder shares the estimator's clock.
  EXPECT_TRUE(est["command"]["offset_measured"].get<bool>());
  EXPECT_NEAR(est["command"]["offset_ms"].get<double>(), 30.0, 0.2);
  EXPECT_NEAR(est["state"]["offset_ms"].get<double>(), 0.0, 0.2);

  // The step 50 -> 200 ms of the reference link at 4 s after its first sample: before it the
  // estimate is 50 ms; within 1 s after it the estimate is within 2 % of 200 ms and stays there.
  const int64_t start_ns = run.summary["run"]["start_time_ns"].get<int64_t>();
  const int64_t step_ns = start_ns + 4'000'000'000LL;
  const auto rows = read_csv(run.dir / "delay_estimator.csv");
  ASSERT_GT(rows.size(), 600u);
  double before = -1;
  std::optional<double> settled_after_s;
  for (const auto& row : rows) {
    const int64_t t = std::stoll(row.at(runfolder::csv::t_ns));
    const double p50 = std::stod(row.at(runfolder::csv::link("reference", ".fwd_p50_ms")));
    if (t > step_ns - 500'000'000LL && t < step_ns) before = p50;
    if (t < step_ns) continue;
    const bool within = std::abs(p50 - 200.0) <= 0.02 * 200.0;
    if (within && !settled_after_s) settled_after_s = static_cast<double>(t - step_ns) * 1e-9;
    if (!within) settled_after_s.reset();  // must stay within once reached
  }
  EXPECT_NEAR(before, 50.0, tolerance_ms(50.0));
  ASSERT_TRUE(settled_after_s.has_value()) << "the estimate never settled within 2 % of 200 ms";
  EXPECT_LT(*settled_after_s, 1.0);
  std::cout << "step 50 -> 200 ms: estimate within 2 % after " << *settled_after_s << " s" << std::endl;

  // The summary's delay section puts injected, measured and estimated figures side by side.
  const auto& d = run.summary["delay"]["plant:slave/servo_jf"];
  ASSERT_FALSE(d.is_null()) << run.summary["delay"].dump(2);
  // The plant takes commands once per 1 ms tick, 0.7 ms after the controller's phase: the delay it
  // sees is the injected 5 ms plus that wait.
  EXPECT_GE(d["measured_ms"]["p50"].get<double>(), 5.0) << d.dump();
  EXPECT_LE(d["measured_ms"]["p50"].get<double>(), 6.2) << d.dump();
  EXPECT_EQ(d["estimator"]["link"], "command");
}

/// Slave figures of a seed002 run, printed for the closing note.
const nlohmann::json& slave(const Run& run) {
  const auto& t = run.summary["tracking"]["slave"];
  std::cout << "tracking.slave: " << t.dump() << std::endl;
  return t;
}

TEST(Seed002Exp3, UncompensatedHalfSecondCommandDelayTracksAtLeastFiveTimesWorseThanExp2) {
  const auto run = launch_seed("seed002_exp3");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  const auto& t = slave(run);
  ASSERT_TRUE(t.contains("lag_rms_mm")) << t.dump();
  EXPECT_DOUBLE_EQ(t["lag_shift_s"].get<double>(), 0.5);
  // Against exp2 run here (lockstep: the same figures as any other run of it). Even against the
  // shifted reference, the part a controller could remove, exp3 stays far off.
  const auto exp2 = launch_seed("seed002_exp2");
  ASSERT_EQ(exp2.launcher.exit_code, 0) << exp2.launcher.output;
  const double exp2_rms = slave(exp2)["rms_mm"].get<double>();
  EXPECT_GT(t["lag_rms_mm"].get<double>(), 5.0 * exp2_rms) << t.dump() << " vs exp2 rms " << exp2_rms;
  EXPECT_GT(t["rms_mm"].get<double>(), 5.0 * exp2_rms) << t.dump() << " vs exp2 rms " << exp2_rms;
}

TEST(Seed002Exp4, PredictorCompensatesTheHalfSecondDelayWithinHalfAMillimetreAndTwiceExp2) {
  const auto exp2 = launch_seed("seed002_exp2");
  ASSERT_EQ(exp2.launcher.exit_code, 0) << exp2.launcher.output;
  const double exp2_rms = slave(exp2)["rms_mm"].get<double>();

  const auto run = launch_seed("seed002_exp4");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  ASSERT_EQ(run.summary["run"]["status"], "completed");
  const auto& t = slave(run);
  ASSERT_TRUE(t.contains("lag_rms_mm")) << t.dump();
  EXPECT_DOUBLE_EQ(t["lag_shift_s"].get<double>(), 0.5);
  EXPECT_GT(t["samples"].get<int>(), 6000);
  EXPECT_LT(t["lag_rms_mm"].get<double>(), 0.5) << t.dump();
  EXPECT_LT(t["lag_p99_mm"].get<double>(), 1.0) << t.dump();
  EXPECT_LT(t["lag_rms_mm"].get<double>(), 2.0 * exp2_rms) << t.dump() << " vs exp2 rms " << exp2_rms;
  // The horizon came from the estimator (its bound of the 500 ms link), not only from the file.
  const auto ctrl = read_json(run.dir / "controller.loop.json");
  EXPECT_GT(ctrl["predictor"]["estimates_used"].get<int>(), 100) << ctrl.dump(2);
  EXPECT_NEAR(ctrl["predictor"]["horizon_s"].get<double>(), 0.5, 0.01) << ctrl.dump(2);
  // At most the initial wait for the first command (it arrives after 0.5 s); never during tracking.
  EXPECT_LE(run.summary["loops"]["plant"]["safe_stop_entries"].get<int>(), 1);
  for (const auto& [name, loop] : run.summary["loops"].items())
    std::cout << name << " loop: " << loop.dump() << std::endl;
}

}  // namespace
}  // namespace teleop::itest
