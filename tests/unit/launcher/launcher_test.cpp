// The launcher core's run flow with fake services (the test child behind teleop_<kind> symlinks)
// and a fake RunControl publisher: completion, crashes, timeouts, stragglers, interrupts.
#include "launcher.hpp"

#include <chrono>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "fake_run.hpp"
#include "runtime/signals.hpp"
#include "test_util.hpp"

using namespace teleop;
using namespace teleop::launcher;
using namespace teleop::launcher::test;
namespace fs = std::filesystem;

TEST_F(LauncherRun, CompletedRunWritesSummaryAndScenarioCopy) {
  add("station", config::StationConfig{}, "master");
  ASSERT_EQ(run(), kExitOk) << err_.str() << out_.str();
  EXPECT_EQ(pub_.starts, 1);
  EXPECT_EQ(pub_.duration_s, 0.5);
  EXPECT_EQ(pub_.run_id, setup_.run_id);
  EXPECT_EQ(setup_.partition, setup_.run_id);
  EXPECT_EQ(setup_.run_id.rfind("fake-", 0), 0u);
  EXPECT_TRUE(fs::exists(*opt_.run_dir / "scenario.yaml"));
  EXPECT_TRUE(fs::exists(*opt_.run_dir / "station.log"));
  const auto j = nlohmann::json::parse(read_file(*opt_.run_dir / "summary.json"));
  EXPECT_EQ(j["run"]["run_id"], setup_.run_id);
  EXPECT_EQ(j["run"]["status"], "completed");
  EXPECT_EQ(j["run"]["start_time_ns"].get<std::int64_t>(), pub_.start_time_ns);
  EXPECT_NEAR(j["tracking"]["master"]["rms_mm"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(j["loops"]["station"]["overruns"], 0);
  EXPECT_EQ(j["scenario"]["scenario"], "fake");
  EXPECT_NE(out_.str().find("run folder: "), std::string::npos);
  EXPECT_NE(out_.str().find("rms 1.000 mm"), std::string::npos) << out_.str();
  expect_all_gone();
}

TEST_F(LauncherRun, CrashingServiceStopsTheOthersAndIsReported) {
  add("long", config::StationConfig{}, "master");
  add("crash", config::PlantConfig{}, "slave");
  scenario_.duration_s = 30;
  EXPECT_EQ(run(), kExitFailure);
  const std::string err = err_.str();
  EXPECT_NE(err.find("service 'crash'"), std::string::npos) << err;
  EXPECT_NE(err.find("signal 11"), std::string::npos) << err;
  EXPECT_NE(err.find("about to crash"), std::string::npos) << err;  // its log tail
  EXPECT_EQ(pub_.starts, 1);
  EXPECT_GE(pub_.stops, 1);
  EXPECT_LT(elapsed_s_, 10.0);
  expect_all_gone();
  const auto j = nlohmann::json::parse(read_file(*opt_.run_dir / "summary.json"));
  EXPECT_NE(j["run"]["status"].get<std::string>().find("crash"), std::string::npos);
}

TEST_F(LauncherRun, NonZeroExitIsReported) {
  add("long", config::StationConfig{}, "master");
  add("exit3", config::ControllerConfig{}, "master");
  scenario_.duration_s = 30;
  EXPECT_EQ(run(), kExitFailure);
  EXPECT_NE(err_.str().find("service 'exit3' failed: exit code 3"), std::string::npos) << err_.str();
  EXPECT_NE(err_.str().find("giving up"), std::string::npos) << err_.str();
  expect_all_gone();
}

TEST_F(LauncherRun, ServiceThatNeverGetsReadyTimesOut) {
  add("long", config::StationConfig{}, "master");
  add("never", config::PlantConfig{}, "slave");
  opt_.ready_timeout_s = 1.0;
  EXPECT_EQ(run(), kExitFailure);
  const std::string err = err_.str();
  EXPECT_NE(err.find("not ready after 1 s: never"), std::string::npos) << err;
  EXPECT_NE(err.find("waiting for a writer that never comes"), std::string::npos) << err;
  EXPECT_EQ(err.find("not ready after 1 s: long"), std::string::npos) << err;
  EXPECT_EQ(pub_.starts, 0);
  EXPECT_LT(elapsed_s_, 6.0);
  expect_all_gone();
}

TEST_F(LauncherRun, ServiceThatIgnoresStopAndSigtermIsKilled) {
  add("stubborn", config::StationConfig{}, "master");
  scenario_.duration_s = 0.2;
  opt_.stop_grace_s = 0.3;
  opt_.kill_grace_s = 0.5;
  EXPECT_EQ(run(), kExitFailure);
  EXPECT_NE(err_.str().find("did not stop in time"), std::string::npos) << err_.str();
  EXPECT_GE(pub_.stops, 1);
  expect_all_gone();
}

TEST_F(LauncherRun, InterruptStopsEverythingAndReturns130) {
  add("long", config::StationConfig{}, "master");
  add("long2", config::PlantConfig{}, "slave");
  scenario_.duration_s = 30;
  std::thread ctrl_c([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    runtime::request_stop();
  });
  EXPECT_EQ(run(), kExitInterrupted);
  ctrl_c.join();
  EXPECT_LT(elapsed_s_, 10.0);
  expect_all_gone();
  // The services handled SIGTERM: they still wrote their logs.
  EXPECT_TRUE(fs::exists(*opt_.run_dir / "long.csv"));
  const auto j = nlohmann::json::parse(read_file(*opt_.run_dir / "summary.json"));
  EXPECT_EQ(j["run"]["status"], "interrupted");
}

TEST_F(LauncherRun, MissingServiceExecutableFailsBeforeStartingAnything) {
  add("station", config::StationConfig{}, "master");
  fs::remove(bin_ / "teleop_station");
  EXPECT_EQ(run(), kExitFailure);
  EXPECT_NE(err_.str().find("teleop_station"), std::string::npos) << err_.str();
  EXPECT_FALSE(fs::exists(*opt_.run_dir / "station.log"));
}

TEST(RunId, HasScenarioUtcStampAndPidAndFitsTheMessage) {
  const std::string id = make_run_id("seed002 exp2", 4242);
  EXPECT_EQ(id.rfind("seed002_exp2-", 0), 0u) << id;
  EXPECT_EQ(id.substr(id.size() - 5), "-4242");
  EXPECT_EQ(id.size(), std::string("seed002_exp2-20260101T000000-4242").size());
  EXPECT_EQ(id[13 + 8], 'T');
  EXPECT_LE(make_run_id(std::string(200, 'x'), 4194304).size(), 63u);
  for (int pid : {1, 199, 200, 4242}) {
    EXPECT_GE(default_domain(pid), 1);
    EXPECT_LE(default_domain(pid), 200);
  }
}
