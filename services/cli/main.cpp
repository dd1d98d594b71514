/// teleop: one command for users, git-style, over the framework's executables (docs/cli.md).
///   teleop run SCENARIO [options]   = teleop_launch SCENARIO [options]
///   teleop check SCENARIO           = teleop_launch SCENARIO --check
///   teleop schema                   = teleop_launch --schema
///   teleop agent [options]          = teleop_agent [options]
///   teleop record [options]         = teleop_record [options]
///   teleop hosts up N | down | ...  = deploy/hosts (the source tree's)
///   teleop runs [--domain D]        the runs under runs/ (or those live on domain D)
///   teleop topic list|echo|hz|delay a live run's topics, by --run ID or --domain and --partition
///   teleop view [--port P]          a live page of the run (node tools/live_view/server.mjs)
///   teleop replay FILE [options]    a recording's samples published again, by --run ID or --domain and --partition
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <filesystem>

#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "dds/qos_profiles.hpp"
#include "process/own_bin_dir.hpp"
#include "run_lookup.hpp"
#include "source_paths.hpp"
#include "replay_command.hpp"
#include "topic_commands.hpp"

namespace {

using namespace teleop::cli;

/// Replaces this process with `tool` (beside this executable) and `args`; returns only on failure.
int exec_tool(const std::string& tool, const std::vector<std::string>& args) {
  const std::string path = (teleop::process::own_bin_dir() / tool).string();
  std::vector<char*> argv{const_cast<char*>(path.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(path.c_str(), argv.data());
  std::cerr << "teleop: cannot run " << path << ": " << std::strerror(errno) << "\n";
  return 127;
}

/// Replaces this process with Node.js (`node` on the PATH, or $TELEOP_NODE) on the live page's server.
int exec_live_view(const std::vector<std::string>& args) {
  const char* env = std::getenv("TELEOP_NODE");
  const std::string node = env != nullptr && *env != '\0' ? env : "node";
  const std::string server = (live_view_dir() / "server.mjs").string();
  std::vector<char*> argv{const_cast<char*>(node.c_str()), const_cast<char*>(server.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execvp(node.c_str(), argv.data());
  std::cerr << "teleop view: cannot run " << node << " (Node.js; deploy/setup installs it): " << std::strerror(errno)
            << "\n";
  return 127;
}

/// `teleop hosts ...`: the source tree's deploy/hosts (namespace hosts on one machine, docs/hosts.md);
/// an installed tree has no such script, and says so.
int exec_hosts(const std::vector<std::string>& args) {
  const std::string script = hosts_script().string();
  std::vector<char*> argv{const_cast<char*>(script.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(script.c_str(), argv.data());
  std::cerr << "teleop hosts: cannot run " << script << " (namespace hosts need the source tree's deploy/hosts): "
            << std::strerror(errno) << "\n";
  return 127;
}

/// The run a topic command looks at: --run ID (its run.json), or --domain and --partition.
struct TargetOptions {
  std::string run_id, partition, runs_root = "runs";
  int domain = -1;
  void add(CLI::App* cmd) {
    cmd->add_option("--run", run_id, "the run's id (its folder under --runs-root has the run.json the launcher writes)");
    cmd->add_option("--partition", partition, "the run's DDS partition (its run id), with --domain");
    cmd->add_option("--domain", domain, "the run's DDS domain id")->check(CLI::Range(0, 232));
    cmd->add_option("--runs-root", runs_root, "where the run folders are")->capture_default_str();
  }
  RunTarget resolve() const {
    if (!run_id.empty()) {
      const auto r = read_run(runs_root, run_id);
      return {domain >= 0 ? domain : r.domain, r.partition, r.time_mode};
    }
    if (partition.empty() || domain < 0)
      throw CLI::ValidationError("--run", "give --run ID, or --domain and --partition");
    return {domain, partition};
  }
};

/// The subcommands that hand over to another tool.
struct ToolCommands {
  CLI::App *run = nullptr, *check = nullptr, *schema = nullptr, *agent = nullptr, *hosts = nullptr, *record = nullptr;
  std::string check_file;
};

void add_tool_commands(CLI::App& app, ToolCommands& t) {
  const auto pass_through = [&](const char* name, const char* what) {
    auto* c = app.add_subcommand(name, what);
    c->prefix_command();
    c->allow_extras();
    c->set_help_flag();  // --help goes to the tool itself
    return c;
  };
  t.run = pass_through("run", "run a scenario: teleop_launch SCENARIO [options] (teleop run --help lists them)");
  t.check = app.add_subcommand("check", "load and validate a scenario: teleop_launch SCENARIO --check");
  t.check->add_option("scenario", t.check_file, "scenario file")->required();
  t.schema = app.add_subcommand("schema", "print the JSON Schema of scenario files: teleop_launch --schema");
  t.agent = pass_through("agent", "run the host agent of runs over several hosts: teleop_agent [options]");
  t.hosts = pass_through("hosts", "namespace hosts on one machine: deploy/hosts up N | down | exec HOST CMD | list (docs/hosts.md)");
  t.record = pass_through("record", "record a run's DDS traffic into MCAP: teleop_record [options] (docs/recording.md)");
}

/// The chosen tool's exit code (it replaced this process unless it could not start), or nothing.
std::optional<int> dispatch_tools(const ToolCommands& t) {
  if (*t.run) return exec_tool("teleop_launch", t.run->remaining());
  if (*t.check) return exec_tool("teleop_launch", {t.check_file, "--check"});
  if (*t.schema) return exec_tool("teleop_launch", {"--schema"});
  if (*t.agent) return exec_tool("teleop_agent", t.agent->remaining());
  if (*t.record) return exec_tool("teleop_record", t.record->remaining());
  if (*t.hosts) return exec_hosts(t.hosts->remaining());
  return std::nullopt;
}

/// `teleop runs` and `teleop topic list | echo | hz | delay`.
struct TopicCommands {
  CLI::App *runs = nullptr, *list = nullptr, *echo = nullptr, *hz = nullptr, *delay = nullptr;
  TopicOptions opt;
  std::optional<int> runs_domain;
  std::string runs_root = "runs", name;
  std::vector<std::string> echo_topics;
  TargetOptions target;
};

void add_topic_commands(CLI::App& app, TopicCommands& t) {
  t.runs = app.add_subcommand("runs", "the run folders with their run.json, or the runs live on a domain");
  t.runs->add_option("--domain", t.runs_domain, "list the runs (partitions) with writers on this DDS domain");
  t.runs->add_option("--runs-root", t.runs_root, "where the run folders are")->capture_default_str();
  t.runs->add_option("--discovery", t.opt.discovery_s, "seconds of discovery")->capture_default_str();
  auto* topic = app.add_subcommand("topic", "a live run's topics");
  topic->require_subcommand(1);
  t.list = topic->add_subcommand("list", "every topic of the run: name, type, writers");
  t.echo = topic->add_subcommand("echo", "each sample of TOPIC (or of several topics) as a JSON line");
  t.hz = topic->add_subcommand("hz", "rate, period spread and gaps of TOPIC (like ros2 topic hz)");
  t.delay = topic->add_subcommand("delay", "arrival minus source stamp of TOPIC (like ros2 topic delay)");
  for (auto* c : {t.list, t.echo, t.hz, t.delay}) {
    t.target.add(c);
    c->add_option("--discovery", t.opt.discovery_s, "seconds to wait for the run's writers")->capture_default_str();
  }
  t.echo->add_option("topic", t.echo_topics, "the DDS topics, e.g. slave/measured_js master/measured_cp")->required();
  t.echo->add_option("--every", t.opt.every, "print one sample in N per topic (the first one included)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  t.echo->add_option("--count", t.opt.count, "stop after this many samples (0: no limit)")->capture_default_str();
  for (auto* c : {t.hz, t.delay}) {
    c->add_option("topic", t.name, "the DDS topic, e.g. slave/measured_js")->required();
    c->add_option("--window", t.opt.window, "samples in the sliding window")->capture_default_str();
    c->add_option("--report", t.opt.report_s, "seconds between reports")->capture_default_str();
  }
  for (auto* c : {t.echo, t.hz, t.delay})
    c->add_option("--duration", t.opt.duration_s, "stop after this many seconds (0: at Ctrl-C)")->capture_default_str();
}

std::optional<int> dispatch_topics(const TopicCommands& t) {
  if (*t.runs) return list_runs(t.runs_domain, t.runs_root, t.opt, std::cout);
  if (!*t.list && !*t.echo && !*t.hz && !*t.delay) return std::nullopt;
  const RunTarget where = t.target.resolve();
  if (*t.list) return topic_list(where, t.opt, std::cout);
  if (*t.echo) return topic_echo(where, t.echo_topics, t.opt, std::cout);
  if (*t.hz) return topic_hz(where, t.name, t.opt, std::cout);
  if (where.time_mode == "lockstep") {
    // Its source stamps are simulated times: arrival minus stamp would be a wall-clock artefact.
    std::cerr << "teleop topic delay: run " << where.partition
              << " is in lockstep: its stamps are simulated time, so arrival minus stamp is no delay "
                 "(docs/time.md); summary.json's `delay` has the run's injected, measured and estimated delays\n";
    return 2;
  }
  return topic_delay(where, t.name, t.opt, std::cout);
}

/// `teleop view`.
struct ViewCommand {
  CLI::App* cmd = nullptr;
  TargetOptions target;
  int port = 8765;
  long every = 10;
  double linger_s = 2, discovery_s = 1;
};

void add_view_command(CLI::App& app, ViewCommand& v) {
  v.cmd = app.add_subcommand("view", "serve a live page of the run on 127.0.0.1 while it lasts (docs/live_view.md)");
  v.target.add(v.cmd);
  v.cmd->add_option("--port", v.port, "the page's TCP port on 127.0.0.1")->capture_default_str()->check(CLI::Range(1, 65535));
  v.cmd->add_option("--every", v.every, "take one sample in N of each topic (teleop topic echo --every)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  v.cmd->add_option("--linger", v.linger_s, "seconds the page stays served after the run ended (--run only)")
      ->capture_default_str();
  v.cmd->add_option("--discovery", v.discovery_s, "seconds to wait for the run's writers")->capture_default_str();
}

std::optional<int> dispatch_view(const ViewCommand& v) {
  if (!*v.cmd) return std::nullopt;
  const RunTarget w = v.target.resolve();
  std::vector<std::string> args{"--teleop", (teleop::process::own_bin_dir() / "teleop").string(),
                                "--domain", std::to_string(w.domain), "--partition", w.partition,
                                "--port", std::to_string(v.port), "--every", std::to_string(v.every),
                                "--discovery", std::to_string(v.discovery_s), "--linger", std::to_string(v.linger_s)};
  if (!v.target.run_id.empty())
    args.insert(args.end(), {"--run-dir", std::filesystem::absolute(std::filesystem::path(v.target.runs_root) / v.target.run_id).string()});
  return exec_live_view(args);
}

/// `teleop replay`.
struct ReplayCommand {
  CLI::App* cmd = nullptr;
  TargetOptions target;
  std::string file;
  ReplayOptions opt;
};

void add_replay_command(CLI::App& app, ReplayCommand& r) {
  r.cmd = app.add_subcommand("replay", "publish a recording's samples again at their recorded pace (docs/recording.md#replay)");
  r.cmd->add_option("file", r.file, "the recording: traffic.mcap of a run, or of teleop record")->required()->check(CLI::ExistingFile);
  r.target.add(r.cmd);
  r.cmd->add_option("--topics", r.opt.topics, "the topics to replay (default: every recorded topic but the run's machinery)");
  r.cmd->add_option("--speed", r.opt.speed, "pace against the recording's")->capture_default_str()->check(CLI::PositiveNumber);
  r.cmd->add_option("--wait-readers", r.opt.wait_readers_s, "seconds to wait for a reader on every topic before the first sample")
      ->capture_default_str();
  r.cmd->add_option("--qos", r.opt.qos, "the writers' QoS profile (docs/topics.md)")
      ->capture_default_str()
      ->check(CLI::IsMember(teleop::dds::qos_profile_names()));
}

std::optional<int> dispatch_replay(const ReplayCommand& r) {
  if (!*r.cmd) return std::nullopt;
  return replay_recording(r.file, r.target.resolve(), r.opt, std::cout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"teleop: runs teleoperation scenarios and looks at live runs (docs/cli.md)", "teleop"};
  app.require_subcommand(1);
  ToolCommands tools;
  TopicCommands topics;
  ViewCommand view;
  ReplayCommand replay;
  add_tool_commands(app, tools);
  add_topic_commands(app, topics);
  add_view_command(app, view);
  add_replay_command(app, replay);
  CLI11_PARSE(app, argc, argv);
  try {
    if (auto code = dispatch_tools(tools)) return *code;
    if (auto code = dispatch_topics(topics)) return *code;
    if (auto code = dispatch_view(view)) return *code;
    if (auto code = dispatch_replay(replay)) return *code;
  } catch (const CLI::Error& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "teleop: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
