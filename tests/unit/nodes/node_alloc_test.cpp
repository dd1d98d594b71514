// The real service nodes over real in-process Cyclone DDS (loopback, own domain and partition): after
// start-up and a warm-up, N ticks of each node allocate nothing on the ticking thread, and the probe
// responder's reply path allocates nothing at all. Counted with tests/unit/common/alloc_counter.cpp,
// which replaces the global operator new (C++ allocations; Cyclone's own C allocations are not C++
// operator new calls and are not counted).
//
// The nodes tick one after another on this thread on 1 ms absolute deadlines, as their services would:
// a 1 kHz node every round, the 100 Hz delay estimator every tenth. Allocations of the threads around the ticks (CSV
// writers, the estimator's reply thread, the probe responder) are printed, not asserted: they are not
// the tick's path.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/scenario.hpp"
#include "controller/controller_node.hpp"
#include "dds/env.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "dds/wait.hpp"
#include "dds/writer.hpp"
#include "dds_test_util.hpp"  // tests/unit/common
#include "delay_estimator/estimator_node.hpp"
#include "plant/plant_node.hpp"
#include "runtime/clock.hpp"
#include "runtime/messages.hpp"
#include "runtime/periodic_loop.hpp"
#include "runtime/probe_responder.hpp"
#include "station/joint_station_node.hpp"
#include "station/operator_station_node.hpp"
#include "station/station_node.hpp"

long operator_new_calls();
long operator_new_calls_on_this_thread();
long malloc_calls_on_this_thread();  // malloc_counter.cpp: C heap calls, Cyclone's included
long malloc_calls();

namespace {

using namespace teleop;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr int64_t kWarmupRounds = 800;    // > the 0.5 s command latency of seed002_exp4: its release path runs
constexpr int64_t kMeasuredRounds = 1000;  // 1 s of 1 kHz ticks
constexpr double kRoundRateHz = 1000.0;

fs::path scenario_file(const std::string& name) {
  return teleop::test_paths::source_dir() / "deploy" / "scenarios" / (name + ".yaml");
}

/// A folder of its own for the nodes' CSV logs, removed at the end.
class LogDir {
 public:
  LogDir() {
    path_ = fs::temp_directory_path() / ("teleop_node_alloc_" + teleop::test::unique_partition());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~LogDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// The nodes of one scenario on one participant, ticked in rounds of 1 ms.
class NodeRig {
 public:
  NodeRig(const config::Scenario& scenario, dds::Participant& participant, const fs::path& log_dir)
      : scenario_(scenario), participant_(participant), log_dir_(log_dir) {}
  ~NodeRig() {
    for (auto& r : responders_) r->stop();
  }

  template <class Node>
  void add(const std::string& service) {
    const auto& svc = scenario_.service(service);
    contexts_.push_back(runtime::ServiceContext{scenario_, svc, participant_, log_dir_, "alloc-test", lockstep_inputs_});
    Entry e;
    e.name = service;
    e.node = std::make_unique<Node>(contexts_.back());
    e.every = static_cast<int64_t>(kRoundRateHz / svc.rate_hz + 0.5);
    e.rate_hz = svc.rate_hz;
    e.node->require_matches(waiter_);
    if (runtime::ProbeResponder::needed(scenario_, svc)) {
      responders_.push_back(std::make_unique<runtime::ProbeResponder>(participant_, scenario_, svc));
      responders_.back()->require_matches(waiter_);
      responders_.back()->start();
    }
    entries_.push_back(std::move(e));
  }

  bool wait_matched() { return waiter_.wait(15s); }
  std::string unmatched() const { return waiter_.describe_unmatched(); }

  /// Runs the nodes on 1 kHz absolute deadlines (PeriodicLoop, as their services do, so simulated and
  /// wall time agree and the injected latencies match the predictor's horizon) for warm-up + measured
  /// rounds; adds each tick's allocations on this thread to its node from round `warmup_rounds` on.
  void run(int64_t warmup_rounds, int64_t measured_rounds) {
    runtime::PeriodicLoop loop(kRoundRateHz);
    std::atomic<bool> stop{false};
    const double duration_s = static_cast<double>(warmup_rounds + measured_rounds - 1) / kRoundRateHz;
    loop.run(runtime::wall_time_ns() + 20'000'000, duration_s, stop, [&](const runtime::Tick& round) {
      const bool count = round.index >= warmup_rounds;
      for (auto& e : entries_) {
        const int64_t index = round.index / e.every;
        if (index == e.last_index) continue;  // not this node's period yet
        const runtime::Tick tick{index, e.last_index < 0 ? 0 : index - e.last_index, round.wall_time_ns,
                                 static_cast<double>(index) / e.rate_hz, round.stamp_ns};
        e.last_index = index;
        const long mallocs_before = malloc_calls_on_this_thread();
        const long before = operator_new_calls_on_this_thread();
        const auto status = e.node->tick(tick);
        const long allocations = operator_new_calls_on_this_thread() - before;
        const long mallocs = malloc_calls_on_this_thread() - mallocs_before;
        if (status != runtime::TickStatus::ok) ++e.not_ok;
        if (count) {
          e.allocations += allocations;
          e.mallocs += mallocs;
          ++e.ticks;
        }
      }
    });
    skipped_deadlines_ = loop.stats().skipped_deadlines();
  }
  int64_t skipped_deadlines() const { return skipped_deadlines_; }

  /// Finishes every node and returns their reports by service name.
  nlohmann::json finish() {
    nlohmann::json j;
    for (auto& e : entries_) j[e.name] = e.node->finish();
    return j;
  }

  struct Entry {
    std::string name;
    std::unique_ptr<runtime::ServiceNode> node;
    int64_t every = 1;  ///< ticks every this many rounds
    double rate_hz = 1000;
    int64_t last_index = -1;  ///< index of its last tick
    int64_t ticks = 0, allocations = 0, mallocs = 0, not_ok = 0;
  };
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  const config::Scenario& scenario_;
  dds::Participant& participant_;
  fs::path log_dir_;
  runtime::LockstepInputs lockstep_inputs_;  // unused: these nodes run in real time
  std::deque<runtime::ServiceContext> contexts_;  // the nodes keep references into them
  dds::MatchWaiter waiter_;
  std::vector<std::unique_ptr<runtime::ProbeResponder>> responders_;
  std::vector<Entry> entries_;
  int64_t skipped_deadlines_ = 0;
};

/// Starts the rig's nodes, warms them up, measures kMeasuredRounds rounds and checks every node.
void expect_ticks_do_not_allocate(NodeRig& rig) {
  ASSERT_TRUE(rig.wait_matched()) << "not matched: " << rig.unmatched();
  const long process_before = operator_new_calls();
  rig.run(kWarmupRounds, kMeasuredRounds);
  const long process_allocations = operator_new_calls() - process_before;
  std::printf("[ alloc ] %ld operator new calls in the whole process (all threads) over the %lld warm-up and "
              "%lld measured rounds; %lld deadlines skipped by the loop\n",
              process_allocations, static_cast<long long>(kWarmupRounds), static_cast<long long>(kMeasuredRounds),
              static_cast<long long>(rig.skipped_deadlines()));
  for (const auto& e : rig.entries()) {
    // operator new is ours to keep at zero; malloc also counts the DDS layer's C allocations inside
    // Cyclone (reported, not asserted: not this project's code).
    std::printf("[ alloc ] %-16s %6lld ticks: %lld operator new, %lld malloc/calloc/realloc (%.2f per tick) "
                "on the ticking thread\n",
                e.name.c_str(), static_cast<long long>(e.ticks), static_cast<long long>(e.allocations),
                static_cast<long long>(e.mallocs), e.ticks ? static_cast<double>(e.mallocs) / e.ticks : 0.0);
    EXPECT_GT(e.ticks, 0) << e.name;
    EXPECT_EQ(e.allocations, 0) << e.name << ": its tick allocates";
    EXPECT_EQ(e.not_ok, 0) << e.name << ": a tick did not return ok";
  }
}

class NodeAlloc : public ::testing::Test {
 protected:
  void SetUp() override { dds::use_default_config_if_unset(); }
  LogDir logs_;
};

}  // namespace

// seed002_exp4: task-space station, PD+G controller with the Krstic predictor fed by the delay
// estimator, the Omni plant behind a 0.5 s command latency (and its probe responder).
TEST_F(NodeAlloc, TaskSpaceStationControllerWithPredictorPlantAndDelayEstimatorTicksDoNotAllocate) {
  const auto scenario = config::load_scenario(scenario_file("seed002_exp4"), config::TimeMode::realtime);
  dds::Participant participant(teleop::test::test_domain(), teleop::test::unique_partition());
  NodeRig rig(scenario, participant, logs_.path());
  rig.add<plant::PlantNode>("plant");
  rig.add<controller::ControllerNode>("controller");
  rig.add<station::StationNode>("station");
  rig.add<delay_estimator::EstimatorNode>("delay_estimator");
  expect_ticks_do_not_allocate(rig);
  // The data really flowed: the controller took states and references, the plant commands, the
  // estimator answers.
  const auto report = rig.finish();
  // Commands in the measured rounds too (there were more than the warm-up's rounds).
  EXPECT_GT(report["controller"]["commands_sent"].get<int64_t>(), kWarmupRounds) << report["controller"].dump();
  EXPECT_GT(report["plant"]["received"]["slave/servo_jf"].get<int64_t>(), 0) << report["plant"].dump();
  EXPECT_GT(report["delay_estimator"]["estimates"]["slave_command"]["received"].get<int64_t>(), 0)
      << report["delay_estimator"].dump();
}

// The ROS 2 mode: the station and the plant also publish their state, the controller its commands, as ROS 2 messages (with
// sequences of joint names and values over preallocated storage, runtime/ros2_mirror.hpp).
TEST_F(NodeAlloc, Ros2ModeMirrorsOfStationPlantAndControllerDoNotAllocate) {
  std::stringstream text;
  text << std::ifstream(scenario_file("seed002_exp2")).rdbuf();
  std::string yaml = text.str();
  yaml.replace(yaml.find("duration_s: 10\n"), 15, "ros2: true\nduration_s: 10\n");
  const auto file = logs_.path() / "ros2.yaml";
  std::ofstream(file) << yaml;
  const auto scenario = config::load_scenario(file, config::TimeMode::realtime);
  ASSERT_TRUE(scenario.ros2);
  dds::Participant participant(teleop::test::test_domain(), teleop::test::unique_partition());
  // The mirrors are in the default partition, with no reader here: Cyclone serializes each sample
  // into the writer's history at write time all the same.
  NodeRig rig(scenario, participant, logs_.path());
  rig.add<plant::PlantNode>("plant");
  rig.add<controller::ControllerNode>("controller");
  rig.add<station::StationNode>("station");
  expect_ticks_do_not_allocate(rig);
  EXPECT_GT(rig.finish()["controller"]["commands_sent"].get<int64_t>(), kWarmupRounds);
}

// seed000_exp1: joint-space station (a setpoint, no device), state feedback with integral action on
// the 4B-SPM, its plant.
TEST_F(NodeAlloc, JointSpaceStationStateFeedbackControllerAndPlantTicksDoNotAllocate) {
  const auto scenario = config::load_scenario(scenario_file("seed000_exp1"), config::TimeMode::realtime);
  dds::Participant participant(teleop::test::test_domain(), teleop::test::unique_partition());
  NodeRig rig(scenario, participant, logs_.path());
  rig.add<plant::PlantNode>("plant");
  rig.add<controller::ControllerNode>("controller");
  rig.add<station::JointStationNode>("station");
  expect_ticks_do_not_allocate(rig);
  const auto report = rig.finish();
  EXPECT_GT(report["controller"]["commands_sent"].get<int64_t>(), kWarmupRounds) << report["controller"].dump();
  EXPECT_GT(report["station"]["setpoints_published"].get<int64_t>(), 0) << report["station"].dump();
}

// Seed 003: a joint-space station on a tip path (the chain's inverse position and inverted velocity
// propagation per tick), the kinematic coupling, and the plant integrating the Delta-4 through S(q)
// with the projection on, logging the chain_plant columns.
TEST_F(NodeAlloc, TipPathStationKinematicCouplingAndChainPlantTicksDoNotAllocate) {
  const auto scenario = config::load_scenario(scenario_file("seed003_delta4_zline"), config::TimeMode::realtime);
  dds::Participant participant(teleop::test::test_domain(), teleop::test::unique_partition());
  NodeRig rig(scenario, participant, logs_.path());
  rig.add<plant::PlantNode>("plant");
  rig.add<controller::ControllerNode>("controller");
  rig.add<station::JointStationNode>("station");
  expect_ticks_do_not_allocate(rig);
  const auto report = rig.finish();
  EXPECT_GT(report["controller"]["commands_sent"].get<int64_t>(), kWarmupRounds) << report["controller"].dump();
  EXPECT_GT(report["plant"]["received"]["delta/servo_jf"].get<int64_t>(), kWarmupRounds) << report["plant"].dump();
}

// The bilateral channel's passivity paths: an operator station whose master exchanges ChannelPort
// samples with the slave's controller (the two-port TDPA, wave variables through 200 ms), the
// controller's slave port (its damper; the wave's slave half with its four law evaluations) and the
// plant with a wall.
void expect_bilateral_ticks_do_not_allocate(const std::string& name, const LogDir& logs) {
  const auto scenario = config::load_scenario(scenario_file(name), config::TimeMode::realtime);
  dds::Participant participant(teleop::test::test_domain(), teleop::test::unique_partition());
  NodeRig rig(scenario, participant, logs.path());
  rig.add<plant::PlantNode>("plant");
  rig.add<controller::ControllerNode>("controller");
  rig.add<station::OperatorStationNode>("station");
  expect_ticks_do_not_allocate(rig);
  const auto report = rig.finish();
  EXPECT_GT(report["controller"]["received"]["master/channel"].get<int64_t>(), kWarmupRounds) << report["controller"].dump();
  EXPECT_GT(report["station"]["received"]["slave/channel"].get<int64_t>(), kWarmupRounds) << report["station"].dump();
}

TEST_F(NodeAlloc, TwoPortTdpaStationControllerAndContactPlantTicksDoNotAllocate) {
  expect_bilateral_ticks_do_not_allocate("bilateral/pf_press_2p", logs_);
}

TEST_F(NodeAlloc, WaveVariablesStationControllerAndContactPlantTicksDoNotAllocate) {
  expect_bilateral_ticks_do_not_allocate("bilateral/wave_press", logs_);
}

// The probe responder's thread (take, delay line, reply) over a probed topic whose name is longer
// than std::string's small buffer (15 characters): an estimator stand-in on this thread writes probes and takes the
// replies; every operator new of the process in the window is counted (this thread's write and take
// do not allocate: see test_dds's HotPath test).
TEST_F(NodeAlloc, ProbeResponderReplyPathDoesNotAllocate) {
  // The robot "slave" renamed: its topics ("<robot>/servo_jf") become longer than the small buffer.
  const std::string robot = "slave_robot_with_a_long_name";
  const std::string long_topic = robot + "/servo_jf";
  const std::string link = robot + "_command";
  std::ostringstream text;
  text << std::ifstream(scenario_file("seed002_exp4")).rdbuf();
  std::string yaml = text.str();
  for (std::size_t at = yaml.find("slave"); at != std::string::npos; at = yaml.find("slave", at + robot.size()))
    yaml.replace(at, 5, robot);
  const auto file = logs_.path() / "long_topic.yaml";
  std::ofstream(file) << yaml;
  const auto scenario = config::load_scenario(file, config::TimeMode::realtime);  // the responder's thread
  const auto& plant = scenario.service("plant");
  ASSERT_TRUE(runtime::ProbeResponder::needed(scenario, plant));

  dds::Participant participant(teleop::test::test_domain(), teleop::test::unique_partition());
  dds::Topic<teleop_msg_DelayProbe> probe_topic(participant, runtime::kProbeTopic);
  dds::Topic<teleop_msg_DelayReply> reply_topic(participant, runtime::kReplyTopic);
  dds::Writer<teleop_msg_DelayProbe> probes(participant, probe_topic, dds::qos_profile("probe"));
  dds::Reader<teleop_msg_DelayReply> replies(participant, reply_topic, dds::qos_profile("probe"));
  runtime::ProbeResponder responder(participant, scenario, plant);
  dds::MatchWaiter waiter;
  waiter.add(probes).add(replies);
  responder.require_matches(waiter);
  ASSERT_TRUE(waiter.wait(15s)) << waiter.describe_unmatched();
  responder.start();

  teleop_msg_DelayProbe probe{};
  runtime::set_bounded_string(probe.estimator, "delay_estimator");
  runtime::set_bounded_string(probe.responder, "plant");
  runtime::set_bounded_string(probe.link, link);
  runtime::set_bounded_string(probe.topic, long_topic);
  int64_t link_replies = 0, clock_replies = 0;
  auto exchange = [&](int64_t i) {
    probe.sequence_number = static_cast<uint64_t>(i + 1);
    probe.clock_probe = i % 10 == 0;
    probe.t1_ns = runtime::wall_time_ns();
    probes.write(probe);
    replies.take_each([&](const teleop_msg_DelayReply& r, const dds::SampleMeta&) {
      ++(r.clock_probe ? clock_replies : link_replies);
    });
    std::this_thread::sleep_for(2ms);
  };
  // Warm-up beyond the link's 0.5 s latency, so delayed probes are being released and answered.
  int64_t i = 0;
  for (; i < 400; ++i) exchange(i);
  const int64_t link_before = link_replies, clock_before = clock_replies;
  const long before = operator_new_calls();
  const long mallocs_before = malloc_calls();
  for (; i < 900; ++i) exchange(i);
  const long allocations = operator_new_calls() - before;
  const long mallocs = malloc_calls() - mallocs_before;
  responder.stop();
  std::printf("[ alloc ] probe responder: %lld link and %lld clock replies, %ld operator new in the process; "
              "%ld malloc/calloc/realloc in the process (Cyclone's threads included) for 500 probes\n",
              static_cast<long long>(link_replies - link_before), static_cast<long long>(clock_replies - clock_before),
              allocations, mallocs);
  EXPECT_GT(link_replies - link_before, 0);
  EXPECT_GT(clock_replies - clock_before, 0);
  EXPECT_EQ(allocations, 0);
  const auto report = responder.report();
  EXPECT_EQ(report["unknown_topic"], 0) << report.dump();
}

// Cyclone's own C heap use on the write and take path, measured on this thread (not this project's
// code, so reported rather than held to zero): malloc calls per write and per take of a JointState
// with one matched reader in the same participant. Asserted: no operator new, and every sample taken.
TEST_F(NodeAlloc, CycloneWriteAndTakeCHeapUseIsMeasured) {
  dds::Participant participant(teleop::test::test_domain(), teleop::test::unique_partition());
  dds::Topic<teleop_msg_JointState> topic(participant, "alloc/measured_js");
  dds::Writer<teleop_msg_JointState> writer(participant, topic, dds::qos_profile("control"));
  dds::Reader<teleop_msg_JointState> reader(participant, topic, dds::qos_profile("control"));
  dds::MatchWaiter waiter;
  waiter.add(writer).add(reader);
  ASSERT_TRUE(waiter.wait(15s)) << waiter.describe_unmatched();
  teleop_msg_JointState sample{};
  runtime::set_robot_id(sample.robot_id, "slave");
  sample.joint_count = 3;
  constexpr int kWarmup = 100, kMeasured = 1000;
  long write_mallocs = 0, take_mallocs = 0, new_calls = 0, min_write = 1 << 30, max_write = 0;
  std::size_t taken = 0;
  for (int i = 0; i < kWarmup + kMeasured; ++i) {
    sample.sequence_number = static_cast<uint64_t>(i + 1);
    const long n0 = operator_new_calls_on_this_thread();
    const long m0 = malloc_calls_on_this_thread();
    writer.write(sample);
    const long m1 = malloc_calls_on_this_thread();
    const std::size_t got = reader.take_each([](const teleop_msg_JointState&, const dds::SampleMeta&) {});
    const long m2 = malloc_calls_on_this_thread();
    if (i < kWarmup) continue;
    taken += got;
    write_mallocs += m1 - m0;
    take_mallocs += m2 - m1;
    min_write = std::min(min_write, m1 - m0);
    max_write = std::max(max_write, m1 - m0);
    new_calls += operator_new_calls_on_this_thread() - n0;
  }
  std::printf("[ alloc ] Cyclone, JointState, local reader: %.2f malloc per write (min %ld, max %ld), %.2f per take; "
              "%ld operator new\n",
              static_cast<double>(write_mallocs) / kMeasured, min_write, max_write,
              static_cast<double>(take_mallocs) / kMeasured, new_calls);
  EXPECT_EQ(new_calls, 0);
  EXPECT_EQ(taken, static_cast<std::size_t>(kMeasured));
}
