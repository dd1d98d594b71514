// The run session's steps one by one with fake services: each failing step names itself and the
// service, and leaves no process behind.
#include "run_session.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "fake_run.hpp"
#include "runtime/signals.hpp"
#include "test_util.hpp"

using namespace teleop;
using namespace teleop::launcher;
using namespace teleop::launcher::test;

namespace {
using RunSessionSteps = LauncherRun;
}  // namespace

TEST_F(RunSessionSteps, StepsInOrderCompleteARun) {
  add("station", config::StationConfig{}, "master");
  RunSession s(scenario_, opt_, fake_publisher(), out_, err_);
  ASSERT_FALSE(s.prepare()) << err_.str();
  EXPECT_TRUE(s.supervisor().children().empty());  // prepare starts nothing
  EXPECT_TRUE(fs::exists(*opt_.run_dir / "scenario.yaml"));
  EXPECT_EQ(s.setup().partition, s.setup().run_id);
  ASSERT_FALSE(s.spawn()) << err_.str();
  EXPECT_EQ(s.supervisor().children().size(), 1u);
  ASSERT_FALSE(s.await_ready()) << err_.str();
  EXPECT_TRUE(s.supervisor().all_ready());
  EXPECT_EQ(pub_.starts, 0);
  ASSERT_FALSE(s.start()) << err_.str();
  EXPECT_TRUE(s.started());
  EXPECT_EQ(pub_.starts, 1);
  EXPECT_EQ(pub_.start_time_ns, s.start_time_ns());
  const auto failure = s.supervise();
  ASSERT_FALSE(failure) << failure->describe();
  EXPECT_TRUE(s.supervisor().all_exited());
  s.stop(false);
  EXPECT_EQ(pub_.stops, 0);  // nothing was left to stop
  EXPECT_EQ(s.summarise(failure), kExitOk);
  const auto j = nlohmann::json::parse(read_file(*opt_.run_dir / "summary.json"));
  EXPECT_EQ(j["run"]["status"], "completed");
  EXPECT_FALSE(j["run"].contains("failed_step"));
}

TEST_F(RunSessionSteps, PrepareWarnsThatARunOverSeveralHostsIsNotSecured) {
  add("station", config::StationConfig{}, "master");
  add("plant", config::PlantConfig{}, "slave");
  scenario_.hosts = {{"h1", "127.0.0.1", 0.0}, {"h2", "127.0.0.2", 0.0}};
  scenario_.services[1].host = "h2";
  opt_.host = "h1";
  RunSession s(scenario_, opt_, fake_publisher(), out_, err_);
  ASSERT_FALSE(s.prepare()) << err_.str();
  const std::string out = out_.str();
  const auto at = out.find("warning: a run over several hosts without --security");
  ASSERT_NE(at, std::string::npos) << out;
  EXPECT_EQ(out.find("warning:", at + 1), std::string::npos) << "one line: " << out;
  EXPECT_NE(out.find("only DDS Security stops one that lies (docs/security.md)"), std::string::npos) << out;
}

TEST_F(RunSessionSteps, PrepareDoesNotWarnForARunOnOneHost) {
  add("station", config::StationConfig{}, "master");
  RunSession s(scenario_, opt_, fake_publisher(), out_, err_);
  ASSERT_FALSE(s.prepare()) << err_.str();
  EXPECT_EQ(out_.str().find("without --security"), std::string::npos) << out_.str();
}

TEST_F(RunSessionSteps, PrepareNamesTheServiceWhoseExecutableIsMissing) {
  add("station", config::StationConfig{}, "master");
  add("plant", config::PlantConfig{}, "slave");
  fs::remove(bin_ / "teleop_plant");
  RunSession s(scenario_, opt_, fake_publisher(), out_, err_);
  const auto f = s.prepare();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->step, Step::prepare);
  EXPECT_EQ(f->service, "plant");
  EXPECT_EQ(f->exit_code, kExitFailure);
  EXPECT_NE(f->what.find("teleop_plant"), std::string::npos) << f->what;
  EXPECT_NE(err_.str().find("prepare: service 'plant' cannot execute"), std::string::npos) << err_.str();
  EXPECT_TRUE(s.supervisor().children().empty());
}

TEST_F(RunSessionSteps, PrepareRefusesABadDomainAsAConfigurationError) {
  add("station", config::StationConfig{}, "master");
  opt_.domain = 300;
  RunSession s(scenario_, opt_, fake_publisher(), out_, err_);
  const auto f = s.prepare();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->step, Step::prepare);
  EXPECT_EQ(f->exit_code, kExitConfigError);
  EXPECT_NE(f->what.find("(got '300')"), std::string::npos) << f->what;
}

TEST_F(RunSessionSteps, AwaitReadyNamesTheServiceThatNeverGetsReady) {
  add("long", config::StationConfig{}, "master");
  add("never", config::PlantConfig{}, "slave");
  opt_.ready_timeout_s = 1.0;
  RunSession s(scenario_, opt_, fake_publisher(), out_, err_);
  ASSERT_FALSE(s.prepare());
  ASSERT_FALSE(s.spawn());
  const auto f = s.await_ready();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->step, Step::await_ready);
  EXPECT_EQ(f->service, "never");
  EXPECT_EQ(f->describe().rfind("await_ready: service 'never' ", 0), 0u) << f->describe();
  s.stop(false);
  EXPECT_EQ(pub_.starts, 0);
  EXPECT_EQ(pub_.stops, 0);  // never started: no RUN_STOP, only signals
  EXPECT_EQ(s.supervisor().alive_count(), 0u);
}

// The only service crashes: the poll that sees it exit ends the loop, and the crash must still be reported
// (before the run session, such a run ended as "completed").
TEST_F(RunSessionSteps, SuperviseReportsACrashOfTheOnlyService) {
  add("crash_before", config::PlantConfig{}, "slave");
  RunSession s(scenario_, opt_, fake_publisher(), out_, err_);
  ASSERT_FALSE(s.prepare());
  ASSERT_FALSE(s.spawn());
  // The crash child prints READY, then crashes 0.3 s later: supervise reports it.
  const auto f = s.await_ready();
  ASSERT_FALSE(f) << f->describe();
  ASSERT_FALSE(s.start());
  const auto g = s.supervise();
  ASSERT_TRUE(g);
  EXPECT_EQ(g->step, Step::supervise);
  EXPECT_EQ(g->service, "crash_before");
  EXPECT_NE(g->what.find("signal 11"), std::string::npos) << g->what;
  s.stop(false);
  EXPECT_EQ(s.summarise(g), kExitFailure);
  const auto j = nlohmann::json::parse(read_file(*opt_.run_dir / "summary.json"));
  EXPECT_EQ(j["run"]["failed_step"], "supervise");
  EXPECT_EQ(j["run"]["failed_service"], "crash_before");
}

TEST_F(RunSessionSteps, SuperviseReportsAnInterruptAsItsOwnExitCode) {
  add("long", config::StationConfig{}, "master");
  scenario_.duration_s = 30;
  RunSession s(scenario_, opt_, fake_publisher(), out_, err_);
  ASSERT_FALSE(s.prepare());
  ASSERT_FALSE(s.spawn());
  ASSERT_FALSE(s.await_ready());
  ASSERT_FALSE(s.start());
  runtime::request_stop();
  const auto f = s.supervise();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->step, Step::supervise);
  EXPECT_EQ(f->exit_code, kExitInterrupted);
  EXPECT_TRUE(f->service.empty());
  s.stop(true);
  EXPECT_EQ(pub_.stops, 1);
  EXPECT_EQ(s.supervisor().alive_count(), 0u);
  EXPECT_EQ(s.summarise(f), kExitInterrupted);
}

TEST_F(RunSessionSteps, DestroyingASessionLeavesNoProcess) {
  add("long", config::StationConfig{}, "master");
  {
    RunSession s(scenario_, opt_, fake_publisher(), out_, err_);
    ASSERT_FALSE(s.prepare());
    ASSERT_FALSE(s.spawn());
    ASSERT_FALSE(s.await_ready());
  }
  expect_all_gone();
}
