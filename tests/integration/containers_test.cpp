// Runs over several hosts in real containers (docs/compose.md): the shipped three-host scenario
// (deploy/scenarios/seed002_exp2_three_hosts.yaml) through deploy/compose, one container per host on a
// Docker engine, the image of this build's binaries (made by the fixture `containers.image`, the engine
// started by `containers.engine_up` when none runs: tests/integration/CMakeLists.txt). The counterpart of
// hosts_test.cpp (namespace hosts), with the engine's bridge network, name spaces and images between
// the hosts. Each test has its own compose project and subnet and takes its containers down at the end.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "process.hpp"

namespace teleop::itest {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// The image the fixture built (tests/integration/CMakeLists.txt passes the same name to deploy/compose).
const std::string kImage = TELEOP_CONTAINER_IMAGE;

std::string shell_quote(const std::string& s) { return "'" + std::regex_replace(s, std::regex("'"), "'\\''") + "'"; }

/// The Docker client deploy/engine uses.
std::string docker() {
  static const std::string client = [] {
    auto r = run_command(source_path("deploy/engine") + " docker");
    return r.exit_code == 0 ? r.output.substr(0, r.output.find_last_not_of("\n") + 1) : std::string("docker");
  }();
  return client;
}

/// Seconds from launch to RUN_START, from the launcher's "RUN_START <s> s after launch" line.
double run_start_after_s(const std::string& launcher_output) {
  std::smatch m;
  if (!std::regex_search(launcher_output, m, std::regex("RUN_START ([0-9.]+) s after launch"))) return -1;
  return std::stod(m[1]);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class Containers : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(geteuid(), 0) << "the container tests start a Docker engine when none runs: run them as root";
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fresh_dir(std::string("containers-") + info->name());
    // A project and a subnet per test: a set left by a killed run never collides with the next one.
    static int index = 0;
    project_ = "teleop-itest-" + std::to_string(getpid()) + "-" + std::to_string(++index);
    subnet_ = "10.78." + std::to_string(100 + (getpid() + index) % 100);
  }
  void TearDown() override {
    if (!compose_file_.empty()) compose("down -t 1 --remove-orphans");
  }

  /// The shipped three-host scenario, with `clock offsets` (h2 +50 ms, h3 -50 ms) if asked; then 5 s
  /// long, as the real-time checks need (the analysis settles after 3 s).
  fs::path scenario(bool wrong_clocks) {
    std::string s = read_text(source_path("deploy/scenarios/seed002_exp2_three_hosts.yaml"));
    if (wrong_clocks) {
      s = with_duration(s, 5);
      for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
               {"{address: 10.77.0.2}", "{address: 10.77.0.2, clock_offset_s: 0.05}"},
               {"{address: 10.77.0.3}", "{address: 10.77.0.3, clock_offset_s: -0.05}"}}) {
        const auto at = s.find(from);
        EXPECT_NE(at, std::string::npos) << "seed002_exp2_three_hosts.yaml's hosts block changed";
        if (at != std::string::npos) s.replace(at, from.size(), to);
      }
    }
    const auto file = dir_ / "three_hosts.yaml";
    std::ofstream(file) << s;
    return file;
  }

  /// deploy/compose of `scenario` into dir_/set with `options`; the set's compose file is then used.
  void generate(const fs::path& scenario, const std::string& options = "") {
    const auto out = dir_ / "set";
    const auto r = run_command("BUILD_DIR=" + shell_quote(teleop::test_paths::build_dir().string()) + " " +
                               source_path("deploy/compose") + " " + scenario.string() + " " + out.string() +
                               " --image " + kImage + " --subnet " + subnet_ + " " + options);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    compose_file_ = out / "docker-compose.yml";
  }

  CommandResult compose(const std::string& args) const {
    return run_command("docker-compose --ansi never -p " + project_ + " -f " + compose_file_.string() + " " + args);
  }
  std::string compose_command(const std::string& args) const {
    return "docker-compose --ansi never -p " + project_ + " -f " + compose_file_.string() + " " + args;
  }
  std::string container(const std::string& host) const { return project_ + "_" + host + "_1"; }
  fs::path runs() const { return compose_file_.parent_path() / "runs"; }

  /// The commands of the processes in `host`'s container (docker top), without docker's init.
  std::vector<std::string> processes_in(const std::string& host) const {
    const auto r = run_command(docker() + " top " + container(host) + " -o pid,comm");  // docker top needs the pid
    std::vector<std::string> names;
    std::istringstream in(r.output);
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string pid, comm;
      if (fields >> pid >> comm && comm != "docker-init") names.push_back(comm);
    }
    return names;
  }

  /// The launcher in h1's container over the agents of h2 and h3, started first (`up -d`).
  itest::Run launch_in_h1(const std::string& name, const std::string& options = "") {
    const auto up = compose("up -d h2 h3");
    EXPECT_EQ(up.exit_code, 0) << up.output;
    itest::Run run;
    run.dir = runs() / name;
    run.launcher = compose(launcher_command(name, options));
    if (fs::exists(run.dir / "summary.json")) run.summary = read_json(run.dir / "summary.json");
    return run;
  }
  /// `up --exit-code-from h1`, as a user runs it: the run the launcher's container made (its folder
  /// from the launcher's "run folder:" line; no folder if it printed none).
  itest::Run up_until_h1_exits() {
    itest::Run run;
    run.launcher = compose("up --exit-code-from h1");
    std::smatch m;
    if (std::regex_search(run.launcher.output, m, std::regex("run folder: /runs/(\\S+)"))) run.dir = runs() / m[1].str();
    if (!run.dir.empty() && fs::exists(run.dir / "summary.json")) run.summary = read_json(run.dir / "summary.json");
    return run;
  }

  std::string launcher_command(const std::string& name, const std::string& options) const {
    return "run --rm h1 /opt/teleop/bin/teleop_launch /teleop/scenario.yaml --host h1 --no-progress --run-dir /runs/" +
           name + " " + options;
  }



  fs::path dir_;
  std::string project_;
  std::string subnet_;
  fs::path compose_file_;
};

// As a user runs it (docs/compose.md): `docker-compose up --exit-code-from h1`, the launcher's container
// exiting with the run. Lockstep: the figures are those of the one-host run of seed002_exp2.yaml.
TEST_F(Containers, Seed002Exp2InLockstepOnThreeContainersGivesTheOneHostFigures) {
  const auto one_host = launch_seed("seed002_exp2");
  ASSERT_EQ(one_host.launcher.exit_code, 0) << one_host.launcher.output;
  generate(scenario(false));
  const auto three = up_until_h1_exits();
  const auto& up = three.launcher;
  expect_completed_on_three_hosts(three);
  if (HasFatalFailure()) return;
  EXPECT_EQ(control_figures(one_host.summary), control_figures(three.summary))
      << "the lockstep run over three containers differs from the one on one host";
  const double one_s = run_start_after_s(one_host.launcher.output), three_s = run_start_after_s(up.output);
  EXPECT_GT(three_s, 0.0) << up.output;
  std::cout << "launch to RUN_START: one host " << one_s << " s, three containers " << three_s << " s; slave rms "
            << three.summary["tracking"]["slave"]["rms_mm"] << " mm on both" << std::endl;
}

// Real time, h2's clock +50 ms and h3's -50 ms: the launcher measures the offsets and corrects them, and
// the slave tracks within the 1 mm after 3 s that seed002_exp2.yaml is tuned for (its header).
TEST_F(Containers, Seed002Exp2InRealTimeAcrossContainersWithWrongClocksIsCorrected) {
  generate(scenario(true));
  const auto run = launch_in_h1("realtime", "--time realtime");
  expect_completed_on_three_hosts(run);
  if (HasFatalFailure()) return;
  const auto& hosts = run.summary["run"]["hosts"];
  EXPECT_NEAR(hosts["h2"]["clock_offset_ms"].get<double>(), 50.0, 5.0) << hosts.dump(2);
  EXPECT_NEAR(hosts["h3"]["clock_offset_ms"].get<double>(), -50.0, 5.0) << hosts.dump(2);
  EXPECT_EQ(hosts["h2"]["clock_corrected"], true);
  EXPECT_NEAR(run.summary["loops"]["controller"]["run_clock_shift_ms"].get<double>(), 0.0, 5.0)
      << "h2's run clock is not the launcher's after the correction";
  const auto& slave = run.summary["tracking"]["slave"];
  EXPECT_LT(slave["rms_mm"].get<double>(), 1.0) << slave.dump();
  const double p50 = run.summary["loops"]["controller"]["links"]["slave/measured_js"]["measured_delay_ms"]["p50"];
  EXPECT_LT(p50, 10.0) << "h3's 100 ms clock error against h2 still shows in the delays";
  std::cout << "real time over three containers, clocks +50/-50 ms corrected: slave rms " << slave["rms_mm"]
            << " mm, max " << slave["max_mm"] << " mm; controller slave/measured_js p50 " << p50
            << " ms; RUN_START " << run_start_after_s(run.launcher.output) << " s after launch" << std::endl;
}

// `docker kill` of the plant's host: the launcher names the lost host within --agent-timeout (2 s) and
// its heartbeat period, the surviving agent stops its service and runs only itself, and the surviving
// hosts' logs are in the run folder.
TEST_F(Containers, AKilledAgentContainerStopsTheRunNamingItsHostAndLeavesNothingRunning) {
  generate(scenario(false));
  const auto up = compose("up -d h2 h3");
  ASSERT_EQ(up.exit_code, 0) << up.output;
  Background launcher(compose_command(launcher_command("killed", "--time realtime")), dir_ / "launcher.log");
  ASSERT_TRUE(launcher.wait_for("RUN_START", 30s)) << launcher.log();
  std::this_thread::sleep_for(2s);
  const auto killed_at = std::chrono::steady_clock::now();
  const auto kill = run_command(docker() + " kill " + container("h3"));
  ASSERT_EQ(kill.exit_code, 0) << kill.output;
  const bool named = launcher.wait_for("agent lost: no word from host 'h3'", 30s);
  const double named_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  const auto code = launcher.wait_exit(30s);
  const double stopped_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  EXPECT_TRUE(named) << launcher.log();
  ASSERT_TRUE(code.has_value()) << "the launcher did not stop after h3's container was killed\n" << launcher.log();
  EXPECT_EQ(*code, 1) << launcher.log();
  const auto summary = read_json(runs() / "killed" / "summary.json");
  EXPECT_NE(summary["run"]["status"].get<std::string>().find("h3"), std::string::npos) << summary["run"].dump(2);
  for (const char* log : {"station.log", "controller.log", "controller.csv"})
    EXPECT_TRUE(fs::exists(runs() / "killed" / log)) << log << " of a surviving host is not in the run folder";
  std::vector<std::string> left;
  for (int i = 0; i < 50 && (left = processes_in("h2")) != std::vector<std::string>{"teleop_agent"}; ++i)
    std::this_thread::sleep_for(100ms);
  EXPECT_EQ(left, std::vector<std::string>{"teleop_agent"}) << "left running on h2";
  const auto ps = compose("ps -q h1");
  EXPECT_EQ(ps.output.find_first_not_of(" \n"), std::string::npos) << "a launcher container is left: " << ps.output;
  // Printed, not asserted (a wall-clock time on a shared machine): the loss is named after --agent-timeout
  // (2 s) plus a heartbeat period; the exit comes after the fetch step's --lost-host-wait (5 s).
  std::cout << "h3's container killed: lost host named after " << named_after_s << " s, launcher exit " << *code
            << " after " << stopped_after_s << " s" << std::endl;
}

// DDS Security (docs/security.md) between containers: the credentials of deploy/security/make-credentials
// copied into the set (deploy/compose --security), every process with its identity, every sample
// encrypted; the figures are those of the one-host run without security.
TEST_F(Containers, ASecuredRunGivesTheFiguresOfAnUnsecuredOne) {
  const auto one_host = launch_seed("seed002_exp2");
  ASSERT_EQ(one_host.launcher.exit_code, 0) << one_host.launcher.output;
  const auto file = scenario(false);
  const auto creds = dir_ / "creds";
  const auto made = run_command(source_path("deploy/security/make-credentials") + " " + file.string() + " " +
                                creds.string());
  ASSERT_EQ(made.exit_code, 0) << made.output;
  generate(file, "--security " + creds.string());
  const auto secured = up_until_h1_exits();
  const auto& up = secured.launcher;
  expect_completed_on_three_hosts(secured);
  if (HasFatalFailure()) return;
  EXPECT_EQ(up.output.find("without --security"), std::string::npos) << up.output;
  // The launcher's own participant is secured, and with the governance's refusal of unauthenticated
  // participants it could not have reached an agent, nor a service its peer, that was not.
  EXPECT_NE(up.output.find("DDS Security: credentials from /teleop/security"), std::string::npos) << up.output;
  EXPECT_EQ(secured.summary["run"]["dds_security"], "/teleop/security");
  EXPECT_EQ(control_figures(one_host.summary), control_figures(secured.summary));
}

}  // namespace
}  // namespace teleop::itest
