// `teleop` against a real run: seed002_exp2 in real time, started by `teleop run`, and the topic
// tools beside it (`teleop runs`, `teleop topic list | echo | hz | delay`), each its own process
// with its own participant in the run's domain and partition. What echo printed is checked
// against the plant's CSV after the run.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "process.hpp"

namespace teleop::itest {
namespace {

using namespace std::chrono_literals;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

/// The three numbers after `what` in `text` ("min A s  max B s ...", "average rate R Hz").
double number_after(const std::string& text, const std::string& what) {
  const auto at = text.find(what);
  EXPECT_NE(at, std::string::npos) << "no '" << what << "' in:\n" << text;
  return at == std::string::npos ? NAN : std::stod(text.substr(at + what.size()));
}

TEST(TeleopCli, TopicToolsSeeALiveRunAndEchoWhatThePlantLogged) {
  const auto root = fresh_dir("teleop_cli");
  const std::string teleop = executable("teleop");
  // 6 s: the tools' 2 s windows and discovery fit, with room on a loaded host.
  Background run(teleop + " run " + seed_with_duration("seed002_exp2", root, 6).string() +
                     " --time realtime --no-progress --runs-root " + root.string(),
                 root / "launcher.out");
  // The run folder and its run.json appear before any service starts.
  const std::string run_id = wait_for_run_json(root, 5s);
  ASSERT_FALSE(run_id.empty()) << run.log();
  ASSERT_TRUE(run.wait_for("started plant", 10s)) << run.log();
  const std::string where = " --run " + run_id + " --runs-root " + root.string();
  // Side by side, while the run lasts (6 s).
  Background list(teleop + " topic list" + where, root / "list.out");
  Background echo(teleop + " topic echo slave/measured_js --count 5" + where, root / "echo.out");
  Background hz(teleop + " topic hz master/measured_cp --duration 2 --report 10" + where, root / "hz.out");
  Background delay(teleop + " topic delay slave/servo_jf --duration 2 --report 10" + where, root / "delay.out");
  const auto runs = run_command(teleop + " runs --runs-root " + root.string());
  for (auto* tool : {&list, &echo, &hz, &delay}) ASSERT_EQ(tool->wait_exit(20s), 0) << tool->log();
  ASSERT_EQ(run.wait_exit(60s), 0) << run.log();

  EXPECT_NE(runs.output.find(run_id + "  domain "), std::string::npos) << runs.output;
  EXPECT_NE(runs.output.find("live"), std::string::npos) << runs.output;
  // Every topic seed002_exp2's services write, with its type and one writer.
  for (const std::string expected :
       {"master/measured_cp  teleop::msg::TaskState  1 writer", "master/measured_js  teleop::msg::JointState  1 writer",
        "master/setpoint_cp  teleop::msg::TaskState  1 writer", "slave/measured_cp  teleop::msg::TaskState  1 writer",
        "slave/measured_js  teleop::msg::JointState  1 writer",
        "slave/servo_jf  teleop::msg::JointEffortCommand  1 writer", "run_control  teleop::msg::RunControl  1 writer"})
    EXPECT_NE(list.log().find(expected), std::string::npos) << expected << " not in:\n" << list.log();

  // echo: five JSON lines of the slave's joint state, each one the plant logged in its CSV.
  const auto echoed = lines_of(echo.log());
  ASSERT_EQ(echoed.size(), 5u) << echo.log();
  const CsvFile plant = read_csv(root / run_id / "plant.csv");
  uint64_t previous = 0;
  for (const auto& line : echoed) {
    const auto j = nlohmann::json::parse(line);
    const auto& s = j["sample"];
    EXPECT_EQ(j["topic"], "slave/measured_js");
    EXPECT_EQ(s["robot_id"], "slave");
    EXPECT_EQ(s["joint_count"], 3);
    EXPECT_GT(s["sequence_number"].get<uint64_t>(), previous);
    previous = s["sequence_number"].get<uint64_t>();
    EXPECT_GE(j["arrival_ns"].get<int64_t>(), j["source_time_ns"].get<int64_t>());
    bool found = false;  // the CSV row with these joint positions (logged with 10 significant digits)
    for (std::size_t r = 0; r < plant.rows.size() && !found; ++r) {
      found = true;
      for (int i = 0; i < 3; ++i) {
        const double logged = plant.number(r, "q" + std::to_string(i)), sent = s["position"][i].get<double>();
        found = found && std::abs(logged - sent) <= 1e-9 * std::max(1.0, std::abs(sent));
      }
    }
    EXPECT_TRUE(found) << "no plant.csv row has the echoed q " << s["position"].dump();
  }

  // hz and delay: a report over their window; spreads ordered; on one host a sample never arrives
  // before it was stamped.
  const std::string h = hz.log();
  EXPECT_NE(h.find(" missing by sequence number"), std::string::npos) << h;
  EXPECT_GT(number_after(h, "master/measured_cp: "), 100) << h;
  EXPECT_LE(number_after(h, "min "), number_after(h, "max ")) << h;
  EXPECT_GT(number_after(h, "average rate "), 0) << h;
  const std::string d = delay.log();
  EXPECT_GE(number_after(d, "min "), 0.0) << d;
  EXPECT_LE(number_after(d, "min "), number_after(d, "average delay ")) << d;
  EXPECT_LE(number_after(d, "average delay "), number_after(d, "max ")) << d;
  std::cout << "teleop topic hz:\n" << h << "teleop topic delay:\n" << d << "teleop topic list:\n" << list.log();
}

TEST(TeleopCli, SubcommandsRunTheToolsTheyName) {
  const std::string teleop = executable("teleop");
  const auto check = run_command(teleop + " check " + source_path("deploy/scenarios/seed002_exp2.yaml"));
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("scenario OK"), std::string::npos) << check.output;
  const auto bad = run_command(teleop + " check /no/such/scenario.yaml");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;  // teleop_launch's code for an invalid scenario
  const auto schema = run_command(teleop + " schema");
  ASSERT_EQ(schema.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(schema.output)["$schema"], "https://json-schema.org/draft/2020-12/schema");
  const auto help = run_command(teleop + " run --help");
  EXPECT_NE(help.output.find("Usage: teleop_launch"), std::string::npos) << help.output;  // the tool's own help
  const auto record = run_command(teleop + " record --help");
  EXPECT_NE(record.output.find("Usage: teleop_record"), std::string::npos) << record.output;
  const auto hosts = run_command(teleop + " hosts list --prefix tcli");  // no such hosts: an empty list
  EXPECT_EQ(hosts.exit_code, 0) << hosts.output;
}

TEST(TeleopCli, ATopicNobodyWritesAndAnUnknownRunAreNamedAndFail) {
  const auto root = fresh_dir("teleop_cli_errors");
  const auto none = run_command(executable("teleop") + " topic echo nobody/writes --domain 231 --partition no_such_run --discovery 0.3");
  EXPECT_NE(none.exit_code, 0);
  EXPECT_NE(none.output.find("no writer of 'nobody/writes' in run no_such_run on domain 231"), std::string::npos)
      << none.output;
  const auto unknown = run_command(executable("teleop") + " topic list --run missing --runs-root " + root.string());
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find((root / "missing" / "run.json").string() + ": cannot open"), std::string::npos)
      << unknown.output;
  // `delay` of a lockstep run (found by its run.json) is refused: its stamps are simulated time.
  std::filesystem::create_directories(root / "lockstep_run");
  std::ofstream(root / "lockstep_run" / "run.json")
      << R"({"run_id": "lockstep_run", "domain": 231, "partition": "lockstep_run", "time_mode": "lockstep"})";
  const auto lockstep = run_command(executable("teleop") + " topic delay slave/measured_js --run lockstep_run --runs-root " +
                                    root.string());
  EXPECT_EQ(lockstep.exit_code, 2);
  EXPECT_NE(lockstep.output.find("run lockstep_run is in lockstep: its stamps are simulated time"), std::string::npos)
      << lockstep.output;
  const auto neither = run_command(executable("teleop") + " topic list");
  EXPECT_NE(neither.exit_code, 0);
  EXPECT_NE(neither.output.find("give --run ID, or --domain and --partition"), std::string::npos) << neither.output;
}

}  // namespace
}  // namespace teleop::itest
