#include "runtime/service_main.hpp"

#include <nlohmann/json.hpp>

#include <CLI/CLI.hpp>

#include <sched.h>
#include <sys/mman.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <thread>

#include "dds/env.hpp"
#include "dds/error.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "runfolder/schema.hpp"
#include "runtime/clock.hpp"
#include "runtime/probe_responder.hpp"
#include "teleop.h"

namespace teleop::runtime {

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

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
};

/// Waits for the launcher's START for this run; returns its start time and duration, or nothing
/// if the process was asked to stop first.
std::optional<std::pair<int64_t, double>> wait_for_start(dds::Reader<teleop_msg_RunControl>& reader,
                                                         const std::string& run_id) {
  while (!g_stop.load()) {
    if (!reader.wait_for_data(std::chrono::milliseconds(100))) continue;
    std::optional<std::pair<int64_t, double>> start;
    bool stop = false;
    reader.take_each([&](const teleop_msg_RunControl& rc, const dds::SampleMeta&) {
      if (run_id != rc.run_id) return;
      if (rc.command == teleop_msg_RUN_START) start = std::make_pair(rc.start_time_ns, rc.duration_s);
      if (rc.command == teleop_msg_RUN_STOP) stop = true;
    });
    if (stop) return std::nullopt;
    if (start) return start;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> use_realtime_scheduling(int priority) {
  sched_param param{};
  param.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0)
    return std::string("sched_setscheduler(SCHED_FIFO, ") + std::to_string(priority) + "): " + std::strerror(errno);
  // Page faults on the loop path would cost more than any scheduling gain.
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) return std::string("mlockall: ") + std::strerror(errno);
  return std::nullopt;
}

int service_main(int argc, char** argv, config::ServiceKind kind, const std::string& description,
                 const NodeFactory& make_node) {
  const std::string exe = std::string("teleop_") + config::to_string(kind);
  Options opt;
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const std::string tag = exe + "[" + opt.name + "]";

  std::optional<config::Scenario> scenario;
  const config::ServiceConfig* svc = nullptr;
  try {
    scenario = config::load_scenario(opt.scenario);
    svc = &scenario->service(opt.name);
    if (svc->kind != kind)
      throw config::ScenarioError(scenario->file.string() + ": services." + opt.name + ".kind: this executable runs a " +
                                  config::to_string(kind) + " (got '" + config::to_string(svc->kind) + "')");
  } catch (const config::ScenarioError& e) {
    std::cerr << tag << ": configuration error: " << e.what() << std::endl;
    return 2;
  }
  if (opt.run_id.empty()) opt.run_id = scenario->name;
  if (opt.partition.empty()) opt.partition = opt.run_id;
  const uint32_t domain = static_cast<uint32_t>(opt.domain >= 0 ? opt.domain : scenario->domain_id.value_or(0));

  install_signal_handlers();
  try {
    // Before any thread exists: the DDS layer's threads inherit the policy, so a real-time loop never
    // waits on a DDS thread that runs at normal priority.
    if (svc->realtime_priority > 0) {
      if (auto problem = use_realtime_scheduling(svc->realtime_priority))
        std::cerr << tag << ": running without real-time scheduling: " << *problem << std::endl;
    }
    dds::use_default_config_if_unset();
    dds::Participant participant(domain, opt.partition);
    std::filesystem::create_directories(opt.log_dir);
    ServiceContext ctx{*scenario, *svc, participant, opt.log_dir, opt.run_id};
    std::unique_ptr<ServiceNode> node;
    try {
      node = make_node(ctx);
    } catch (const config::ScenarioError& e) {
      std::cerr << tag << ": configuration error: " << e.what() << std::endl;
      return 2;
    } catch (const std::invalid_argument& e) {
      std::cerr << tag << ": configuration error: " << e.what() << std::endl;
      return 2;
    }

    dds::Topic<teleop_msg_RunControl> run_topic(participant, "run_control");
    std::optional<dds::Reader<teleop_msg_RunControl>> run_reader;
    dds::MatchWaiter waiter(participant);
    node->require_matches(waiter);
    // Answers delay probes on its own thread for the whole life of the service.
    std::unique_ptr<ProbeResponder> responder;
    if (ProbeResponder::needed(*scenario, *svc)) {
      responder = std::make_unique<ProbeResponder>(participant, *scenario, *svc);
      responder->require_matches(waiter);
      responder->start();
    }
    if (!opt.autostart) {
      run_reader.emplace(participant, run_topic, dds::qos_profile("run_control"));
      waiter.add(*run_reader);
    }
    const auto ready_deadline = std::chrono::steady_clock::now() +
                                std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(opt.ready_timeout_s));
    while (!waiter.wait(std::chrono::milliseconds(100))) {
      if (g_stop.load()) return 0;
      if (std::chrono::steady_clock::now() > ready_deadline) {
        std::cerr << tag << ": not ready after " << opt.ready_timeout_s
                  << " s; unmatched: " << waiter.describe_unmatched() << std::endl;
        return 1;
      }
    }
    std::cout << "READY " << opt.name << std::endl;

    int64_t start_ns = 0;
    double duration_s = opt.duration_s > 0 ? opt.duration_s : scenario->duration_s;
    if (opt.autostart) {
      start_ns = wall_time_ns() + 100'000'000;
    } else {
      auto start = wait_for_start(*run_reader, opt.run_id);
      if (!start) {
        std::cerr << tag << ": stopped before the run started" << std::endl;
        nlohmann::json ignored = node->finish();
        return 0;
      }
      start_ns = start->first;
      duration_s = start->second;
    }

    // RUN_STOP during the run: a watcher thread turns it into the stop flag the loop polls.
    std::atomic<bool> loop_done{false};
    std::thread stop_watcher;
    if (run_reader) {
      stop_watcher = std::thread([&] {
        while (!loop_done.load() && !g_stop.load()) {
          if (!run_reader->wait_for_data(std::chrono::milliseconds(50))) continue;
          run_reader->take_each([&](const teleop_msg_RunControl& rc, const dds::SampleMeta&) {
            if (opt.run_id == rc.run_id && rc.command == teleop_msg_RUN_STOP) g_stop.store(true);
          });
        }
      });
    }

    PeriodicLoop loop(svc->rate_hz, svc->phase_s);
    loop.set_clock_offset_ns(static_cast<int64_t>(svc->clock_offset_s * 1e9));
    std::cerr << tag << ": running " << duration_s << " s at " << svc->rate_hz << " Hz" << std::endl;
    loop.run(start_ns, duration_s, g_stop, [&](const Tick& t) { node->tick(t); });
    loop_done.store(true);
    if (stop_watcher.joinable()) stop_watcher.join();

    nlohmann::json report = node->finish();
    if (responder) {
      responder->stop();
      report[runfolder::loop::probe_responder] = responder->report();
    }
    if (svc->clock_offset_s != 0) report[runfolder::loop::clock_offset_s] = svc->clock_offset_s;
    const auto& st = loop.stats();
    report[runfolder::loop::service] = svc->name;
    report[runfolder::loop::kind] = config::to_string(kind);
    report[runfolder::loop::robot] = svc->robot;
    report[runfolder::loop::nominal_rate_hz] = svc->rate_hz;
    report[runfolder::loop::rate_hz] = st.rate_hz();
    report[runfolder::loop::ticks] = st.ticks();
    report[runfolder::loop::jitter_p50_us] = st.jitter_percentile_us(50);
    report[runfolder::loop::jitter_p99_us] = st.jitter_percentile_us(99);
    report[runfolder::loop::jitter_max_us] = st.jitter_max_us();
    report[runfolder::loop::overruns] = st.overruns();
    report[runfolder::loop::skipped_deadlines] = st.skipped_deadlines();
    report[runfolder::loop::start_time_ns] = start_ns;
    report[runfolder::loop::duration_s] = duration_s;
    std::ofstream(std::filesystem::path(opt.log_dir) / (svc->name + ".loop.json")) << report.dump(2) << "\n";
    std::cout << "DONE " << opt.name << std::endl;
    return 0;
  } catch (const dds::DdsError& e) {
    std::cerr << tag << ": DDS error: " << e.what() << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << tag << ": error: " << e.what() << std::endl;
    return 1;
  }
}

}  // namespace teleop::runtime
