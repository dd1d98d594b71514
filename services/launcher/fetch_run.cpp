#include "fetch_run.hpp"

#include <cstdlib>
#include <ctime>
#include <fstream>
#include <ostream>

#include "analysis/run_analysis.hpp"
#include "config/cyclone_config.hpp"
#include "credentials.hpp"
#include "dds/env.hpp"
#include "runfolder/atomic_file.hpp"

namespace teleop::launcher {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// The files a service leaves in its run folder (docs/summary.md).
std::vector<std::string> service_files(const std::string& service) {
  return {service + ".csv", service + ".loop.json", service + ".log"};
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&t, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return stamp;
}

/// A run folder --fetch cannot use: its message names the file and what is wrong.
struct BadRunFolder : std::runtime_error {
  using std::runtime_error::runtime_error;
};

json read_summary(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw BadRunFolder(file.string() + ": cannot read it (is this a run folder?)");
  try {
    auto j = json::parse(in);
    for (const char* key : {"run_id", "domain", "start_time_ns"})
      if (!j["run"].contains(key)) throw BadRunFolder(file.string() + ": run." + key + " is missing");
    return j;
  } catch (const json::exception& e) {
    throw BadRunFolder(file.string() + ": " + e.what());
  }
}

/// The run's scenario: the copy in the run folder, else the file it was run from.
config::Scenario load_run_scenario(const fs::path& run_dir, const json& summary) {
  const auto copy = run_dir / "scenario.yaml";
  try {
    return config::load_scenario(copy);
  } catch (const std::exception& copy_error) {
    // The copy names its reference files relative to the original's folder.
    const fs::path original = summary.value("scenario_file", "");
    std::error_code ec;
    if (original.empty() || !fs::exists(original, ec)) throw BadRunFolder(copy_error.what());
    return config::load_scenario(original);
  }
}

/// This host's DDS configuration, as the run had it (docs/hosts.md#network), and its identity when
/// the run was secured.
void configure_dds(const config::Scenario& scenario, const std::string& host, const fs::path& run_dir,
                   const std::optional<fs::path>& security_dir) {
  if (dds::config_uri().empty()) {
    const auto xml = run_dir / ("cyclonedds." + host + ".xml");
    std::ofstream(xml) << config::cyclone_config_xml(scenario.hosts, host, scenario.file.string());
    dds::use_default_config_if_unset(xml.string());
  }
  dds::use_default_config_if_unset();
  if (!security_dir) return;
  if (auto missing = agent::missing_credentials(*security_dir, {agent::kLauncherIdentity})) throw BadRunFolder(*missing);
  ::setenv("CYCLONEDDS_URI", agent::secured_uri(dds::config_uri(), *security_dir, agent::kLauncherIdentity).c_str(), 1);
}

std::vector<std::string> service_names(const config::Scenario& scenario, const std::string& host) {
  std::vector<std::string> names;
  for (const auto* svc : scenario.services_on(host)) names.push_back(svc->name);
  return names;
}

/// The run analysed again with what is now in its folder; `run` (the old summary's) kept as it was.
int write_summary(const config::Scenario& scenario, const fs::path& run_dir, const json& run, std::ostream& out,
                  std::ostream& err) {
  analysis::Summary summary;
  try {
    summary = analysis::analyse_run(scenario, run_dir, run["start_time_ns"].get<std::int64_t>());
  } catch (const std::exception& e) {
    err << "teleop_launch: --fetch: analysis failed: " << e.what() << "\n";
    summary.errors.push_back(e.what());
  }
  summary.run.run_id = run["run_id"].get<std::string>();
  summary.run.domain = run["domain"].get<int>();
  summary.run.partition = run.value("partition", summary.run.run_id);
  summary.run.start_time_ns = run["start_time_ns"].get<std::int64_t>();
  summary.run.duration_s = run.value("duration_s", scenario.duration_s);
  summary.run.extra = run;
  const auto path = run_dir / "summary.json";
  out << "\n" << analysis::format_summary(summary);
  if (auto problem = runfolder::write_file_atomically(
          path, analysis::to_json(summary).dump(2, ' ', false, json::error_handler_t::replace) + "\n")) {
    err << "teleop_launch: --fetch: " << *problem << "\n";
    return kExitFailure;
  }
  out << "status: " << run.value("status", "") << "\nsummary: " << path.string() << "\n";
  return kExitOk;
}

}  // namespace

std::string fetch_command(const fs::path& run_dir) { return "teleop_launch --fetch " + run_dir.string(); }

void set_host_files(json& entry, const config::Scenario& scenario, const std::string& host, const HostFiles& files,
                    const fs::path& run_dir, const std::string& run_id) {
  entry["fetched"] = files.result;
  entry.erase("missing");
  if (files.complete) return;
  json missing_files = json::array();
  std::error_code ec;
  const auto services = service_names(scenario, host);
  for (const auto& s : services)
    for (const auto& f : service_files(s))
      if (!fs::exists(run_dir / f, ec)) missing_files.push_back(f);
  entry["missing"] = {{"services", services},
                      {"files", missing_files},
                      {"host", host},
                      {"agent_folder", files.agent_dir.empty() ? "<its agent's --work-dir>/" + run_id : files.agent_dir},
                      {"fetch_command", fetch_command(run_dir)}};
}

std::string describe_missing(const std::string& host, const json& entry) {
  if (!entry.contains("missing")) return "";
  const auto& m = entry["missing"];
  std::string files;
  for (const auto& f : m["files"]) files += " " + f.get<std::string>();
  return "  not fetched from " + host + ":" + files + "; they wait on host " + host + " in " +
         m["agent_folder"].get<std::string>() + "; fetch them with: " + m["fetch_command"].get<std::string>() + "\n";
}

int fetch_run(const fs::path& run_dir_arg, const LaunchOptions& options, const AgentTransportFactory& make_transport,
              std::ostream& out, std::ostream& err) {
  const auto run_dir = fs::absolute(run_dir_arg);
  json summary;
  config::Scenario scenario;
  std::string host;
  std::vector<std::string> hosts;  // those with missing files
  try {
    summary = read_summary(run_dir / "summary.json");
    const json listed = summary["run"].value("hosts", json::object());
    for (const auto& [h, entry] : listed.items())
      if (entry.contains("missing")) hosts.push_back(h);
    if (hosts.empty()) {
      out << "nothing to fetch: " << (run_dir / "summary.json").string() << " lists no missing files\n";
      return kExitOk;
    }
    scenario = load_run_scenario(run_dir, summary);
    host = launcher_host(scenario, options.host);
  } catch (const std::exception& e) {
    err << "teleop_launch: --fetch: " << e.what() << "\n";
    return kExitConfigError;
  }
  json& run = summary["run"];
  const std::string secured = run.value("dds_security", "");
  const auto security_dir = options.security_dir ? options.security_dir
                                                 : secured.empty() ? std::nullopt : std::optional<fs::path>(secured);
  RunSetup setup{run["run_id"].get<std::string>(), run_dir, run["domain"].get<int>(), run.value("partition", "")};
  std::unique_ptr<agent::Transport> transport;
  try {
    configure_dds(scenario, host, run_dir, security_dir);
    transport = make_transport(setup);
  } catch (const std::exception& e) {
    err << "teleop_launch: --fetch: " << e.what() << "\n";
    return kExitFailure;
  }
  RemoteHosts remote(*transport, setup.run_id, options.agent_timeout_s);
  out << "fetching run " << setup.run_id << " from";
  for (const auto& h : hosts) out << " " << h;
  out << " (domain " << setup.domain << ")\n" << std::flush;
  for (const auto& h : hosts) remote.adopt_kept_run(h);
  for (const auto& h : remote.connect(hosts, ms(options.ready_timeout_s)))
    remote.give_up(h, "no agent answered on domain " + std::to_string(setup.domain) + " within " +
                          std::to_string(static_cast<int>(options.ready_timeout_s)) + " s");
  auto fetched = remote.fetch(run_dir, ms(options.fetch_timeout_s));
  remote.end();
  for (const auto& e : remote.errors()) err << "teleop_launch: host " << e << "\n";
  int code = kExitOk;
  for (const auto& h : hosts) {
    auto& entry = run["hosts"][h];
    auto& files = fetched[h];
    if (files.agent_dir.empty()) files.agent_dir = entry["missing"].value("agent_folder", "");
    if (files.complete) files.result += " (teleop_launch --fetch, " + utc_now() + ")";
    set_host_files(entry, scenario, h, files, run_dir, setup.run_id);
    out << "  fetched from " << h << ": " << files.result << "\n" << describe_missing(h, entry);
    if (!files.complete) code = kExitFailure;
  }
  const int written = write_summary(scenario, run_dir, run, out, err);
  return code == kExitOk ? written : code;
}

}  // namespace teleop::launcher
