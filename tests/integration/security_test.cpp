// DDS Security (docs/security.md) end to end: credentials made by deploy/security/make-credentials,
// the launcher and every service with its own identity. A secured run gives the unsecured figures;
// a participant without credentials, or with an identity from another CA, gets no sample of the
// run; a service cannot write a topic its permissions do not grant.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <signal.h>

#include <fstream>
#include <future>
#include <regex>
#include <sstream>

#include "dds/env.hpp"
#include "process.hpp"

namespace teleop::itest {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr int kDomain = 183;

class Secured : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_dir(std::string("security-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    // seed002_exp2 on a fixed domain (the security documents name it).
    std::ifstream in(source_path("deploy/scenarios/seed002_exp2.yaml"));
    std::stringstream text;
    text << in.rdbuf();
    scenario_ = dir_ / "seed002_exp2_secured.yaml";
    std::ofstream(scenario_) << text.str() << "\ndomain_id: " << kDomain << "\n";
    const auto made = run_command(source_path("deploy/security/make-credentials") + " " + scenario_.string() + " " +
                                  (dir_ / "ca1").string() + " --identity monitor:");
    ASSERT_EQ(made.exit_code, 0) << made.output;
    // Another CA with the same subjects: a valid-looking identity the run's CA never signed.
    const auto other = run_command(source_path("deploy/security/credentials") + " " + (dir_ / "ca2").string() + " " +
                                   std::to_string(kDomain) + " '*' monitor: station:slave/measured_js");
    ASSERT_EQ(other.exit_code, 0) << other.output;
  }

  itest::Run launch_with(const fs::path& scenario, const std::string& name, const std::string& options) {
    itest::Run run;
    run.dir = dir_ / name;
    run.launcher = run_command(executable("teleop_launch") + " " + scenario.string() + " --no-progress --run-dir " +
                               run.dir.string() + " " + options);
    if (fs::exists(run.dir / "summary.json")) run.summary = read_json(run.dir / "summary.json");
    return run;
  }

  /// The loopback configuration plus `identity`'s credentials from `ca` ("" = none).
  std::string uri_for(const std::string& ca, const std::string& identity) const {
    const std::string base = "file://" + dds::default_config_path();
    if (ca.empty()) return base;
    return base + ",file://" + (dir_ / ca / (identity + ".security.xml")).string();
  }

  /// The type-evolution peer as another participant of the run (JointState is appendable, so the
  /// peer's extended type reads the run's samples).
  std::string peer(const std::string& uri, const std::string& args) const {
    return "CYCLONEDDS_URI='" + uri + "' " + (teleop::test_paths::bin_dir() / "type_evolution_peer_v2").string() + " " + args;
  }

  fs::path dir_, scenario_;
};

TEST_F(Secured, ASecuredRunGivesTheFiguresOfAnUnsecuredOne) {
  // 4 s runs (the analysis settles after 3 s): the lockstep figures compare as well as over 10 s, and
  // the real-time ones below need a few thousand samples.
  std::ifstream in(scenario_);
  std::stringstream text;
  text << in.rdbuf();
  const auto short_run = dir_ / "seed002_exp2_secured_4s.yaml";
  std::ofstream(short_run) << with_duration(text.str(), 4);
  const auto plain = launch_with(short_run, "plain", "");
  ASSERT_EQ(plain.launcher.exit_code, 0) << plain.launcher.output;
  const auto secured = launch_with(short_run, "secured", "--security " + (dir_ / "ca1").string());
  ASSERT_EQ(secured.launcher.exit_code, 0) << secured.launcher.output;
  EXPECT_NE(secured.launcher.output.find("DDS Security: credentials from"), std::string::npos);
  EXPECT_NE(secured.summary["run"]["dds_security"].get<std::string>(), "");
  EXPECT_EQ(control_figures(plain.summary), control_figures(secured.summary))
      << "the secured lockstep run differs from the unsecured one";
  // The cost of security on the links, from real-time runs of one invocation (printed, not asserted).
  const auto plain_rt = launch_with(short_run, "plain_rt", "--time realtime");
  const auto secured_rt = launch_with(short_run, "secured_rt", "--time realtime --security " + (dir_ / "ca1").string());
  ASSERT_EQ(plain_rt.launcher.exit_code, 0) << plain_rt.launcher.output;
  ASSERT_EQ(plain_rt.summary["run"]["duration_s"], 4.0) << plain_rt.launcher.output;
  ASSERT_EQ(secured_rt.launcher.exit_code, 0) << secured_rt.launcher.output;
  for (const auto* r : {&plain_rt, &secured_rt}) {
    const auto& d = r->summary["loops"]["plant"]["links"]["slave/servo_jf"]["measured_delay_ms"];
    const auto& s = r->summary["loops"]["controller"]["links"]["slave/measured_js"]["measured_delay_ms"];
    std::cout << (r == &plain_rt ? "unsecured" : "secured  ") << ": slave/servo_jf delay p50 " << d["p50"] << " p99 "
              << d["p99"] << " ms; slave/measured_js p50 " << s["p50"] << " p99 " << s["p99"] << " ms; ready after "
              << r->summary["run"]["services"]["plant"]["ready_after_s"] << " s" << std::endl;
  }
}

TEST_F(Secured, OnlyTheRunsCredentialsGetSamplesAndNoServiceWritesAnotherServicesTopic) {
  // A paced lockstep run of 30 s: every writer is reliable, and there is time for the probes.
  std::ifstream in(scenario_);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = with_duration(text.str(), 30);
  s = std::regex_replace(s, std::regex("\ntime:\n  mode: lockstep"), "\ntime:\n  paced: true\n  mode: lockstep");
  const auto long_run = dir_ / "seed002_exp2_secured_30s.yaml";
  std::ofstream(long_run) << s;
  Background launcher(executable("teleop_launch") + " " + long_run.string() + " --no-progress --run-dir " +
                          (dir_ / "long").string() + " --security " + (dir_ / "ca1").string(),
                      dir_ / "launcher.log");
  ASSERT_TRUE(launcher.wait_for("RUN_START", 30s)) << launcher.log();
  std::smatch m;
  const auto log = launcher.log();
  ASSERT_TRUE(std::regex_search(log, m, std::regex("partition (\\S+)"))) << log;
  const std::string partition = m[1];
  const std::string read = "sub " + std::to_string(kDomain) + " 20 6 slave/measured_js " + partition;
  auto with = [&](const std::string& uri, const std::string& args) {
    return std::async(std::launch::async, [this, uri, args] { return run_command(peer(uri, args)); });
  };
  auto monitor = with(uri_for("ca1", "monitor"), read);
  auto no_credentials = with(uri_for("", ""), read);
  auto other_ca = with(uri_for("ca2", "monitor"), read);
  auto intruder = with(uri_for("ca1", "station"), "pub " + std::to_string(kDomain) + " 5 slave/measured_js " + partition);
  const auto monitor_run = monitor.get();
  EXPECT_EQ(monitor_run.exit_code, 0) << "the run's own CA should let its monitor read: " << monitor_run.output;
  EXPECT_NE(monitor_run.output.find("received 20 samples"), std::string::npos) << monitor_run.output;
  for (auto* f : {&no_credentials, &other_ca}) {
    const auto r = f->get();
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("received 0 samples"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("got seq="), std::string::npos) << r.output;
  }
  const auto intruder_run = intruder.get();
  EXPECT_EQ(intruder_run.exit_code, 3) << intruder_run.output;
  EXPECT_NE(intruder_run.output.find("create writer: -13"), std::string::npos)
      << "DDS_RETCODE_NOT_ALLOWED_BY_SECURITY expected: " << intruder_run.output;
  launcher.stop(SIGINT);
}

}  // namespace
}  // namespace teleop::itest
