#include "run_session.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <algorithm>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analysis/foreign_writers.hpp"
#include "analysis/non_finite.hpp"
#include "analysis/run_analysis.hpp"
#include "config/cyclone_config.hpp"
#include "credentials.hpp"
#include "core/printable.hpp"
#include "core/run_clock.hpp"
#include "runfolder/atomic_file.hpp"
#include "runfolder/disk_budget.hpp"
#include "dds/env.hpp"
#include "fetch_run.hpp"
#include "process/own_bin_dir.hpp"
#include "runtime/signals.hpp"

namespace teleop::launcher {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

/// The run clock (core/run_clock.hpp): the clock of the run's start time.
std::int64_t realtime_now_ns() { return run_clock_now_ns(); }

/// The steady-clock instant corresponding to a CLOCK_REALTIME time stamp (close enough for timeouts).
Clock::time_point steady_at(std::int64_t realtime_ns) {
  return Clock::now() + std::chrono::nanoseconds(realtime_ns - realtime_now_ns());
}

double seconds_since(Clock::time_point t0, Clock::time_point t) {
  return std::chrono::duration<double>(t - t0).count();
}

void print_log_tail(std::ostream& err, const ChildInfo& c, std::size_t n = 12) {
  if (!c.host.empty()) {
    // A remote service: the tail its agent sent with its exit.
    if (c.log_tail.empty()) {
      err << "    (no log lines from host '" << c.host << "')\n";
      return;
    }
    err << "    last lines of its log on host '" << c.host << "':\n";
    for (const auto& l : c.log_tail) err << "    | " << l << "\n";
    return;
  }
  const auto lines = process::tail_lines(c.log_file, n);
  if (lines.empty()) {
    err << "    (log " << c.log_file.string() << " is empty)\n";
    return;
  }
  err << "    last lines of " << c.log_file.string() << ":\n";
  for (const auto& l : lines) err << "    | " << l << "\n";
}

/// Per service: start to READY, CPU time and share, peak resident memory ("n/a" when unknown).
void print_service_usage(std::ostream& out, const std::vector<ChildInfo>& children) {
  out << "services (start to READY, CPU, peak resident memory):\n" << std::fixed;
  for (const auto& c : children) {
    if (c.replaced) continue;
    out << "  " << std::left << std::setw(16) << c.name << std::right << std::setprecision(2) << " ready ";
    if (c.ready_at)
      out << seconds_since(c.started, *c.ready_at) << " s";
    else
      out << "n/a";
    if (c.usage)
      out << "  cpu " << c.usage->cpu_s << " s (" << std::setprecision(1) << 100.0 * c.usage->cpu_share()
          << " % of a core)  peak RSS " << static_cast<double>(c.usage->max_rss_kib) / 1024.0 << " MiB\n";
    else
      out << "  cpu n/a  peak RSS n/a\n";
  }
}

/// One line per second, or a \r-updated line on a terminal. In lockstep it shows simulated time,
/// its speed against real time, and which service the others wait on (the one whose last tick is the
/// oldest, by the LockstepClock samples); in real time the wall clock against the duration.
class Progress {
 public:
  Progress(std::ostream& out, bool enabled, bool tty) : out_(out), enabled_(enabled), tty_(tty) {}
  /// `ticks`: lockstep only, each service's last tick; `start_ns`: the run clock's start [ns].
  void update(double elapsed_s, double duration_s, std::size_t alive, std::size_t total,
              const std::vector<RunControlPublisher::ServiceTick>& ticks = {}, std::int64_t start_ns = 0) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (tty_ ? now - last_ < milliseconds(200) : now - last_ < milliseconds(1000)) return;
    last_ = now;
    std::ostringstream line;
    line << std::fixed << std::setprecision(1);
    if (ticks.empty()) {
      line << "  [" << std::setw(6) << std::max(0.0, elapsed_s) << " / " << duration_s << " s]";
    } else {
      const auto slowest = std::min_element(ticks.begin(), ticks.end(), [](const auto& a, const auto& b) {
        return a.tick_time_ns < b.tick_time_ns;
      });
      const double sim_s = std::max(0.0, static_cast<double>(slowest->tick_time_ns - start_ns) * 1e-9);
      line << "  [simulated " << std::setw(6) << sim_s << " / " << duration_s << " s, "
           << std::setprecision(2) << (elapsed_s > 0 ? sim_s / elapsed_s : 0.0) << "x real time, waiting on "
           << slowest->service << "]" << std::setprecision(1);
    }
    line << "  services alive " << alive << "/" << total;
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
const ChildInfo* find_failure(const Fleet& sup, bool before_start, bool before_end) {
  for (const auto& c : sup.children()) {
    if (!c.exit || c.replaced) continue;
    if (before_start || !c.exit->success() || (!c.done && before_end)) return &c;
  }
  return nullptr;
}

}  // namespace

std::string StepFailure::describe() const {
  std::string s = std::string(to_name(step)) + ": ";
  if (!service.empty()) s += "service '" + service + "' ";
  return s + what;
}

RunSession::RunSession(const config::Scenario& scenario, const LaunchOptions& options, PublisherFactory make_publisher,
                       std::ostream& out, std::ostream& err, AgentTransportFactory make_transport)
    : scenario_(scenario),
      options_(options),
      make_publisher_(std::move(make_publisher)),
      make_transport_(std::move(make_transport)),
      out_(out),
      err_(err) {}

RunSession::~RunSession() {
  sup_.terminate_all(ms(options_.kill_grace_s));
  if (remote_) remote_->end();
}

StepFailure RunSession::fail(Step step, const std::string& service, const std::string& what, int code) const {
  StepFailure f{step, service, what, code};
  // A failure may quote the scenario's own text (a file name, a path): never as control codes.
  err_ << "teleop_launch: " << printable(f.describe(), 2000) << "\n";
  return f;
}

StepFailure RunSession::service_failure(Step step, const ChildInfo& c, const char* when) const {
  std::string what = (c.host.empty() ? std::string() : "on host '" + c.host + "' ") + when + ": " + c.exit->describe();
  if (!c.exit->signaled && c.exit->code == 2) what += " (configuration error)";
  if (!c.exit->signaled && c.exit->code == 1) what += " (runtime failure)";
  auto f = fail(step, c.name, what);
  print_log_tail(err_, c);
  return f;
}

std::optional<StepFailure> RunSession::prepare() {
  namespace fs = std::filesystem;
  t_launch_ = Clock::now();
  const int pid = static_cast<int>(::getpid());
  setup_.run_id = make_run_id(scenario_.name, pid);
  setup_.partition = setup_.run_id;
  // The agents wait on a domain known in advance: a run over several hosts does not pick one.
  const int fallback_domain = scenario_.hosts.empty() ? default_domain(pid) : 0;
  setup_.domain = options_.domain ? *options_.domain : scenario_.domain_id ? *scenario_.domain_id : fallback_domain;
  if (setup_.domain < 0 || setup_.domain > 232)
    return fail(Step::prepare, "",
                "--domain: must be an integer in [0, 232] (got '" + std::to_string(setup_.domain) + "')",
                kExitConfigError);
  setup_.run_dir = fs::absolute(options_.run_dir ? *options_.run_dir : options_.runs_root / setup_.run_id);

  // Everything that can be checked is checked before the first process starts.
  const fs::path bin = options_.bin_dir.empty() ? process::own_bin_dir() : options_.bin_dir;
  if (!scenario_.hosts.empty()) {
    try {
      host_ = launcher_host(scenario_, options_.host);
    } catch (const config::ScenarioError& e) {
      return fail(Step::prepare, "", e.what(), kExitConfigError);
    }
    // This host's run clock is the run's reference; its artificial error (tests) applies here too.
    set_run_clock_shift_ns(std::llround(scenario_.host(host_).clock_offset_s * 1e9));
    for (const auto& h : scenario_.hosts) {
      if (h.name == host_) continue;
      RemotePlacement r{h.name, {}};
      for (const auto* svc : scenario_.services_on(h.name))
        r.services.push_back({svc->name, config::to_string(svc->kind())});
      if (!r.services.empty()) remote_placement_.push_back(std::move(r));
    }
  }
  for (const auto& svc : scenario_.services) {
    if (!svc.host.empty() && svc.host != host_) continue;  // its host's agent starts it
    ProcessSpec p;
    p.name = svc.name;
    p.executable = bin / (std::string("teleop_") + config::to_string(svc.kind()));
    if (::access(p.executable.c_str(), X_OK) != 0)
      return fail(Step::prepare, svc.name,
                  "cannot execute " + p.executable.string() + ": " + std::strerror(errno) + " (is it built?)");
    p.log_file = setup_.run_dir / (svc.name + ".log");
    p.log_reserve_bytes = runfolder::kLogAllowanceBytes;  // its last words reach it on a full disk
    p.args = {"--scenario", scenario_.file.string(), "--name", svc.name, "--domain", std::to_string(setup_.domain),
              "--partition", setup_.partition, "--run-id", setup_.run_id, "--log-dir", setup_.run_dir.string(),
              "--time", std::string(to_name(scenario_.time.mode))};
    if (!host_.empty()) p.args.insert(p.args.end(), {"--host", host_, "--clock-correction", "0"});
    specs_.push_back(std::move(p));
  }
  // The folder receives every service's files, the other hosts' fetched at the end.
  std::vector<const config::ServiceConfig*> all;
  for (const auto& svc : scenario_.services) all.push_back(&svc);
  if (options_.disk_check)
    if (auto problem = runfolder::check_disk_space(runfolder::estimate_run_bytes(scenario_, all, true), setup_.run_dir))
      return fail(Step::prepare, "", *problem + " (--no-disk-check starts it anyway)", kExitConfigError);
  try {
    fs::create_directories(setup_.run_dir);
    fs::copy_file(scenario_.file, setup_.run_dir / "scenario.yaml", fs::copy_options::overwrite_existing);
    // Where a tool beside the live run finds it (`teleop topic ... --run <id>`): its domain and partition.
    nlohmann::json where = {{"run_id", setup_.run_id},
                            {"domain", setup_.domain},
                            {"partition", setup_.partition},
                            {"launcher_pid", static_cast<int64_t>(::getpid())},
                            {"scenario", scenario_.name},
                            {"time_mode", scenario_.time.mode == config::TimeMode::lockstep ? "lockstep" : "realtime"}};
    std::ofstream(setup_.run_dir / "run.json") << where.dump(2) << "\n";
  } catch (const fs::filesystem_error& e) {
    return fail(Step::prepare, "", std::string("cannot prepare run folder: ") + e.what());
  }
  // The services inherit CYCLONEDDS_URI: the same default as a service started by hand; over several
  // hosts, this host's configuration generated from the scenario (docs/hosts.md#network).
  if (!host_.empty() && dds::config_uri().empty()) {
    const auto xml = setup_.run_dir / ("cyclonedds." + host_ + ".xml");
    std::ofstream(xml) << config::cyclone_config_xml(scenario_.hosts, host_, scenario_.file.string());
    dds::use_default_config_if_unset(xml.string());
  }
  dds::use_default_config_if_unset();
  if (options_.security_dir) {
    // Each process its own identity: the base configuration plus its credentials (docs/security.md).
    std::vector<std::string> identities{agent::kLauncherIdentity};
    for (const auto& spec : specs_) identities.push_back(spec.name);
    if (auto missing = agent::missing_credentials(*options_.security_dir, identities))
      return fail(Step::prepare, "", *missing, kExitConfigError);
    const std::string base = dds::config_uri();
    for (auto& spec : specs_) spec.env.push_back("CYCLONEDDS_URI=" + agent::secured_uri(base, *options_.security_dir, spec.name));
    ::setenv("CYCLONEDDS_URI", agent::secured_uri(base, *options_.security_dir, agent::kLauncherIdentity).c_str(), 1);
    out_ << "  DDS Security: credentials from " << options_.security_dir->string() << "\n";
  }
  if (!remote_placement_.empty() && !options_.security_dir)
    out_ << "  warning: a run over several hosts without --security: any process on the network can join domain "
         << setup_.domain << "; the services reject writers that do not announce this run, but only DDS Security "
         << "stops one that lies (docs/security.md)\n";
  out_ << "run " << setup_.run_id << "\n  domain " << setup_.domain << ", partition " << setup_.partition
       << "\n  CYCLONEDDS_URI " << dds::config_uri() << "\n  folder " << setup_.run_dir.string() << "\n"
       << std::flush;
  if (!host_.empty()) {
    for (const auto& h : scenario_.hosts) {
      std::string names;
      for (const auto* svc : scenario_.services_on(h.name)) names += " " + svc->name;
      if (h.name == host_)
        for (const auto& svc : scenario_.services)
          if (svc.host.empty()) names += " " + svc.name;
      out_ << "  host " << h.name << " (" << h.address << (h.name == host_ ? ", this host" : "") << "):"
           << (names.empty() ? " nothing" : names) << "\n";
    }
  }
  try {
    publisher_ = make_publisher_(setup_);
  } catch (const std::exception& e) {
    return fail(Step::prepare, "", std::string("cannot create the RunControl writer: ") + e.what());
  }
  return std::nullopt;
}

std::optional<StepFailure> RunSession::spawn() {
  t_spawn_ = Clock::now();
  const int priority = process::supervisor_priority(scenario_.highest_realtime_priority());
  priority_ = std::make_unique<process::ScopedRealtimePriority>(priority);
  if (priority_->problem())
    err_ << "teleop_launch: warning: cannot supervise above the services' SCHED_FIFO priority: " << *priority_->problem()
         << "; on a host their loops fill, this launcher may miss its agents' heartbeats\n";
  else if (priority > 0)
    out_ << "  supervising at SCHED_FIFO " << priority << ", above the services' " << scenario_.highest_realtime_priority()
         << "\n";
  if (scenario_.record) {
    // Before the services: the recorder's readers match their writers before RUN_START.
    try {
      recording_ = std::make_unique<TrafficRecording>(options_.bin_dir.empty() ? process::own_bin_dir() : options_.bin_dir,
                                                      setup_.run_dir, setup_.domain, setup_.partition);
      out_ << "  recording the run's traffic into " << (setup_.run_dir / "traffic.mcap").string() << "\n";
    } catch (const std::exception& e) {
      return fail(Step::spawn, "recorder", e.what());
    }
  }
  // The remote hosts' clocks first: every service, here and there, starts knowing how far they agree.
  if (!remote_placement_.empty())
    if (auto failure = sync_remote()) return failure;
  for (auto& spec : specs_) {
    if (!host_.empty()) spec.args.insert(spec.args.end(), {"--clock-uncertainty", std::to_string(clock_uncertainty_ns_)});
    try {
      const auto& c = sup_.spawn(spec);
      out_ << "  started " << spec.name << " (pid " << c.pid << ")\n";
    } catch (const SupervisorError& e) {
      return fail(Step::spawn, spec.name, e.what());
    }
  }
  if (!remote_placement_.empty()) spawn_remote();
  return std::nullopt;
}

void RunSession::announce_ready(std::vector<bool>& announced) const {
  announced.resize(sup_.children().size(), false);
  for (std::size_t i = 0; i < sup_.children().size(); ++i) {
    const auto& c = sup_.children()[i];
    if (!c.ready() || announced[i]) continue;
    announced[i] = true;
    std::ostringstream line;
    line << "  ready " << c.name << " after " << std::fixed << std::setprecision(2)
         << seconds_since(c.started, *c.ready_at) << " s\n";
    out_ << line.str() << std::flush;
  }
}

std::optional<StepFailure> RunSession::await_ready() {
  const auto deadline = t_spawn_ + ms(options_.ready_timeout_s);
  std::vector<bool> announced;
  while (!sup_.all_ready()) {
    if (runtime::stop_requested())
      return fail(Step::await_ready, "", "interrupted while waiting for the services; stopping them", kExitInterrupted);
    if (const ChildInfo* f = find_failure(sup_, true, true))
      return service_failure(Step::await_ready, *f, "exited before it was ready");
    if (Clock::now() >= deadline) {
      std::ostringstream what;
      what << "timeout: not ready after " << options_.ready_timeout_s << " s:";
      const auto missing = sup_.not_ready();
      for (const auto& n : missing) what << " " << n;
      auto f = fail(Step::await_ready, missing.size() == 1 ? missing.front() : "", what.str());
      for (const auto& c : sup_.children())
        if (!c.ready()) print_log_tail(err_, c);
      return f;
    }
    sup_.poll(milliseconds(100));
    announce_ready(announced);
  }
  return std::nullopt;
}

std::optional<StepFailure> RunSession::start() {
  start_ns_ = realtime_now_ns() + static_cast<std::int64_t>(options_.start_delay_s * 1e9);
  try {
    publisher_->start(setup_.run_id, start_ns_, scenario_.duration_s);
  } catch (const std::exception& e) {
    return fail(Step::start, "", std::string("RUN_START failed: ") + e.what());
  }
  started_ = true;
  std::ostringstream line;
  line << std::fixed << std::setprecision(2) << "  RUN_START " << seconds_since(t_launch_, Clock::now())
       << " s after launch: " << scenario_.duration_s << " s from start_time_ns " << start_ns_ << "\n";
  out_ << line.str() << std::flush;
  return std::nullopt;
}

std::vector<RunControlPublisher::ServiceTick> RunSession::lockstep_ticks(bool lockstep) const {
  if (!lockstep || !options_.progress || !publisher_) return {};  // only the progress line reads them
  return publisher_->lockstep_ticks();
}

std::optional<StepFailure> RunSession::supervise() {
  const auto t_start = steady_at(start_ns_);
  const auto t_end = t_start + ms(scenario_.duration_s);
  // Lockstep runs at the pace the host allows, faster or slower than real time; a service that waits
  // too long for its peers fails by itself (time.stall_timeout_s), so the launcher's own limit is wide.
  const bool lockstep = scenario_.time.mode == config::TimeMode::lockstep;
  const auto t_deadline = t_end + ms(options_.stop_grace_s) +
                          (lockstep ? ms(20 * scenario_.duration_s + 2 * scenario_.time.stall_timeout_s) : ms(0));
  Progress progress(out_, options_.progress, &out_ == &std::cout && ::isatty(STDOUT_FILENO));
  auto service_failed = [&]() -> std::optional<StepFailure> {
    const ChildInfo* f = find_failure(sup_, false, Clock::now() < t_end);
    if (f == nullptr) return std::nullopt;
    if (restart(*f, t_start, t_end)) return std::nullopt;
    progress.finish();
    return service_failure(Step::supervise, *f,
                           f->exit->success() ? "exited before the end of the run without DONE" : "failed");
  };
  while (!sup_.all_exited()) {
    if (runtime::stop_requested()) {
      progress.finish();
      return fail(Step::supervise, "", "interrupted; stopping the services", kExitInterrupted);
    }
    if (auto failure = service_failed()) {
      err_ << "  stopping the other services\n";
      return failure;
    }
    if (Clock::now() >= t_deadline) {
      progress.finish();
      std::string late;
      for (const auto& c : sup_.children())
        if (c.alive()) late += (late.empty() ? "" : " ") + c.name;
      auto failure = fail(Step::supervise, late,
                          "still running " + std::to_string(options_.stop_grace_s) +
                              " s after the end of the run; sending RUN_STOP");
      stop(false);
      for (const auto& c : sup_.children()) {
        if (c.replaced) continue;
        if (!c.exit)  // a remote one whose agent answered neither with an exit nor went silent
          failure = fail(Step::stop, c.name, "on host '" + c.host + "' did not stop in time and its agent reported no exit");
        else if (!c.exit->success())
          failure = service_failure(Step::stop, c, "did not stop in time");
      }
      return failure;
    }
    sup_.poll(milliseconds(100));
    progress.update(seconds_since(t_start, Clock::now()), scenario_.duration_s, sup_.alive_count(),
                    sup_.children().size(), lockstep_ticks(lockstep), start_ns_);
  }
  // The last services may have failed in the poll that saw them exit (a crash of the only one).
  if (auto failure = service_failed()) return failure;
  progress.finish();
  return std::nullopt;
}

bool RunSession::restart(const ChildInfo& c, Clock::time_point t_start, Clock::time_point t_end) {
  const auto& policy = scenario_.service(c.name).restart;
  if (policy.when != config::RestartPolicy::When::on_failure || c.signalled_by_us) return false;
  auto& log = restarts_[c.name];
  const auto now = Clock::now();
  if (static_cast<int>(log.size()) >= policy.limit) {
    err_ << "teleop_launch: service '" << c.name << "' failed again; its " << policy.limit
         << " restart(s) (restart.limit) are used up\n";
    return false;
  }
  if (now >= t_end) return false;  // the run is over: nothing to rejoin
  const double at_s = seconds_since(t_start, now);
  std::ostringstream line;
  line << std::fixed << std::setprecision(2) << "  restarting " << c.name << (c.host.empty() ? "" : " on host " + c.host)
       << ": it failed " << at_s << " s into the run (" << c.exit->describe() << "); restart " << log.size() + 1 << " of "
       << policy.limit << "\n";
  out_ << line.str() << std::flush;
  print_log_tail(err_, c, 6);
  try {
    if (c.host.empty() || c.host == host_) {
      const auto spec = std::find_if(specs_.begin(), specs_.end(), [&](const ProcessSpec& s) { return s.name == c.name; });
      if (spec == specs_.end()) return false;
      sup_.restart_local(*spec);
    } else {
      remote_->restart(c.host, remote_spawn_json_.at(c.host),
                       {c.name, config::to_string(scenario_.service(c.name).kind())});
      sup_.poll(milliseconds(0));
    }
  } catch (const std::exception& e) {
    err_ << "teleop_launch: cannot restart service '" << c.name << "': " << e.what() << "\n";
    return false;
  }
  log.push_back({{"at_s", at_s}, {"exit", c.exit->describe()}, {"pid", c.pid}});
  return true;
}

void RunSession::stop(bool forward) {
  if (started_ && sup_.alive_count() > 0) {
    try {
      publisher_->stop(setup_.run_id);
    } catch (const std::exception& e) {
      err_ << "teleop_launch: " << to_name(Step::stop) << ": RUN_STOP failed: " << e.what() << "\n";
    }
  }
  if (!forward && started_) sup_.wait_all_exited(ms(options_.stop_wait_s));
  sup_.terminate_all(ms(options_.kill_grace_s));
}

nlohmann::json RunSession::services_report() const {
  nlohmann::json services = nlohmann::json::object();
  for (const auto& c : sup_.children()) {
    if (c.replaced) continue;  // an earlier life of a restarted service: in its restarts below
    services[c.name] = {
        {"pid", c.pid},
        {"ready_after_s", c.ready_at ? nlohmann::json(seconds_since(c.started, *c.ready_at)) : nlohmann::json()},
        {"done", c.done},
        {"exit", c.exit ? c.exit->describe() : "running"},
        {"terminated_by_launcher", c.signalled_by_us}};
    // Null (unknown) for a service on a lost host or whose agent does not report them.
    auto& figures = services[c.name];
    figures["cpu_s"] = c.usage ? nlohmann::json(c.usage->cpu_s) : nlohmann::json();
    figures["cpu_share"] = c.usage ? nlohmann::json(c.usage->cpu_share()) : nlohmann::json();
    figures["max_rss_kib"] = c.usage ? nlohmann::json(c.usage->max_rss_kib) : nlohmann::json();
    figures["wall_s"] = c.usage ? nlohmann::json(c.usage->wall_s) : nlohmann::json();
    if (!c.host.empty() || !host_.empty()) figures["host"] = c.host.empty() ? host_ : c.host;
    const auto restarts = restarts_.find(c.name);
    figures["restarts"] = restarts == restarts_.end() ? 0 : restarts->second.size();
    if (restarts != restarts_.end()) figures["restart_log"] = restarts->second;
  }
  return services;
}

int RunSession::summarise(const std::optional<StepFailure>& failure) {
  int code = failure ? failure->exit_code : kExitOk;
  std::string status = "completed";
  if (failure) {
    status = failure->exit_code == kExitInterrupted ? "interrupted" : "failed: " + failure->describe();
  }
  analysis::Summary summary;
  try {
    summary = analysis::analyse_run(scenario_, setup_.run_dir, start_ns_);
  } catch (const std::exception& e) {
    err_ << "teleop_launch: " << to_name(Step::summarise) << ": analysis failed: " << e.what() << "\n";
    summary.errors.push_back(e.what());
  }
  // A completed run whose control links met other writers says so, and exits with its own code.
  if (const auto rejected = analysis::rejected_writers_status(summary.rejected_writers); !failure && !rejected.empty()) {
    status = "completed, " + rejected;
    code = kExitForeignWriters;
  }
  summary.run.run_id = setup_.run_id;
  summary.run.domain = setup_.domain;
  summary.run.partition = setup_.partition;
  summary.run.start_time_ns = start_ns_;
  summary.run.duration_s = scenario_.duration_s;
  summary.run.extra["status"] = status;
  if (failure) {
    summary.run.extra["failed_step"] = std::string(to_name(failure->step));
    summary.run.extra["failed_service"] = failure->service;
  }
  summary.run.extra["run_dir"] = setup_.run_dir.string();
  summary.run.extra["dds_security"] = options_.security_dir ? options_.security_dir->string() : std::string();
  summary.run.extra["services"] = services_report();
  if (recording_) {
    summary.run.extra["recording"] = recording_report_;
    if (!recording_report_.value("closed", false)) {
      // A recording asked for and lost: the run did not do what it was asked.
      err_ << "teleop_launch: " << to_name(Step::summarise) << ": the recorder did not close "
           << recording_report_.value("file", std::string()) << " (" << recording_report_.value("exit", std::string())
           << "; its log: recorder.log)\n";
      if (!failure) status = "failed: the traffic recording was not closed";
      summary.run.extra["status"] = status;
      code = code == kExitOk || code == kExitForeignWriters ? kExitFailure : code;
    }
  }
  if (!clock_sync_.empty()) summary.run.extra["hosts"] = hosts_report();
  // A figure that came out NaN or infinite (a diverged slave) is named, and the run is no success.
  if (const auto bad = analysis::non_finite_figures(analysis::to_json(summary)); !bad.empty()) {
    std::string names;
    for (std::size_t i = 0; i < bad.size() && i < 3; ++i) names += (i ? ", " : "") + bad[i];
    if (bad.size() > 3) names += " and " + std::to_string(bad.size() - 3) + " more";
    status = (failure ? status + "; " : std::string()) + "non-finite figures: " + names;
    summary.run.extra["status"] = status;
    summary.run.extra["non_finite_figures"] = bad;
    err_ << "teleop_launch: " << to_name(Step::summarise) << ": " << bad.size()
         << " figure(s) of the run are not finite (the slave or a law diverged): " << names << "\n";
    code = code == kExitOk || code == kExitForeignWriters ? kExitFailure : code;  // a failure outranks a warning
  }
  const auto summary_path = setup_.run_dir / "summary.json";
  // Written whole or not at all: never an empty or half summary.json.
  const auto not_written = runfolder::write_file_atomically(
      summary_path, analysis::to_json(summary).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  if (not_written) {
    // A run whose record is lost did not complete; an earlier failure stays the status.
    const auto f = fail(Step::summarise, "", *not_written);
    if (!failure) status = "failed: " + f.describe();
    code = code == kExitOk || code == kExitForeignWriters ? kExitFailure : code;  // a failure outranks a warning
  }
  out_ << "\n" << analysis::format_summary(summary);
  print_service_usage(out_, sup_.children());
  if (recording_ && recording_report_.contains("summary"))
    out_ << "recording: " << recording_report_["summary"].value("messages", 0) << " messages in "
         << recording_report_.value("file", std::string()) << "\n";
  out_ << "status: " << printable(status, 2000) << "\nrun folder: " << setup_.run_dir.string() << "\nsummary: "
       << (not_written ? "not written" : summary_path.string()) << "\n"
       << std::flush;
  return code;
}

int RunSession::run() {
  if (auto f = prepare()) return f->exit_code;
  // A run that fails before it starts still fetches what other hosts wrote (the failed service's
  // log), so that their agents, which keep a run's folder until it is fetched, can delete it.
  auto abandon = [&](const StepFailure& f, bool forward) {
    stop(forward);
    fetch_remote();
    return f.exit_code;
  };
  if (auto f = spawn()) return abandon(*f, false);
  if (auto f = await_ready()) return abandon(*f, f->exit_code == kExitInterrupted);
  if (auto f = start()) return abandon(*f, false);
  const auto failure = supervise();
  // After supervise the services are done, or stop() ends them; an interrupt forwards SIGTERM at once.
  stop(failure && failure->exit_code == kExitInterrupted);
  if (recording_) recording_report_ = recording_->finish(ms(10.0));
  priority_.reset();  // fetching and analysis at normal priority
  fetch_remote();
  return summarise(failure);
}

}  // namespace teleop::launcher
