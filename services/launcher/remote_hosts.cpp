#include "remote_hosts.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/run_clock.hpp"

namespace teleop::launcher {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;
constexpr auto kHeartbeat = milliseconds(200);

milliseconds after_s(double seconds) { return milliseconds(static_cast<long long>(seconds * 1000.0)); }

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", s);
  return buf;
}

}  // namespace

RemoteHosts::RemoteHosts(agent::Transport& transport, std::string run_id, double agent_timeout_s)
    : transport_(transport), run_id_(std::move(run_id)), agent_timeout_s_(agent_timeout_s) {}

agent::Packet RemoteHosts::command(const std::string& host, agent::Kind kind) const {
  agent::Packet p;
  p.host = host;
  p.run_id = run_id_;
  p.kind = kind;
  return p;
}

std::vector<std::string> RemoteHosts::hosts() const {
  std::vector<std::string> out;
  for (const auto& [name, h] : hosts_) out.push_back(name);
  return out;
}

void RemoteHosts::send(agent::Packet p) {
  // A write that times out (a peer stopped acknowledging) must not end the launcher: the host's
  // silence is what marks it lost.
  const std::string what = p.host + ": cannot send " + std::string(to_name(p.kind)) + ": ";
  try {
    transport_.send(std::move(p));
  } catch (const std::exception& e) {
    errors_.push_back(what + e.what());
  }
}

void RemoteHosts::receive(int timeout_ms) {
  for (const auto& p : transport_.receive(timeout_ms)) {
    try {
      handle(p);
    } catch (const std::exception& e) {
      errors_.push_back(p.host + ": bad " + std::string(to_name(p.kind)) + " event: " + e.what());
    }
  }
}

process::ChildInfo* RemoteHosts::child(const std::string& host, const std::string& service) {
  // The newest start of the service: a restarted one's earlier lives are history.
  for (auto it = children_.rbegin(); it != children_.rend(); ++it)
    if (it->host == host && it->name == service && !it->replaced) return &*it;
  return nullptr;
}

std::vector<std::string> RemoteHosts::connect(const std::vector<std::string>& hosts, milliseconds timeout) {
  for (const auto& h : hosts) hosts_[h];
  const auto deadline = Clock::now() + timeout;
  auto missing = [&] {
    std::vector<std::string> m;
    for (const auto& h : hosts)
      if (!agents_.count(h)) m.push_back(h);
    return m;
  };
  while (!missing().empty() && Clock::now() < deadline)
    receive(50);
  const auto now = Clock::now();
  for (auto& [name, h] : hosts_) h.last_seen = now;
  return missing();
}

void RemoteHosts::handle(const agent::Packet& p) {
  using agent::Kind;
  if (p.kind == Kind::hello) {
    try {
      const auto j = json::parse(p.data);
      agents_[p.host] = AgentInfo{j.value("pid", 0), j.value("build", ""), j.value("bin_dir", "")};
    } catch (const std::exception&) {
      agents_[p.host] = AgentInfo{};
    }
  }
  auto it = hosts_.find(p.host);
  if (it == hosts_.end()) return;
  it->second.last_seen = Clock::now();
  if (p.run_id != run_id_) return;
  switch (p.kind) {
    case Kind::begin:
      it->second.begun = true;
      if (!p.data.empty()) it->second.agent_dir = json::parse(p.data).value(agent::kBeginRunFolder, "");
      return;
    case Kind::sync:
      sync_replies_.push_back(p);
      return;
    case Kind::spawned:
      if (auto* c = child(p.host, p.service)) c->pid = json::parse(p.data).value("pid", -1);
      return;
    case Kind::line:
      if (auto* c = child(p.host, p.service)) {
        if (p.data.rfind("READY", 0) == 0 && !c->ready_at) c->ready_at = Clock::now();
        if (p.data.rfind("DONE", 0) == 0) c->done = true;
      }
      return;
    case Kind::exited:
      if (auto* c = child(p.host, p.service)) {
        const auto j = json::parse(p.data);
        process::ExitStatus es;
        es.signaled = j.value("signaled", false);
        es.code = j.value("code", 0);
        es.signal = j.value("signal", 0);
        c->exit = es;
        c->signalled_by_us = j.value("by_agent", false);
        c->done = c->done || j.value("done", false);
        c->log_tail = j.value("log_tail", std::vector<std::string>{});
        // An agent built before these figures existed sends none: then the usage stays unknown.
        if (j.contains("cpu_s") && j.contains("max_rss_kib") && j.contains("wall_s"))
          c->usage = process::ResourceUsage{j["cpu_s"].get<double>(), j["max_rss_kib"].get<long>(),
                                            j["wall_s"].get<double>()};
      }
      return;
    case Kind::file: {
      const auto files = files_.find(p.host);
      if (files == files_.end()) return;
      try {
        if (files->second.add(p)) ++it->second.files_received;
      } catch (const std::exception& e) {
        // A file not written (a full disk, a bad name): the agent must keep its copy.
        if (!it->second.file_problem) it->second.file_problem = e.what();
        throw;
      }
      return;
    }
    case Kind::fetched:
      it->second.fetched = true;
      try {
        const auto j = json::parse(p.data);
        it->second.files_announced = j.value("files", std::size_t{0});
        it->second.fetch_result = std::to_string(j.value("files", 0)) + " files, " +
                                  std::to_string(j.value("bytes", 0)) + " bytes";
      } catch (const std::exception&) {
        it->second.fetch_result = "fetched";
        it->second.file_problem = "FETCHED without its file count";
      }
      return;
    case Kind::error: {
      errors_.push_back(p.host + ": " + p.data);
      // A service the agent could not start has ended before it began.
      if (auto* c = child(p.host, p.service); c && !c->exit && c->pid < 0) {
        process::ExitStatus es;
        es.code = 127;
        c->exit = es;
        c->log_tail = {p.data};
      }
      return;
    }
    default:
      return;
  }
}

void RemoteHosts::begin(const std::string& host, int64_t clock_offset_ns, milliseconds timeout) {
  auto p = command(host, agent::Kind::begin);
  p.data = json{{"clock_offset_ns", clock_offset_ns}}.dump();
  send(p);
  const auto deadline = Clock::now() + timeout;
  while (!hosts_[host].begun) {
    if (Clock::now() >= deadline)
      throw std::runtime_error("its agent did not accept the run within " +
                               seconds_text(std::chrono::duration<double>(timeout).count()) + " s" +
                               (errors_.empty() ? std::string() : ": " + errors_.back()));
    receive(50);
  }
}

int64_t run_clock_uncertainty_ns(const std::map<std::string, ClockSync>& syncs, bool corrected) {
  int64_t largest = 0, second = 0;  // the launcher's host: 0
  for (const auto& [host, sync] : syncs) {
    const int64_t u = std::max<int64_t>(0, (sync.rtt_ns + 1) / 2) + (corrected ? 0 : std::abs(sync.offset_ns));
    if (u > largest) {
      second = largest;
      largest = u;
    } else if (u > second) {
      second = u;
    }
  }
  return largest + second;
}

ClockSync RemoteHosts::sync(const std::string& host, int rounds, milliseconds timeout) {
  ClockSync best;
  best.rtt_ns = INT64_MAX;
  for (int i = 0; i < rounds; ++i) {
    sync_replies_.clear();
    auto p = command(host, agent::Kind::sync);
    p.t1_ns = run_clock_now_ns();
    send(p);
    const auto deadline = Clock::now() + timeout;
    std::optional<agent::Packet> reply;
    while (!reply && Clock::now() < deadline) {
      receive(20);
      for (const auto& r : sync_replies_)
        if (r.host == host && r.t1_ns == p.t1_ns) reply = r;
    }
    const int64_t t4 = run_clock_now_ns();
    if (!reply) continue;
    // NTP's estimate: the offset is exact when both directions take equally long.
    const int64_t rtt = (t4 - reply->t1_ns) - (reply->t3_ns - reply->t2_ns);
    if (rtt < best.rtt_ns) {
      best.rtt_ns = rtt;
      best.offset_ns = ((reply->t2_ns - reply->t1_ns) + (reply->t3_ns - t4)) / 2;
    }
    ++best.rounds;
  }
  if (best.rounds == 0) throw std::runtime_error("its agent answered none of " + std::to_string(rounds) + " clock probes");
  return best;
}

void RemoteHosts::send_file(const std::string& host, const std::filesystem::path& path, const std::string& name) {
  for (auto& p : agent::file_packets(path, name, command(host, agent::Kind::file))) send(std::move(p));
}

void RemoteHosts::spawn(const std::string& host, std::string spawn_json, const std::vector<RemoteService>& services) {
  auto j = json::parse(spawn_json);
  j["services"] = json::array();
  for (const auto& s : services) {
    j["services"].push_back({{"name", s.name}, {"kind", s.kind}});
    process::ChildInfo c;
    c.name = s.name;
    c.host = host;
    c.started = Clock::now();
    children_.push_back(std::move(c));
  }
  auto p = command(host, agent::Kind::spawn);
  p.data = j.dump();
  send(p);
}

void RemoteHosts::restart(const std::string& host, std::string spawn_json, const RemoteService& service) {
  if (auto* c = child(host, service.name)) c->replaced = true;
  auto j = json::parse(spawn_json);
  j["rejoin"] = true;
  spawn(host, j.dump(), {service});
}

void RemoteHosts::poll(milliseconds timeout) {
  const auto now = Clock::now();
  if (now >= next_heartbeat_) {
    next_heartbeat_ = now + kHeartbeat;
    for (const auto& [name, h] : hosts_)
      if (!h.lost) send(command(name, agent::Kind::heartbeat));
  }
  receive(static_cast<int>(std::min(timeout, kHeartbeat).count()));
  for (auto& [name, h] : hosts_) {
    if (h.lost || Clock::now() - h.last_seen <= after_s(agent_timeout_s_)) continue;
    mark_lost(name, h, "agent lost: no word from host '" + name + "' for " + seconds_text(agent_timeout_s_) + " s");
  }
}

void RemoteHosts::mark_lost(const std::string& name, Host& h, const std::string& why) {
  h.lost = why;
  h.lost_at = Clock::now();
  for (auto& c : children_) {
    if (c.host != name || c.exit) continue;
    process::ExitStatus es;
    es.lost = "lost with its host: " + why;
    c.exit = es;
  }
}

void RemoteHosts::adopt_kept_run(const std::string& host) { hosts_[host].begun = true; }

void RemoteHosts::give_up(const std::string& host, const std::string& why) {
  auto& h = hosts_[host];
  if (!h.lost) mark_lost(host, h, why);
}

std::optional<std::string> RemoteHosts::lost_host() const {
  for (const auto& [name, h] : hosts_)
    if (h.lost) return name + ": " + *h.lost;
  return std::nullopt;
}

void RemoteHosts::stop(milliseconds grace) {
  for (const auto& [name, h] : hosts_) {
    if (h.lost) continue;
    const bool alive = std::any_of(children_.begin(), children_.end(),
                                   [&](const process::ChildInfo& c) { return c.host == name && !c.exit; });
    if (!alive) continue;
    auto p = command(name, agent::Kind::stop);
    p.data = json{{"grace_ms", grace.count()}}.dump();
    send(p);
  }
  // Each agent sends SIGKILL after the grace; the exits follow, or the host is lost.
  const auto deadline = Clock::now() + grace + after_s(agent_timeout_s_) + milliseconds(500);
  while (Clock::now() < deadline &&
         std::any_of(children_.begin(), children_.end(), [](const process::ChildInfo& c) { return !c.exit; }))
    poll(milliseconds(50));
}

std::map<std::string, HostFiles> RemoteHosts::fetch(const std::filesystem::path& run_dir, milliseconds timeout,
                                                    milliseconds lost_wait) {
  const auto start = Clock::now();
  auto ask = [&](const std::string& name, Host& h) {
    files_.try_emplace(name, run_dir);
    h.fetch_sent = true;
    h.fetched = false;
    h.files_received = 0;
    h.file_problem.reset();
    send(command(name, agent::Kind::fetch));
  };
  for (auto& [name, h] : hosts_)
    if (!h.lost && h.begun) ask(name, h);  // a host that never began the run has no folder of it
  auto pending = [&] {
    return std::any_of(hosts_.begin(), hosts_.end(), [&](const auto& kv) {
      const Host& h = kv.second;
      return h.fetch_sent ? !h.fetched : h.lost && h.begun && Clock::now() < start + lost_wait;
    });
  };
  while (pending() && Clock::now() < start + timeout) {
    poll(milliseconds(50));
    // A lost host heard again (its link is back): its agent kept the run's files for this FETCH.
    for (auto& [name, h] : hosts_)
      if (h.lost && h.begun && !h.fetch_sent && h.last_seen > h.lost_at) ask(name, h);
  }
  std::map<std::string, HostFiles> out;
  for (auto& [name, h] : hosts_) {
    out[name] = fetch_report(name, h, timeout);
    h.complete = out[name].complete;
  }
  files_.clear();
  return out;
}

HostFiles RemoteHosts::fetch_report(const std::string& name, const Host& h, milliseconds timeout) const {
  HostFiles f;
  f.agent_dir = h.agent_dir;
  if (!h.begun) {
    f.result = "nothing to fetch: the run did not begin there";
    f.complete = true;
    return f;
  }
  if (!h.fetched) {
    f.result = "not fetched: " + (h.lost && !h.fetch_sent ? *h.lost
                                                          : "no answer within " + seconds_text(std::chrono::duration<double>(timeout).count()) + " s");
    return f;
  }
  std::string incomplete;
  if (const auto files = files_.find(name); files != files_.end())
    for (const auto& n : files->second.incomplete()) incomplete += " " + n;
  f.complete = !h.file_problem && incomplete.empty() && h.files_received == h.files_announced;
  f.result = h.fetch_result + (h.lost ? " (after its host came back)" : "");
  if (h.file_problem) f.result = "incomplete: " + *h.file_problem + "; " + f.result;
  else if (!incomplete.empty()) f.result = "incomplete: parts missing of" + incomplete + "; " + f.result;
  else if (!f.complete)
    f.result = "incomplete: " + std::to_string(h.files_received) + " of " + std::to_string(h.files_announced) +
               " files arrived; " + f.result;
  return f;
}

void RemoteHosts::end() {
  for (const auto& [name, h] : hosts_) {
    if (h.lost && !h.fetch_sent) continue;  // nothing reaches it
    if (!h.begun) continue;                  // nothing to end there
    auto p = command(name, agent::Kind::end);
    p.data = json{{agent::kEndFilesReceived, h.complete}}.dump();
    send(p);
  }
}

}  // namespace teleop::launcher
