#pragma once
/// Supervision of the service processes of one run: start, watch their stdout protocol lines
/// ("READY <name>", "DONE <name>"), reap their exits, and stop them so that nothing is left running.
///
/// Each child runs in its own process group (so a terminal's Ctrl-C reaches only the launcher,
/// which forwards it deliberately, and signals reach grandchildren too) and gets
/// PR_SET_PDEATHSIG(SIGTERM), so it is stopped even if the launcher itself is killed.
/// It starts at SCHED_OTHER even when its supervisor runs SCHED_FIFO (realtime_priority.hpp).
/// No DDS in here. Used by the launcher (its host) and the host agents (theirs).
#include <sys/resource.h>
#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace teleop::process {

/// A child could not be started (what() names it and the reason).
class SupervisorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How to start one child.
struct ProcessSpec {
  std::string name;                  ///< service name (for messages)
  std::filesystem::path executable;  ///< absolute path
  std::vector<std::string> args;     ///< arguments after argv[0]
  std::filesystem::path log_file;    ///< receives stderr and the non-protocol stdout lines (truncated)
  /// "NAME=value" entries that replace or add to the environment it inherits.
  std::vector<std::string> env;
  /// Keep what the log holds and append to it (a service started again during its run).
  bool append_log = false;
  /// Disk space reserved beyond the log's end when it is opened (fallocate KEEP_SIZE) [bytes], so
  /// that what the child says reaches the log even once its filesystem is full (a service that
  /// cannot write its CSV says why). 0: none. Best effort: a filesystem without fallocate gets none.
  std::uint64_t log_reserve_bytes = 0;
};

/// How a child ended.
struct ExitStatus {
  bool signaled = false;  ///< true: killed by `signal`; false: exited with `code`
  int code = 0;
  int signal = 0;
  /// Not known: the child ran on another host whose agent was lost (`lost` says why).
  std::string lost;
  [[nodiscard]] bool success() const { return lost.empty() && !signaled && code == 0; }
  /// "exit code 3" or "killed by signal 11 (Segmentation fault)".
  [[nodiscard]] std::string describe() const;
};

/// What a child used of its host over its whole life (its own figures, from wait4 when it was reaped).
struct ResourceUsage {
  double cpu_s = 0.0;        ///< user + system CPU time [s] (ru_utime + ru_stime)
  long max_rss_kib = 0;      ///< peak resident set size [KiB] (ru_maxrss)
  double wall_s = 0.0;       ///< from its start to its exit [s]
  /// cpu_s / wall_s: the mean number of cores it kept busy (1 = one core all the time); 0 if wall_s <= 0.
  [[nodiscard]] double cpu_share() const { return wall_s > 0.0 ? cpu_s / wall_s : 0.0; }
};

/// The usage of a reaped child from its rusage (as wait4 fills it) and its life time [s].
ResourceUsage resource_usage_of(const struct rusage& usage, double wall_s);

/// What the supervisor knows about one child.
struct ChildInfo {
  std::string name;
  std::string host;                  ///< the host it runs on ("" = this one)
  pid_t pid = -1;                    ///< on its host (-1 until a remote agent has started it)
  std::filesystem::path log_file;
  std::chrono::steady_clock::time_point started;
  std::optional<std::chrono::steady_clock::time_point> ready_at;  ///< when "READY" was read
  bool done = false;                 ///< "DONE" was read
  std::optional<ExitStatus> exit;    ///< set once reaped
  /// Set once reaped; a remote child's comes with its agent's exit report (absent if the agent is
  /// older than this field or its host was lost).
  std::optional<ResourceUsage> usage;
  bool signalled_by_us = false;      ///< we sent it SIGTERM/SIGKILL
  std::vector<std::string> log_tail; ///< remote children: the last lines of its log, from its agent
  /// A later start of the same service took over (a restart): this entry is history.
  bool replaced = false;
  [[nodiscard]] bool ready() const { return ready_at.has_value(); }
  [[nodiscard]] bool alive() const { return !exit.has_value(); }
};

/// Whether every child printed READY / has exited; how many are alive; names of those not READY.
/// Replaced children (restarted services' earlier lives) are left out of all_ready and not_ready.
bool all_ready(const std::vector<ChildInfo>& children);
bool all_exited(const std::vector<ChildInfo>& children);
std::size_t alive_count(const std::vector<ChildInfo>& children);
std::vector<std::string> not_ready(const std::vector<ChildInfo>& children);

/// Starts and supervises child processes. Not thread-safe; one instance per run.
/// The destructor stops every child still running (SIGTERM, then SIGKILL) and reaps it.
class Supervisor {
 public:
  /// Called for each stdout line of a child (protocol lines included), e.g. for echoing.
  using LineCallback = std::function<void(const ChildInfo& child, const std::string& line)>;

  Supervisor() = default;
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;
  ~Supervisor();

  /// Starts a child: stdin from /dev/null, stdout to a pipe read by poll(), stderr to spec.log_file.
  /// Throws SupervisorError if the log cannot be created or the program cannot be executed
  /// (the exec failure is reported synchronously, the child is reaped).
  const ChildInfo& spawn(const ProcessSpec& spec);

  /// Waits up to `timeout` for output or exits (returns early on any event or on a signal),
  /// reads every complete stdout line and reaps exited children.
  void poll(std::chrono::milliseconds timeout);

  [[nodiscard]] const std::vector<ChildInfo>& children() const { return children_; }
  [[nodiscard]] bool all_ready() const { return process::all_ready(children_); }
  [[nodiscard]] bool all_exited() const { return process::all_exited(children_); }
  [[nodiscard]] std::size_t alive_count() const { return process::alive_count(children_); }
  /// Names of the children that have not printed READY.
  [[nodiscard]] std::vector<std::string> not_ready() const { return process::not_ready(children_); }

  /// Marks children()[index] replaced (a restart of its service follows it).
  void mark_replaced(std::size_t index) { children_.at(index).replaced = true; }

  /// Sends `sig` to the process group of every child still alive.
  void signal_all(int sig);

  /// Polls until every child has exited or `timeout` passes; returns whether all have exited.
  /// `keep_going` (optional) is checked every poll; returning false ends the wait early.
  bool wait_all_exited(std::chrono::milliseconds timeout, const std::function<bool()>& keep_going = {});

  /// Stops everything: SIGTERM to the living children, up to `grace` to exit, then SIGKILL and
  /// wait until each is reaped. Afterwards no child is running.
  void terminate_all(std::chrono::milliseconds grace);

  void set_line_callback(LineCallback cb) { on_line_ = std::move(cb); }

 private:
  struct Io {
    int out_fd = -1;   // read end of the child's stdout pipe (-1 once at EOF)
    int log_fd = -1;   // our append handle on the child's log
    std::string partial;
  };
  void drain(std::size_t i);
  void handle_line(std::size_t i, const std::string& line);
  void reap();
  /// Sets a reaped child's exit and usage (`status`, `usage` as wait4 returned them).
  static void record_exit(ChildInfo& c, int status, const struct rusage& usage);

  std::vector<ChildInfo> children_;
  std::vector<Io> io_;
  LineCallback on_line_;
};

/// The last `n` lines of a text file (empty if it cannot be read).
std::vector<std::string> tail_lines(const std::filesystem::path& file, std::size_t n);

}  // namespace teleop::process
