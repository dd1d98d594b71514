// The steps of a run session that reach the other hosts (run_session.hpp): measure their clocks
// and send them the scenario before anything starts, spawn their services, fetch their files.
#include <cmath>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "credentials.hpp"
#include "fetch_run.hpp"
#include "run_session.hpp"

namespace teleop::launcher {

std::optional<StepFailure> RunSession::sync_remote() {
  namespace fs = std::filesystem;
  if (!make_transport_) return fail(Step::spawn, "", "this launcher has no connection to host agents");
  try {
    transport_ = make_transport_(setup_);
  } catch (const std::exception& e) {
    return fail(Step::spawn, "", std::string("cannot join the host agents' partition: ") + e.what());
  }
  remote_ = std::make_unique<RemoteHosts>(*transport_, setup_.run_id, options_.agent_timeout_s);
  sup_.set_remote(remote_.get());
  std::vector<std::string> hosts;
  for (const auto& r : remote_placement_) hosts.push_back(r.host);
  const auto missing = remote_->connect(hosts, ms(options_.ready_timeout_s));
  if (!missing.empty()) {
    std::string list;
    for (const auto& h : missing) list += (list.empty() ? "'" : ", '") + h + "' (" + scenario_.host(h).address + ")";
    return fail(Step::spawn, "",
                "no agent answered for host " + list + " within " + std::to_string(options_.ready_timeout_s) +
                    " s on domain " + std::to_string(setup_.domain) + ": start `teleop_agent --host <name> --scenario " +
                    scenario_.file.filename().string() + "` there (docs/hosts.md)");
  }
  // What a remote service needs of the scenario: the file and the files it names (reference files
  // and plugins, at the same paths relative to it; docs/hosts.md). A plugin named by an absolute
  // path is not sent: every host must have it at that path (docs/extending.md).
  std::vector<std::pair<fs::path, std::string>> bundle{{scenario_.file, "scenario/" + scenario_.file.filename().string()}};
  for (const auto& plugin : scenario_.plugins) {
    if (fs::path(plugin.written).is_absolute()) continue;
    const auto rel = fs::path(plugin.written).lexically_normal().generic_string();
    if (!agent::is_safe_relative_name(rel))
      return fail(Step::spawn, "", "plugin " + plugin.written +
                                       " is outside the scenario's folder, so it cannot be sent to other hosts "
                                       "(name it by an absolute path that every host has, docs/extending.md)");
    bundle.emplace_back(plugin.file, "scenario/" + rel);
  }
  for (const auto& svc : scenario_.services) {
    const auto* st = std::get_if<config::StationConfig>(&svc.role);
    if (st == nullptr) continue;
    for (const auto& file : st->files()) {
      const auto rel = file.lexically_relative(scenario_.file.parent_path()).generic_string();
      if (!agent::is_safe_relative_name(rel))
        return fail(Step::spawn, svc.name, "its input file " + file.string() +
                                               " is outside the scenario's folder, so it cannot be sent to other hosts");
      bundle.emplace_back(file, "scenario/" + rel);
    }
  }
  for (const auto& r : remote_placement_) {
    const auto& info = remote_->agent(r.host);
    if (info.build != TELEOP_IDL_SHA256)
      return fail(Step::spawn, "",
                  "host '" + r.host + "': its agent (pid " + std::to_string(info.pid) +
                      ") was built from other message types (idl/teleop.idl " + info.build + ", this launcher's " +
                      TELEOP_IDL_SHA256 + "): build both from the same sources (docs/hosts.md#builds)");
    const auto& host = scenario_.host(r.host);
    ClockSync sync;
    try {
      remote_->begin(r.host, std::llround(host.clock_offset_s * 1e9), ms(5.0));
      sync = remote_->sync(r.host, options_.clock_sync_rounds, ms(1.0));
      for (const auto& [path, name] : bundle) remote_->send_file(r.host, path, name);
    } catch (const std::exception& e) {
      return fail(Step::spawn, "", "host '" + r.host + "': " + e.what());
    }
    clock_sync_[r.host] = sync;
  }
  clock_uncertainty_ns_ = run_clock_uncertainty_ns(clock_sync_, options_.clock_sync);
  std::ostringstream line;
  line << std::fixed << std::setprecision(3) << "  clocks " << (options_.clock_sync ? "corrected" : "NOT corrected (--no-clock-sync)")
       << ": any two hosts agree within " << static_cast<double>(clock_uncertainty_ns_) * 1e-6 << " ms"
       << (scenario_.time.mode == config::TimeMode::lockstep
               ? " (lockstep: the samples' ages are in simulated time)"
               : ", which widens the age limits of received samples (docs/hosts.md#clocks)");
  out_ << line.str() << "\n";
  remote_bundle_scenario_ = bundle.front().second;
  return std::nullopt;
}

void RunSession::spawn_remote() {
  for (const auto& r : remote_placement_) {
    const auto& info = remote_->agent(r.host);
    const auto& sync = clock_sync_.at(r.host);
    const int64_t correction = options_.clock_sync ? sync.offset_ns : 0;
    const nlohmann::json spawn_spec{{"domain", setup_.domain},
                                    {"partition", setup_.partition},
                                    {"time", std::string(to_name(scenario_.time.mode))},
                                    {"correction_ns", correction},
                                    {"clock_uncertainty_ns", clock_uncertainty_ns_},
                                    {"security", options_.security_dir.has_value()},
                                    {"scenario", remote_bundle_scenario_},
                                    {"supervisor_priority", priority_->priority()}};
    remote_spawn_json_[r.host] = spawn_spec.dump();
    remote_->spawn(r.host, spawn_spec.dump(), r.services);
    std::ostringstream line;
    line << std::fixed << std::setprecision(3) << "  host " << r.host << ": agent pid " << info.pid
         << ", clock offset " << std::showpos << static_cast<double>(sync.offset_ns) * 1e-6 << std::noshowpos
         << " ms (round trip " << static_cast<double>(sync.rtt_ns) * 1e-6 << " ms, best of " << sync.rounds
         << " probes)" << (options_.clock_sync ? "" : ", NOT corrected (--no-clock-sync)") << "; starting";
    for (const auto& svc : r.services) line << " " << svc.name;
    out_ << line.str() << "\n" << std::flush;
  }
  sup_.poll(std::chrono::milliseconds(0));
}

void RunSession::fetch_remote() {
  if (!remote_) return;
  for (const auto& [host, files] : remote_->fetch(setup_.run_dir, ms(options_.fetch_timeout_s), ms(options_.lost_host_wait_s))) {
    set_host_files(fetched_[host], scenario_, host, files, setup_.run_dir, setup_.run_id);
    out_ << "  fetched from " << host << ": " << files.result << "\n" << describe_missing(host, fetched_[host]);
  }
  for (const auto& e : remote_->errors()) err_ << "teleop_launch: host " << e << "\n";
  remote_->end();
  out_ << std::flush;
}

nlohmann::json RunSession::hosts_report() const {
  nlohmann::json hosts = nlohmann::json::object();
  for (const auto& [host, sync] : clock_sync_) {
    hosts[host] = {{"clock_offset_ms", static_cast<double>(sync.offset_ns) * 1e-6},
                   {"clock_sync_rtt_ms", static_cast<double>(sync.rtt_ns) * 1e-6},
                   {"clock_corrected", options_.clock_sync},
                   {"clock_uncertainty_ms", static_cast<double>(clock_uncertainty_ns_) * 1e-6},
                   {"fetched", "not fetched"}};
    if (fetched_.count(host)) hosts[host].update(fetched_.at(host));
  }
  return hosts;
}

}  // namespace teleop::launcher
