#include "launcher.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "analysis/run_analysis.hpp"
#include "supervisor.hpp"

#ifndef TELEOP_SOURCE_DIR
#define TELEOP_SOURCE_DIR "."
#endif

namespace teleop::launcher {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::atomic<bool> g_interrupted{false};

extern "C" void on_interrupt_signal(int) { g_interrupted.store(true); }

std::int64_t realtime_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// The steady-clock instant corresponding to a CLOCK_REALTIME time stamp (close enough for timeouts).
Clock::time_point steady_at(std::int64_t realtime_ns) {
  return Clock::now() + std::chrono::nanoseconds(realtime_ns - realtime_now_ns());
}

milliseconds ms(double seconds) { return milliseconds(static_cast<long long>(seconds * 1000.0)); }

double seconds_since(Clock::time_point t0, Clock::time_point t) {
  return std::chrono::duration<double>(t - t0).count();
}

void print_log_tail(std::ostream& err, const ChildInfo& c, std::size_t n = 12) {
  const auto lines = tail_lines(c.log_file, n);
  if (lines.empty()) {
    err << "    (log " << c.log_file.string() << " is empty)\n";
    return;
  }
  err << "    last lines of " << c.log_file.string() << ":\n";
  for (const auto& l : lines) err << "    | " << l << "\n";
}

/// One line per second, or a \r-updated line on a terminal.
class Progress {
 public:
  Progress(std::ostream& out, bool enabled, bool tty) : out_(out), enabled_(enabled), tty_(tty) {}
  void update(double elapsed_s, double duration_s, std::size_t alive, std::size_t total) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (tty_ ? now - last_ < milliseconds(200) : now - last_ < milliseconds(1000)) return;
    last_ = now;
    std::ostringstream line;
    line << std::fixed << std::setprecision(1) << "  [" << std::setw(6) << std::max(0.0, elapsed_s) << " / "
         << duration_s << " s]  services alive " << alive << "/" << total;
    if (tty_) {
      out_ << "\r" << line.str() << "   " << std::flush;
      open_ = true;
    } else {
      out_ << line.str() << "\n" << std::flush;
    }
  }
  void finish() {
    if (open_) out_ << "\n" << std::flush;
    open_ = false;
  }

 private:
  std::ostream& out_;
  bool enabled_, tty_;
  bool open_ = false;
  Clock::time_point last_{};
};

/// First child that failed: any exit before READY/START (`before_start`), else a non-zero exit or
/// signal, or an exit 0 without DONE before the run's end.
const ChildInfo* find_failure(const Supervisor& sup, bool before_start, bool before_end) {
  for (const auto& c : sup.children()) {
    if (!c.exit) continue;
    if (before_start || !c.exit->success() || (!c.done && before_end)) return &c;
  }
  return nullptr;
}

std::string sanitise(const std::string& s) {
  std::string out;
  for (char ch : s) {
    const bool ok = std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.';
    out.push_back(ok ? ch : '_');
  }
  return out.empty() ? "run" : out;
}

}  // namespace

std::string make_run_id(const std::string& scenario_name, int pid) {
  std::string name = sanitise(scenario_name);
  if (name.size() > 39) name.resize(39);  // run ids must fit RunControl.run_id (63 characters)
  const std::time_t t = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&t, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%S", &utc);
  return name + "-" + stamp + "-" + std::to_string(pid);
}

int default_domain(int pid) { return 1 + pid % 200; }

std::filesystem::path cyclonedds_config_path() {
  if (const char* env = std::getenv("TELEOP_CYCLONEDDS_CONFIG"); env && *env) return env;
  return std::filesystem::path(TELEOP_SOURCE_DIR) / "deploy" / "cyclonedds" / "loopback.xml";
}

std::string export_cyclonedds_uri() {
  if (const char* env = std::getenv("CYCLONEDDS_URI"); env && *env) return env;
  const std::string uri = "file://" + std::filesystem::absolute(cyclonedds_config_path()).string();
  ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  return uri;
}

std::filesystem::path own_bin_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::current_path() : exe.parent_path();
}

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a signal wakes poll() at once
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::signal(SIGPIPE, SIG_IGN);
}

void request_interrupt() { g_interrupted.store(true); }
void clear_interrupt() { g_interrupted.store(false); }

int launch(const LaunchOptions& options, const PublisherFactory& make_publisher, std::ostream& out,
           std::ostream& err) {
  config::Scenario scenario;
  try {
    scenario = config::load_scenario(options.scenario_file);
  } catch (const config::ScenarioError& e) {
    err << "teleop_launch: invalid scenario: " << e.what() << "\n";
    return kExitConfigError;
  } catch (const std::exception& e) {
    err << "teleop_launch: invalid scenario: " << options.scenario_file.string() << ": " << e.what() << "\n";
    return kExitConfigError;
  }
  if (options.check_only) {
    out << "scenario OK: " << scenario.file.string() << " (" << scenario.name << ", " << scenario.services.size()
        << " services, " << scenario.robots.size() << " robots, " << scenario.duration_s << " s)\n";
    return kExitOk;
  }
  return run_scenario(scenario, options, make_publisher, out, err);
}

int run_scenario(const config::Scenario& scenario, const LaunchOptions& options,
                 const PublisherFactory& make_publisher, std::ostream& out, std::ostream& err) {
  namespace fs = std::filesystem;
  const int pid = static_cast<int>(::getpid());
  RunSetup setup;
  setup.run_id = make_run_id(scenario.name, pid);
  setup.partition = setup.run_id;
  setup.domain = options.domain ? *options.domain : scenario.domain_id ? *scenario.domain_id : default_domain(pid);
  if (setup.domain < 0 || setup.domain > 232) {
    err << "teleop_launch: --domain: must be an integer in [0, 232] (got '" << setup.domain << "')\n";
    return kExitConfigError;
  }
  setup.run_dir = fs::absolute(options.run_dir ? *options.run_dir : options.runs_root / setup.run_id);

  // Everything that can be checked is checked before the first process starts.
  const fs::path bin = options.bin_dir.empty() ? own_bin_dir() : options.bin_dir;
  std::vector<ProcessSpec> specs;
  for (const auto& svc : scenario.services) {
    ProcessSpec p;
    p.name = svc.name;
    p.executable = bin / (std::string("teleop_") + config::to_string(svc.kind));
    if (::access(p.executable.c_str(), X_OK) != 0) {
      err << "teleop_launch: service '" << svc.name << "': cannot execute " << p.executable.string() << ": "
          << std::strerror(errno) << " (is it built?)\n";
      return kExitFailure;
    }
    p.log_file = setup.run_dir / (svc.name + ".log");
    p.args = {"--scenario", scenario.file.string(), "--name", svc.name, "--domain", std::to_string(setup.domain),
              "--partition", setup.partition, "--run-id", setup.run_id, "--log-dir", setup.run_dir.string()};
    specs.push_back(std::move(p));
  }
  try {
    fs::create_directories(setup.run_dir);
    fs::copy_file(scenario.file, setup.run_dir / "scenario.yaml", fs::copy_options::overwrite_existing);
  } catch (const fs::filesystem_error& e) {
    err << "teleop_launch: cannot prepare run folder: " << e.what() << "\n";
    return kExitFailure;
  }
  const std::string uri = export_cyclonedds_uri();
  out << "run " << setup.run_id << "\n  domain " << setup.domain << ", partition " << setup.partition
      << "\n  CYCLONEDDS_URI " << uri << "\n  folder " << setup.run_dir.string() << "\n"
      << std::flush;

  std::unique_ptr<RunControlPublisher> publisher;
  try {
    publisher = make_publisher(setup);
  } catch (const std::exception& e) {
    err << "teleop_launch: cannot create the RunControl writer: " << e.what() << "\n";
    return kExitFailure;
  }

  Supervisor sup;
  const auto t_spawn = Clock::now();
  for (const auto& spec : specs) {
    try {
      const auto& c = sup.spawn(spec);
      out << "  started " << spec.name << " (pid " << c.pid << ")\n";
    } catch (const SupervisorError& e) {
      err << "teleop_launch: " << e.what() << "\n";
      sup.terminate_all(ms(options.kill_grace_s));
      return kExitFailure;
    }
  }

  auto report_failure = [&](const ChildInfo& c, const char* when) {
    err << "teleop_launch: service '" << c.name << "' " << when << ": " << c.exit->describe();
    if (!c.exit->signaled && c.exit->code == 2) err << " (configuration error)";
    if (!c.exit->signaled && c.exit->code == 1) err << " (runtime failure)";
    err << "\n";
    print_log_tail(err, c);
  };
  // Stops every child still running: RUN_STOP (if the run started), a moment to write logs, then
  // SIGTERM and SIGKILL. `forward` sends SIGTERM at once (the launcher itself was interrupted).
  bool started = false;
  auto stop_all = [&](bool forward) {
    if (started && sup.alive_count() > 0) {
      try {
        publisher->stop(setup.run_id);
      } catch (const std::exception& e) {
        err << "teleop_launch: RUN_STOP failed: " << e.what() << "\n";
      }
    }
    if (!forward && started) sup.wait_all_exited(ms(options.stop_wait_s));
    sup.terminate_all(ms(options.kill_grace_s));
  };

  // 1. Wait until every service says READY.
  const auto ready_deadline = t_spawn + ms(options.ready_timeout_s);
  std::vector<bool> announced;
  while (!sup.all_ready()) {
    if (g_interrupted.load()) {
      err << "teleop_launch: interrupted while waiting for the services; stopping them\n";
      stop_all(true);
      return kExitInterrupted;
    }
    if (const ChildInfo* f = find_failure(sup, true, true)) {
      report_failure(*f, "exited before it was ready");
      stop_all(false);
      return kExitFailure;
    }
    if (Clock::now() >= ready_deadline) {
      const auto missing = sup.not_ready();
      err << "teleop_launch: timeout: not ready after " << options.ready_timeout_s << " s:";
      for (const auto& n : missing) err << " " << n;
      err << "\n";
      for (const auto& c : sup.children())
        if (!c.ready()) print_log_tail(err, c);
      stop_all(false);
      return kExitFailure;
    }
    sup.poll(milliseconds(100));
    announced.resize(sup.children().size(), false);
    for (std::size_t i = 0; i < sup.children().size(); ++i) {
      const auto& c = sup.children()[i];
      if (!c.ready() || announced[i]) continue;
      announced[i] = true;
      std::ostringstream line;
      line << "  ready " << c.name << " after " << std::fixed << std::setprecision(2)
           << seconds_since(t_spawn, *c.ready_at) << " s\n";
      out << line.str() << std::flush;
    }
  }

  // 2. Start the run.
  const std::int64_t start_ns = realtime_now_ns() + static_cast<std::int64_t>(options.start_delay_s * 1e9);
  try {
    publisher->start(setup.run_id, start_ns, scenario.duration_s);
  } catch (const std::exception& e) {
    err << "teleop_launch: RUN_START failed: " << e.what() << "\n";
    stop_all(false);
    return kExitFailure;
  }
  started = true;
  out << "  RUN_START: " << scenario.duration_s << " s from start_time_ns " << start_ns << "\n" << std::flush;

  // 3. Supervise until every service is done, one fails, we are interrupted, or time is up.
  const auto t_start = steady_at(start_ns);
  const auto t_end = t_start + ms(scenario.duration_s);
  const auto t_deadline = t_end + ms(options.stop_grace_s);
  Progress progress(out, options.progress, &out == &std::cout && ::isatty(STDOUT_FILENO));
  std::string status = "completed";
  int code = kExitOk;
  while (!sup.all_exited()) {
    if (g_interrupted.load()) {
      progress.finish();
      err << "teleop_launch: interrupted; stopping the services\n";
      stop_all(true);
      status = "interrupted";
      code = kExitInterrupted;
      break;
    }
    if (const ChildInfo* f = find_failure(sup, false, Clock::now() < t_end)) {
      progress.finish();
      report_failure(*f, f->exit->success() ? "exited before the end of the run without DONE" : "failed");
      err << "  stopping the other services\n";
      stop_all(false);
      status = "failed: " + f->name + " " + f->exit->describe();
      code = kExitFailure;
      break;
    }
    if (Clock::now() >= t_deadline) {
      progress.finish();
      err << "teleop_launch: still running " << options.stop_grace_s << " s after the end of the run:";
      for (const auto& c : sup.children())
        if (c.alive()) err << " " << c.name;
      err << "; sending RUN_STOP\n";
      stop_all(false);
      for (const auto& c : sup.children())
        if (!c.exit->success()) {
          report_failure(c, "did not stop in time");
          status = "failed: " + c.name + " did not stop in time";
          code = kExitFailure;
        }
      break;
    }
    sup.poll(milliseconds(100));
    progress.update(seconds_since(t_start, Clock::now()), scenario.duration_s, sup.alive_count(),
                    sup.children().size());
  }
  progress.finish();
  sup.terminate_all(ms(options.kill_grace_s));  // no-op unless something slipped through

  // 4. Analyse and write summary.json.
  analysis::Summary summary;
  try {
    summary = analysis::analyse_run(scenario, setup.run_dir, start_ns);
  } catch (const std::exception& e) {
    err << "teleop_launch: analysis failed: " << e.what() << "\n";
    summary.errors.push_back(e.what());
  }
  summary.run.run_id = setup.run_id;
  summary.run.domain = setup.domain;
  summary.run.partition = setup.partition;
  summary.run.start_time_ns = start_ns;
  summary.run.duration_s = scenario.duration_s;
  summary.run.extra["status"] = status;
  summary.run.extra["run_dir"] = setup.run_dir.string();
  for (const auto& c : sup.children()) {
    summary.run.extra["services"][c.name] = {
        {"pid", c.pid},
        {"ready_after_s", c.ready_at ? seconds_since(t_spawn, *c.ready_at) : -1.0},
        {"done", c.done},
        {"exit", c.exit ? c.exit->describe() : "running"},
        {"terminated_by_launcher", c.signalled_by_us}};
  }
  const auto summary_path = setup.run_dir / "summary.json";
  {
    std::ofstream f(summary_path);
    f << analysis::to_json(summary).dump(2) << "\n";
    if (!f) {
      err << "teleop_launch: cannot write " << summary_path.string() << "\n";
      code = code == kExitOk ? kExitFailure : code;
    }
  }
  out << "\n" << analysis::format_summary(summary);
  out << "status: " << status << "\nrun folder: " << setup.run_dir.string() << "\nsummary: "
      << summary_path.string() << "\n"
      << std::flush;
  return code;
}

}  // namespace teleop::launcher
