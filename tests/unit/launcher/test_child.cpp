// Helper child for the launcher tests. Two ways to call it:
//   launcher_test_child MODE NAME [SECONDS]         (supervisor tests)
//   teleop_<kind> --name NAME --log-dir DIR ...      (a symlink; fake service; MODE from NAME)
// Modes: "run" (default): READY, work SECONDS (0.8), write <DIR>/<NAME>.csv/.loop.json, DONE, exit 0;
// SIGTERM ends the work early (logs still written, exit 0). "long": like run with 60 s.
// "exit3": READY, after SECONDS (0.3) exit 3. "crash": READY, after SECONDS (0.3) SIGSEGV.
// "never": never READY, complains on stderr, sleeps 60 s. "stubborn": READY, ignores SIGTERM, 60 s.
// "burn": READY, touches 64 MiB, spins until it has used SECONDS (0.3) of CPU time, exit 0.
// Fake services also write <DIR>/<NAME>.pid so the tests can check the process is gone.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

namespace {
std::atomic<bool> g_term{false};
extern "C" void on_term(int) { g_term.store(true); }

bool sleep_unless_term(double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (g_term.load()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  std::string self = argv[0];
  self = self.substr(self.find_last_of('/') + 1);
  std::string mode, name, log_dir;
  double seconds = -1;
  if (self.rfind("teleop_", 0) == 0) {
    for (int i = 1; i + 1 < argc; ++i) {
      if (std::strcmp(argv[i], "--name") == 0) name = argv[i + 1];
      if (std::strcmp(argv[i], "--log-dir") == 0) log_dir = argv[i + 1];
    }
    for (const char* m : {"long", "exit3", "crash", "never", "stubborn"})
      if (name.find(m) != std::string::npos) mode = m;
    if (mode.empty()) mode = "run";
    std::ofstream(log_dir + "/" + name + ".pid") << ::getpid() << "\n";
  } else {
    if (argc < 3) return 64;
    mode = argv[1];
    name = argv[2];
    if (argc > 3) seconds = std::atof(argv[3]);
  }
  struct sigaction sa {};
  sa.sa_handler = mode == "stubborn" ? SIG_IGN : on_term;
  ::sigaction(SIGTERM, &sa, nullptr);

  std::cerr << "test child " << name << " mode " << mode << " pid " << ::getpid() << std::endl;
  if (mode == "never") {
    std::cerr << name << ": waiting for a writer that never comes" << std::endl;
    sleep_unless_term(60);
    return 1;
  }
  std::cout << "hello from " << name << "\n";
  std::cout << "READY " << name << std::endl;
  if (mode == "exit3") {
    sleep_unless_term(seconds >= 0 ? seconds : 0.3);
    std::cerr << name << ": giving up with exit code 3" << std::endl;
    return 3;
  }
  if (mode == "crash") {
    sleep_unless_term(seconds >= 0 ? seconds : 0.3);
    std::cerr << name << ": about to crash" << std::endl;
    ::signal(SIGSEGV, SIG_DFL);
    ::raise(SIGSEGV);
    return 99;
  }
  if (mode == "burn") {
    std::vector<char> memory(64u << 20);
    for (std::size_t i = 0; i < memory.size(); i += 4096) memory[i] = 1;  // resident, not just reserved
    const double cpu_s = seconds >= 0 ? seconds : 0.3;
    timespec used{};
    do {
      ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &used);
    } while (static_cast<double>(used.tv_sec) + static_cast<double>(used.tv_nsec) * 1e-9 < cpu_s);
    return memory[4096] == 1 ? 0 : 1;
  }
  if (mode == "stubborn") {
    for (int i = 0; i < 6000; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return 0;
  }
  const bool full = sleep_unless_term(seconds >= 0 ? seconds : mode == "long" ? 60.0 : 0.8);
  if (!log_dir.empty()) {
    // A station-like CSV: tip = reference + 1 mm in x.
    std::ofstream csv(log_dir + "/" + name + ".csv");
    csv << "t_ns,tick,ref_x,ref_y,ref_z,tip_x,tip_y,tip_z\n";
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    const long long t0 = std::chrono::duration_cast<std::chrono::nanoseconds>(now).count();
    for (int i = 0; i < 100; ++i) csv << t0 + i * 1000000LL << "," << i << ",0,0,0,0.001,0,0\n";
    std::ofstream(log_dir + "/" + name + ".loop.json")
        << R"({"service": ")" << name
        << R"(", "kind": "station", "robot": "r", "nominal_rate_hz": 1000, "rate_hz": 1000, "ticks": 100,)"
        << R"( "jitter_p50_us": 1, "jitter_p99_us": 5, "jitter_max_us": 9, "overruns": 0,)"
        << R"( "received": {}, "rejected": {}})";
  }
  if (full) std::cout << "DONE " << name << std::endl;
  return 0;
}
