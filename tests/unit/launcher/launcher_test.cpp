// The launcher core's run flow with fake services (the test child behind teleop_<kind> symlinks)
// and a fake RunControl publisher: completion, crashes, timeouts, stragglers, interrupts.
#include "launcher.hpp"
#include "runtime/signals.hpp"

#include <chrono>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "test_util.hpp"

using namespace teleop;
using namespace teleop::launcher;
using namespace teleop::launcher::test;
namespace fs = std::filesystem;

namespace {

struct PublisherLog {
  int starts = 0;
  int stops = 0;
  std::int64_t start_time_ns = 0;
  double duration_s = 0;
  std::string run_id;
};

class FakePublisher final : public RunControlPublisher {
 public:
  explicit FakePublisher(PublisherLog& log) : log_(log) {}
  void start(const std::string& run_id, std::int64_t start_time_ns, double duration_s) override {
    ++log_.starts;
    log_.run_id = run_id;
    log_.start_time_ns = start_time_ns;
    log_.duration_s = duration_s;
  }
  void stop(const std::string&) override { ++log_.stops; }

 private:
  PublisherLog& log_;
};

class LauncherRun : public ::testing::Test {
 protected:
  void SetUp() override {
    runtime::clear_stop();
    bin_ = tmp_.path() / "bin";
    fs::create_directories(bin_);
    for (const char* kind : {"station", "plant", "controller"})
      fs::create_symlink(TEST_CHILD, bin_ / (std::string("teleop_") + kind));
    scenario_.name = "fake";
    scenario_.file = tmp_.path() / "fake.yaml";
    std::ofstream(scenario_.file) << "scenario: fake\nduration_s: 0.5\n";
    scenario_.duration_s = 0.5;
    scenario_.analysis.settle_s = 0.0;
    opt_.run_dir = tmp_.path() / "run";
    opt_.bin_dir = bin_;
    opt_.progress = false;
    opt_.ready_timeout_s = 10;
    opt_.stop_grace_s = 3.0;
    opt_.stop_wait_s = 0.3;
    opt_.kill_grace_s = 1.0;
  }
  void TearDown() override { runtime::clear_stop(); }

  void add(const std::string& name, config::ServiceKind kind, const std::string& robot) {
    config::ServiceConfig s;
    s.name = name;
    s.kind = kind;
    s.robot = robot;
    scenario_.services.push_back(s);
    scenario_.robots[robot].name = robot;
  }

  int run() {
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = run_scenario(
        scenario_, opt_, [this](const RunSetup& s) {
          setup_ = s;
          return std::make_unique<FakePublisher>(pub_);
        },
        out_, err_);
    elapsed_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rc;
  }

  /// pid a fake service wrote at start (-1 if it never ran).
  pid_t pid_of(const std::string& name) const {
    std::ifstream in(*opt_.run_dir / (name + ".pid"));
    pid_t pid = -1;
    in >> pid;
    return pid;
  }

  void expect_all_gone() const {
    for (const auto& s : scenario_.services) {
      const pid_t pid = pid_of(s.name);
      if (pid > 0) {
        EXPECT_TRUE(gone(pid)) << s.name << " (pid " << pid << ") is still running";
      }
    }
  }

  TempDir tmp_;
  fs::path bin_;
  config::Scenario scenario_;
  LaunchOptions opt_;
  PublisherLog pub_;
  RunSetup setup_;
  std::ostringstream out_, err_;
  double elapsed_s_ = 0;
};

}  // namespace

TEST_F(LauncherRun, CompletedRunWritesSummaryAndScenarioCopy) {
  add("station", config::ServiceKind::station, "master");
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
  add("long", config::ServiceKind::station, "master");
  add("crash", config::ServiceKind::plant, "slave");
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
  add("long", config::ServiceKind::station, "master");
  add("exit3", config::ServiceKind::controller, "master");
  scenario_.duration_s = 30;
  EXPECT_EQ(run(), kExitFailure);
  EXPECT_NE(err_.str().find("service 'exit3' failed: exit code 3"), std::string::npos) << err_.str();
  EXPECT_NE(err_.str().find("giving up"), std::string::npos) << err_.str();
  expect_all_gone();
}

TEST_F(LauncherRun, ServiceThatNeverGetsReadyTimesOut) {
  add("long", config::ServiceKind::station, "master");
  add("never", config::ServiceKind::plant, "slave");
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
  add("stubborn", config::ServiceKind::station, "master");
  scenario_.duration_s = 0.2;
  opt_.stop_grace_s = 0.3;
  opt_.kill_grace_s = 0.5;
  EXPECT_EQ(run(), kExitFailure);
  EXPECT_NE(err_.str().find("did not stop in time"), std::string::npos) << err_.str();
  EXPECT_GE(pub_.stops, 1);
  expect_all_gone();
}

TEST_F(LauncherRun, InterruptStopsEverythingAndReturns130) {
  add("long", config::ServiceKind::station, "master");
  add("long2", config::ServiceKind::plant, "slave");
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
  add("station", config::ServiceKind::station, "master");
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
