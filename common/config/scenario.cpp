#include "config/scenario.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <sstream>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "config/document_json.hpp"
#include "config/fields.hpp"
#include "config/schema.hpp"
#include "config/sections.hpp"

namespace teleop::config {
namespace {

/// Service and robot names become file names (<service>.csv, .log, .loop.json) and DDS keys
/// (string<31>): 1..31 characters of A-Z a-z 0-9 _ -, starting with a letter or digit.
void check_name(const Fields& parent, const std::string& name, const char* what) {
  const bool ok = !name.empty() && name.size() <= 31 && std::isalnum(static_cast<unsigned char>(name.front())) &&
                  std::all_of(name.begin(), name.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; });
  if (!ok)
    parent.fail(parent.child_path(name),
                std::string(what) + " name is 1..31 characters of A-Z a-z 0-9 _ -, starting with a letter or digit "
                                    "(it names files and DDS keys)",
                name);
}

/// A list of CPU indices (cpu_affinity): absent = empty; present = 1..1024 distinct integers in
/// [0, 1023] (CPU_SETSIZE). Whether the CPUs exist is checked where the service runs.
std::vector<int> cpu_list(Fields& f, const std::string& key) {
  if (!f.has(key)) return {};
  const std::vector<double> v = f.numbers(key);
  require(!v.empty(), f, key, "must list at least one CPU (leave it out for any CPU)", "[]");
  std::vector<int> cpus;
  for (double c : v) {
    require(c >= 0 && c <= 1023 && c == std::floor(c), f, key, "must list CPU indices: integers in [0, 1023]", fmt_num(c));
    const int cpu = static_cast<int>(c);
    require(std::find(cpus.begin(), cpus.end(), cpu) == cpus.end(), f, key, "lists a CPU twice", fmt_num(c));
    cpus.push_back(cpu);
  }
  return cpus;
}

ServiceConfig parse_service(Fields f, const std::string& name, const Scenario& s) {
  ServiceConfig svc;
  svc.name = name;
  const auto kind = enum_field<ServiceKind>(f, "kind", "service kind");

  int dof = 0;
  if (kind == ServiceKind::delay_estimator) {
    require(!f.has("robot"), f, "robot", "a delay_estimator commands no robot; remove the key",
            f.has("robot") ? Fields::describe(f.raw("robot")) : "");
  } else {
    svc.robot = f.string("robot");
    auto robot_it = s.robots.find(svc.robot);
    if (robot_it == s.robots.end())
      f.fail(f.child_path("robot"), "names no robot of the scenario's robots section", svc.robot);
    dof = *model_dof(robot_it->second.model);
  }

  svc.rate_hz = f.number("rate_hz", svc.rate_hz);  // defaults: the struct's member initialisers
  // >= 1 Hz: a loop's period is at most 1 s (and 1e9 / rate fits the loops' integer nanoseconds).
  require(svc.rate_hz >= 1 && svc.rate_hz <= 20000, f, "rate_hz", "must be in [1, 20000] Hz", fmt_num(svc.rate_hz));
  // The estimator's estimates are state for monitors and controllers: every one of them counts.
  {
    auto q = qos(f, "publish_qos", kind == ServiceKind::delay_estimator ? "telemetry" : "control");
    svc.publish_qos = q.name;
    svc.publish_qos_profile = q.profile;
  }
  const double prio = f.number("realtime_priority", svc.realtime_priority);
  require(prio >= 0 && prio <= 99 && prio == std::floor(prio), f, "realtime_priority", "must be an integer in [0, 99]",
          fmt_num(prio));
  svc.realtime_priority = static_cast<int>(prio);
  svc.lock_memory = f.boolean("lock_memory", svc.realtime_priority > 0);
  const double stack_kib = f.number("thread_stack_kib", svc.thread_stack_kib);
  require(stack_kib >= 64 && stack_kib <= 65536 && stack_kib == std::floor(stack_kib), f, "thread_stack_kib",
          "must be an integer in [64, 65536] KiB", fmt_num(stack_kib));
  svc.thread_stack_kib = static_cast<int>(stack_kib);
  svc.cpu_affinity = cpu_list(f, "cpu_affinity");
  svc.log_writer_cpu_affinity = cpu_list(f, "log_writer_cpu_affinity");
  svc.phase_s = f.number("phase_s", svc.phase_s);
  require(svc.phase_s >= 0 && svc.phase_s < 1.0 / svc.rate_hz, f, "phase_s", "must be in [0, 1/rate_hz) s",
          fmt_num(svc.phase_s));
  svc.clock_offset_s = f.number("clock_offset_s", svc.clock_offset_s);
  require(std::abs(svc.clock_offset_s) <= 10, f, "clock_offset_s", "must be in [-10, 10] s", fmt_num(svc.clock_offset_s));
  svc.host = f.string("host", "");
  if (f.has("host") &&
      std::none_of(s.hosts.begin(), s.hosts.end(), [&](const HostConfig& h) { return h.name == svc.host; })) {
    std::string known;
    for (const auto& h : s.hosts) known += (known.empty() ? "" : ", ") + h.name;
    f.fail(f.child_path("host"),
           s.hosts.empty() ? "names a host, but the scenario has no hosts section"
                           : "names no host of the scenario's hosts section (" + known + ")",
           svc.host);
  }

  if (f.has("restart")) {
    auto r = f.map("restart");
    svc.restart.when = enum_field<RestartPolicy::When>(r, "policy", "restart policy");
    const double limit = r.number("limit", svc.restart.limit);
    require(limit >= 1 && limit <= 100 && limit == std::floor(limit), r, "limit", "must be an integer in [1, 100]",
            fmt_num(limit));
    svc.restart.limit = static_cast<int>(limit);
    r.finish();
  } else {
    f.raw("restart");
  }

  switch (kind) {
    case ServiceKind::station:
      svc.role.emplace<StationConfig>(parse_station(f, svc.robot, s, dof, 1.0 / svc.rate_hz));
      break;
    case ServiceKind::plant:
      svc.role.emplace<PlantConfig>(parse_plant(f, s.robots.at(svc.robot), dof, 1.0 / svc.rate_hz));
      break;
    case ServiceKind::controller:
      svc.role.emplace<ControllerConfig>(parse_controller(f, svc.robot, s, dof, 1.0 / svc.rate_hz));
      break;
    case ServiceKind::delay_estimator:
      svc.role.emplace<DelayEstimatorConfig>(parse_estimator(f.map("links"), f));
      break;
  }
  f.finish();
  return svc;
}

/// svc's settings of kind Role::kind; throws std::logic_error naming the service and its kind otherwise.
template <typename Role, typename Service>
auto& role_of(Service& svc) {
  if (auto* role = std::get_if<Role>(&svc.role)) return *role;
  throw std::logic_error("service '" + svc.name + "' is a " + to_string(svc.kind()) + ", not a " +
                         to_string(Role::kind));
}

}  // namespace

const StationConfig& ServiceConfig::station() const { return role_of<StationConfig>(*this); }
StationConfig& ServiceConfig::station() { return role_of<StationConfig>(*this); }
const PlantConfig& ServiceConfig::plant() const { return role_of<PlantConfig>(*this); }
PlantConfig& ServiceConfig::plant() { return role_of<PlantConfig>(*this); }
const ControllerConfig& ServiceConfig::controller() const { return role_of<ControllerConfig>(*this); }
ControllerConfig& ServiceConfig::controller() { return role_of<ControllerConfig>(*this); }
const DelayEstimatorConfig& ServiceConfig::delay_estimator() const { return role_of<DelayEstimatorConfig>(*this); }
DelayEstimatorConfig& ServiceConfig::delay_estimator() { return role_of<DelayEstimatorConfig>(*this); }

namespace {
template <class Link, class Svc>
std::vector<ReaderLinkOf<Link>> links_of(Svc& svc) {
  std::vector<ReaderLinkOf<Link>> out;
  // (A plant's ROS 2 command source is outside the run: not a link of it.)
  if (auto* p = std::get_if<PlantConfig>(&svc.role); p && !p->commands_from_ros2)
    out.push_back({"command", &p->command_in, "JointEffortCommand"});
  if (auto* c = std::get_if<ControllerConfig>(&svc.role)) {
    out.push_back({"state", &c->state_in, "JointState"});
    const bool joint = c->reference_space == ControllerConfig::ReferenceSpace::joint;
    out.push_back({"reference", &c->reference_in, joint ? "JointState" : "TaskState"});
    if (c->console_in) out.push_back({"console", &*c->console_in, "OperatorConsole"});
    if (c->channel) out.push_back({"channel", &c->channel->in, "ChannelPort"});
  }
  if (auto* st = std::get_if<StationConfig>(&svc.role); st && st->coupling_in)
    out.push_back({"coupling", &*st->coupling_in, "JointState"});
  if (auto* st = std::get_if<StationConfig>(&svc.role); st && st->feedback) {
    if (st->feedback->reads_state) out.push_back({"feedback.state", &st->feedback->state_in, "TaskState"});
    if (st->feedback->reads_force) out.push_back({"feedback.force", &st->feedback->force_in, "Wrench"});
    if (st->feedback->channel) out.push_back({"feedback.channel", &st->feedback->channel->in, "ChannelPort"});
  }
  return out;
}
}  // namespace

std::vector<ReaderLink> reader_links(ServiceConfig& svc) { return links_of<LinkConfig>(svc); }
std::vector<ConstReaderLink> reader_links(const ServiceConfig& svc) { return links_of<const LinkConfig>(svc); }

const LinkConfig* ServiceConfig::reader_link(const std::string& topic) const {
  for (const auto& r : reader_links(*this))
    if (r.link->topic == topic) return r.link;
  return nullptr;
}

const ServiceConfig& Scenario::service(const std::string& name) const {
  for (const auto& s : services)
    if (s.name == name) return s;
  throw ScenarioError(file.string() + ": services." + name + ": no such service in the scenario");
}

const RobotConfig& Scenario::robot(const std::string& name) const {
  auto it = robots.find(name);
  if (it == robots.end()) throw ScenarioError(file.string() + ": robots." + name + ": no such robot in the scenario");
  return it->second;
}

const HostConfig& Scenario::host(const std::string& name) const {
  for (const auto& h : hosts)
    if (h.name == name) return h;
  throw ScenarioError(file.string() + ": hosts." + name + ": no such host in the scenario");
}

std::vector<const ServiceConfig*> Scenario::services_on(const std::string& name) const {
  std::vector<const ServiceConfig*> out;
  for (const auto& s : services)
    if (s.host == name) out.push_back(&s);
  return out;
}

int Scenario::highest_realtime_priority() const {
  int highest = 0;
  for (const auto& s : services) highest = std::max(highest, s.realtime_priority);
  return highest;
}

const char* to_string(ServiceKind kind) { return to_name(kind).data(); }

std::string read_scenario_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ScenarioError(message_text(file.string()) + ": cannot be read");
  // Block by block, at most one block past the limit: a huge file (or /dev/zero) is refused, not
  // read whole, and a few-kB file does not cost a buffer of the limit's size in every service.
  std::string text;
  std::array<char, 16 * 1024> block;
  while (in.read(block.data(), static_cast<std::streamsize>(block.size())) || in.gcount() > 0) {
    text.append(block.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxScenarioBytes)
      throw ScenarioError(message_text(file.string()) + ": is more than " + std::to_string(kMaxScenarioBytes) +
                          " bytes; a scenario file holds at most that (the shipped ones hold a few kB)");
  }
  if (in.bad()) throw ScenarioError(message_text(file.string()) + ": cannot be read");
  return text;
}

Scenario load_scenario(const std::filesystem::path& path, std::optional<TimeMode> time_mode) {
  const auto file = std::filesystem::absolute(path);
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw ScenarioError(message_text(file.string()) + ": file does not exist");
  if (std::filesystem::is_directory(file, ec)) throw ScenarioError(message_text(file.string()) + ": is a folder, not a file");
  return load_scenario_text(read_scenario_text(file), file, time_mode);
}

namespace {

/// The field path of the node at `mark` under `node` (`path` being node's), or "" if none is there:
/// names the field of a yaml-cpp exception that escaped the readers.
/// `budget`: nodes left to visit (aliases can make a small file a huge tree).
std::string path_at(const YAML::Node& node, const YAML::Mark& mark, const std::string& path, long& budget,
                    int depth = 0) {
  if (depth > 64 || --budget < 0) return "";
  const auto at = [&](const YAML::Node& n) {
    return n.IsDefined() && n.Mark().line == mark.line && n.Mark().column == mark.column;
  };
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "<key>";
      const std::string child = path.empty() ? key : path + "." + key;
      if (at(kv.first) || at(kv.second)) return child;
      if (auto p = path_at(kv.second, mark, child, budget, depth + 1); !p.empty()) return p;
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string child = path + "[" + std::to_string(i) + "]";
      if (at(node[i])) return child;
      if (auto p = path_at(node[i], mark, child, budget, depth + 1); !p.empty()) return p;
    }
  }
  return "";
}

/// Records where each document starts and ignores the rest (counting documents without building them).
struct DocumentStarts final : YAML::EventHandler {
  std::vector<YAML::Mark> marks;
  void OnDocumentStart(const YAML::Mark& mark) override { marks.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

/// What `load_scenario_text` does once the text is one parsed YAML document.
Scenario load_document(const YAML::Node& root, const std::filesystem::path& path, std::optional<TimeMode> time_mode);

}  // namespace

Scenario load_scenario_text(const std::string& text, const std::filesystem::path& path,
                            std::optional<TimeMode> time_mode, PluginPolicy plugin_policy) {
  const std::string file = path.string();
  if (text.size() > kMaxScenarioBytes)
    throw ScenarioError(message_text(file) + ": is more than " + std::to_string(kMaxScenarioBytes) +
                        " bytes; a scenario file holds at most that");
  YAML::Node root;
  try {
    // A second document (a stray '---') would otherwise be dropped without a word. Counted by a
    // parser of our own, not YAML::LoadAll: yaml-cpp 0.7's LoadAll never returns (allocating until
    // memory runs out) on a parser that makes no progress, e.g. a ',' at the start of a line
    // (yaml-cpp issue 1040, fixed in 0.8 by its pull request 1319); found by the fuzzer.
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentStarts starts;
    for (int n = 0; n < 2 && parser.HandleNextDocument(starts);) n = static_cast<int>(starts.marks.size());
    if (starts.marks.size() > 1) {
      if (starts.marks[1].pos == starts.marks[0].pos)
        throw ScenarioError(message_text(file) + ": not valid YAML: yaml-cpp: error at line " +
                            std::to_string(starts.marks[0].line + 1) + ", column " +
                            std::to_string(starts.marks[0].column + 1) +
                            ": the parser cannot go on (a ',' outside [] or {}?)");
      throw ScenarioError(message_text(file) + ": holds 2 YAML documents (a '---' line starts another); a scenario "
                          "file holds one");
    }
    if (!starts.marks.empty()) root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(message_text(file) + ": not valid YAML: " + message_text(e.what()));
  }
  try {
    // The plugins first: their components' sections are part of the schema the rest is read with.
    auto plugins = load_plugins(root, path, plugin_policy);
    Scenario s = load_document(root, path, time_mode);
    s.plugins = std::move(plugins);
    s.document = std::make_shared<const nlohmann::json>(document_json(root, message_text(file)));
    return s;
  } catch (const ScenarioError& e) {
    // Every message printable and short, whichever check wrote it (scenario_checks.cpp echoes names).
    throw ScenarioError(message_text(e.what(), 2000));
  } catch (const YAML::Exception& e) {
    // A conversion no reader guarded (each should: this names the field from the position).
    long budget = 100000;
    const std::string field = e.mark.is_null() ? "" : path_at(root, e.mark, "", budget);
    throw ScenarioError(message_text(file) + ": " + (field.empty() ? "<unknown field>" : message_text(field)) +
                        ": cannot be read as the loader expects" +
                        (e.mark.is_null() ? std::string()
                                          : " at line " + std::to_string(e.mark.line + 1) + ", column " +
                                                std::to_string(e.mark.column + 1)) +
                        " (" + message_text(e.msg) + ")");
  }
}

namespace {

Scenario load_document(const YAML::Node& root, const std::filesystem::path& path, std::optional<TimeMode> time_mode) {
  Scenario s;
  s.file = path;
  const std::string file = s.file.string();
  Fields top(root, "", file, schema::scenario());
  s.name = top.string("scenario");
  s.description = top.string("description", std::string());
  top.raw("plugins");  // loaded before this reader (load_plugins)
  s.duration_s = top.number("duration_s");  // required: Scenario::duration_s's value is no default
  require(s.duration_s > 0 && s.duration_s <= 24 * 3600, top, "duration_s", "must be in (0, 86400] s", fmt_num(s.duration_s));
  if (top.has("domain_id")) {
    const double d = top.number("domain_id");
    require(d >= 0 && d <= 232 && d == std::floor(d), top, "domain_id", "must be an integer in [0, 232]", fmt_num(d));
    s.domain_id = static_cast<int>(d);
  } else {
    top.raw("domain_id");
  }
  s.record = top.boolean("record", s.record);
  s.ros2 = top.boolean("ros2", s.ros2);

  if (top.has("hosts")) s.hosts = parse_hosts(top.map("hosts"));
  else top.raw("hosts");

  auto robots = top.map("robots");
  robots.limit_entries("robots");
  for (const auto& name : robots.keys()) {
    check_name(robots, name, "a robot");
    s.robots.emplace(name, parse_robot(robots.entry(name), name));
  }
  robots.finish();
  if (s.robots.empty()) top.fail("robots", "must name at least one robot", "");

  auto services = top.map("services");
  services.limit_entries("services");
  for (const auto& name : services.keys()) {
    check_name(services, name, "a service");
    s.services.push_back(parse_service(services.entry(name), name, s));
  }
  services.finish();
  if (s.services.empty()) top.fail("services", "must name at least one service", "");

  if (top.has("analysis")) {
    auto a = top.map("analysis");
    s.analysis.settle_s = a.number("settle_s", s.analysis.settle_s);
    require(s.analysis.settle_s >= 0 && s.analysis.settle_s < s.duration_s, a, "settle_s",
            "must be in [0, duration_s)", fmt_num(s.analysis.settle_s));
    a.finish();
  } else {
    top.raw("analysis");
  }
  if (top.has("time")) s.time = parse_time(top.map("time"));
  else top.raw("time");
  top.finish();
  if (time_mode) s.time.mode = *time_mode;

  resolve_feedback(s);
  check_topology(s);
  check_couplings(s);
  resolve_delay_links(s);
  resolve_input_ages(s);
  check_lockstep(s);
  apply_time_mode(s);
  return s;
}

}  // namespace

}  // namespace teleop::config
