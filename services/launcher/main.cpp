/// teleop_launch: runs one scenario end to end and writes its run folder (see docs/summary.md).
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "config/cyclone_config.hpp"
#include "config/schema.hpp"
#include "plugin/loader.hpp"
#include "dds_agent_transport.hpp"
#include "dds/env.hpp"
#include "dds/error.hpp"
#include "dds_run_control.hpp"
#include "fetch_run.hpp"
#include "launcher.hpp"
#include "security.hpp"
#include "runtime/signals.hpp"

int main(int argc, char** argv) {
  using namespace teleop::launcher;
  LaunchOptions opt;
  CLI::App app{"Runs a teleoperation scenario: starts every service of the scenario as its own process, "
               "waits until they are ready, runs for the scenario's duration, stops them and writes "
               "<run folder>/summary.json. Before starting anything it checks that the run folder's filesystem has "
               "the bytes the run may write (every service's CSV rows at their longest, logs, loop.json, "
               "summary.json, a margin). A service that cannot write its CSV during the run stops and fails the "
               "run. Exit codes: 0 ok, 1 runtime failure (also: a file of the run folder could not be written, or "
               "non-finite figures), 2 invalid scenario or options, or not enough disk space (nothing started), "
               "3 completed but foreign writers rejected (docs/security.md), 130 interrupted.",
               "teleop_launch"};
  std::string scenario, runs_root = "runs", run_dir;
  int domain = -1;
  auto* scenario_option =
      app.add_option("scenario", scenario, "scenario file (YAML), e.g. deploy/scenarios/seed002_exp2.yaml");
  std::string fetch_dir;
  app.add_option("--fetch", fetch_dir,
                 "fetch the files a run over several hosts left on a host it lost (summary.json lists them under "
                 "run.hosts.<host>.missing) into this run folder, from that host's agent, and re-write its "
                 "summary.json (docs/hosts.md); no scenario needed")
      ->excludes(scenario_option);
  app.add_option("--runs-root", runs_root, "the run folder is <runs-root>/<run id>")->capture_default_str();
  app.add_option("--run-dir", run_dir, "use this run folder instead of <runs-root>/<run id>");
  app.add_option("--domain", domain, "DDS domain id (default: the scenario's domain_id, else 1 + pid % 200)")
      ->check(CLI::Range(0, 232));
  app.add_flag("--check", opt.check_only, "only load and validate the scenario, print 'scenario OK'");
  // Before --schema (CLI11 runs the callbacks in the order they are declared): the schema it prints
  // then holds the plugins' sections.
  app.add_option_function<std::vector<std::string>>(
      "--plugin",
      [](const std::vector<std::string>& files) {
        for (const auto& file : files) {
          try {
            teleop::plugin::load_plugin(file);
          } catch (const teleop::plugin::PluginError& e) {
            throw CLI::ValidationError("--plugin", e.what());
          }
        }
      },
      "load this plugin first (repeatable), as if the scenario named it under plugins: (docs/extending.md); "
      "with --schema, the schema then holds its components' sections");
  // Before the required scenario is checked: --schema needs none.
  app.add_flag_callback(
      "--schema",
      [] {
        std::cout << teleop::config::schema::json_schema().dump(2) << "\n";
        throw CLI::Success();
      },
      "print the JSON Schema (draft 2020-12) of scenario files and exit (docs/scenario.md)");
  std::string time_mode;
  app.add_option("--time", time_mode, "time mode for this run, overriding the scenario's time.mode (docs/time.md)")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  std::string host, cyclone_for;
  app.add_option("--host", host,
                 "a scenario with hosts: the one this machine is (default: the host whose address is one of its own)");
  app.add_option("--agent-timeout", opt.agent_timeout_s, "seconds of silence after which a host's agent is lost")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--lost-host-wait", opt.lost_host_wait_s,
                 "seconds the fetch step waits for a lost host to come back, to fetch its files with the run "
                 "(else they wait on that host for --fetch; docs/hosts.md)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--no-clock-sync", [&](std::int64_t) { opt.clock_sync = false; },
               "measure the remote hosts' clock offsets but do not correct them (to see what they do)");
  app.add_option("--cyclone-config", cyclone_for,
                 "print the Cyclone DDS configuration of this host of the scenario and exit (docs/hosts.md)");
  std::string security;
  bool grants = false;
  app.add_option("--security", security,
                 "DDS Security: run every process with its identity from this credentials folder "
                 "(deploy/security/make-credentials; docs/security.md)");
  app.add_flag("--security-grants", grants,
               "print, per identity of the scenario's run, the topics it may publish (input of "
               "deploy/security/make-credentials) and exit");
  app.add_flag("--no-disk-check", [&](std::int64_t) { opt.disk_check = false; },
               "start even if the run folder's filesystem has less free space than the run may write (a "
               "service whose CSV then cannot be written still fails the run; docs/summary.md#disk-space)");
  app.add_flag("--no-progress", [&](std::int64_t) { opt.progress = false; }, "no progress display");
  app.add_option("--ready-timeout", opt.ready_timeout_s, "seconds to wait for every service's READY")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitConfigError;
  }
  if (!host.empty()) opt.host = host;
  if (!security.empty()) opt.security_dir = std::filesystem::absolute(security);
  const AgentTransportFactory agent_transport = [](const RunSetup& s) {
    return teleop::agent::make_dds_transport(static_cast<std::uint32_t>(s.domain), teleop::agent::Side::launcher);
  };
  if (!fetch_dir.empty()) {
    teleop::runtime::install_stop_signal_handlers();
    try {
      return fetch_run(fetch_dir, opt, agent_transport, std::cout, std::cerr);
    } catch (const std::exception& e) {
      std::cerr << "teleop_launch: --fetch: " << e.what() << "\n";
      return kExitFailure;
    }
  }
  if (scenario.empty()) {
    std::cerr << "teleop_launch: a scenario file is required (or --fetch RUN_FOLDER); see --help\n";
    return kExitConfigError;
  }
  opt.scenario_file = scenario;
  if (!time_mode.empty()) opt.time_mode = teleop::from_name<teleop::config::TimeMode>(time_mode);
  opt.runs_root = runs_root;
  if (!run_dir.empty()) opt.run_dir = run_dir;
  if (domain >= 0) opt.domain = domain;
  if (grants) {
    try {
      const auto s = teleop::config::load_scenario(opt.scenario_file);
      for (const auto& [identity, topics] : security_grants(s)) {
        std::cout << identity << ":";
        for (std::size_t i = 0; i < topics.size(); ++i) std::cout << (i ? "," : "") << topics[i];
        std::cout << "\n";
      }
      return kExitOk;
    } catch (const teleop::config::ScenarioError& e) {
      std::cerr << "teleop_launch: --security-grants: " << e.what() << "\n";
      return kExitConfigError;
    }
  }
  if (!cyclone_for.empty()) {
    try {
      const auto s = teleop::config::load_scenario(opt.scenario_file);
      std::cout << teleop::config::cyclone_config_xml(s.hosts, cyclone_for, s.file.string());
      return kExitOk;
    } catch (const teleop::config::ScenarioError& e) {
      std::cerr << "teleop_launch: --cyclone-config: " << e.what() << "\n";
      return kExitConfigError;
    }
  }

  teleop::runtime::install_stop_signal_handlers();
  try {
    return launch(
        opt, [](const RunSetup& s) { return make_dds_run_control(static_cast<std::uint32_t>(s.domain), s.partition); },
        std::cout, std::cerr, agent_transport);
  } catch (const std::exception& e) {
    std::cerr << "teleop_launch: " << e.what() << "\n";
    return kExitFailure;
  }
}
