// Lockstep (docs/time.md) end to end: the same scenario gives the same figures run after run,
// whatever else loads the host; the same binaries still run in real time on request.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <vector>

#include "process.hpp"

namespace teleop::itest {
namespace {

/// Keeps every core of the host busy while it lives: one spinning child process per core.
class BusyHost {
 public:
  BusyHost() {
    const long cores = std::max(1L, sysconf(_SC_NPROCESSORS_ONLN));
    for (long i = 0; i < cores; ++i) {
      const pid_t pid = fork();
      if (pid == 0) {
        volatile unsigned long spin = 0;
        for (;;) spin = spin + 1;
      }
      if (pid > 0) children_.push_back(pid);
    }
  }
  ~BusyHost() {
    for (const pid_t pid : children_) kill(pid, SIGKILL);
    for (const pid_t pid : children_) waitpid(pid, nullptr, 0);
  }
  [[nodiscard]] std::size_t spinners() const { return children_.size(); }

 private:
  std::vector<pid_t> children_;
};

void expect_completed(const Run& run) {
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  ASSERT_EQ(run.summary["run"]["status"], "completed") << run.summary["run"].dump(2);
}

TEST(Lockstep, Seed002Exp4GivesIdenticalFiguresTwiceAndWithEveryCoreBusy) {
  const auto first = launch_seed("seed002_exp4");
  expect_completed(first);
  for (const auto& [name, loop] : first.summary["loops"].items()) EXPECT_EQ(loop["time_mode"], "lockstep") << name;
  const auto second = launch(source_path("deploy/scenarios/seed002_exp4.yaml"), "seed002_exp4_again");
  expect_completed(second);
  EXPECT_EQ(control_figures(first.summary), control_figures(second.summary))
      << "two lockstep runs of one scenario differ";
  itest::Run busy;
  {
    BusyHost load;
    ASSERT_GE(load.spinners(), 1u);
    busy = launch(source_path("deploy/scenarios/seed002_exp4.yaml"), "seed002_exp4_busy");
  }
  expect_completed(busy);
  EXPECT_EQ(control_figures(first.summary), control_figures(busy.summary))
      << "a lockstep run on a busy host differs from one on a quiet host";
  // The figures are the seed's, not just repeatable: the predictor compensates the 500 ms delay.
  const auto& lag = first.summary["tracking"]["slave"];
  EXPECT_LT(lag["lag_rms_mm"].get<double>(), 0.5) << lag.dump();
  for (const char* key : {"wall_time_s", "speed"})
    std::cout << "controller " << key << ": quiet " << first.summary["loops"]["controller"][key] << ", busy "
              << busy.summary["loops"]["controller"][key] << std::endl;
}

TEST(Lockstep, Seed000Exp1GivesIdenticalFiguresTwice) {
  const auto first = launch_seed("seed000_exp1");
  expect_completed(first);
  const auto second = launch(source_path("deploy/scenarios/seed000_exp1.yaml"), "seed000_exp1_again");
  expect_completed(second);
  EXPECT_EQ(control_figures(first.summary), control_figures(second.summary));
  EXPECT_EQ(first.summary["step_response"], second.summary["step_response"]);
}

TEST(Lockstep, RepliesOfTwoRespondersOnOneTopicGiveIdenticalEstimatesTwice) {
  // The plant and the controller both answer on delay/reply; the order in which their replies
  // arrive must not move a reply's release (it did: 4 of 8 runs had a -0.35 ms offset).
  const auto scenario = source_path("tests/integration/scenarios/delay_estimator_links.yaml");
  const auto first = launch(scenario, "estimates-1");
  expect_completed(first);
  const auto second = launch(scenario, "estimates-2");
  expect_completed(second);
  const auto estimates = [](const itest::Run& run) { return read_json(run.dir / "delay_estimator.loop.json")["estimates"]; };
  EXPECT_EQ(estimates(first), estimates(second));
  EXPECT_EQ(control_figures(first.summary), control_figures(second.summary));
  EXPECT_DOUBLE_EQ(estimates(first)["state"]["offset_ms"].get<double>(), 0.0);
}

TEST(Lockstep, ADeadlockingScenarioIsRefusedBeforeAnythingStarts) {
  const auto dir = fresh_dir("lockstep-deadlock");
  const auto file = dir / "deadlock.yaml";
  // seed002_exp4 with the delay estimator on the plant's instants: probe and reply wait on each other.
  std::ostringstream read;
  read << std::ifstream(source_path("deploy/scenarios/seed002_exp4.yaml")).rdbuf();
  std::string text = read.str();
  const std::string phase = "    phase_s: 0.0002";
  const auto at = text.find(phase);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, phase.size(), "    phase_s: 0.0");
  std::ofstream(file) << text;
  const auto r = run_command(executable("teleop_launch") + " " + file.string() + " --no-progress --run-dir " +
                             (dir / "run").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("time.mode: lockstep would deadlock"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("services.delay_estimator.links.slave_command (plant -> delay_estimator on 'delay/reply')"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "run" / "plant.csv")) << "a service was started";
}

TEST(Realtime, Seed002Exp2RunsOnTheHostClockWhenAsked) {
  // Only what holds on a loaded host: the loops ran in real time, every tick counted, nothing
  // rejected but as too old (a stalled process holds samples back beyond their limits, and those
  // are rejected: docs/topics.md#stale-inputs). Rates, jitter and tracking in real time belong to
  // benchmarks.
  // 4 s: the analysis settles after 3 s, and nothing here needs more of the host's clock.
  const auto run = launch(seed_with_duration("seed002_exp2", fresh_dir("seed002_exp2_rt_scenario"), 4).string() +
                              " --time realtime",
                          "seed002_exp2_rt");
  expect_completed(run);
  const auto& loops = run.summary["loops"];
  ASSERT_EQ(loops.size(), 3u);
  for (const auto& [name, loop] : loops.items()) {
    EXPECT_EQ(loop["time_mode"], "realtime") << name;
    EXPECT_GT(loop["ticks"].get<int>(), 0) << name;
    EXPECT_TRUE(loop.contains("jitter_p99_us")) << name;
    EXPECT_EQ(loop["ticks_by_status"]["error"], 0) << name;
  }
  for (const auto& [name, samples] : run.summary["samples"].items())
    for (const auto& [topic, n] : samples["rejected"].items()) {
      const auto& reasons = loops[name]["rejected_by_reason"][topic];
      EXPECT_EQ(n, reasons["too_old"]) << name << " rejected " << topic << ": " << reasons.dump();
    }
  EXPECT_TRUE(run.summary["tracking"]["slave"].contains("rms_mm")) << run.summary["tracking"].dump();
}

}  // namespace
}  // namespace teleop::itest
