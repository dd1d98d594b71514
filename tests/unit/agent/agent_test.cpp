// The host agent protocol end to end without DDS (docs/hosts.md): the launcher's RemoteHosts talks
// to an AgentCore on its own thread through an in-memory transport; the agent runs fake services.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "agent_core.hpp"
#include "remote_hosts.hpp"
#include "test_util.hpp"

namespace teleop {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using agent::Packet;

/// One direction of the in-memory wire.
class Queue {
 public:
  void push(Packet p) {
    {
      std::lock_guard lock(m_);
      q_.push_back(std::move(p));
    }
    cv_.notify_all();
  }
  std::vector<Packet> pop_all(int timeout_ms) {
    std::unique_lock lock(m_);
    cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return !q_.empty(); });
    std::vector<Packet> out(q_.begin(), q_.end());
    q_.clear();
    return out;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Packet> q_;
};

/// Holds whoever passes while closed: a send that blocks, as on a host cut off (docs/hosts.md#failures).
class Gate {
 public:
  void close() {
    std::lock_guard lock(m_);
    closed_ = true;
  }
  void open() {
    {
      std::lock_guard lock(m_);
      closed_ = false;
    }
    cv_.notify_all();
  }
  void pass() {
    std::unique_lock lock(m_);
    cv_.wait(lock, [&] { return !closed_; });
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool closed_ = false;
};

class End final : public agent::Transport {
 public:
  End(Queue& out, Queue& in) : out_(out), in_(in) {}
  void send(Packet p) override {
    sends.pass();
    out_.push(std::move(p));
  }
  Gate sends;
  std::vector<Packet> receive(int timeout_ms) override { return in_.pop_all(timeout_ms); }

 private:
  Queue& out_;
  Queue& in_;
};

int read_pid(const fs::path& pid_file) {
  std::ifstream in(pid_file);
  int pid = 0;
  in >> pid;
  return pid;
}

class AgentProtocol : public ::testing::Test {
 protected:
  void SetUp() override {
    bin_ = tmp_.path() / "bin";
    fs::create_directories(bin_);
    for (const char* kind : {"station", "plant", "controller"})
      fs::create_symlink(teleop::test_paths::bin_dir() / "launcher_test_child", bin_ / (std::string("teleop_") + kind));
    scenario_ = tmp_.path() / "fake.yaml";
    std::ofstream(scenario_) << "scenario: fake\n";
    agent::AgentOptions o;
    o.host = "hA";
    o.work_dir = tmp_.path() / "agent";
    o.bin_dir = bin_;
    o.heartbeat_s = 0.05;
    o.launcher_timeout_s = 0.6;
    o.build = TELEOP_IDL_SHA256;
    core_ = std::make_unique<agent::AgentCore>(o, agent_end_, log_);
    thread_ = std::thread([this] {
      while (!agent_stop_) core_->step(10);
    });
  }
  void TearDown() override { kill_agent(); }
  void lose_launcher(const std::string& run_id, const std::vector<launcher::RemoteService>& services);
  /// Polls `remote` until its one child has exited (up to 10 s); returns whether it has.
  static bool await_exit(launcher::RemoteHosts& remote) {
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!(remote.children().size() == 1 && remote.children()[0].exit) && std::chrono::steady_clock::now() < deadline)
      remote.poll(50ms);
    return remote.children().size() == 1 && remote.children()[0].exit;
  }
  /// Waits until the agent holds no run (up to 5 s); returns whether it holds none.
  bool await_run_ended() {
    const auto until = std::chrono::steady_clock::now() + 5s;
    while (core_->run_id() != "" && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(10ms);
    return core_->run_id().empty();
  }
  /// Polls `remote` until its `services` children are all READY (up to 5 s); returns whether they are.
  static bool await_ready(launcher::RemoteHosts& remote, std::size_t services) {
    auto ready = [&] {
      return remote.children().size() == services &&
             std::all_of(remote.children().begin(), remote.children().end(), [](const auto& c) { return c.ready(); });
    };
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (!ready() && std::chrono::steady_clock::now() < deadline) remote.poll(50ms);
    return ready();
  }
  /// Stops the agent's loop as a SIGKILL would stop its process: no goodbye.
  void kill_agent() {
    agent_stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  /// BEGIN, SYNC, the scenario file and SPAWN of `services` on hA.
  void start(launcher::RemoteHosts& remote, const std::vector<launcher::RemoteService>& services) {
    ASSERT_TRUE(remote.connect({"hA"}, 5s).empty());
    EXPECT_EQ(remote.agent("hA").build, TELEOP_IDL_SHA256);
    remote.begin("hA", 0, 5s);
    const auto sync = remote.sync("hA", 4, 1s);
    EXPECT_EQ(sync.rounds, 4);
    EXPECT_LT(std::abs(sync.offset_ns), 5'000'000) << "one process, one clock";
    remote.send_file("hA", scenario_, "scenario/fake.yaml");
    const nlohmann::json spec{{"domain", 0}, {"partition", "p"}, {"time", "realtime"}, {"correction_ns", 0},
                              {"scenario", "scenario/fake.yaml"}};
    remote.spawn("hA", spec.dump(), services);
  }

  launcher::test::TempDir tmp_;
  fs::path bin_, scenario_;
  Queue to_agent_, to_launcher_;
  End agent_end_{to_launcher_, to_agent_};
  End launcher_end_{to_agent_, to_launcher_};
  std::ostringstream log_;
  std::unique_ptr<agent::AgentCore> core_;
  std::atomic<bool> agent_stop_{false};
  std::thread thread_;
};

TEST_F(AgentProtocol, ServicesRunReportTheirEndAndTheirFilesComeBack) {
  launcher::RemoteHosts remote(launcher_end_, "run1", 2.0);
  start(remote, {{"run", "station"}, {"crash", "plant"}});
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  auto all_exited = [&] {
    return remote.children().size() == 2 &&
           std::all_of(remote.children().begin(), remote.children().end(), [](const auto& c) { return c.exit.has_value(); });
  };
  while (!all_exited() && std::chrono::steady_clock::now() < deadline) remote.poll(50ms);
  ASSERT_TRUE(all_exited()) << log_.str();
  const auto& run = remote.children()[0];
  EXPECT_EQ(run.host, "hA");
  EXPECT_GT(run.pid, 0);
  EXPECT_TRUE(run.ready());
  EXPECT_TRUE(run.done);
  EXPECT_TRUE(run.exit->success()) << run.exit->describe();
  const auto& crash = remote.children()[1];
  EXPECT_TRUE(crash.ready());
  EXPECT_TRUE(crash.exit->signaled);
  EXPECT_EQ(crash.exit->signal, SIGSEGV);
  // Their usage came with the exit reports (run.services.<s>.cpu_s etc. in summary.json).
  for (const auto* c : {&run, &crash}) {
    ASSERT_TRUE(c->usage) << c->name;
    EXPECT_GT(c->usage->max_rss_kib, 0) << c->name;
    EXPECT_GT(c->usage->wall_s, 0.0) << c->name;
    EXPECT_GE(c->usage->cpu_s, 0.0) << c->name;
  }
  const auto run_dir = tmp_.path() / "launcher_run";
  const auto fetched = remote.fetch(run_dir, 10s);
  ASSERT_EQ(fetched.count("hA"), 1u);
  EXPECT_NE(fetched.at("hA").result.find(" files, "), std::string::npos) << fetched.at("hA").result;
  EXPECT_TRUE(fetched.at("hA").complete) << fetched.at("hA").result;
  EXPECT_EQ(fetched.at("hA").agent_dir, fs::absolute(tmp_.path() / "agent" / "run1").string());
  for (const char* f : {"run.csv", "run.loop.json", "run.log", "crash.log"})
    EXPECT_TRUE(fs::exists(run_dir / f)) << f;
  EXPECT_FALSE(fs::exists(run_dir / "scenario")) << "the launcher's own files are not sent back";
  EXPECT_TRUE(remote.errors().empty()) << remote.errors().front();
  remote.end();
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (core_->run_id() != "" && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(core_->run_id(), "");
  EXPECT_FALSE(fs::exists(tmp_.path() / "agent" / "run1")) << "END after a complete FETCH removes the agent's run folder";
}

TEST_F(AgentProtocol, StopEndsLongServicesOnTheAgentsHost) {
  launcher::RemoteHosts remote(launcher_end_, "run2", 2.0);
  start(remote, {{"long", "controller"}});
  ASSERT_TRUE(await_ready(remote, 1));
  const int pid = read_pid(tmp_.path() / "agent" / "run2" / "long.pid");
  ASSERT_GT(pid, 0);
  remote.stop(1000ms);
  ASSERT_TRUE(remote.children()[0].exit.has_value());
  EXPECT_TRUE(remote.children()[0].signalled_by_us);
  EXPECT_NE(::kill(pid, 0), 0) << "the service still runs";
}

TEST_F(AgentProtocol, ALostAgentMarksItsServicesLostNamingTheHost) {
  launcher::RemoteHosts remote(launcher_end_, "run3", 0.5);
  start(remote, {{"long", "controller"}});
  for (int i = 0; i < 10; ++i) remote.poll(20ms);
  kill_agent();
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (!remote.lost_host() && std::chrono::steady_clock::now() < deadline) remote.poll(50ms);
  ASSERT_TRUE(remote.lost_host());
  EXPECT_NE(remote.lost_host()->find("agent lost: no word from host 'hA'"), std::string::npos) << *remote.lost_host();
  ASSERT_TRUE(remote.children()[0].exit.has_value());
  EXPECT_FALSE(remote.children()[0].exit->success());
  EXPECT_NE(remote.children()[0].exit->describe().find("lost with its host"), std::string::npos);
  core_->shutdown(1000ms);  // what the agent's SIGKILL does to its services (PR_SET_PDEATHSIG)
}

TEST_F(AgentProtocol, AnAgentWhoseLauncherFallsSilentStopsTheRunsServices) {
  int pid = 0;
  {
    launcher::RemoteHosts remote(launcher_end_, "run4", 2.0);
    start(remote, {{"long", "controller"}});
    ASSERT_TRUE(await_ready(remote, 1));
    pid = read_pid(tmp_.path() / "agent" / "run4" / "long.pid");
    ASSERT_GT(pid, 0);
  }  // the launcher is gone: no more heartbeats
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (core_->run_id() != "" && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  EXPECT_EQ(core_->run_id(), "");
  EXPECT_NE(::kill(pid, 0), 0) << "the service still runs";
  kill_agent();  // its log is read here, not while it writes
  // It says why and when it stopped them, and where their files wait, in that order.
  const auto log = log_.str();
  const auto lost = log.find("ends: launcher lost: no heartbeat for");
  const auto stopped = log.find("its services ended");
  const auto kept = log.find("keeping the run folder " + (tmp_.path() / "agent" / "run4").string() +
                             ": no launcher fetched its files");
  ASSERT_NE(lost, std::string::npos) << log;
  ASSERT_NE(stopped, std::string::npos) << log;
  ASSERT_NE(kept, std::string::npos) << log;
  EXPECT_LT(lost, stopped) << log;
  EXPECT_LT(stopped, kept) << log;
  EXPECT_NE(log.find(" long exit code 0;", stopped), std::string::npos) << log;  // it ends on SIGTERM
  EXPECT_TRUE(fs::exists(tmp_.path() / "agent" / "run4" / "long.log")) << "a lost launcher's run lost its files";
}

TEST_F(AgentProtocol, TheServicesStopOnTimeWhileTheAgentsLoopIsBlockedInASend) {
  {
    launcher::RemoteHosts remote(launcher_end_, "run9", 2.0);
    start(remote, {{"long", "controller"}});
    ASSERT_TRUE(await_ready(remote, 1));
    agent_end_.sends.close();  // the agent's next send (its HELLO) blocks
  }  // and the launcher is gone
  // The fake service writes its loop.json when SIGTERM ends it; the agent's loop is still blocked then.
  const auto ended = tmp_.path() / "agent" / "run9" / "long.loop.json";
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!fs::exists(ended) && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  EXPECT_TRUE(fs::exists(ended)) << "the service was not stopped while the agent's loop was blocked";
  EXPECT_EQ(core_->run_id(), "run9") << "the agent's loop was not blocked";
  agent_end_.sends.open();
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (core_->run_id() != "" && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(20ms);
  kill_agent();
  const auto log = log_.str();
  const auto lost = log.find("ends: launcher lost");
  ASSERT_NE(lost, std::string::npos) << log;
  EXPECT_NE(log.find("its services had SIGTERM from the launcher watchdog after ", lost), std::string::npos) << log;
}

/// Starts `services` as run `run_id`, lets them run a moment and loses the launcher (no more heartbeats);
/// returns once the agent gave the run up.
void AgentProtocol::lose_launcher(const std::string& run_id, const std::vector<launcher::RemoteService>& services) {
  {
    launcher::RemoteHosts remote(launcher_end_, run_id, 2.0);
    start(remote, services);
    ASSERT_TRUE(await_ready(remote, services.size()));
  }
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (core_->run_id() != "" && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  ASSERT_EQ(core_->run_id(), "");
}

TEST_F(AgentProtocol, AnEndWithoutACompletedFetchKeepsTheRunFolder) {
  launcher::RemoteHosts remote(launcher_end_, "run6", 2.0);
  start(remote, {{"run", "station"}});
  ASSERT_TRUE(await_exit(remote));
  remote.end();  // no FETCH: nothing says the launcher has the files
  ASSERT_TRUE(await_run_ended());
  EXPECT_TRUE(fs::exists(tmp_.path() / "agent" / "run6" / "run.csv"));
}

TEST_F(AgentProtocol, AFetchWhoseFilesCouldNotBeWrittenKeepsTheRunFolder) {
  launcher::RemoteHosts remote(launcher_end_, "run7", 2.0);
  start(remote, {{"run", "station"}});
  ASSERT_TRUE(await_exit(remote));
  // The launcher's run folder cannot be made (a file is in its way), as on a full or broken disk.
  std::ofstream(tmp_.path() / "not_a_folder") << "x";
  const auto fetched = remote.fetch(tmp_.path() / "not_a_folder" / "run", 10s);
  ASSERT_EQ(fetched.count("hA"), 1u);
  EXPECT_FALSE(fetched.at("hA").complete);
  EXPECT_NE(fetched.at("hA").result.find("incomplete"), std::string::npos) << fetched.at("hA").result;
  remote.end();
  ASSERT_TRUE(await_run_ended());
  EXPECT_TRUE(fs::exists(tmp_.path() / "agent" / "run7" / "run.csv")) << "deleted although the launcher could not write it";
  kill_agent();
  EXPECT_NE(log_.str().find("the launcher did not confirm it has every file"), std::string::npos) << log_.str();
}

TEST_F(AgentProtocol, ARunKeptAfterALostLauncherIsFetchedLaterAndThenDeleted) {
  lose_launcher("run8", {{"long", "controller"}});
  const auto kept = tmp_.path() / "agent" / "run8";
  ASSERT_TRUE(fs::exists(kept / "long.log"));
  // A later launcher (teleop_launch --fetch) asks for the run by its id; the agent holds no run now.
  launcher::RemoteHosts later(launcher_end_, "run8", 2.0);
  later.adopt_kept_run("hA");
  ASSERT_TRUE(later.connect({"hA"}, 5s).empty());
  const auto run_dir = tmp_.path() / "launcher_run8";
  const auto fetched = later.fetch(run_dir, 10s);
  ASSERT_TRUE(fetched.at("hA").complete) << fetched.at("hA").result;
  EXPECT_TRUE(fs::exists(run_dir / "long.log"));
  EXPECT_TRUE(fs::exists(run_dir / "long.csv"));
  EXPECT_TRUE(fs::exists(kept)) << "deleted before the launcher confirmed it has the files";
  later.end();
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (fs::exists(kept) && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(10ms);
  EXPECT_FALSE(fs::exists(kept)) << "a kept folder stays after its files were fetched";
  EXPECT_TRUE(later.errors().empty()) << later.errors().front();
}

TEST_F(AgentProtocol, AFetchOfARunTheAgentNeverHadIsAnError) {
  launcher::RemoteHosts later(launcher_end_, "never", 2.0);
  later.adopt_kept_run("hA");
  ASSERT_TRUE(later.connect({"hA"}, 5s).empty());
  const auto fetched = later.fetch(tmp_.path() / "launcher_never", 1s);
  EXPECT_FALSE(fetched.at("hA").complete);
  ASSERT_FALSE(later.errors().empty());
  EXPECT_NE(later.errors().front().find("no run 'never' on this agent and no folder of it"), std::string::npos)
      << later.errors().front();
}

TEST(AgentKeptRuns, FoldersNotFetchedWithinTheAgeLimitAreDeletedAndTheOthersListed) {
  launcher::test::TempDir tmp;
  const auto work = tmp.path() / "agent";
  for (const char* run : {"old-run", "new-run"}) fs::create_directories(work / run / "scenario");
  fs::create_directories(work / "not-a-run");  // no scenario/ in it: not the agent's
  fs::last_write_time(work / "old-run", fs::file_time_type::clock::now() - std::chrono::hours(49));
  fs::last_write_time(work / "not-a-run", fs::file_time_type::clock::now() - std::chrono::hours(49));
  Queue in, out;
  End end{out, in};
  std::ostringstream log;
  agent::AgentOptions o;
  o.host = "hA";
  o.work_dir = work;
  o.unfetched_max_age_days = 2.0;
  { agent::AgentCore core(o, end, log); }
  EXPECT_FALSE(fs::exists(work / "old-run")) << log.str();
  EXPECT_TRUE(fs::exists(work / "new-run")) << log.str();
  EXPECT_TRUE(fs::exists(work / "not-a-run")) << "the agent deleted a folder that is not a run's";
  EXPECT_NE(log.str().find("not fetched within 2 days"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("1 run folder(s) not fetched yet in " + work.string() + ": new-run"), std::string::npos)
      << log.str();
  o.unfetched_max_age_days = 0.0;  // the default: kept until fetched, whatever their age
  fs::last_write_time(work / "new-run", fs::file_time_type::clock::now() - std::chrono::hours(24 * 365));
  { agent::AgentCore core(o, end, log); }
  EXPECT_TRUE(fs::exists(work / "new-run"));
}

TEST(FileParts, AFileSplitIntoPartsIsReassembledAndUnsafeNamesAreRefused) {
  launcher::test::TempDir tmp;
  const auto src = tmp.path() / "big.bin";
  std::string bytes(agent::kPartBytes * 2 + 17, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 31);
  std::ofstream(src, std::ios::binary) << bytes;
  auto parts = agent::file_packets(src, "sub/big.bin", Packet{});
  ASSERT_EQ(parts.size(), 3u);
  agent::FileAssembler files(tmp.path() / "out");
  std::swap(parts[0], parts[2]);  // order does not matter
  EXPECT_FALSE(files.add(parts[0]));
  EXPECT_FALSE(files.add(parts[1]));
  const auto done = files.add(parts[2]);
  ASSERT_TRUE(done);
  std::ifstream in(*done, std::ios::binary);
  std::stringstream got;
  got << in.rdbuf();
  EXPECT_EQ(got.str(), bytes);
  Packet evil = parts[0];
  for (const char* name : {"../x", "/etc/passwd", "a/../../b", "", "a//b"}) {
    evil.name = name;
    EXPECT_THROW(files.add(evil), std::runtime_error) << name;
  }
  EXPECT_EQ(agent::file_packets(tmp.path() / "out/sub/big.bin", "x", Packet{}).size(), 3u);
}

TEST(RunClockUncertainty, TwoLargestHalfRoundTripsAddAndUncorrectedOffsetsCount) {
  using launcher::ClockSync;
  EXPECT_EQ(launcher::run_clock_uncertainty_ns({}, true), 0) << "one host: one clock";
  // Against the launcher's host alone: the remote host's half round trip (rounded up).
  EXPECT_EQ(launcher::run_clock_uncertainty_ns({{"h2", ClockSync{3'000'000, 501'000, 16}}}, true), 250'500);
  const std::map<std::string, ClockSync> three{{"h2", {50'000'000, 400'000, 16}},
                                               {"h3", {-50'000'000, 600'000, 16}},
                                               {"h4", {1'000, 200'000, 16}}};
  // h2 and h3 are the farthest apart: 0.2 ms + 0.3 ms.
  EXPECT_EQ(launcher::run_clock_uncertainty_ns(three, true), 500'000);
  // Not corrected (--no-clock-sync): their measured offsets are errors of the run clock too.
  EXPECT_EQ(launcher::run_clock_uncertainty_ns(three, false), 100'500'000);
}

}  // namespace
}  // namespace teleop
