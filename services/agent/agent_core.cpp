#include "agent_core.hpp"

#include <signal.h>
#include <unistd.h>

#include <mutex>
#include <ostream>

#include <nlohmann/json.hpp>

#include "core/run_clock.hpp"
#include "credentials.hpp"
#include "process/realtime_priority.hpp"

namespace teleop::agent {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

milliseconds ms(double seconds) { return milliseconds(static_cast<long long>(seconds * 1000.0)); }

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
  /// Above the run's FIFO services while the run lasts, as the launcher asks in SPAWN (realtime_priority.hpp).
  std::optional<process::ScopedRealtimePriority> priority;
  Run(std::string run_id, std::filesystem::path folder)
      : id(std::move(run_id)), dir(std::move(folder)), files(dir), last_launcher(Clock::now()) {}
};

AgentCore::AgentCore(AgentOptions options, Transport& transport, std::ostream& log)
    : opt_(std::move(options)), transport_(transport), log_(log) {}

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
    // A command for a run this agent does not hold (an old one, or another launcher's).
    if (p.kind != Kind::heartbeat && p.kind != Kind::end) error(p, "no run '" + p.run_id + "' on this agent");
    return;
  }
  run_->last_launcher = Clock::now();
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
      return end_run("the launcher ended the run");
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
  std::size_t files = 0, bytes = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(run_->dir)) {
    if (!entry.is_regular_file()) continue;
    const auto rel = entry.path().lexically_relative(run_->dir).generic_string();
    if (rel.rfind("scenario/", 0) == 0) continue;  // the launcher sent those
    Packet header;
    header.run_id = p.run_id;
    for (auto& part : file_packets(entry.path(), rel, header)) {
      bytes += part.data.size();
      send(std::move(part));
    }
    ++files;
  }
  Packet done;
  done.kind = Kind::fetched;
  done.data = json{{"files", files}, {"bytes", bytes}}.dump();
  send(std::move(done));
}

void AgentCore::supervise() {
  if (!run_) return;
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
  if (Clock::now() - run_->last_launcher > ms(opt_.launcher_timeout_s))
    end_run("launcher lost: no heartbeat for " + std::to_string(opt_.launcher_timeout_s) + " s");
}

void AgentCore::end_run(const std::string& why) {
  if (!run_) return;
  log_ << "teleop_agent[" << opt_.host << "]: run " << run_->id << " ends: " << why << std::endl;
  run_->sup.terminate_all(milliseconds(1000));
  if (!opt_.keep_run_folders) {
    std::error_code ec;
    std::filesystem::remove_all(run_->dir, ec);
  }
  run_.reset();
  set_run_id("");
  set_run_clock_shift_ns(0);
}

void AgentCore::shutdown(std::chrono::milliseconds grace) {
  if (!run_) return;
  run_->sup.terminate_all(grace);
  end_run("the agent stops");
}

}  // namespace teleop::agent
