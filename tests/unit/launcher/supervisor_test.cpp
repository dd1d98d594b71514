// Supervisor: protocol lines, exit reporting, and that nothing is left running.
#include "test_paths.hpp"
#include "process/supervisor.hpp"
#include "process/realtime_priority.hpp"

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

#include "test_util.hpp"

using namespace teleop::launcher;
using namespace teleop::process;
using namespace teleop::launcher::test;
using namespace std::chrono_literals;

namespace {

ProcessSpec child(const TempDir& dir, const std::string& mode, const std::string& name, double seconds = -1) {
  ProcessSpec p;
  p.name = name;
  p.executable = (teleop::test_paths::bin_dir() / "launcher_test_child").string();
  p.args = {mode, name};
  if (seconds >= 0) p.args.push_back(std::to_string(seconds));
  p.log_file = dir.path() / (name + ".log");
  return p;
}

}  // namespace

TEST(Supervisor, ReadsReadyAndDoneAndLogsTheRest) {
  TempDir dir;
  Supervisor sup;
  sup.spawn(child(dir, "run", "alpha", 0.2));
  EXPECT_TRUE(sup.wait_all_exited(10s));
  const auto& c = sup.children().at(0);
  EXPECT_TRUE(c.ready());
  EXPECT_TRUE(c.done);
  ASSERT_TRUE(c.exit);
  EXPECT_TRUE(c.exit->success()) << c.exit->describe();
  const std::string log = read_file(c.log_file);
  EXPECT_NE(log.find("[stdout] hello from alpha"), std::string::npos) << log;  // non-protocol stdout
  EXPECT_NE(log.find("test child alpha"), std::string::npos) << log;           // stderr
  EXPECT_TRUE(gone(c.pid));
}

TEST(Supervisor, ReportsExitCodeAndSignal) {
  TempDir dir;
  Supervisor sup;
  sup.spawn(child(dir, "exit3", "three", 0.0));
  sup.spawn(child(dir, "crash", "boom", 0.0));
  EXPECT_TRUE(sup.wait_all_exited(10s));
  const auto& three = sup.children().at(0);
  const auto& boom = sup.children().at(1);
  EXPECT_FALSE(three.exit->signaled);
  EXPECT_EQ(three.exit->code, 3);
  EXPECT_EQ(three.exit->describe(), "exit code 3");
  EXPECT_TRUE(boom.exit->signaled);
  EXPECT_EQ(boom.exit->signal, SIGSEGV);
  EXPECT_NE(boom.exit->describe().find("signal 11"), std::string::npos);
  EXPECT_TRUE(boom.ready());
  EXPECT_FALSE(boom.done);
}

TEST(Supervisor, TerminateAllEscalatesToSigkillAndLeavesNothingRunning) {
  TempDir dir;
  Supervisor sup;
  sup.spawn(child(dir, "long", "polite"));
  sup.spawn(child(dir, "stubborn", "stubborn"));
  const auto t0 = std::chrono::steady_clock::now();
  while (!sup.all_ready() && std::chrono::steady_clock::now() - t0 < 10s) sup.poll(50ms);
  ASSERT_TRUE(sup.all_ready());
  sup.terminate_all(300ms);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 10s);
  ASSERT_TRUE(sup.all_exited());
  const auto& polite = sup.children().at(0);
  const auto& stubborn = sup.children().at(1);
  EXPECT_TRUE(polite.exit->success()) << polite.exit->describe();  // handled SIGTERM, exit 0
  EXPECT_TRUE(stubborn.exit->signaled);
  EXPECT_EQ(stubborn.exit->signal, SIGKILL);
  EXPECT_TRUE(gone(polite.pid));
  EXPECT_TRUE(gone(stubborn.pid));
}

TEST(Supervisor, DestructorStopsChildren) {
  TempDir dir;
  pid_t pid = -1;
  {
    Supervisor sup;
    pid = sup.spawn(child(dir, "stubborn", "left_over")).pid;
  }
  EXPECT_TRUE(gone(pid));
}

TEST(Supervisor, UnexecutableProgramThrowsAndLeavesNoChild) {
  TempDir dir;
  Supervisor sup;
  ProcessSpec p = child(dir, "run", "missing");
  p.executable = dir.path() / "no_such_program";
  try {
    sup.spawn(p);
    FAIL() << "spawn should throw";
  } catch (const SupervisorError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_program"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(sup.children().empty());
}

TEST(Supervisor, ReportsTheCpuTimeAndPeakMemoryOfAReapedChild) {
  TempDir dir;
  Supervisor sup;
  sup.spawn(child(dir, "burn", "burner", 0.3));  // 0.3 s of CPU, 64 MiB touched
  sup.spawn(child(dir, "run", "sleeper", 0.3));
  ASSERT_TRUE(sup.wait_all_exited(20s));
  const auto& burner = sup.children().at(0);
  ASSERT_TRUE(burner.exit && burner.exit->success()) << read_file(burner.log_file);
  ASSERT_TRUE(burner.usage);
  EXPECT_GE(burner.usage->cpu_s, 0.3);
  EXPECT_GE(burner.usage->max_rss_kib, 64 * 1024);
  // One thread cannot use more CPU than time passed; but the child runs from fork(), before the
  // parent reads its clock for `started`, and the kernel accounts CPU time in ticks: 50 ms of slack
  // (a fresh clone's run saw cpu 0.306 s over wall 0.304 s).
  EXPECT_GE(burner.usage->wall_s + 0.05, burner.usage->cpu_s);
  EXPECT_GT(burner.usage->cpu_share(), 0.0);
  // A child that sleeps uses far less CPU than the one that spins for as long.
  const auto& sleeper = sup.children().at(1);
  ASSERT_TRUE(sleeper.usage);
  EXPECT_LT(sleeper.usage->cpu_s, burner.usage->cpu_s);
  EXPECT_GT(sleeper.usage->max_rss_kib, 0);
}

TEST(Supervisor, KilledChildrenHaveTheirUsageToo) {
  TempDir dir;
  Supervisor sup;
  sup.spawn(child(dir, "stubborn", "mule"));
  sup.poll(200ms);
  sup.terminate_all(100ms);  // SIGTERM ignored: SIGKILL, reaped in the blocking wait
  const auto& mule = sup.children().at(0);
  ASSERT_TRUE(mule.usage);
  EXPECT_GT(mule.usage->max_rss_kib, 0);
  EXPECT_GT(mule.usage->wall_s, 0.0);
}

TEST(ResourceUsage, AddsUserAndSystemTimeAndDividesByTheLifeTime) {
  struct rusage ru {};
  ru.ru_utime = {1, 250000};  // 1.25 s
  ru.ru_stime = {0, 500000};  // 0.5 s
  ru.ru_maxrss = 20480;
  const auto u = resource_usage_of(ru, 3.5);
  EXPECT_DOUBLE_EQ(u.cpu_s, 1.75);
  EXPECT_EQ(u.max_rss_kib, 20480);
  EXPECT_DOUBLE_EQ(u.wall_s, 3.5);
  EXPECT_DOUBLE_EQ(u.cpu_share(), 0.5);
  EXPECT_DOUBLE_EQ(resource_usage_of(ru, 0.0).cpu_share(), 0.0) << "no life time: no share, not infinity";
}

TEST(Supervisor, TailLines) {
  TempDir dir;
  std::ofstream(dir.path() / "f.log") << "1\n2\n3\n4\n";
  EXPECT_EQ(tail_lines(dir.path() / "f.log", 2), (std::vector<std::string>{"3", "4"}));
  EXPECT_TRUE(tail_lines(dir.path() / "none.log", 2).empty());
}

TEST(SupervisorPriority, IsOneAboveTheServicesOrNormalWhenTheyAre) {
  EXPECT_EQ(supervisor_priority(0), 0);
  EXPECT_EQ(supervisor_priority(50), 51);
  EXPECT_EQ(supervisor_priority(99), 99);  // nothing above 99: level with them
}

TEST(SupervisorPriority, RaisesEveryThreadWhileItLivesButNoChild) {
  // A thread that exists before the raise, as the DDS layer's do.
  std::atomic<bool> stop{false};
  std::promise<pid_t> started;
  std::thread earlier([&] {
    started.set_value(::gettid());
    while (!stop) std::this_thread::sleep_for(1ms);
  });
  const pid_t earlier_tid = started.get_future().get();
  TempDir dir;
  {
    ScopedRealtimePriority raised(7);
    ASSERT_FALSE(raised.problem()) << *raised.problem() << " (needs CAP_SYS_NICE: run as root, as CI does)";
    EXPECT_EQ(raised.priority(), 7);
    EXPECT_EQ(::sched_getscheduler(0), SCHED_FIFO);
    EXPECT_EQ(::sched_getscheduler(earlier_tid), SCHED_FIFO);
    sched_param p{};
    ASSERT_EQ(::sched_getparam(earlier_tid, &p), 0);
    EXPECT_EQ(p.sched_priority, 7);
    int later_policy = -1;
    std::thread([&] { later_policy = ::sched_getscheduler(0); }).join();
    EXPECT_EQ(later_policy, SCHED_FIFO);  // inherited

    Supervisor sup;
    const auto& c = sup.spawn(child(dir, "long", "service"));
    const auto t0 = std::chrono::steady_clock::now();
    while (!sup.all_ready() && std::chrono::steady_clock::now() - t0 < 10s) sup.poll(50ms);
    ASSERT_TRUE(sup.all_ready());
    EXPECT_EQ(::sched_getscheduler(c.pid), SCHED_OTHER) << "a service starts normal and takes its own priority";
    sup.terminate_all(1000ms);
  }
  EXPECT_EQ(::sched_getscheduler(0), SCHED_OTHER);
  EXPECT_EQ(::sched_getscheduler(earlier_tid), SCHED_OTHER);
  stop = true;
  earlier.join();
}

TEST(SupervisorPriority, ZeroLeavesTheSchedulingAlone) {
  ScopedRealtimePriority none(0);
  EXPECT_FALSE(none.problem());
  EXPECT_EQ(none.priority(), 0);
  EXPECT_EQ(::sched_getscheduler(0), SCHED_OTHER);
}
