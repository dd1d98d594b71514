// Runs over several hosts (docs/hosts.md) on namespace hosts (deploy/hosts): three network
// namespaces on one bridge, a host agent in two of them, the launcher in the first, and the
// services placed across them talking real DDS over the bridge. Host clocks are made wrong on
// purpose (h2 +50 ms, h3 -50 ms; namespaces share the kernel clock, so the application clock is
// offset): the launcher measures and corrects them.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

#include "process.hpp"
#include "test_paths.hpp"

namespace teleop::itest {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// The namespace hosts' name prefix (deploy/hosts --prefix): TELEOP_TEST_NETNS_PREFIX if set, so two
/// checkouts can run this test at the same time on one machine without removing each other's hosts.
const std::string kPrefix = [] {
  const char* p = std::getenv("TELEOP_TEST_NETNS_PREFIX");
  return std::string(p != nullptr && *p != '\0' ? p : "itest");
}();

std::string hosts_script() { return source_path("deploy/hosts"); }

/// `command` in namespace host `host`, without a CYCLONEDDS_URI from the test's environment (each
/// program there generates its host's configuration from the scenario).
std::string in_host(const std::string& host, const std::string& command) {
  return hosts_script() + " exec " + host + " --prefix " + kPrefix + " env -u CYCLONEDDS_URI " + command;
}

/// The pids of the processes in namespace host `host`.
std::vector<int> pids_in(const std::string& host) {
  const auto r = run_command("ip netns pids " + kPrefix + "-" + host);
  std::vector<int> pids;
  std::istringstream in(r.output);
  for (int pid; in >> pid;) pids.push_back(pid);
  return pids;
}

/// pids_in(`host`) without the zombies (ended, not yet reaped by their parent).
std::vector<int> running_in(const std::string& host) {
  std::vector<int> running;
  for (const int pid : pids_in(host)) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    const auto paren = text.rfind(')');  // "pid (name) state ..."
    if (paren != std::string::npos && paren + 2 < text.size() && text[paren + 2] != 'Z') running.push_back(pid);
  }
  return running;
}

/// Cuts namespace host `host` off the bridge (the bridge end of its link down) or, `up`, restores it.
void set_link(const std::string& host, bool up) {
  const auto r = run_command("ip link set " + kPrefix + "-" + host + "-br " + (up ? "up" : "down"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

/// CLOCK_REALTIME now [ns]: a host's run clock here (its artificial error corrected).
int64_t realtime_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// Seconds from launch to RUN_START, from the launcher's "RUN_START <s> s after launch" line.
double run_start_after_s(const std::string& launcher_output) {
  std::smatch m;
  if (!std::regex_search(launcher_output, m, std::regex("RUN_START ([0-9.]+) s after launch"))) return -1;
  return std::stod(m[1]);
}

class NamespaceHosts : public ::testing::Test {
 protected:
  void SetUp() override {
    // CI runs as root; elsewhere this test says why it cannot run rather than pass.
    ASSERT_EQ(geteuid(), 0) << "namespace hosts need root (ip netns): run the integration tests as root";
    const auto up = run_command(hosts_script() + " up 3 --prefix " + kPrefix);
    ASSERT_EQ(up.exit_code, 0) << up.output;
    dir_ = fresh_dir(std::string("hosts-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    agents_.clear();
    run_command(hosts_script() + " down --prefix " + kPrefix);
  }

  /// deploy/scenarios/<seed>.yaml placed on the namespace hosts: station on h1 (the launcher's),
  /// controller and delay estimator on h2, plant on h3; h2's clock +50 ms, h3's -50 ms.
  /// `duration_s` > 0 [s] replaces the seed's duration (with_duration).
  fs::path placed(const std::string& seed, double duration_s = 0) {
    std::ifstream in(source_path("deploy/scenarios/" + seed + ".yaml"));
    std::stringstream text;
    text << in.rdbuf();
    std::string s = duration_s > 0 ? with_duration(text.str(), duration_s) : text.str();
    for (const auto& [svc, host] : std::vector<std::pair<std::string, std::string>>{
             {"station", "h1"}, {"controller", "h2"}, {"plant", "h3"}, {"delay_estimator", "h2"}}) {
      const std::string key = "\n  " + svc + ":\n";
      const auto at = s.find(key);
      if (at != std::string::npos) s.insert(at + key.size(), "    host: " + host + "\n");
    }
    s += "\ndomain_id: 177\nhosts:\n  h1: {address: 10.77.0.1}\n  h2: {address: 10.77.0.2, clock_offset_s: 0.05}\n"
         "  h3: {address: 10.77.0.3, clock_offset_s: -0.05}\n";
    std::string stem = seed;
    std::replace(stem.begin(), stem.end(), '/', '_');
    const auto file = dir_ / (stem + "_on_three_hosts.yaml");
    std::ofstream(file) << s;
    return file;
  }

  /// Starts the agents of h2 and h3 (with `options`) and waits until each is ready.
  void start_agents(const fs::path& scenario, const std::string& options = "") {
    for (const char* host : {"h2", "h3"}) {
      agents_.push_back(std::make_unique<Background>(
          in_host(host, executable("teleop_agent") + " --host " + host + " --scenario " + scenario.string() +
                            " --work-dir " + (dir_ / (std::string("agent-") + host)).string() + " " + options),
          dir_ / (std::string("agent-") + host + ".log")));
      ASSERT_TRUE(agents_.back()->wait_for(std::string("READY ") + host, 10s)) << agents_.back()->log();
    }
  }

  /// teleop_launch on h1.
  itest::Run launch_on_h1(const fs::path& scenario, const std::string& name, const std::string& options = "") {
    itest::Run run;
    run.dir = dir_ / name;
    run.launcher = run_command(in_host("h1", executable("teleop_launch") + " " + scenario.string() +
                                                 " --no-progress --run-dir " + run.dir.string() + " " + options));
    if (fs::exists(run.dir / "summary.json")) run.summary = read_json(run.dir / "summary.json");
    return run;
  }



  fs::path dir_;
  std::vector<std::unique_ptr<Background>> agents_;
};

TEST_F(NamespaceHosts, Seed002Exp2InLockstepOnThreeHostsGivesTheOneHostFigures) {
  const auto one_host = launch_seed("seed002_exp2");
  ASSERT_EQ(one_host.launcher.exit_code, 0) << one_host.launcher.output;
  const auto scenario = placed("seed002_exp2");
  start_agents(scenario);
  const auto three_hosts = launch_on_h1(scenario, "three_hosts");
  expect_completed_on_three_hosts(three_hosts);
  EXPECT_EQ(control_figures(one_host.summary), control_figures(three_hosts.summary))
      << "the lockstep run over three hosts differs from the one on one host";
  // The wrong clocks were measured (and did not matter in simulated time).
  EXPECT_NEAR(three_hosts.summary["run"]["hosts"]["h2"]["clock_offset_ms"].get<double>(), 50.0, 5.0);
  EXPECT_NEAR(three_hosts.summary["run"]["hosts"]["h3"]["clock_offset_ms"].get<double>(), -50.0, 5.0);
  std::cout << "launch to RUN_START: one host " << run_start_after_s(one_host.launcher.output) << " s, three hosts "
            << run_start_after_s(three_hosts.launcher.output) << " s" << std::endl;
}

// Wave variables through 200 ms, the master's station on h1, the slave's controller on h2, its plant
// on h3: the waves cross the hosts on master/channel and slave/channel, and the figures are the
// one-host run's, the bilateral ones (energies per port, force and position tracking) included.
TEST_F(NamespaceHosts, WaveVariablesInLockstepOnThreeHostsGiveTheOneHostFigures) {
  const auto one_host = launch(source_path("deploy/scenarios/bilateral/wave_press.yaml"), "wave_press_one_host");
  ASSERT_EQ(one_host.launcher.exit_code, 0) << one_host.launcher.output;
  const auto scenario = placed("bilateral/wave_press");
  start_agents(scenario);
  const auto three_hosts = launch_on_h1(scenario, "three_hosts");
  expect_completed_on_three_hosts(three_hosts);
  EXPECT_EQ(control_figures(one_host.summary), control_figures(three_hosts.summary))
      << "the lockstep run over three hosts differs from the one on one host";
  EXPECT_EQ(one_host.summary["bilateral"], three_hosts.summary["bilateral"]);
  EXPECT_LE(three_hosts.summary["bilateral"]["station"]["channel_energy_j"].get<double>(), 0.0);
  EXPECT_GE(three_hosts.summary["samples"]["station"]["received"]["slave/channel"].get<int64_t>(), 7700);
}

TEST_F(NamespaceHosts, APluginIsSentWithTheScenarioAndLoadedByTheServicesOfEveryHost) {
  // The controller on h2 runs the test plugin's law (tests/unit/plugin), named relative to the scenario.
  fs::create_directories(dir_ / "plugins");
  fs::copy_file(teleop::test_paths::build_dir() / "lib" / "test_plugins" / "good.so", dir_ / "plugins" / "good.so");
  const auto scenario = placed("seed002_exp2");
  std::ifstream in(scenario);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = "plugins: [plugins/good.so]\n" + text.str();
  const std::string law = "      law: pd_gravity_tracking\n      kp: [2.5, 2.5, 2.5]\n      kd: [0.05, 0.05, 0.05]\n";
  const auto at = s.find("  controller:");
  ASSERT_NE(s.find(law, at), std::string::npos) << "the seed's controller section changed";
  s.replace(s.find(law, at), law.size(), "      law: plugin_spring\n      plugin_stiffness: 2.5\n");
  std::ofstream(scenario) << s;
  start_agents(scenario, "--keep-runs");  // the run folders stay, with the copy each host loaded
  const auto run = launch_on_h1(scenario, "plugin");
  expect_completed_on_three_hosts(run);
  // h2's controller loaded the copy the launcher sent to its agent, not the launcher's file.
  std::ifstream log(run.dir / "controller.log");
  const std::string controller_log((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(controller_log, m, std::regex("plugin 'test_plugin' loaded from (\\S+)")))
      << controller_log;
  const fs::path loaded = m[1].str();
  EXPECT_EQ(loaded.filename(), "good.so");
  EXPECT_TRUE(loaded.string().rfind((dir_ / "agent-h2").string(), 0) == 0) << loaded;
  EXPECT_TRUE(loaded.parent_path().filename() == "plugins" && loaded.parent_path().parent_path().filename() == "scenario")
      << loaded;
  EXPECT_EQ(fs::file_size(loaded), fs::file_size(dir_ / "plugins" / "good.so"));
}

TEST_F(NamespaceHosts, Seed002Exp4InLockstepOnThreeHostsGivesTheOneHostFigures) {
  const auto one_host = launch_seed("seed002_exp4");
  ASSERT_EQ(one_host.launcher.exit_code, 0) << one_host.launcher.output;
  const auto scenario = placed("seed002_exp4");
  start_agents(scenario);
  const auto three_hosts = launch_on_h1(scenario, "three_hosts");
  expect_completed_on_three_hosts(three_hosts);
  EXPECT_EQ(three_hosts.summary["run"]["services"]["delay_estimator"]["host"], "h2");
  EXPECT_EQ(control_figures(one_host.summary), control_figures(three_hosts.summary))
      << "the lockstep run over three hosts differs from the one on one host";
  EXPECT_LT(three_hosts.summary["tracking"]["slave"]["lag_rms_mm"].get<double>(), 0.5);
  // The same placement in real time, host clocks corrected: figures printed, not asserted.
  const auto realtime = launch_on_h1(scenario, "three_hosts_realtime", "--time realtime");
  expect_completed_on_three_hosts(realtime);
  const auto& rt = realtime.summary["tracking"]["slave"];
  const auto& est = realtime.summary["loops"]["delay_estimator"]["estimates"];
  std::cout << "seed002_exp4 real time on three hosts: slave rms " << rt["rms_mm"] << " mm, lag rms " << rt["lag_rms_mm"]
            << " mm (lockstep " << three_hosts.summary["tracking"]["slave"]["lag_rms_mm"] << " mm); estimates "
            << est.dump() << std::endl;
}

// DDS Security across hosts (docs/security.md): the agents and every service with their identities.
TEST_F(NamespaceHosts, ASecuredRunOnThreeHostsGivesTheOneHostFigures) {
  const auto one_host = launch_seed("seed002_exp2");
  ASSERT_EQ(one_host.launcher.exit_code, 0) << one_host.launcher.output;
  const auto scenario = placed("seed002_exp2");
  const auto creds = dir_ / "creds";
  const auto made = run_command(source_path("deploy/security/make-credentials") + " " + scenario.string() + " " +
                                creds.string());
  ASSERT_EQ(made.exit_code, 0) << made.output;
  start_agents(scenario, "--security " + creds.string());
  const auto secured = launch_on_h1(scenario, "secured", "--security " + creds.string());
  expect_completed_on_three_hosts(secured);
  EXPECT_EQ(secured.summary["run"]["dds_security"], creds.string());
  EXPECT_EQ(control_figures(one_host.summary), control_figures(secured.summary))
      << "the secured run over three hosts differs from the unsecured one on one host";
}

// Real time across hosts whose clocks are 100 ms apart: corrected, the links' measured delays are
// the network's; uncorrected (--no-clock-sync), they carry the clocks' error, which shows the
// offsets really reach the time stamps. Real-time figures are printed, not asserted.
TEST_F(NamespaceHosts, Seed002Exp2InRealTimeAcrossHostsWithWrongClocks) {
  const auto scenario = placed("seed002_exp2", 4);  // thousands of samples per link: enough for a p50
  start_agents(scenario);
  const auto corrected = launch_on_h1(scenario, "corrected", "--time realtime");
  expect_completed_on_three_hosts(corrected);
  const auto uncorrected = launch_on_h1(scenario, "uncorrected", "--time realtime --no-clock-sync");
  ASSERT_EQ(uncorrected.launcher.exit_code, 0) << uncorrected.launcher.output;
  EXPECT_EQ(uncorrected.summary["run"]["hosts"]["h2"]["clock_corrected"], false);
  // slave/measured_js goes from h3 (-50 ms) to h2 (+50 ms): uncorrected it looks 100 ms late.
  auto p50 = [](const itest::Run& r, const char* svc, const char* topic) {
    return r.summary["loops"][svc]["links"][topic]["measured_delay_ms"]["p50"].get<double>();
  };
  const double error_ms = p50(uncorrected, "controller", "slave/measured_js") - p50(corrected, "controller", "slave/measured_js");
  EXPECT_NEAR(error_ms, 100.0, 10.0) << "the hosts' clock error did not reach the time stamps as it should";
  // Uncorrected, the age check counts the measured offsets as clock uncertainty (docs/hosts.md#clocks):
  // the state from h3, 100 ms "late" by h2's clock, is not rejected wholesale as too old.
  EXPECT_NEAR(uncorrected.summary["run"]["hosts"]["h2"]["clock_uncertainty_ms"].get<double>(), 100.0, 10.0);
  const auto& state_in = uncorrected.summary["loops"]["controller"];
  EXPECT_LT(state_in["rejected_by_reason"]["slave/measured_js"]["too_old"].get<int64_t>(),
            uncorrected.summary["samples"]["controller"]["received"]["slave/measured_js"].get<int64_t>() / 10);
  const double shift_ms = corrected.summary["loops"]["controller"]["run_clock_shift_ms"].get<double>();
  EXPECT_NEAR(shift_ms, 0.0, 5.0) << "h2's run clock is not the launcher's after the correction";
  for (const auto* r : {&corrected, &uncorrected})
    std::cout << (r == &corrected ? "corrected  " : "uncorrected") << ": slave rms "
              << r->summary["tracking"]["slave"]["rms_mm"] << " mm, max " << r->summary["tracking"]["slave"]["max_mm"]
              << " mm; controller slave/measured_js p50 " << p50(*r, "controller", "slave/measured_js")
              << " ms, master/measured_cp p50 " << p50(*r, "controller", "master/measured_cp")
              << " ms; plant slave/servo_jf p50 " << p50(*r, "plant", "slave/servo_jf") << " ms" << std::endl;
}

// A link held back and released (deliverable 2 of issue 21): h2's outgoing traffic, the controller's
// commands to the plant on h3, is queued for ~300 ms by a token bucket of 8 bit/s on h2's eth0 and
// then let go at 10 Gbit/s, so the plant receives a burst of commands up to ~300 ms old at once
// (once h2's socket buffers are full of queued packets the controller's sends block, so its loop
// stalls too: the held-back link pauses the writer as well).
// (A cut of the link, `ip link set down`, loses the packets instead: the kernel queues nothing for a
// veth without carrier, and best-effort DDS does not resend, so it gives no reliable backlog.) The
// plant's command reader keeps 256 samples (a history override; a reader-local policy) so that it
// takes every sample of the burst, not only the newest in its cache when it ticks. Asserted: the
// old commands came (too_old > 0) and none was applied: every CSV row in mode following applies a
// command whose stamp is within command_timeout_s + the clocks' uncertainty of the row's tick.
TEST_F(NamespaceHosts, CommandsHeldBackOnALinkAndReleasedAreRejectedAsTooOldNeverApplied) {
  const auto scenario = placed("seed002_exp2");
  {
    std::ifstream in(scenario);
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    const std::string qos = "      topic: slave/servo_jf\n      qos: control\n";
    const auto at = s.find(qos);
    ASSERT_NE(at, std::string::npos) << "seed002_exp2.yaml's plant command link changed";
    s.replace(at, qos.size(),
              "      topic: slave/servo_jf\n      qos: {profile: control, history: {kind: keep_last, depth: 256}}\n");
    std::ofstream(scenario) << s;
  }
  start_agents(scenario);
  const auto run_dir = dir_ / "held_back";
  Background launcher(in_host("h1", executable("teleop_launch") + " " + scenario.string() +
                                        " --time realtime --no-progress --run-dir " + run_dir.string()),
                      dir_ / "launcher.log");
  ASSERT_TRUE(launcher.wait_for("RUN_START", 30s)) << launcher.log();
  std::this_thread::sleep_for(4s);  // the slave follows by then
  const std::string tbf = " tc qdisc replace dev eth0 root tbf burst 1600 limit 10000000 rate ";
  const auto hold = run_command(in_host("h2", tbf + "8bit"));
  ASSERT_EQ(hold.exit_code, 0) << hold.output;
  std::this_thread::sleep_for(300ms);
  const auto release = run_command(in_host("h2", tbf + "10gbit"));
  ASSERT_EQ(release.exit_code, 0) << release.output;
  const auto code = launcher.wait_exit(60s);
  ASSERT_TRUE(code.has_value()) << launcher.log();
  EXPECT_EQ(*code, 0) << launcher.log();

  const auto plant = read_json(run_dir / "plant.loop.json");
  const int64_t too_old = plant["rejected_by_reason"]["slave/servo_jf"]["too_old"].get<int64_t>();
  EXPECT_GT(too_old, 0) << "no old command reached the plant: the link was not held back\n" << plant.dump(2);
  const double uncertainty_ms = plant["clock_uncertainty_ms"].get<double>();
  const int64_t limit_ns = std::llround((0.03 + uncertainty_ms * 1e-3) * 1e9);  // command_timeout_s 30 ms
  const auto csv = read_csv(run_dir / "plant.csv");
  const std::size_t c_t = csv.col("t_ns"), c_mode = csv.col("mode"), c_cmd_t = csv.col("cmd_t_ns");
  int64_t following = 0, too_old_applied = 0, oldest_applied_ns = 0;
  for (const auto& r : csv.rows) {
    if (r.size() != csv.header.size() || std::stoi(r[c_mode]) != 0) continue;  // following rows only
    ++following;
    const int64_t age_ns = std::stoll(r[c_t]) - std::stoll(r[c_cmd_t]);
    oldest_applied_ns = std::max(oldest_applied_ns, age_ns);
    if (age_ns > limit_ns) ++too_old_applied;
  }
  EXPECT_GT(following, 1000) << "the slave hardly followed its commands";
  EXPECT_EQ(too_old_applied, 0) << "rows in mode following applied a command older than " << limit_ns * 1e-6
                                << " ms; the oldest " << oldest_applied_ns * 1e-6 << " ms";
  std::cout << "held back ~300 ms: the plant rejected " << too_old << " commands as too old; the oldest applied was "
            << oldest_applied_ns * 1e-6 << " ms old (limit " << limit_ns * 1e-6 << " ms); safe stops "
            << plant["safe_stop_entries"] << std::endl;
}

TEST_F(NamespaceHosts, AKilledAgentStopsTheRunNamingItsHostAndLeavesNothingRunning) {
  const auto scenario = placed("seed002_exp2");
  start_agents(scenario);
  const auto run_dir = dir_ / "killed";
  Background launcher(in_host("h1", executable("teleop_launch") + " " + scenario.string() +
                                        " --time realtime --no-progress --run-dir " + run_dir.string()),
                      dir_ / "launcher.log");
  ASSERT_TRUE(launcher.wait_for("RUN_START", 30s)) << launcher.log();
  std::this_thread::sleep_for(2s);
  const auto killed_at = std::chrono::steady_clock::now();
  agents_.back()->stop(SIGKILL);  // h3's agent: the plant's host
  const auto code = launcher.wait_exit(30s);
  const double stopped_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  ASSERT_TRUE(code.has_value()) << "the launcher did not stop after the agent was killed\n" << launcher.log();
  EXPECT_EQ(*code, 1) << launcher.log();
  const auto out = launcher.log();
  EXPECT_NE(out.find("agent lost: no word from host 'h3'"), std::string::npos) << out;
  EXPECT_NE(out.find("service 'plant' on host 'h3'"), std::string::npos) << out;
  const auto summary = read_json(run_dir / "summary.json");
  EXPECT_NE(summary["run"]["status"].get<std::string>().find("h3"), std::string::npos) << summary["run"].dump(2);
  // Nothing is left: h3 is empty (its agent's services died with it), h2 runs only its agent, h1 nothing.
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(pids_in("h3").empty()) << "left running on h3: " << run_command("ip netns pids " + kPrefix + "-h3").output;
  EXPECT_EQ(pids_in("h2"), (std::vector<int>{agents_.front()->pid()}));
  EXPECT_TRUE(pids_in("h1").empty());
  std::cout << "launcher exit " << *code << " " << stopped_after_s << " s after the agent of h3 was killed" << std::endl;
}

/// A run in real time with the plant's host h3 cut off 2 s after RUN_START. Returns the launcher's exit
/// code; `cut_ns` gets the cut's time on the run clock, `isolated_s` how long h3's services ran after it.
struct CutRun {
  std::optional<int> exit;
  std::string output;
  int64_t cut_ns = 0;
  double isolated_s = -1;
  nlohmann::json summary;
};

CutRun run_with_h3_cut(const fs::path& scenario, const fs::path& run_dir, const fs::path& log,
                       std::chrono::milliseconds restore_after, int agent_pid) {
  CutRun r;
  Background launcher(in_host("h1", executable("teleop_launch") + " " + scenario.string() +
                                        " --time realtime --no-progress --run-dir " + run_dir.string()),
                      log);
  if (!launcher.wait_for("RUN_START", 30s)) {
    r.output = launcher.log();
    return r;
  }
  std::this_thread::sleep_for(2s);
  const auto cut = std::chrono::steady_clock::now();
  r.cut_ns = realtime_ns();
  set_link("h3", false);
  // Until only its agent is left on h3 (docs/hosts.md#failures: the isolated services' bound).
  while (std::chrono::steady_clock::now() - cut < 10s && running_in("h3") != std::vector<int>{agent_pid})
    std::this_thread::sleep_for(10ms);
  r.isolated_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - cut).count();
  if (restore_after.count() > 0) {
    std::this_thread::sleep_until(cut + restore_after);
    set_link("h3", true);
  }
  r.exit = launcher.wait_exit(60s);
  r.output = launcher.log();
  if (fs::exists(run_dir / "summary.json")) r.summary = read_json(run_dir / "summary.json");
  return r;
}

/// The run failed and said that it lost h3.
void expect_failed_naming_h3(const CutRun& r) {
  ASSERT_TRUE(r.exit.has_value()) << "the launcher did not end\n" << r.output;
  EXPECT_EQ(*r.exit, 1) << r.output;
  EXPECT_NE(r.output.find("agent lost: no word from host 'h3'"), std::string::npos) << r.output;
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_NE(r.summary["run"]["status"].get<std::string>().find("h3"), std::string::npos) << r.summary["run"].dump(2);
}

/// The plant's CSV shows its safe stop after the cut: rows in mode 1 stamped after `cut_ns`.
void expect_safe_stop_after(const fs::path& plant_csv, int64_t cut_ns) {
  const auto csv = read_csv(plant_csv);
  std::size_t after_cut = 0, safe_stop = 0;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    if (csv.number(i, "t_ns") <= static_cast<double>(cut_ns)) continue;
    ++after_cut;
    if (csv.number(i, "mode") == 1) ++safe_stop;
  }
  EXPECT_GT(after_cut, 0u) << plant_csv << ": no row after the cut";
  EXPECT_GT(safe_stop, 0u) << plant_csv << ": no safe-stop row after the cut";
}

// A host cut off for longer than the agent timeout: the run fails naming it, its agent keeps the
// host's files, summary.json says which are missing and where they wait, and once the link is
// back `teleop_launch --fetch` brings them, after which summary.json lists nothing missing and the
// agent deletes its copy.
TEST_F(NamespaceHosts, ACutHostKeepsItsFilesUntilTeleopLaunchFetchBringsThem) {
  const auto scenario = placed("seed002_exp2");
  start_agents(scenario);
  const auto run_dir = dir_ / "cut";
  // The link stays down until the launcher is done (its wait for lost hosts included).
  const auto r = run_with_h3_cut(scenario, run_dir, dir_ / "launcher.log", 0ms, agents_.back()->pid());
  set_link("h3", true);
  expect_failed_naming_h3(r);
  const auto& h3 = r.summary["run"]["hosts"]["h3"];
  ASSERT_TRUE(h3.contains("missing")) << h3.dump(2);
  const auto& missing = h3["missing"];
  EXPECT_EQ(missing["files"], nlohmann::json({"plant.csv", "plant.loop.json", "plant.log"})) << missing.dump(2);
  EXPECT_EQ(missing["services"], nlohmann::json({"plant"}));
  EXPECT_EQ(missing["host"], "h3");
  const fs::path kept = missing["agent_folder"].get<std::string>();
  EXPECT_EQ(kept, dir_ / "agent-h3" / r.summary["run"]["run_id"].get<std::string>());
  EXPECT_EQ(missing["fetch_command"], "teleop_launch --fetch " + run_dir.string());
  EXPECT_NE(r.output.find("not fetched from h3: plant.csv plant.loop.json plant.log; they wait on host h3 in " +
                          kept.string()),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(r.summary["run"]["hosts"]["h2"].contains("missing")) << "h2 was not cut: its files came back";
  // The agent kept them and said so.
  for (const char* f : {"plant.csv", "plant.loop.json", "plant.log"}) EXPECT_TRUE(fs::exists(kept / f)) << f;
  EXPECT_FALSE(fs::exists(run_dir / "plant.csv"));
  const auto agent_log = agents_.back()->log();
  EXPECT_NE(agent_log.find("keeping the run folder " + kept.string() + ": no launcher fetched its files"),
            std::string::npos)
      << agent_log;

  const auto later = run_command(in_host("h1", executable("teleop_launch") + " --fetch " + run_dir.string()));
  EXPECT_EQ(later.exit_code, 0) << later.output;
  EXPECT_NE(later.output.find("fetched from h3: 3 files"), std::string::npos) << later.output;
  const auto summary = read_json(run_dir / "summary.json");
  EXPECT_FALSE(summary["run"]["hosts"]["h3"].contains("missing")) << summary["run"]["hosts"].dump(2);
  EXPECT_NE(summary["run"]["hosts"]["h3"]["fetched"].get<std::string>().find("teleop_launch --fetch"), std::string::npos);
  EXPECT_EQ(summary["run"]["status"], r.summary["run"]["status"]) << "the run's outcome is history";
  EXPECT_TRUE(summary["loops"].contains("plant")) << "the re-written summary has not read the plant's loop.json";
  EXPECT_GE(summary["loops"]["plant"]["safe_stop_entries"].get<int>(), 1) << summary["loops"]["plant"].dump(2);
  expect_safe_stop_after(run_dir / "plant.csv", r.cut_ns);
  // The agent deletes its copy once fetched.
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (fs::exists(kept) && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(50ms);
  EXPECT_FALSE(fs::exists(kept)) << agents_.back()->log();
  std::cout << "h3's services ran " << r.isolated_s << " s after the cut" << std::endl;
}

// The 3 s cut: the host is back while the launcher's fetch step waits for it, so its files
// come back with the run. The agent's log says when and why it stopped the plant.
TEST_F(NamespaceHosts, AHostCutForThreeSecondsIsFetchedWhenItComesBackDuringTheFetchStep) {
  const auto scenario = placed("seed002_exp2");
  start_agents(scenario);
  const auto run_dir = dir_ / "cut3s";
  const auto r = run_with_h3_cut(scenario, run_dir, dir_ / "launcher.log", 3000ms, agents_.back()->pid());
  expect_failed_naming_h3(r);
  const auto& h3 = r.summary["run"]["hosts"]["h3"];
  EXPECT_FALSE(h3.contains("missing")) << h3.dump(2) << r.output;
  EXPECT_NE(h3["fetched"].get<std::string>().find("after its host came back"), std::string::npos) << h3.dump(2);
  EXPECT_TRUE(r.summary["loops"].contains("plant")) << r.output;
  expect_safe_stop_after(run_dir / "plant.csv", r.cut_ns);
  const auto agent_log = agents_.back()->log();
  const auto lost = agent_log.find("ends: launcher lost: no heartbeat for");
  const auto stopped = agent_log.find("its services ended", lost);
  ASSERT_NE(lost, std::string::npos) << agent_log;
  ASSERT_NE(stopped, std::string::npos) << agent_log;
  EXPECT_NE(agent_log.find("plant ", stopped), std::string::npos) << agent_log;
  const auto kept = dir_ / "agent-h3" / r.summary["run"]["run_id"].get<std::string>();
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (fs::exists(kept) && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(50ms);
  EXPECT_FALSE(fs::exists(kept)) << "fetched, yet kept\n" << agent_log;
  std::cout << "h3's services ran " << r.isolated_s << " s after the cut" << std::endl;
}

}  // namespace
}  // namespace teleop::itest
