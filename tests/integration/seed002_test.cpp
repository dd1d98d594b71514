// Seed 002's experiments run end to end: the launcher starts station, controller and plant as
// separate processes that talk over DDS; the assertions read the run's summary.json.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "process.hpp"

namespace teleop::itest {
namespace {

/// Every loop was configured at 1 kHz and ran its ticks (the seed scenarios run in lockstep, so every
/// tick runs). Real-time rates and jitter belong in a benchmark as ratios to a baseline.
void expect_loops_configured_at_1khz(const nlohmann::json& summary, double duration_s) {
  ASSERT_TRUE(summary.contains("loops"));
  ASSERT_EQ(summary["loops"].size(), 3u) << summary["loops"].dump(2);
  for (const auto& [name, loop] : summary["loops"].items()) {
    const double nominal = loop["nominal_rate_hz"].get<double>();
    EXPECT_DOUBLE_EQ(nominal, 1000.0) << name;
    EXPECT_GE(loop["ticks"].get<double>(), 0.95 * duration_s * nominal) << name;
    std::cout << name << " loop: rate " << loop["rate_hz"] << " Hz, jitter p50 " << loop["jitter_p50_us"]
              << " us, p99 " << loop["jitter_p99_us"] << " us, overruns " << loop["overruns"] << std::endl;
  }
}

TEST(Seed002Exp2, MasterAndSlaveTrackWithinOneMillimetreAfterThreeSecondsAtOneKilohertz) {
  const auto run = launch_seed("seed002_exp2");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  const auto& s = run.summary;
  ASSERT_EQ(s["run"]["status"], "completed") << s["run"].dump(2);
  for (const char* robot : {"master", "slave"}) {
    const auto& t = s["tracking"][robot];
    ASSERT_TRUE(t.contains("rms_mm")) << robot << ": " << t.dump();
    EXPECT_DOUBLE_EQ(t["settle_s"].get<double>(), 3.0);
    EXPECT_GT(t["samples"].get<int>(), 6000) << robot;  // ~7 s at 1 kHz after settling
    // Robust statistics: a single scheduling stall of this shared 2-core machine can spike the
    // maximum (it is reported in summary.json and in the closing notes), not the 99th percentile.
    EXPECT_LT(t["p99_mm"].get<double>(), 1.0) << robot << ": " << t.dump();
    EXPECT_LT(t["rms_mm"].get<double>(), 1.0) << robot << ": " << t.dump();
    std::cout << robot << " tracking: " << t.dump() << std::endl;
  }
  // The slave follows the master's measured tip, not the circle itself.
  EXPECT_EQ(s["tracking"]["slave"]["reference_source"], "controller.ref");
  expect_loops_configured_at_1khz(s, 10.0);
  EXPECT_EQ(s["loops"]["plant"]["safe_stop_entries"], 0) << "the plant fell back to its safe stop during the run";
  // What each service used of the host and how long it took to be READY (run.services, docs/summary.md).
  EXPECT_EQ(service_usage_problems(s), "");
  for (const auto& [name, samples] : s["samples"].items())
    for (const auto& [topic, n] : samples["rejected"].items()) EXPECT_EQ(n, 0) << name << " rejected " << topic;
}

// In lockstep every sample arrives in simulated time exactly as the phases plan it: the station's
// sample at 0.6 ms reaches the controller's tick at 1.3 ms, its command the plant's tick at 2.0 ms.
// So the tick latency measured from the plant's stamps is the budget (docs/summary.md, latency).
TEST(Seed002Exp2, InLockstepEveryCommandReachesThePlantWithinTheBudgetThePhasesAllow) {
  const auto run = launch_seed("seed002_exp2");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  const auto& l = run.summary["latency"]["plant"];
  ASSERT_TRUE(l["e2e_ms"].is_object()) << l.dump(2);
  EXPECT_EQ(l["station"], "station");
  EXPECT_EQ(l["controller"], "controller");
  EXPECT_NEAR(l["budget_ms"]["e2e"].get<double>(), 1.4, 1e-9) << l.dump(2);
  EXPECT_GT(l["e2e_ms"]["samples"].get<int>(), 6000) << l.dump(2);
  EXPECT_NEAR(l["e2e_ms"]["p50"].get<double>(), 1.4, 1e-6) << l.dump(2);
  EXPECT_NEAR(l["e2e_ms"]["max"].get<double>(), 1.4, 1e-6) << l.dump(2);
  EXPECT_NEAR(l["reference_hop_ms"]["p50"].get<double>(), 0.7, 1e-6) << l.dump(2);
  EXPECT_NEAR(l["command_hop_ms"]["p50"].get<double>(), 0.7, 1e-6) << l.dump(2);
  EXPECT_EQ(l["over_budget_pct"].get<double>(), 0.0) << l.dump(2);
}

TEST(Seed002Exp1, BothDevicesTrackTheSameCircle) {
  const auto run = launch_seed("seed002_exp1");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  const auto& s = run.summary;
  for (const char* robot : {"master", "slave"}) {
    const auto& t = s["tracking"][robot];
    ASSERT_TRUE(t.contains("rms_mm")) << robot << ": " << t.dump();
    EXPECT_LT(t["rms_mm"].get<double>(), 1.0) << robot << ": " << t.dump();
    EXPECT_LT(t["p99_mm"].get<double>(), 1.0) << robot << ": " << t.dump();  // README: "p99 < 1 mm"
  }
  expect_loops_configured_at_1khz(s, 10.0);
}

TEST(Seed002Exp2Literal, SeedLawAndGainsTrackWorseThanTheDefaults) {
  // The seed's printed law damps the absolute velocity and its gains are low: with joint friction
  // the slave lags the master by millimetres. This is the comparison the defaults are chosen for.
  const auto literal = launch_seed("seed002_exp2_literal");
  ASSERT_EQ(literal.launcher.exit_code, 0) << literal.launcher.output;
  const double literal_rms = literal.summary["tracking"]["slave"]["rms_mm"].get<double>();
  EXPECT_GT(literal_rms, 1.0) << literal.summary["tracking"].dump(2);
  std::cout << "seed002_exp2_literal tracking: " << literal.summary["tracking"].dump() << std::endl;
}

TEST(Launcher, MalformedScenarioExitsNonZeroNamingFileFieldAndValueBeforeStartingAnything) {
  const auto dir = fresh_dir("bad-scenario");
  const auto file = dir / "bad.yaml";
  {
    std::ifstream in(source_path("deploy/scenarios/seed002_exp2.yaml"));
    std::stringstream text;
    text << in.rdbuf();
    std::string yaml = text.str();
    // The plant's rate, made negative.
    const auto plant = yaml.find("\n  plant:\n");
    ASSERT_NE(plant, std::string::npos);
    const std::string from = "    rate_hz: 1000\n";
    const auto at = yaml.find(from, plant);
    ASSERT_NE(at, std::string::npos);
    yaml.replace(at, from.size(), "    rate_hz: -1000\n");
    std::ofstream(file) << yaml;
  }
  const auto run_dir = dir / "run";
  const auto r = run_command(executable("teleop_launch") + " " + file.string() + " --no-progress --run-dir " + run_dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(file.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("services.plant.rate_hz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("-1000"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("started"), std::string::npos) << "a service was started: " << r.output;
  EXPECT_FALSE(std::filesystem::exists(run_dir / "plant.log"));
}

}  // namespace
}  // namespace teleop::itest
