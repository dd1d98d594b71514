/// teleop_agent: the host agent (docs/hosts.md). Runs on each host of a run over several hosts and
/// starts, watches and stops the services the launcher places there; no ssh.
#include <unistd.h>

#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>

#include "agent_core.hpp"
#include "config/cyclone_config.hpp"
#include "credentials.hpp"
#include "config/scenario.hpp"
#include "dds/env.hpp"
#include "dds/error.hpp"
#include "dds_agent_transport.hpp"
#include "process/own_bin_dir.hpp"
#include "runtime/signals.hpp"

int main(int argc, char** argv) {
  using namespace teleop;
  agent::AgentOptions opt;
  std::string scenario, work_dir, bin_dir;
  int domain = 0;
  CLI::App app{"Host agent: starts and stops, for a launcher on another host, the services of a run that the "
               "scenario places on this host, and sends their run-folder files back (docs/hosts.md). "
               "Exit codes: 0 stopped by SIGINT/SIGTERM, 1 runtime failure, 2 bad options.",
               "teleop_agent"};
  app.add_option("--host", opt.host, "this host's name in the scenarios' hosts section")->required();
  app.add_option("--scenario", scenario,
                 "a scenario whose hosts section describes the hosts: the DDS configuration (unicast peers, "
                 "this host's interface) and the domain are taken from it unless CYCLONEDDS_URI / --domain are given");
  app.add_option("--domain", domain, "DDS domain id of the runs (default: the scenario's domain_id, else 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--work-dir", work_dir, "run folders go to <work-dir>/<run id> (default: /tmp/teleop-agent-<host>)");
  app.add_option("--bin-dir", bin_dir, "where teleop_<kind> are (default: next to this program)");
  app.add_option("--launcher-timeout", opt.launcher_timeout_s,
                 "seconds without the launcher's heartbeat before the run's services are stopped")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  std::string security;
  app.add_option("--security", security,
                 "DDS Security: this agent's identity and its services' from this credentials folder "
                 "(deploy/security/make-credentials; docs/security.md)");
  app.add_flag("--keep-runs", opt.keep_run_folders, "leave each run folder in place when the run ends, even once fetched");
  app.add_option("--unfetched-max-age", opt.unfetched_max_age_days,
                 "days after which a run folder no launcher fetched is deleted (0: keep it until fetched, "
                 "`teleop_launch --fetch`)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const std::string tag = "teleop_agent[" + opt.host + "]";
  opt.work_dir = work_dir.empty() ? std::filesystem::path("/tmp/teleop-agent-" + opt.host) : std::filesystem::path(work_dir);
  opt.bin_dir = bin_dir.empty() ? process::own_bin_dir() : std::filesystem::absolute(bin_dir);
  opt.build = TELEOP_IDL_SHA256;
  try {
    if (!scenario.empty()) {
      const auto s = config::load_scenario(scenario);
      if (app.count("--domain") == 0 && s.domain_id) domain = *s.domain_id;
      if (dds::config_uri().empty()) {
        std::filesystem::create_directories(opt.work_dir);
        const auto xml = opt.work_dir / ("cyclonedds." + opt.host + ".xml");
        std::ofstream(xml) << config::cyclone_config_xml(s.hosts, opt.host, s.file.string());
        dds::use_default_config_if_unset(xml.string());
      }
    }
    dds::use_default_config_if_unset();
    if (!security.empty()) {
      opt.security_dir = std::filesystem::absolute(security);
      if (auto missing = agent::missing_credentials(*opt.security_dir, {agent::agent_identity(opt.host)})) {
        std::cerr << tag << ": " << *missing << std::endl;
        return 2;
      }
      opt.base_uri = dds::config_uri();
      ::setenv("CYCLONEDDS_URI", agent::secured_uri(opt.base_uri, *opt.security_dir, agent::agent_identity(opt.host)).c_str(), 1);
    }
    runtime::install_stop_signal_handlers();
    auto transport = agent::make_dds_transport(static_cast<uint32_t>(domain), agent::Side::agent);
    std::cerr << tag << ": pid " << ::getpid() << ", domain " << domain << ", CYCLONEDDS_URI " << dds::config_uri()
              << ", runs in " << opt.work_dir.string() << std::endl;
    std::cout << "READY " << opt.host << std::endl;
    agent::AgentCore core(opt, *transport, std::cerr);
    while (!runtime::stop_requested()) core.step(100);
    core.shutdown(std::chrono::milliseconds(2000));
    return 0;
  } catch (const config::ScenarioError& e) {
    std::cerr << tag << ": invalid scenario: " << e.what() << std::endl;
    return 2;
  } catch (const dds::DdsError& e) {
    std::cerr << tag << ": DDS error: " << e.what() << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << tag << ": error: " << e.what() << std::endl;
    return 1;
  }
}
