// Supervisor: protocol lines, exit reporting, and that nothing is left running.
#include "process/supervisor.hpp"

#include <signal.h>

#include <chrono>

#include "test_util.hpp"

using namespace teleop::launcher;
using namespace teleop::process;
using namespace teleop::launcher::test;
using namespace std::chrono_literals;

namespace {

ProcessSpec child(const TempDir& dir, const std::string& mode, const std::string& name, double seconds = -1) {
  ProcessSpec p;
  p.name = name;
  p.executable = TEST_CHILD;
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

TEST(Supervisor, TailLines) {
  TempDir dir;
  std::ofstream(dir.path() / "f.log") << "1\n2\n3\n4\n";
  EXPECT_EQ(tail_lines(dir.path() / "f.log", 2), (std::vector<std::string>{"3", "4"}));
  EXPECT_TRUE(tail_lines(dir.path() / "none.log", 2).empty());
}
