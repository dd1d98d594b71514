#include "launcher.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <algorithm>
#include <cctype>
#include <ctime>
#include <ostream>

#include "core/printable.hpp"
#include "run_session.hpp"
#include "startup_checks.hpp"

namespace teleop::launcher {
namespace {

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

int launch(const LaunchOptions& options, const PublisherFactory& make_publisher, std::ostream& out,
           std::ostream& err, const AgentTransportFactory& make_transport) {
  config::Scenario scenario;
  try {
    scenario = config::load_scenario(options.scenario_file, options.time_mode);
  } catch (const config::ScenarioError& e) {
    err << "teleop_launch: invalid scenario: " << e.what() << "\n";
    return kExitConfigError;
  } catch (const std::exception& e) {
    err << "teleop_launch: invalid scenario: " << printable(options.scenario_file.string()) << ": " << printable(e.what(), 2000)
        << "\n";
    return kExitConfigError;
  }
  if (auto problem = check_service_startup(scenario)) {
    err << "teleop_launch: invalid scenario: " << *problem << "\n";
    return kExitConfigError;
  }
  if (options.check_only) {
    out << "scenario OK: " << printable(scenario.file.string()) << " (" << printable(scenario.name) << ", "
        << scenario.services.size()
        << " services, " << scenario.robots.size() << " robots, " << scenario.duration_s << " s)\n";
    return kExitOk;
  }
  return run_scenario(scenario, options, make_publisher, out, err, make_transport);
}

int run_scenario(const config::Scenario& scenario, const LaunchOptions& options,
                 const PublisherFactory& make_publisher, std::ostream& out, std::ostream& err,
                 const AgentTransportFactory& make_transport) {
  return RunSession(scenario, options, make_publisher, out, err, make_transport).run();
}

std::string launcher_host(const config::Scenario& scenario, const std::optional<std::string>& requested) {
  std::string names;
  for (const auto& h : scenario.hosts) names += (names.empty() ? "" : ", ") + h.name;
  if (requested) {
    for (const auto& h : scenario.hosts)
      if (h.name == *requested) return h.name;
    throw config::ScenarioError("--host: names no host of " + scenario.file.string() + " (" + names + ") (got '" +
                                *requested + "')");
  }
  std::vector<std::string> own;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) == 0) {
    for (auto* a = list; a != nullptr; a = a->ifa_next) {
      if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
      char text[INET_ADDRSTRLEN];
      ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(a->ifa_addr)->sin_addr, text, sizeof text);
      own.emplace_back(text);
    }
    ::freeifaddrs(list);
  }
  for (const auto& h : scenario.hosts)
    if (std::find(own.begin(), own.end(), h.address) != own.end()) return h.name;
  std::string mine;
  for (const auto& a : own) mine += (mine.empty() ? "" : ", ") + a;
  throw config::ScenarioError(scenario.file.string() + ": hosts: none of them (" + names +
                              ") has an address of this machine (" + mine + "); say which one it is with --host");
}

}  // namespace teleop::launcher
