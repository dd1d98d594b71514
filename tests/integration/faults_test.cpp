// Faults over real processes and real DDS, one at a time: the plant's 30 ms watchdog (commands that
// stop, or turn to NaN), a controller killed and restarted by the launcher, a station, a controller
// and a plant stopped (SIGSTOP) for a while. What is asserted comes from the services' own logs and
// reports (tick indices, modes, positions), not from the host's timing; the times the host took
// (how long until the restarted controller commanded again) are printed for the closing notes.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <thread>

#include "dds/env.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic.hpp"
#include "dds/writer.hpp"
#include "process.hpp"
#include "runfolder/schema.hpp"
#include "runtime/clock.hpp"
#include "runtime/messages.hpp"

namespace teleop::itest {
namespace {

using namespace std::chrono_literals;
namespace csv = runfolder::csv;

constexpr int kFollowing = 0, kSafeStop = 1;
constexpr double kPeriodS = 0.001;       // every service of these scenarios runs at 1 kHz
constexpr int kWatchdogTicks = 30 + 1;   // the default command_timeout_s (30 ms) + one period

/// The plant's log, one entry per tick.
struct PlantTrace {
  std::vector<int64_t> t_ns, tick, cmd_seq;
  std::vector<int> mode;
  std::vector<Eigen::Vector3d> tip;
  explicit PlantTrace(const std::filesystem::path& file) {
    const auto f = read_csv(file);
    const std::size_t c_t = f.col(csv::t_ns), c_tick = f.col(csv::tick), c_mode = f.col(csv::mode),
                      c_seq = f.col(csv::cmd_seq), c_x = f.col(csv::tip_x), c_y = f.col(csv::tip_y),
                      c_z = f.col(csv::tip_z);
    for (const auto& r : f.rows) {
      if (r.size() != f.header.size()) continue;  // a row the end of the run cut
      t_ns.push_back(std::stoll(r[c_t]));
      tick.push_back(std::stoll(r[c_tick]));
      mode.push_back(std::stoi(r[c_mode]));
      cmd_seq.push_back(std::stoll(r[c_seq]));
      tip.emplace_back(std::stod(r[c_x]), std::stod(r[c_y]), std::stod(r[c_z]));
    }
  }
  [[nodiscard]] std::size_t size() const { return tick.size(); }
};

/// One entry into the safe stop while following.
struct SafeStop {
  std::size_t row = 0;          ///< the first safe-stop row
  int64_t ticks_after = 0;      ///< since the tick that took the last valid command
  int64_t skipped = 0;          ///< deadlines the plant itself skipped in between (its host stalled it)
  std::optional<std::size_t> resumed_row;  ///< the first row following again
};

std::vector<SafeStop> safe_stops(const PlantTrace& p) {
  std::vector<SafeStop> out;
  std::size_t last_command_row = 0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (p.cmd_seq[i] != p.cmd_seq[i - 1]) last_command_row = i;
    if (p.mode[i - 1] == kFollowing && p.mode[i] == kSafeStop) {
      SafeStop s{i, p.tick[i] - p.tick[last_command_row], 0, std::nullopt};
      for (std::size_t k = last_command_row + 1; k <= i; ++k) s.skipped += p.tick[k] - p.tick[k - 1] - 1;
      out.push_back(s);
    }
    if (!out.empty() && !out.back().resumed_row && p.mode[i - 1] == kSafeStop && p.mode[i] == kFollowing)
      out.back().resumed_row = i;
  }
  return out;
}

/// The largest distance of the slave's tip from where it was at row `from`, over rows [from, to) [m].
double excursion_m(const PlantTrace& p, std::size_t from, std::size_t to) {
  double worst = 0;
  for (std::size_t i = from; i < std::min(to, p.size()); ++i) worst = std::max(worst, (p.tip[i] - p.tip[from]).norm());
  return worst;
}

/// The longest stall of the plant's own loop over rows [from, to) [ticks]: deadlines it skipped because
/// its host did not run it. Over a stall the simulated device goes on with the torque held (as a drive
/// holds its last command) and replays those periods afterwards: motion that no service could act on.
int64_t plant_stall_ticks(const PlantTrace& p, std::size_t from, std::size_t to) {
  int64_t worst = 0;
  for (std::size_t i = std::max<std::size_t>(from, 1); i < std::min(to, p.size()); ++i)
    worst = std::max(worst, p.tick[i] - p.tick[i - 1] - 1);
  return worst;
}

/// The slave's excursion bound [mm]: 1 mm (the figure), unless the plant's own loop stalled
/// for more than 5 ms in the window (a host too loaded to run it; printed), then 5 mm.
double excursion_bound_mm(int64_t plant_stall) {
  if (plant_stall <= 5) return 1.0;
  std::cout << "the plant's own loop stalled " << plant_stall
            << " ms in the window (host load): bound 5 mm instead of 1 mm" << std::endl;
  return 5.0;
}

/// The first plant row at or after run time `t_s` [s since the run's start].
std::size_t row_at(const PlantTrace& p, int64_t start_ns, double t_s) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (static_cast<double>(p.t_ns[i] - start_ns) * 1e-9 >= t_s) return i;
  return p.size();
}

// ---------------------------------------------------------------------------------------- watchdog

TEST(Watchdog, SafeStopWithinTheTimeoutPlusOnePeriodEveryTimeCommandsStopOrTurnToNaN) {
  const auto dir = fresh_dir("watchdog");
  const int domain = 100 + getpid() % 100;
  const std::string partition = "watchdog-" + std::to_string(getpid());
  dds::use_default_config_if_unset();
  Background plant(executable("teleop_plant") + " --scenario " + source_path("tests/integration/scenarios/watchdog.yaml") +
                       " --name plant --autostart --domain " + std::to_string(domain) + " --partition " + partition +
                       " --log-dir " + dir.string(),
                   dir / "plant.out");
  dds::Participant participant(static_cast<uint32_t>(domain), partition);
  // The test stands in for the scenario's controller: its writer announces that service of the
  // plant's run (by default the scenario's name), or the plant would reject its commands as foreign.
  participant.set_writer_identity({"watchdog", "controller", "itest", static_cast<int64_t>(getpid())});
  dds::Topic<teleop_msg_JointEffortCommand> topic(participant, "slave/servo_jf");
  dds::Writer<teleop_msg_JointEffortCommand> writer(participant, topic, dds::qos_profile("telemetry"));
  ASSERT_TRUE(plant.wait_for("READY plant", 15s)) << plant.log();
  std::this_thread::sleep_for(200ms);  // the loop starts 100 ms after READY

  uint64_t seq = 0;
  auto send_for = [&](std::chrono::milliseconds how_long, double effort, std::chrono::microseconds every) {
    const auto end = std::chrono::steady_clock::now() + how_long;
    while (std::chrono::steady_clock::now() < end) {
      teleop_msg_JointEffortCommand c{};
      runtime::set_robot_id(c.robot_id, "slave");
      c.sequence_number = ++seq;
      c.source_time_ns = runtime::wall_time_ns();
      c.joint_count = 3;
      c.effort[0] = effort;
      writer.write(c);
      std::this_thread::sleep_for(every);
    }
  };
  constexpr int kCycles = 4;
  for (int i = 0; i < kCycles; ++i) {  // valid commands, then none
    send_for(250ms, 0.0, 1ms);
    std::this_thread::sleep_for(150ms);
  }
  for (int i = 0; i < kCycles; ++i) {  // valid commands, then a NaN flood at 5 kHz
    send_for(250ms, 0.0, 1ms);
    send_for(150ms, std::nan(""), 200us);
  }
  const auto code = plant.wait_exit(20s);
  ASSERT_TRUE(code.has_value() && *code == 0) << plant.log();

  const PlantTrace trace(dir / "plant.csv");
  const auto stops = safe_stops(trace);
  // At least one stop per cycle; a test process starved for 30 ms by the host adds more, which must
  // obey the same bound.
  ASSERT_GE(stops.size(), 2u * kCycles) << plant.log();
  int64_t worst = 0;
  for (const auto& s : stops) {
    EXPECT_LE(s.ticks_after, kWatchdogTicks + s.skipped)
        << "safe stop " << s.ticks_after << " ticks after the last valid command (row " << s.row << ")";
    worst = std::max(worst, s.ticks_after - s.skipped);
  }
  const auto report = read_json(dir / "plant.loop.json");
  EXPECT_GT(report["rejected_by_reason"]["slave/servo_jf"]["non_finite"].get<int>(), 100) << report.dump(2);
  for (const auto& r : read_csv(dir / "plant.csv").rows)
    for (const auto& cell : r) ASSERT_EQ(cell.find("nan"), std::string::npos) << "NaN reached the plant's state";
  std::cout << stops.size() << " safe stops, the latest " << worst << " ticks (ms) after the last valid command"
            << std::endl;
}

// ------------------------------------------------------------------------------ faults in a run

/// A real-time run of tests/integration/scenarios/faults.yaml (seed002_exp2 in real time, 8 s, the
/// controller and station restarted on failure) with a fault injected by `inject` once the run has
/// started; `pid_of` gives a service's pid from the launcher's "started" lines.
class FaultRun : public ::testing::Test {
 protected:
  struct Result {
    int exit_code = -1;
    std::string log;
    std::filesystem::path dir;
    nlohmann::json summary;
    int64_t start_ns = 0;
  };

  /// `duration_s` > 0 [s] replaces faults.yaml's 8 s (with_duration).
  Result run(const std::string& name, const std::function<void(Background&, int64_t start_ns)>& inject,
             double duration_s = 0) {
    Result r;
    r.dir = fresh_dir("faults-" + name) / "run";
    std::string scenario = source_path("tests/integration/scenarios/faults.yaml");
    if (duration_s > 0) {
      std::ifstream in(scenario);
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      scenario = (r.dir.parent_path() / "faults.yaml").string();
      std::ofstream(scenario) << with_duration(text, duration_s);
    }
    Background launcher(executable("teleop_launch") + " " + scenario + " --no-progress --run-dir " + r.dir.string(),
                        r.dir.parent_path() / "launcher.out");
    EXPECT_TRUE(launcher.wait_for("RUN_START", 30s)) << launcher.log();
    r.start_ns = std::stoll(first_group(launcher.log(), "start_time_ns (\\d+)").value_or("0"));
    inject(launcher, r.start_ns);
    const auto code = launcher.wait_exit(60s);
    r.exit_code = code.value_or(-1);
    r.log = launcher.log();
    if (std::filesystem::exists(r.dir / "summary.json")) r.summary = read_json(r.dir / "summary.json");
    return r;
  }

  /// The first group of the first match of `re` in `text`.
  static std::optional<std::string> first_group(const std::string& text, const std::string& re) {
    std::smatch m;
    if (!std::regex_search(text, m, std::regex(re))) return std::nullopt;
    return m[1].str();
  }

  static pid_t pid_of(const Background& launcher, const std::string& service) {
    return static_cast<pid_t>(std::stoi(first_group(launcher.log(), "started " + service + " \\(pid (\\d+)\\)").value_or("-1")));
  }

  /// run() with `service` stopped (SIGSTOP) 3.5 s into the run for `how_long` (at most 1 s), then
  /// continued; the run lasts 6 s, time enough after the longest stop to see the loop recover.
  Result run_with_stopped(const std::string& name, const std::string& service, std::chrono::milliseconds how_long) {
    return run(name, [&](Background& launcher, int64_t start_ns) {
      sleep_until_run_time(start_ns, 3.5);
      const pid_t pid = pid_of(launcher, service);
      ASSERT_GT(pid, 0) << launcher.log();
      ASSERT_EQ(kill(pid, SIGSTOP), 0);
      std::this_thread::sleep_for(how_long);
      ASSERT_EQ(kill(pid, SIGCONT), 0);
    }, 6.0);
  }

  /// Sleeps until `t_s` seconds after the run's start.
  static void sleep_until_run_time(int64_t start_ns, double t_s) {
    const int64_t wait_ns = start_ns + static_cast<int64_t>(t_s * 1e9) - runtime::wall_time_ns();
    if (wait_ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait_ns));
  }
};

TEST_F(FaultRun, AKilledControllerIsRestartedRejoinsTheRunAndTheSlaveHoldsMeanwhile) {
  int64_t killed_ns = 0;
  const auto r = run("controller-killed", [&](Background& launcher, int64_t start_ns) {
    sleep_until_run_time(start_ns, 4.0);
    const pid_t pid = pid_of(launcher, "controller");
    ASSERT_GT(pid, 0) << launcher.log();
    killed_ns = runtime::wall_time_ns();
    ASSERT_EQ(kill(pid, SIGKILL), 0);
  });
  ASSERT_EQ(r.exit_code, 0) << r.log;
  EXPECT_NE(r.log.find("restarting controller"), std::string::npos) << r.log;
  const auto& svc = r.summary["run"]["services"]["controller"];
  EXPECT_EQ(svc["restarts"], 1) << svc.dump(2);
  EXPECT_EQ(svc["restart_log"][0]["exit"], "killed by signal 9 (Killed)") << svc.dump(2);
  EXPECT_TRUE(svc["done"].get<bool>()) << "the restarted controller ran to the end";
  EXPECT_EQ(r.summary["run"]["status"], "completed");
  const auto loop = read_json(r.dir / "controller.loop.json");
  EXPECT_GT(loop["first_tick"].get<int64_t>(), 4000) << "it joined the running run at its current tick";

  const PlantTrace plant(r.dir / "plant.csv");
  const auto kill_row = row_at(plant, r.start_ns, static_cast<double>(killed_ns - r.start_ns) * 1e-9 - 0.1);
  std::optional<SafeStop> stop;
  for (const auto& s : safe_stops(plant))
    if (s.row >= kill_row) {
      stop = s;
      break;
    }
  ASSERT_TRUE(stop.has_value()) << "the plant never stopped after the controller was killed";
  EXPECT_LE(stop->ticks_after, kWatchdogTicks + stop->skipped);
  ASSERT_TRUE(stop->resumed_row.has_value()) << "the plant never followed the restarted controller";
  const double held_mm = excursion_m(plant, stop->row, *stop->resumed_row) * 1e3;
  EXPECT_LT(held_mm, excursion_bound_mm(plant_stall_ticks(plant, stop->row, *stop->resumed_row)))
      << "the slave left its hold position while the controller was away";
  const double resumed_after_s = static_cast<double>(plant.t_ns[*stop->resumed_row] - killed_ns) * 1e-9;
  EXPECT_LT(resumed_after_s, 4.0) << "following again before the end of the run";
  std::cout << "controller killed at " << static_cast<double>(killed_ns - r.start_ns) * 1e-9
            << " s: plant safe stop " << stop->ticks_after << " ticks after its last command, following again "
            << resumed_after_s << " s after the kill; slave held within " << held_mm << " mm" << std::endl;
}

TEST_F(FaultRun, AStoppedStationIsCaughtAtTheControllerWhichHoldsTheSlave) {
  const auto r = run_with_stopped("station-stopped", "station", 1s);
  ASSERT_EQ(r.exit_code, 0) << r.log;
  const auto loop = read_json(r.dir / "controller.loop.json");
  const auto& input = loop["inputs"]["master/measured_cp"];
  ASSERT_GE(input["stale_episodes"].get<int>(), 1) << loop.dump(2);
  EXPECT_GE(loop["safe_hold"]["entries"].get<int>(), 1) << loop.dump(2);
  // The longest episode is the stop (the host may add short ones).
  double from_s = 0, to_s = 0;
  for (const auto& e : input["episodes"])
    if (!e["to_s"].is_null() && e["to_s"].get<double>() - e["from_s"].get<double>() > to_s - from_s) {
      from_s = e["from_s"];
      to_s = e["to_s"];
    }
  EXPECT_GT(to_s - from_s, 0.8) << input.dump(2);
  const PlantTrace plant(r.dir / "plant.csv");
  const auto from = row_at(plant, r.start_ns, from_s), to = row_at(plant, r.start_ns, to_s);
  const double held_mm = excursion_m(plant, from, to) * 1e3;
  EXPECT_LT(held_mm, excursion_bound_mm(plant_stall_ticks(plant, from, to))) << "the slave moved while the station was stopped";
  std::cout << "station stopped 1 s: the controller held the slave from " << from_s << " s to " << to_s
            << " s; slave excursion " << held_mm << " mm" << std::endl;
}

TEST_F(FaultRun, AStoppedControllerBringsThePlantToItsSafeStopWithinTheWatchdogAndBack) {
  const auto r = run_with_stopped("controller-stopped", "controller", 200ms);
  ASSERT_EQ(r.exit_code, 0) << r.log;
  const PlantTrace plant(r.dir / "plant.csv");
  const auto stops = safe_stops(plant);
  ASSERT_FALSE(stops.empty()) << "the plant never stopped";
  double worst_mm = 0;
  int64_t stall = 0;
  for (const auto& s : stops) {
    EXPECT_LE(s.ticks_after, kWatchdogTicks + s.skipped);
    ASSERT_TRUE(s.resumed_row.has_value()) << "the plant never followed again";
    worst_mm = std::max(worst_mm, excursion_m(plant, s.row, *s.resumed_row) * 1e3);
    stall = std::max(stall, plant_stall_ticks(plant, s.row, *s.resumed_row));
  }
  EXPECT_LT(worst_mm, excursion_bound_mm(stall)) << "the slave left its hold position during a safe stop";
  std::cout << stops.size() << " safe stop(s), the first " << stops.front().ticks_after
            << " ticks after the last command; slave held within " << worst_mm << " mm" << std::endl;
}

TEST_F(FaultRun, AStoppedPlantMakesTheControllerStopCommanding) {
  const auto r = run_with_stopped("plant-stopped", "plant", 300ms);
  ASSERT_EQ(r.exit_code, 0) << r.log;
  const auto loop = read_json(r.dir / "controller.loop.json");
  const auto& state = loop["inputs"]["slave/measured_js"];
  EXPECT_GE(state["stale_episodes"].get<int>(), 1) << loop.dump(2);
  EXPECT_GT(state["longest_stale_s"].get<double>(), 0.2) << "the 300 ms stop, less the 20 ms max age";
  EXPECT_GT(loop["stale_state_ticks"].get<int>(), 200) << loop.dump(2);
}

}  // namespace
}  // namespace teleop::itest
