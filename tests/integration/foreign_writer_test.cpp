// Only the expected writers count (docs/security.md), over real processes and real DDS, in real time:
// - a second station started by hand on a running seed002_exp2's domain and partition (both printed
//   by the launcher), with another circle: the controller rejects its samples and names it, the
//   slave sweeps what it sweeps without the intruder (a baseline run of the same test), summary.json
//   names the writer and the run ends "completed, foreign writers rejected on ..." with exit code 3;
// - a peer that claims the station's identity (this test process, with the run's id) and writes
//   sequence numbers that go back: those are rejected and counted, while its samples numbered forward
//   are taken (they reach the controller's checks): what only --security stops.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <regex>
#include <thread>

#include <Eigen/Core>

#include "dds/env.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic.hpp"
#include "dds/writer.hpp"
#include "process.hpp"
#include "runfolder/schema.hpp"

namespace teleop::itest {
namespace {

using namespace std::chrono_literals;
namespace csv = runfolder::csv;

constexpr const char* kReferenceTopic = "master/measured_cp";  // the controller's reference in seed002_exp2

std::optional<std::string> first_group(const std::string& text, const std::string& re) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(re))) return std::nullopt;
  return m[1].str();
}

/// The run's id, domain and partition from the launcher's printout.
struct RunAddress {
  std::string run_id;
  int domain = -1;
  std::string partition;
};
RunAddress address_of(const std::string& launcher_log) {
  RunAddress a;
  a.run_id = first_group(launcher_log, "(?:^|\n)run (\\S+)\n").value_or("");
  a.domain = std::stoi(first_group(launcher_log, "domain (\\d+), partition").value_or("-1"));
  a.partition = first_group(launcher_log, "partition (\\S+)\n").value_or("");
  return a;
}

/// The diagonal of the box the slave's tip swept after `settle_s` [mm] (plant.csv).
double slave_sweep_mm(const std::filesystem::path& run_dir, int64_t start_ns, double settle_s) {
  const auto f = read_csv(run_dir / "plant.csv");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  for (std::size_t i = 0; i < f.rows.size(); ++i) {
    if (f.rows[i].size() != f.header.size()) continue;
    if (static_cast<double>(std::stoll(f.rows[i][f.col(csv::t_ns)]) - start_ns) * 1e-9 < settle_s) continue;
    const Eigen::Vector3d tip(f.number(i, csv::tip_x), f.number(i, csv::tip_y), f.number(i, csv::tip_z));
    lo = lo.cwiseMin(tip);
    hi = hi.cwiseMax(tip);
  }
  return (hi - lo).norm() * 1e3;
}

/// seed002_exp2 with another circle (70 mm, 3 s) and a longer duration, for the intruding station.
std::filesystem::path intruder_scenario(const std::filesystem::path& dir) {
  std::ifstream in(source_path("deploy/scenarios/seed002_exp2.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text = std::regex_replace(text, std::regex("radius_m: 0.035"), "radius_m: 0.07");
  text = std::regex_replace(text, std::regex("period_s: 6"), "period_s: 3");
  text = with_duration(text, 14);
  const auto file = dir / "intruder.yaml";
  std::ofstream(file) << text;
  return file;
}

struct RealtimeRun {
  std::optional<int> exit_code;
  std::string log;
  std::filesystem::path dir;
  nlohmann::json summary;
  int64_t start_ns = 0;
};


/// seed002_exp2 (6 s) in real time; `during(launcher)` runs once the launcher printed the run's address.
RealtimeRun run_exp2(const std::string& name, const std::function<void(Background&)>& during) {
  RealtimeRun r;
  r.dir = fresh_dir("foreign-" + name) / "run";
  Background launcher(executable("teleop_launch") + " " + seed_with_duration("seed002_exp2", r.dir.parent_path(), 6).string() +
                          " --time realtime --no-progress --run-dir " + r.dir.string(),
                      r.dir.parent_path() / "launcher.out");
  EXPECT_TRUE(launcher.wait_for("partition", 30s)) << launcher.log();
  during(launcher);
  r.exit_code = launcher.wait_exit(90s);
  r.log = launcher.log();
  r.start_ns = std::stoll(first_group(r.log, "start_time_ns (\\d+)").value_or("0"));
  if (std::filesystem::exists(r.dir / "summary.json")) r.summary = read_json(r.dir / "summary.json");
  return r;
}

}  // namespace

TEST(ForeignWriter, ASecondStationOnTheRunsPartitionIsRejectedNamedAndReported) {
  const auto baseline = run_exp2("baseline", [](Background&) {});
  ASSERT_EQ(baseline.exit_code, 0) << baseline.log;
  EXPECT_EQ(baseline.summary["run"]["status"], "completed");
  EXPECT_TRUE(baseline.summary["foreign_writers"].empty()) << baseline.summary["foreign_writers"].dump(2);
  EXPECT_NE(baseline.log.find("foreign writers: none"), std::string::npos) << baseline.log;
  const auto baseline_loop = read_json(baseline.dir / "controller.loop.json");
  EXPECT_EQ(baseline_loop["links"][kReferenceTopic]["foreign"], 0);
  EXPECT_EQ(baseline_loop["links"][kReferenceTopic]["expected_writer"], "station");

  std::unique_ptr<Background> intruder;
  const auto r = run_exp2("intruded", [&](Background& launcher) {
    const auto at = address_of(launcher.log());
    ASSERT_GE(at.domain, 0) << launcher.log();
    ASSERT_FALSE(at.partition.empty()) << launcher.log();
    const auto dir = fresh_dir("foreign-intruder");
    intruder = std::make_unique<Background>(
        executable("teleop_station") + " --scenario " + intruder_scenario(dir).string() +
            " --name station --autostart --time realtime --domain " + std::to_string(at.domain) + " --partition " +
            at.partition + " --log-dir " + dir.string(),
        dir / "station.out");
    EXPECT_TRUE(intruder->wait_for("READY", 30s)) << intruder->log();
  });
  ASSERT_TRUE(r.exit_code.has_value()) << r.log;
  EXPECT_EQ(*r.exit_code, 3) << r.log;
  ASSERT_TRUE(intruder);
  const pid_t intruder_pid = intruder->pid();

  // The controller counted the intruder's samples and named it, once, on its stderr.
  const auto loop = read_json(r.dir / "controller.loop.json");
  const auto& link = loop["links"][kReferenceTopic];
  EXPECT_GT(link["foreign"].get<uint64_t>(), 1000u) << link.dump(2);
  EXPECT_EQ(link["sequence_regressions"], 0) << link.dump(2);
  ASSERT_EQ(link["foreign_writers"].size(), 1u) << link.dump(2);
  const auto& w = link["foreign_writers"][0];
  EXPECT_EQ(w["process"], "teleop_station");
  EXPECT_EQ(w["pid"], intruder_pid);
  EXPECT_EQ(w["service"], "station");
  EXPECT_EQ(w["run"], "seed002_exp2");
  EXPECT_NE(w["reason"].get<std::string>().find("of another run"), std::string::npos) << w.dump(2);
  std::ifstream log_file(r.dir / "controller.log");
  const std::string controller_log((std::istreambuf_iterator<char>(log_file)), std::istreambuf_iterator<char>());
  const std::string line = "rejecting the samples of a foreign writer on '" + std::string(kReferenceTopic) + "'";
  const auto first = controller_log.find(line);
  ASSERT_NE(first, std::string::npos) << controller_log;
  EXPECT_EQ(controller_log.find(line, first + 1), std::string::npos) << "logged once per foreign writer";
  EXPECT_NE(controller_log.find("process teleop_station (pid " + std::to_string(intruder_pid) + ")"), std::string::npos)
      << controller_log;

  // summary.json names it, and the status and printout say so.
  const auto& foreign = r.summary["foreign_writers"][kReferenceTopic];
  EXPECT_EQ(foreign["foreign"], link["foreign"]) << r.summary["foreign_writers"].dump(2);
  ASSERT_EQ(foreign["writers"].size(), 1u);
  EXPECT_EQ(foreign["writers"][0]["pid"], intruder_pid);
  EXPECT_EQ(foreign["writers"][0]["reader"], "controller");
  EXPECT_FALSE(foreign["writers"][0]["host"].get<std::string>().empty());
  EXPECT_EQ(r.summary["run"]["status"], "completed, foreign writers rejected on master/measured_cp");
  EXPECT_NE(r.log.find("status: completed, foreign writers rejected on master/measured_cp"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("process teleop_station (pid " + std::to_string(intruder_pid) + "), read by controller"),
            std::string::npos)
      << r.log;

  // The slave followed the run's own station: it swept what it sweeps without the intruder (the
  // 35 mm circle: about 70 mm; the intruder's 70 mm circle followed as well would make it ~140 mm or more).
  const double settle_s = 3.0;
  const double sweep = slave_sweep_mm(r.dir, r.start_ns, settle_s);
  const double baseline_sweep = slave_sweep_mm(baseline.dir, baseline.start_ns, settle_s);
  EXPECT_NEAR(sweep, baseline_sweep, 0.1 * baseline_sweep) << "intruded " << sweep << " mm, baseline " << baseline_sweep << " mm";
  std::cout << "slave swept " << sweep << " mm with the intruder, " << baseline_sweep << " mm without; "
            << link["foreign"] << " of its samples rejected" << std::endl;
}

TEST(ForeignWriter, AWriterThatClaimsTheIdentityIsCheckedForSequenceOnly) {
  dds::use_default_config_if_unset();
  uint64_t written_back = 0;
  const auto r = run_exp2("impostor", [&](Background& launcher) {
    ASSERT_TRUE(launcher.wait_for("RUN_START", 30s)) << launcher.log();
    const auto at = address_of(launcher.log());
    ASSERT_FALSE(at.run_id.empty()) << launcher.log();
    // The impostor: this process, announcing the run's station (what anyone who saw the run's
    // announcements could do; only DDS Security authenticates an identity).
    dds::Participant p(static_cast<uint32_t>(at.domain), at.partition);
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    p.set_writer_identity(dds::WriterIdentity{at.run_id, "station", host, static_cast<int64_t>(::getpid())});
    dds::Topic<teleop_msg_TaskState> topic(p, kReferenceTopic);
    dds::Writer<teleop_msg_TaskState> writer(p, topic, dds::qos_profile("control"));
    ASSERT_TRUE(writer.wait_for_readers(1, 10s));
    std::this_thread::sleep_for(1s);
    teleop_msg_TaskState s{};
    // Numbered forward: taken by the filter (the identity is right). A NaN position, so the
    // controller's own checks drop them (counted in its loop.json "rejected").
    std::strncpy(s.robot_id, "master", sizeof s.robot_id - 1);
    s.position[0] = std::nan("");
    for (uint64_t seq = 1'000'000; seq < 1'000'020; ++seq) {
      s.sequence_number = seq;
      writer.write(s);
      std::this_thread::sleep_for(3ms);
    }
    // Numbered back, 0.2 m off: never taken.
    s.position[0] = 0.2;
    for (uint64_t seq = 1; seq <= 300; ++seq) {
      s.sequence_number = seq;
      writer.write(s);
      ++written_back;
      std::this_thread::sleep_for(3ms);
    }
    std::this_thread::sleep_for(100ms);
  });
  ASSERT_TRUE(r.exit_code.has_value()) << r.log;
  EXPECT_EQ(*r.exit_code, 3) << r.log;
  const auto loop = read_json(r.dir / "controller.loop.json");
  const auto& link = loop["links"][kReferenceTopic];
  // Best effort, depth 1: a sample may be overwritten in the reader's cache before a tick takes it.
  EXPECT_GT(link["sequence_regressions"].get<uint64_t>(), written_back / 2) << link.dump(2);
  EXPECT_LE(link["sequence_regressions"].get<uint64_t>(), written_back) << link.dump(2);
  EXPECT_EQ(link["foreign"], 0) << "the claimed identity is taken: only --security stops a liar";
  EXPECT_GE(loop["rejected"][kReferenceTopic].get<uint64_t>(), 1u)
      << "its forward-numbered samples reached the controller's checks";
  EXPECT_EQ(r.summary["run"]["status"], "completed, samples out of sequence rejected on master/measured_cp");
  EXPECT_EQ(r.summary["foreign_writers"][kReferenceTopic]["sequence_regressions"], link["sequence_regressions"]);
  // None of the backward samples moved the slave: one taken would put its reference 200 mm off for a
  // tick, and the slave's error against the controller's reference far above the bound (a few mm on a
  // loaded host, 0.3 mm on a quiet one).
  const auto& slave = r.summary["tracking"]["slave"];
  ASSERT_TRUE(slave["max_mm"].is_number()) << slave.dump(2);
  EXPECT_LT(slave["max_mm"].get<double>(), 20.0) << slave.dump(2);
}

}  // namespace teleop::itest
