#include "agent_core.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <ostream>

#include <nlohmann/json.hpp>

#include "core/run_clock.hpp"
#include "credentials.hpp"
#include "process/realtime_priority.hpp"
#include "runfolder/disk_budget.hpp"

namespace teleop::agent {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

milliseconds ms(double seconds) { return milliseconds(static_cast<long long>(seconds * 1000.0)); }

/// SIGTERM to SIGKILL when the agent itself ends a run (END, a lost launcher, its own exit).
constexpr milliseconds kEndGrace{1000};

std::string seconds_text(std::chrono::steady_clock::duration d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", std::chrono::duration<double>(d).count());
  return buf;
}

bool launcher_has_files(const Packet& end) {
  if (end.data.empty()) return false;  // a launcher from before the keep rule: keep
  const auto j = json::parse(end.data);
  return j.value(kEndFilesReceived, false);
}

bool is_protocol_line(const std::string& line) {
  return line.rfind("READY", 0) == 0 || line.rfind("DONE", 0) == 0;
}

}  // namespace

struct AgentCore::Run {
  std::string id;
  std::filesystem::path dir;
  FileAssembler files;
  process::Supervisor sup;
  std::vector<bool> exit_reported;
  Clock::time_point last_launcher;
  std::optional<Clock::time_point> kill_at;  ///< STOP: SIGKILL whoever is left at this time
  bool fetched = false;                      ///< a FETCH of its folder completed (FETCHED sent)
  /// Above the run's FIFO services while the run lasts, as the launcher asks in SPAWN (realtime_priority.hpp).
  std::optional<process::ScopedRealtimePriority> priority;
  Run(std::string run_id, std::filesystem::path folder)
      : id(std::move(run_id)), dir(std::move(folder)), files(dir), last_launcher(Clock::now()) {}
};

AgentCore::AgentCore(AgentOptions options, Transport& transport, std::ostream& log)
    : opt_(std::move(options)), transport_(transport), log_(log), watchdog_(ms(opt_.launcher_timeout_s), kEndGrace) {
  expire_kept_runs();
}

AgentCore::~AgentCore() { shutdown(milliseconds(1000)); }

std::string AgentCore::run_id() const {
  std::lock_guard lock(run_id_mutex_);
  return run_id_;
}

void AgentCore::set_run_id(const std::string& id) {
  std::lock_guard lock(run_id_mutex_);
  run_id_ = id;
}

void AgentCore::send(Packet p) {
  p.host = opt_.host;
  if (p.run_id.empty() && run_) p.run_id = run_->id;
  const auto kind = p.kind;
  try {
    transport_.send(std::move(p));
  } catch (const std::exception& e) {
    // The launcher stopped acknowledging (it died): its heartbeat's absence ends the run.
    log_ << "teleop_agent[" << opt_.host << "]: cannot send " << to_name(kind) << ": " << e.what() << std::endl;
  }
}

void AgentCore::error(const Packet& cause, const std::string& what) {
  log_ << "teleop_agent[" << opt_.host << "]: " << to_name(cause.kind) << ": " << what << std::endl;
  Packet e;
  e.kind = Kind::error;
  e.run_id = cause.run_id;
  e.service = cause.service;
  e.data = std::string(to_name(cause.kind)) + ": " + what;
  send(std::move(e));
}

void AgentCore::step(int timeout_ms) {
  const auto now = Clock::now();
  if (now >= next_hello_) {
    next_hello_ = now + ms(opt_.heartbeat_s);
    Packet h;
    h.kind = Kind::hello;
    h.data = json{{"pid", static_cast<int>(::getpid())},
                  {"build", opt_.build},
                  {"bin_dir", opt_.bin_dir.string()},
                  {"run", run_ ? run_->id : std::string()}}
                 .dump();
    send(std::move(h));
  }
  const int wait = run_ ? std::min(timeout_ms, 20) : timeout_ms;  // a run's services are watched often
  for (const auto& p : transport_.receive(wait)) {
    const int64_t received = run_clock_now_ns();
    if (p.host != opt_.host) continue;
    try {
      handle(p, received);
    } catch (const std::exception& e) {
      error(p, e.what());
    }
  }
  supervise();
}

void AgentCore::handle(const Packet& p, int64_t received_ns) {
  if (p.kind == Kind::begin) return on_begin(p);
  if (!run_ || p.run_id != run_->id) {
    // A command for a run this agent does not hold: a kept one's FETCH or END, an old one, another launcher's.
    if (p.kind == Kind::fetch || p.kind == Kind::end) return on_kept_run(p);
    if (p.kind != Kind::heartbeat) error(p, "no run '" + p.run_id + "' on this agent");
    return;
  }
  run_->last_launcher = Clock::now();
  watchdog_.heard();
  switch (p.kind) {
    case Kind::sync: {
      Packet r;
      r.kind = Kind::sync;
      r.t1_ns = p.t1_ns;
      r.t2_ns = received_ns;
      r.t3_ns = run_clock_now_ns();
      send(std::move(r));
      return;
    }
    case Kind::file:
      run_->files.add(p);
      return;
    case Kind::spawn:
      return on_spawn(p);
    case Kind::heartbeat:
      return;
    case Kind::stop: {
      const auto j = json::parse(p.data.empty() ? "{}" : p.data);
      run_->sup.signal_all(SIGTERM);
      run_->kill_at = Clock::now() + milliseconds(j.value("grace_ms", 2000));
      return;
    }
    case Kind::fetch:
      return on_fetch(p);
    case Kind::end:
      return end_run("the launcher ended the run", launcher_has_files(p));
    default:
      error(p, "not a command");
  }
}

void AgentCore::on_begin(const Packet& p) {
  if (run_ && run_->id != p.run_id)
    throw std::runtime_error("busy with run '" + run_->id + "'; refused run '" + p.run_id + "'");
  if (run_) return;  // a repeated BEGIN
  if (!is_safe_relative_name(p.run_id) || p.run_id.find('/') != std::string::npos)
    throw std::runtime_error("run id '" + p.run_id + "' is not a folder name");
  const auto j = json::parse(p.data.empty() ? "{}" : p.data);
  std::filesystem::create_directories(opt_.work_dir / p.run_id);
  run_ = std::make_unique<Run>(p.run_id, opt_.work_dir / p.run_id);
  set_run_id(p.run_id);
  watchdog_.arm();
  // The host's artificial clock error (tests on namespace hosts): this agent and its services
  // keep time on CLOCK_REALTIME + it, as on a host whose clock is wrong.
  set_run_clock_shift_ns(j.value("clock_offset_ns", int64_t{0}));
  run_->sup.set_line_callback([this](const process::ChildInfo& c, const std::string& line) {
    if (!is_protocol_line(line)) return;
    Packet l;
    l.kind = Kind::line;
    l.service = c.name;
    l.data = line;
    send(std::move(l));
  });
  log_ << "teleop_agent[" << opt_.host << "]: run " << p.run_id << " in " << run_->dir.string() << std::endl;
  Packet ok;
  ok.kind = Kind::begin;
  ok.data = json{{kBeginRunFolder, std::filesystem::absolute(run_->dir).string()}}.dump();
  send(std::move(ok));
}

void AgentCore::on_spawn(const Packet& p) {
  const auto j = json::parse(p.data);
  const std::string scenario = j.at("scenario").get<std::string>();
  if (!is_safe_relative_name(scenario)) throw std::runtime_error("scenario name '" + scenario + "' refused");
  const bool secured = j.value("security", false);
  if (secured != opt_.security_dir.has_value())
    throw std::runtime_error(secured ? "the run is secured but this agent runs without --security"
                                     : "this agent runs with --security but the run is not secured");
  if (const int priority = j.value("supervisor_priority", 0); priority > 0 && !run_->priority) {
    run_->priority.emplace(priority);
    if (run_->priority->problem())
      log_ << "teleop_agent[" << opt_.host << "]: warning: cannot supervise above the services' SCHED_FIFO priority: "
           << *run_->priority->problem() << std::endl;
    else
      log_ << "teleop_agent[" << opt_.host << "]: supervising at SCHED_FIFO " << priority << std::endl;
  }
  for (const auto& s : j.at("services")) {
    process::ProcessSpec spec;
    spec.name = s.at("name").get<std::string>();
    spec.executable = opt_.bin_dir / ("teleop_" + s.at("kind").get<std::string>());
    spec.log_file = run_->dir / (spec.name + ".log");
    spec.log_reserve_bytes = runfolder::kLogAllowanceBytes;  // its last words reach it on a full disk
    spec.args = {"--scenario", (run_->dir / scenario).string(), "--name", spec.name,
                 "--domain", std::to_string(j.at("domain").get<int>()), "--partition", j.at("partition").get<std::string>(),
                 "--run-id", run_->id, "--log-dir", run_->dir.string(), "--time", j.at("time").get<std::string>(),
                 "--host", opt_.host, "--clock-correction", std::to_string(j.at("correction_ns").get<int64_t>()),
                 "--clock-uncertainty", std::to_string(j.value("clock_uncertainty_ns", int64_t{0}))};
    if (j.value("rejoin", false)) {  // a restart: keep the earlier life's log lines and CSV rows
      spec.append_log = true;
      spec.args.emplace_back("--rejoin");
    }
    if (secured) {
      if (auto missing = missing_credentials(*opt_.security_dir, {spec.name})) throw std::runtime_error(*missing);
      spec.env.push_back("CYCLONEDDS_URI=" + secured_uri(opt_.base_uri, *opt_.security_dir, spec.name));
    }
    Packet r;
    r.service = spec.name;
    try {
      const auto& c = run_->sup.spawn(spec);
      watchdog_.watch(c.pid, run_->dir / (spec.name + ".loop.json"));  // service_main.cpp's finish writes it last
      run_->exit_reported.push_back(false);
      r.kind = Kind::spawned;
      r.data = json{{"pid", static_cast<int>(c.pid)}}.dump();
      log_ << "teleop_agent[" << opt_.host << "]: started " << spec.name << " (pid " << c.pid << ")" << std::endl;
      send(std::move(r));
    } catch (const process::SupervisorError& e) {
      r.kind = Kind::spawn;
      error(r, e.what());
    }
  }
}

void AgentCore::on_fetch(const Packet& p) {
  if (const auto alive = run_->sup.alive_count(); alive > 0) {
    // The launcher gave this host up (a cut longer than its agent timeout) and is back before this
    // agent gave the launcher up: the run is over, so the services stop first and their files are final.
    log_ << tag() << ": FETCH while " << alive << " service(s) still run: stopping them first" << std::endl;
    run_->sup.terminate_all(kEndGrace);
    supervise();  // their EXITED reports
    if (!run_) return;
  }
  send_folder(p.run_id, run_->dir);
  run_->fetched = true;
}

void AgentCore::on_kept_run(const Packet& p) {
  const bool name_ok = is_safe_relative_name(p.run_id) && p.run_id.find('/') == std::string::npos;
  const auto dir = opt_.work_dir / p.run_id;
  std::error_code ec;
  const bool kept = name_ok && std::filesystem::is_directory(dir, ec);
  const auto fetched = std::find(kept_fetched_.begin(), kept_fetched_.end(), p.run_id);
  if (p.kind == Kind::fetch) {
    if (!kept) throw std::runtime_error("no run '" + p.run_id + "' on this agent and no folder of it in " + opt_.work_dir.string());
    log_ << tag() << ": sending the kept files of run " << p.run_id << " from " << dir.string() << std::endl;
    send_folder(p.run_id, dir);
    if (fetched == kept_fetched_.end()) kept_fetched_.push_back(p.run_id);
    return;
  }
  // END: the folder goes only after a FETCH of it completed and the launcher confirms it has the files.
  if (fetched == kept_fetched_.end()) return;
  kept_fetched_.erase(fetched);
  if (!kept || opt_.keep_run_folders || !launcher_has_files(p)) return;
  std::filesystem::remove_all(dir, ec);
  log_ << tag() << ": deleted the kept run folder " << dir.string() << ": its launcher has its files" << std::endl;
}

void AgentCore::send_folder(const std::string& run_id, const std::filesystem::path& dir) {
  std::size_t files = 0, bytes = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const auto rel = entry.path().lexically_relative(dir).generic_string();
    if (rel.rfind("scenario/", 0) == 0) continue;  // the launcher sent those
    Packet header;
    header.run_id = run_id;
    for (auto& part : file_packets(entry.path(), rel, header)) {
      bytes += part.data.size();
      send(std::move(part));
    }
    ++files;
  }
  Packet done;
  done.kind = Kind::fetched;
  done.run_id = run_id;
  done.data = json{{"files", files}, {"bytes", bytes}}.dump();
  send(std::move(done));
}

void AgentCore::supervise() {
  if (!run_) return;
  // First: after a lost launcher the exits are the agent's own doing, reported by end_run.
  if (Clock::now() - run_->last_launcher > ms(opt_.launcher_timeout_s) || watchdog_.fired())
    return end_run("launcher lost: no heartbeat for " + seconds_text(ms(opt_.launcher_timeout_s)) + " s");
  auto& sup = run_->sup;
  sup.poll(milliseconds(0));
  if (run_->kill_at && Clock::now() >= *run_->kill_at && sup.alive_count() > 0) {
    sup.signal_all(SIGKILL);
    run_->kill_at.reset();
  }
  for (std::size_t i = 0; i < sup.children().size(); ++i) {
    const auto& c = sup.children()[i];
    if (!c.exit || run_->exit_reported[i]) continue;
    run_->exit_reported[i] = true;
    Packet e;
    e.kind = Kind::exited;
    e.service = c.name;
    json exit_report{{"signaled", c.exit->signaled},
                     {"code", c.exit->code},
                     {"signal", c.exit->signal},
                     {"by_agent", c.signalled_by_us},
                     {"done", c.done},
                     {"log_tail", process::tail_lines(c.log_file, 12)}};
    // What it used of this host (run.services.<s> in summary.json); the supervisor always has it
    // for a reaped child.
    if (c.usage) {
      exit_report["cpu_s"] = c.usage->cpu_s;
      exit_report["max_rss_kib"] = c.usage->max_rss_kib;
      exit_report["wall_s"] = c.usage->wall_s;
    }
    e.data = exit_report.dump();
    log_ << "teleop_agent[" << opt_.host << "]: " << c.name << " ended: " << c.exit->describe() << std::endl;
    send(std::move(e));
  }
}

void AgentCore::end_run(const std::string& why, bool launcher_has_files) {
  if (!run_) return;
  log_ << tag() << ": run " << run_->id << " ends: " << why << std::endl;
  // When and how they stopped, for the bound of docs/hosts.md#failures. The watchdog stays armed
  // meanwhile: it kills a service that has written its files rather than wait for its DDS teardown.
  const auto t0 = Clock::now();
  const bool any_alive = run_->sup.alive_count() > 0;
  run_->sup.terminate_all(kEndGrace);
  if (const auto silence = watchdog_.disarm())
    log_ << tag() << ": its services had SIGTERM from the launcher watchdog after " << seconds_text(*silence)
         << " s without the launcher, SIGKILL once they had written their files" << std::endl;
  std::string ended;
  for (std::size_t i = 0; i < run_->sup.children().size(); ++i) {
    const auto& c = run_->sup.children()[i];
    if (c.exit && i < run_->exit_reported.size() && !run_->exit_reported[i]) ended += " " + c.name + " " + c.exit->describe() + ";";
  }
  if (!ended.empty())
    log_ << tag() << ": its services ended"
         << (any_alive ? " within " + seconds_text(Clock::now() - t0) + " s (SIGTERM, SIGKILL after " + seconds_text(kEndGrace) + " s)" : "")
         << ":" << ended << std::endl;
  const bool fetched = run_->fetched && launcher_has_files;
  if (fetched && !opt_.keep_run_folders) {
    std::error_code ec;
    std::filesystem::remove_all(run_->dir, ec);
  } else if (!fetched) {
    log_ << tag() << ": keeping the run folder " << run_->dir.string() << ": "
         << (run_->fetched ? "the launcher did not confirm it has every file" : "no launcher fetched its files")
         << "; `teleop_launch --fetch <the launcher's run folder>` fetches them, then it is deleted (docs/hosts.md)"
         << std::endl;
  }
  run_.reset();
  set_run_id("");
  set_run_clock_shift_ns(0);
  if (!fetched) expire_kept_runs();
}

void AgentCore::expire_kept_runs() {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<std::string> kept;
  const auto max_age = std::chrono::duration<double>(opt_.unfetched_max_age_days * 86400.0);
  for (const auto& e : fs::directory_iterator(opt_.work_dir, ec)) {
    std::error_code entry_ec;
    // A run folder has the launcher's scenario/ in it; nothing else in the work folder is touched.
    if (!fs::is_directory(e.path() / "scenario", entry_ec) || (run_ && e.path() == run_->dir)) continue;
    const auto age = fs::file_time_type::clock::now() - e.last_write_time(entry_ec);
    if (opt_.unfetched_max_age_days > 0 && !entry_ec && age > max_age) {
      fs::remove_all(e.path(), entry_ec);
      log_ << tag() << ": deleted " << e.path().string() << ": not fetched within " << opt_.unfetched_max_age_days
           << " days (--unfetched-max-age)" << std::endl;
      continue;
    }
    kept.push_back(e.path().filename().string());
  }
  if (kept.empty()) return;
  log_ << tag() << ": " << kept.size() << " run folder(s) not fetched yet in " << opt_.work_dir.string() << ":";
  for (const auto& k : kept) log_ << " " << k;
  log_ << std::endl;
}

void AgentCore::shutdown(std::chrono::milliseconds grace) {
  if (!run_) return;
  run_->sup.terminate_all(grace);
  end_run("the agent stops");
}

}  // namespace teleop::agent
