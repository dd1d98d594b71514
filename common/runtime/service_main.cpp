#include "runtime/service_main.hpp"

#include <CLI/CLI.hpp>

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/run_clock.hpp"
#include "dds/env.hpp"
#include "dds/error.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "runfolder/atomic_file.hpp"
#include "runfolder/schema.hpp"
#include "runtime/clock.hpp"
#include "runtime/probe_responder.hpp"
#include "runtime/process_memory.hpp"
#include "runtime/signals.hpp"
#include "teleop.h"

namespace teleop::runtime {

namespace {

/// The host a service's writers name in their identity: its scenario host, else the host name.
std::string identity_host(const std::string& scenario_host) {
  if (!scenario_host.empty()) return scenario_host;
  char name[256] = {};
  return ::gethostname(name, sizeof name - 1) == 0 && name[0] != 0 ? std::string(name) : std::string("unknown");
}

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitConfigError = 2;

struct Options {
  std::string scenario;
  std::string name;
  int domain = -1;
  std::string partition;
  std::string run_id;
  std::string log_dir = ".";
  bool autostart = false;
  double duration_s = -1;
  double ready_timeout_s = 15;
  std::string time_mode;  ///< --time: overrides the scenario's time.mode
  std::string host;       ///< --host: where the launcher placed it ("" = the scenario's `host:`)
  long long clock_correction_ns = 0;  ///< --clock-correction: its host's measured offset to the launcher's
  long long clock_uncertainty_ns = 0;  ///< --clock-uncertainty: how far two hosts' run clocks may disagree
  bool rejoin = false;  ///< --rejoin: a restart during the run (the launcher's restart: policy)
};

/// Parses the command line into `opt`; returns the exit code if the process should end now
/// (--help: 0, a bad option: 2).
std::optional<int> parse_options(int argc, char** argv, const std::string& description, const std::string& exe,
                                 Options& opt) {
  CLI::App app{description, exe};
  app.add_option("--scenario", opt.scenario, "Scenario file (YAML)")->required();
  app.add_option("--name", opt.name, "This service's name in the scenario's services section")->required();
  app.add_option("--domain", opt.domain, "DDS domain id (default: the scenario's domain_id, else 0)");
  app.add_option("--partition", opt.partition, "DDS partition isolating this run (default: the run id)");
  app.add_option("--run-id", opt.run_id, "Run id to wait for in the launcher's RunControl (default: the scenario name)");
  app.add_option("--log-dir", opt.log_dir, "Folder for <name>.csv and <name>.loop.json")->capture_default_str();
  app.add_flag("--autostart", opt.autostart, "Start as soon as ready instead of waiting for the launcher");
  app.add_option("--duration", opt.duration_s, "With --autostart: run length [s] (default: the scenario's)");
  app.add_option("--ready-timeout", opt.ready_timeout_s, "Seconds to wait for every reader to match a writer")
      ->capture_default_str();
  app.add_option("--time", opt.time_mode, "Time mode, overriding the scenario's time.mode")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  app.add_option("--host", opt.host, "The scenario host this service runs on (default: its host: key)");
  app.add_option("--clock-correction", opt.clock_correction_ns,
                 "This host's clock minus the launcher host's [ns], as the launcher measured it through this host's agent (docs/hosts.md)");
  app.add_option("--clock-uncertainty", opt.clock_uncertainty_ns,
                 "How far the run clocks of any two hosts of the run may disagree [ns], from the launcher's clock "
                 "measurement: widens the age limits of received samples (docs/hosts.md#clocks)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--rejoin", opt.rejoin,
               "Started again during a running run (the launcher's restart: policy): append to the CSV log");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitConfigError;
  }
  return std::nullopt;
}

/// One service process, step by step (see service_main.hpp). A step that fails prints what failed
/// on stderr, prefixed with the service's tag, and returns the exit code.
class ServiceProcess {
 public:
  ServiceProcess(config::ServiceKind kind, Options opt)
      : kind_(kind), opt_(std::move(opt)), tag_(std::string("teleop_") + config::to_string(kind) + "[" + opt_.name + "]") {}

  std::optional<int> load();
  std::optional<int> configure(const NodeFactory& make_node);
  std::optional<int> await_ready();
  /// The run's window, or nothing if the process was stopped (or RUN_STOP came) first.
  std::optional<RunWindow> await_start();
  void run(const RunWindow& window);
  int finish(const std::optional<RunWindow>& window);

  const std::string& tag() const { return tag_; }

 private:
  void watch_run_stop(const std::atomic<bool>& loop_done);
  bool lockstep() const { return scenario_->time.mode == config::TimeMode::lockstep; }
  MemoryPlan memory_plan() const {
    return {.thread_stack_bytes = static_cast<std::size_t>(svc_->thread_stack_kib) * 1024, .lock = svc_->lock_memory};
  }
  nlohmann::json memory_report() const;
  /// --clock-uncertainty [s]; 0 in lockstep, whose stamps are simulated time on every host.
  double clock_uncertainty_s() const { return lockstep() ? 0.0 : static_cast<double>(opt_.clock_uncertainty_ns) * 1e-9; }
  nlohmann::json loop_report(const RunWindow& window) const;

  config::ServiceKind kind_;
  Options opt_;
  std::string tag_;
  std::optional<config::Scenario> scenario_;
  bool realtime_scheduling_ = false;  // SCHED_FIFO was granted
  bool memory_locked_ = false;        // mlockall succeeded
  const config::ServiceConfig* svc_ = nullptr;
  std::optional<dds::Participant> participant_;
  std::optional<ServiceContext> ctx_;
  Lifecycle lifecycle_;
  std::optional<dds::Topic<teleop_msg_RunControl>> run_topic_;
  std::optional<dds::Reader<teleop_msg_RunControl>> run_reader_;
  std::optional<dds::MatchWaiter> waiter_;
  std::unique_ptr<ProbeResponder> responder_;
  LockstepInputs lockstep_inputs_;
  std::optional<LockstepLoop> lockstep_;
  std::optional<PeriodicLoop> loop_;
  MemoryFigures memory_at_loop_start_;
  PageFaults loop_faults_;  // of the loop thread from the first tick to the last
};

std::optional<int> ServiceProcess::load() {
  try {
    std::optional<config::TimeMode> time_mode;
    if (!opt_.time_mode.empty()) time_mode = from_name<config::TimeMode>(opt_.time_mode);
    scenario_ = config::load_scenario(opt_.scenario, time_mode);
    svc_ = &scenario_->service(opt_.name);
    if (svc_->kind() != kind_)
      throw config::ScenarioError(scenario_->file.string() + ": services." + opt_.name + ".kind: this executable runs a " +
                                  config::to_string(kind_) + " (got '" + config::to_string(svc_->kind()) + "')");
  } catch (const config::ScenarioError& e) {
    std::cerr << tag_ << ": configuration error: " << e.what() << std::endl;
    return kExitConfigError;
  }
  // Which library each component came from, in the service's log (on another host: its copy).
  for (const auto& plugin : scenario_->plugins)
    std::cerr << tag_ << ": plugin '" << plugin.name << "' loaded from " << plugin.file.string() << std::endl;
  if (opt_.run_id.empty()) opt_.run_id = scenario_->name;
  if (opt_.partition.empty()) opt_.partition = opt_.run_id;
  // The run clock (core/run_clock.hpp) before any DDS entity stamps with it.
  if (opt_.host.empty()) opt_.host = svc_->host;
  if (!opt_.host.empty()) {
    const auto host = std::find_if(scenario_->hosts.begin(), scenario_->hosts.end(),
                                    [&](const config::HostConfig& h) { return h.name == opt_.host; });
    if (host == scenario_->hosts.end()) {
      std::cerr << tag_ << ": configuration error: --host: names no host of " << scenario_->file.string()
                << " (got '" << opt_.host << "')" << std::endl;
      return kExitConfigError;
    }
    set_run_clock_shift_ns(std::llround(host->clock_offset_s * 1e9) - opt_.clock_correction_ns);
  }
  return std::nullopt;
}

std::optional<int> ServiceProcess::configure(const NodeFactory& make_node) {
  // Before any thread exists: the DDS layer's threads inherit the policy, so a real-time loop never
  // waits on a DDS thread that runs at normal priority.
  if (!svc_->cpu_affinity.empty()) {
    if (auto problem = pin_to_cpus(svc_->cpu_affinity)) {
      std::cerr << tag_ << ": configuration error: services." << svc_->name << ".cpu_affinity: " << *problem << std::endl;
      return kExitConfigError;
    }
  }
  if (!svc_->log_writer_cpu_affinity.empty()) {
    if (auto problem = check_cpus_exist(svc_->log_writer_cpu_affinity)) {
      std::cerr << tag_ << ": configuration error: services." << svc_->name << ".log_writer_cpu_affinity: " << *problem
                << std::endl;
      return kExitConfigError;
    }
  }
  if (svc_->realtime_priority > 0) {
    if (auto problem = use_realtime_scheduling(svc_->realtime_priority))
      std::cerr << tag_ << ": running without real-time scheduling: " << *problem << std::endl;
    else
      realtime_scheduling_ = true;
  }
  // Before any thread exists: every thread's stack sized, one malloc arena, and with lock_memory the
  // pages the process touches locked, since a page fault on the loop path would cost more than any
  // scheduling gain (process_memory.hpp).
  const MemorySetup memory = prepare_process_memory(memory_plan());
  memory_locked_ = memory.locked;
  if (!memory.lock_problem.empty()) std::cerr << tag_ << ": running without locked memory: " << memory.lock_problem << std::endl;
  if (!memory.stack_problem.empty()) std::cerr << tag_ << ": default thread stacks: " << memory.stack_problem << std::endl;
  dds::use_default_config_if_unset();
  dds::use_service_sizing(memory_plan().thread_stack_bytes);
  const auto domain = static_cast<uint32_t>(opt_.domain >= 0 ? opt_.domain : scenario_->domain_id.value_or(0));
  participant_.emplace(domain, opt_.partition);
  // Before any writer exists: every writer announces this, every reader takes only its run's writers.
  participant_->set_writer_identity(dds::WriterIdentity{opt_.run_id, svc_->name, identity_host(opt_.host),
                                                        static_cast<int64_t>(::getpid())});
  std::filesystem::create_directories(opt_.log_dir);
  ctx_.emplace(ServiceContext{*scenario_, *svc_, *participant_, opt_.log_dir, opt_.run_id, lockstep_inputs_, opt_.rejoin,
                              clock_uncertainty_s()});
  try {
    lifecycle_.configure([&] { return make_node(*ctx_); });
  } catch (const config::ScenarioError& e) {
    std::cerr << tag_ << ": configuration error: " << e.what() << std::endl;
    return kExitConfigError;
  } catch (const std::invalid_argument& e) {
    std::cerr << tag_ << ": configuration error: " << e.what() << std::endl;
    return kExitConfigError;
  }
  run_topic_.emplace(*participant_, "run_control");
  waiter_.emplace(*participant_);
  lifecycle_.node().require_matches(*waiter_);
  // Answers delay probes: in real time on its own thread for the whole life of the service, in
  // lockstep after each tick.
  if (ProbeResponder::needed(*scenario_, *svc_)) {
    responder_ = std::make_unique<ProbeResponder>(*participant_, *scenario_, *svc_);
    responder_->require_matches(*waiter_);
    if (lockstep()) lockstep_inputs_.add(responder_->probe_reader());
    else responder_->start();
  }
  if (lockstep()) {
    lockstep_.emplace(*participant_, *scenario_, *svc_, lockstep_inputs_);
    lockstep_->require_matches(*waiter_);
    if (responder_) lockstep_->set_after_tick([this](const Tick& tick) { responder_->answer(tick.wall_time_ns); });
  }
  if (!opt_.autostart) {
    run_reader_.emplace(*participant_, *run_topic_, dds::qos_profile("run_control"));
    waiter_->add(*run_reader_);
  }
  return std::nullopt;
}

std::optional<int> ServiceProcess::await_ready() {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(opt_.ready_timeout_s));
  while (!waiter_->wait(std::chrono::milliseconds(100))) {
    if (stop_requested()) return kExitOk;
    if (std::chrono::steady_clock::now() > deadline) {
      std::cerr << tag_ << ": not ready after " << opt_.ready_timeout_s
                << " s; unmatched: " << waiter_->describe_unmatched() << std::endl;
      return kExitFailure;
    }
  }
  std::cout << "READY " << opt_.name << std::endl;
  return std::nullopt;
}

std::optional<RunWindow> ServiceProcess::await_start() {
  const double duration_s = opt_.duration_s > 0 ? opt_.duration_s : scenario_->duration_s;
  if (opt_.autostart) return RunWindow{wall_time_ns() + 100'000'000, duration_s};
  while (!stop_requested()) {
    if (!run_reader_->wait_for_data(std::chrono::milliseconds(100))) continue;
    std::optional<RunWindow> start;
    bool stop = false;
    run_reader_->take_each([&](const teleop_msg_RunControl& rc, const dds::SampleMeta&) {
      if (opt_.run_id != rc.run_id) return;
      if (rc.command == teleop_msg_RUN_START) start = RunWindow{rc.start_time_ns, rc.duration_s};
      if (rc.command == teleop_msg_RUN_STOP) stop = true;
    });
    if (stop) break;
    if (start) return start;
  }
  std::cerr << tag_ << ": stopped before the run started" << std::endl;
  return std::nullopt;
}

void ServiceProcess::watch_run_stop(const std::atomic<bool>& loop_done) {
  while (!loop_done.load() && !stop_requested()) {
    if (!run_reader_->wait_for_data(std::chrono::milliseconds(50))) continue;
    run_reader_->take_each([&](const teleop_msg_RunControl& rc, const dds::SampleMeta&) {
      if (opt_.run_id == rc.run_id && rc.command == teleop_msg_RUN_STOP) request_stop();
    });
  }
}

void ServiceProcess::run(const RunWindow& window) {
  // RUN_STOP during the run: a watcher thread turns it into the stop flag the loop polls.
  std::atomic<bool> loop_done{false};
  std::thread stop_watcher;
  if (run_reader_) stop_watcher = std::thread([&] { watch_run_stop(loop_done); });
  std::cerr << tag_ << ": running " << window.duration_s << " s at " << svc_->rate_hz << " Hz"
            << (lockstep() ? " in lockstep" : "") << std::endl;
  // What the loop's first ticks will use is resident (and locked) before they run, after start-up
  // took what it needed from the heap.
  prefault_for_loop(memory_plan());
  memory_at_loop_start_ = read_memory_figures();
  const PageFaults faults_before = thread_page_faults();
  try {
    if (lockstep()) {
      lifecycle_.run(*lockstep_, window, stop_flag());
    } else {
      loop_.emplace(svc_->rate_hz, svc_->phase_s);
      loop_->set_clock_offset_ns(static_cast<int64_t>(svc_->clock_offset_s * 1e9));
      lifecycle_.run(*loop_, window, stop_flag());
    }
  } catch (...) {
    loop_done.store(true);
    if (stop_watcher.joinable()) stop_watcher.join();
    throw;
  }
  const PageFaults faults_after = thread_page_faults();
  loop_faults_ = {faults_after.minor - faults_before.minor, faults_after.major - faults_before.major};
  loop_done.store(true);
  if (stop_watcher.joinable()) stop_watcher.join();
  if (lifecycle_.error_ticks() > 0)
    std::cerr << tag_ << ": " << lifecycle_.error_ticks() << " ticks returned ERROR (first: tick "
              << lifecycle_.first_error_tick().value_or(-1) << ")" << std::endl;
  if (lifecycle_.ended_by_node()) std::cerr << tag_ << ": the node ended the run (DEACTIVATE)" << std::endl;
}

nlohmann::json ServiceProcess::loop_report(const RunWindow& window) const {
  nlohmann::json r;
  r[runfolder::loop::service] = svc_->name;
  r[runfolder::loop::kind] = config::to_string(kind_);
  r[runfolder::loop::robot] = svc_->robot;
  r[runfolder::loop::nominal_rate_hz] = svc_->rate_hz;
  if (lockstep_) {
    // Simulated time: ticks run on their grid by construction; no wake-up figures exist.
    r.update(lockstep_->report());
    r[runfolder::loop::rate_hz] = svc_->rate_hz;
    r[runfolder::loop::ticks] = lockstep_->ticks();
  } else {
    const auto& st = loop_->stats();
    r[runfolder::loop::time_mode] = "realtime";
    r[runfolder::loop::rate_hz] = st.rate_hz();
    r[runfolder::loop::ticks] = st.ticks();
    r[runfolder::loop::jitter_p50_us] = st.jitter_percentile_us(50);
    r[runfolder::loop::jitter_p99_us] = st.jitter_percentile_us(99);
    r[runfolder::loop::jitter_max_us] = st.jitter_max_us();
    r[runfolder::loop::wake_latency_p50_us] = st.wake_latency_percentile_us(50);
    r[runfolder::loop::wake_latency_p99_us] = st.wake_latency_percentile_us(99);
    r[runfolder::loop::wake_latency_max_us] = st.wake_latency_max_us();
    r[runfolder::loop::overruns] = st.overruns();
    r[runfolder::loop::skipped_deadlines] = st.skipped_deadlines();
    // A restarted service joined the running run at this tick (0: it ran from the start).
    r["first_tick"] = loop_->first_index();
    // What the real-time options achieved (benchmarks/loop_latency compares them).
    cpu_set_t set;
    CPU_ZERO(&set);
    std::vector<int> cpus;
    if (sched_getaffinity(0, sizeof(set), &set) == 0)
      for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) cpus.push_back(c);
    r["scheduling"] = {{"policy", realtime_scheduling_ ? "fifo" : "other"},
                       {"priority", realtime_scheduling_ ? svc_->realtime_priority : 0},
                       {"memory_locked", memory_locked_},
                       {"cpus", cpus},
                       {"log_writer_cpus", svc_->log_writer_cpu_affinity}};
  }
  r[runfolder::loop::start_time_ns] = window.start_time_ns;
  r[runfolder::loop::duration_s] = window.duration_s;
  r[runfolder::loop::memory] = memory_report();
  return r;
}

nlohmann::json ServiceProcess::memory_report() const {
  const MemoryFigures now = read_memory_figures();
  return {{"locked", memory_locked_},
          {"thread_stack_kib", svc_->thread_stack_kib},
          {"resident_kib", now.resident_kib},
          {"peak_resident_kib", now.peak_resident_kib},
          {"locked_kib", now.locked_kib},
          {"heap_kib_at_loop_start", memory_at_loop_start_.heap_kib},
          {"heap_kib_at_end", now.heap_kib},
          {"loop_page_faults_minor", loop_faults_.minor},
          {"loop_page_faults_major", loop_faults_.major},
          {"csv_chunks_grown", ctx_ && ctx_->log ? ctx_->log->chunks_grown() : 0},
          {"csv_waits_for_writer", ctx_ && ctx_->log ? ctx_->log->waits_for_writer() : 0}};
}

int ServiceProcess::finish(const std::optional<RunWindow>& window) {
  nlohmann::json report = lifecycle_.finish();  // closes the CSV log: its last rows are written now
  // A run whose rows did not all reach the disk failed, whatever else went well; loop.json is
  // still tried (the failure may be the CSV's alone).
  const bool log_failed = ctx_ && ctx_->log && ctx_->log->failed();
  if (log_failed)
    std::cerr << tag_ << ": error: " << ctx_->log->failure() << "; " << ctx_->log->rows_written()
              << " rows were recorded, the run stopped after " << lifecycle_.ok_ticks() + lifecycle_.error_ticks()
              << " ticks" << std::endl;
  // Stopped before the run: the log is closed, nothing ran, so there is nothing to report.
  if (!window) return log_failed ? kExitFailure : kExitOk;
  if (responder_) {
    responder_->stop();
    report[runfolder::loop::probe_responder] = responder_->report();
  }
  if (svc_->clock_offset_s != 0) report[runfolder::loop::clock_offset_s] = svc_->clock_offset_s;
  if (participant_->refused_match_count() > 0) {
    report[runfolder::loop::refused_matches] = participant_->refused_matches();
    report[runfolder::loop::refused_match_count] = participant_->refused_match_count();
  }
  if (!opt_.host.empty()) {
    report[runfolder::loop::host] = opt_.host;
    report[runfolder::loop::run_clock_shift_ms] = static_cast<double>(run_clock_shift_ns()) * 1e-6;
    report[runfolder::loop::clock_uncertainty_ms] = clock_uncertainty_s() * 1e3;
  }
  report.update(loop_report(*window));
  // Written whole or not at all (a reader or a crash never sees half of it).
  if (auto problem = runfolder::write_file_atomically(std::filesystem::path(opt_.log_dir) / (svc_->name + ".loop.json"),
                                                      report.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n")) {
    std::cerr << tag_ << ": " << *problem << std::endl;
    return kExitFailure;
  }
  if (log_failed) return kExitFailure;
  std::cout << "DONE " << opt_.name << std::endl;
  return kExitOk;
}

}  // namespace

std::optional<std::string> use_realtime_scheduling(int priority) {
  sched_param param{};
  param.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0)
    return std::string("sched_setscheduler(SCHED_FIFO, ") + std::to_string(priority) + "): " + std::strerror(errno);
  return std::nullopt;
}

std::optional<std::string> check_cpus_exist(const std::vector<int>& cpus) {
  const long configured = sysconf(_SC_NPROCESSORS_CONF);
  for (int cpu : cpus)
    if (cpu >= configured)
      return "CPU " + std::to_string(cpu) + " does not exist on this host (CPUs 0-" + std::to_string(configured - 1) + ")";
  return std::nullopt;
}

std::optional<std::string> pin_to_cpus(const std::vector<int>& cpus) {
  if (auto problem = check_cpus_exist(cpus)) return problem;
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int cpu : cpus) CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof(set), &set) != 0) return std::string("sched_setaffinity: ") + std::strerror(errno);
  return std::nullopt;
}

int service_main(int argc, char** argv, config::ServiceKind kind, const std::string& description,
                 const NodeFactory& make_node) {
  Options opt;
  if (auto code = parse_options(argc, argv, description, std::string("teleop_") + config::to_string(kind), opt))
    return *code;
  ServiceProcess process(kind, std::move(opt));
  if (auto code = process.load()) return *code;
  install_stop_signal_handlers();
  try {
    if (auto code = process.configure(make_node)) return *code;
    if (auto code = process.await_ready()) return *code;
    const auto window = process.await_start();
    if (window) process.run(*window);
    return process.finish(window);
  } catch (const dds::DdsError& e) {
    std::cerr << process.tag() << ": DDS error: " << e.what() << std::endl;
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << process.tag() << ": error: " << e.what() << std::endl;
    return kExitFailure;
  }
}

}  // namespace teleop::runtime
