#include "process/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <deque>
#include <fstream>
#include <thread>

extern char** environ;

namespace teleop::process {
namespace {

std::string errno_text(int e) { return std::string(std::strerror(e)); }

/// How a child ended, from waitpid's status.
ExitStatus exit_status_of(int status) {
  ExitStatus es;
  if (WIFSIGNALED(status)) {
    es.signaled = true;
    es.signal = WTERMSIG(status);
  } else {
    es.code = WEXITSTATUS(status);
  }
  return es;
}

/// Reaps child `pid` (blocking unless WNOHANG is in `options`) with its resource usage; returns
/// waitpid's result (pid, 0 or -1).
pid_t reap_with_usage(pid_t pid, int options, int& status, struct rusage& usage) {
  pid_t r;
  do {
    r = ::wait4(pid, &status, options, &usage);
  } while (r < 0 && errno == EINTR);
  return r;
}

double seconds_of(const timeval& t) { return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6; }

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

ResourceUsage resource_usage_of(const struct rusage& usage, double wall_s) {
  ResourceUsage u;
  u.cpu_s = seconds_of(usage.ru_utime) + seconds_of(usage.ru_stime);
  u.max_rss_kib = usage.ru_maxrss;  // KiB on Linux
  u.wall_s = wall_s;
  return u;
}

std::string ExitStatus::describe() const {
  if (!lost.empty()) return lost;
  if (signaled) {
    const char* s = ::strsignal(signal);
    return "killed by signal " + std::to_string(signal) + (s ? std::string(" (") + s + ")" : std::string());
  }
  return "exit code " + std::to_string(code);
}

Supervisor::~Supervisor() {
  terminate_all(std::chrono::milliseconds(2000));
  for (auto& io : io_) {
    close_fd(io.out_fd);
    close_fd(io.log_fd);
  }
}

const ChildInfo& Supervisor::spawn(const ProcessSpec& spec) {
  // Everything the child needs is prepared before fork(): after it, the child may only make
  // async-signal-safe calls (the launcher has DDS threads).
  std::vector<std::string> argv_s;
  argv_s.push_back(spec.executable.string());
  argv_s.insert(argv_s.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string exe = spec.executable.string();
  std::vector<std::string> env_s;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const auto name = entry.substr(0, entry.find('=') + 1);
    const bool replaced = std::any_of(spec.env.begin(), spec.env.end(),
                                      [&](const std::string& o) { return o.rfind(name, 0) == 0; });
    if (!replaced) env_s.push_back(entry);
  }
  env_s.insert(env_s.end(), spec.env.begin(), spec.env.end());
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);

  const int log_fd =
      ::open(spec.log_file.c_str(), O_WRONLY | O_CREAT | (spec.append_log ? 0 : O_TRUNC) | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0)
    throw SupervisorError(spec.name + ": cannot create log " + spec.log_file.string() + ": " + errno_text(errno));
  if (spec.log_reserve_bytes > 0) {
    struct stat st {};
    if (::fstat(log_fd, &st) == 0)
      ::fallocate(log_fd, FALLOC_FL_KEEP_SIZE, st.st_size, static_cast<off_t>(spec.log_reserve_bytes));
  }
  int out[2];
  int err[2];  // exec failure report: the child writes errno, a successful exec closes it (CLOEXEC)
  if (::pipe2(out, O_CLOEXEC) != 0) {
    ::close(log_fd);
    throw SupervisorError(spec.name + ": pipe: " + errno_text(errno));
  }
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(log_fd);
    ::close(out[0]);
    ::close(out[1]);
    throw SupervisorError(spec.name + ": pipe: " + errno_text(errno));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    for (int fd : {log_fd, out[0], out[1], err[0], err[1]}) ::close(fd);
    throw SupervisorError(spec.name + ": fork: " + errno_text(e));
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the launcher died before prctl
    // Default signal handling and an empty mask for the service.
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    for (int s : {SIGINT, SIGTERM, SIGPIPE, SIGCHLD, SIGHUP}) ::sigaction(s, &dfl, nullptr);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    // Normal scheduling, whatever the supervisor runs at (realtime_priority.hpp): a service takes
    // its own realtime_priority itself.
    sched_param normal{};
    ::sched_setscheduler(0, SCHED_OTHER, &normal);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::dup2(out[1], 1);
    ::dup2(log_fd, 2);
    ::execve(exe.c_str(), argv.data(), envp.data());
    const int e = errno;
    [[maybe_unused]] auto n = ::write(err[1], &e, sizeof e);
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from the parent, so the group exists before we might signal it
  ::close(out[1]);
  ::close(err[1]);
  int child_errno = 0;
  ssize_t n;
  do {
    n = ::read(err[0], &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  ::close(err[0]);
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    ::close(out[0]);
    ::close(log_fd);
    throw SupervisorError(spec.name + ": cannot execute " + exe + ": " + errno_text(child_errno));
  }
  ::fcntl(out[0], F_SETFL, ::fcntl(out[0], F_GETFL) | O_NONBLOCK);

  ChildInfo c;
  c.name = spec.name;
  c.pid = pid;
  c.log_file = spec.log_file;
  c.started = std::chrono::steady_clock::now();
  children_.push_back(std::move(c));
  io_.push_back(Io{out[0], log_fd, {}});
  return children_.back();
}

void Supervisor::handle_line(std::size_t i, const std::string& line) {
  ChildInfo& c = children_[i];
  const auto space = line.find(' ');
  const std::string word = line.substr(0, space);
  if (word == "READY") {
    if (!c.ready_at) c.ready_at = std::chrono::steady_clock::now();
  } else if (word == "DONE") {
    c.done = true;
  } else if (io_[i].log_fd >= 0) {
    const std::string entry = "[stdout] " + line + "\n";
    [[maybe_unused]] auto n = ::write(io_[i].log_fd, entry.data(), entry.size());
  }
  if (on_line_) on_line_(c, line);
}

void Supervisor::drain(std::size_t i) {
  Io& io = io_[i];
  char buf[4096];
  while (io.out_fd >= 0) {
    const ssize_t n = ::read(io.out_fd, buf, sizeof buf);
    if (n > 0) {
      io.partial.append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = io.partial.find('\n')) != std::string::npos) {
        std::string line = io.partial.substr(0, nl);
        io.partial.erase(0, nl + 1);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        handle_line(i, line);
      }
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    // EOF (or a read error): a last unterminated line still counts.
    if (!io.partial.empty()) {
      handle_line(i, io.partial);
      io.partial.clear();
    }
    close_fd(io.out_fd);
  }
}

void Supervisor::record_exit(ChildInfo& c, int status, const struct rusage& usage) {
  c.exit = exit_status_of(status);
  c.usage = resource_usage_of(usage, std::chrono::duration<double>(std::chrono::steady_clock::now() - c.started).count());
}

void Supervisor::reap() {
  for (std::size_t i = 0; i < children_.size(); ++i) {
    ChildInfo& c = children_[i];
    if (c.exit) continue;
    int status = 0;
    struct rusage usage {};
    if (reap_with_usage(c.pid, WNOHANG, status, usage) != c.pid) continue;
    drain(i);  // whatever it printed before exiting (e.g. DONE) is in the pipe
    record_exit(c, status, usage);
  }
}

void Supervisor::poll(std::chrono::milliseconds timeout) {
  std::vector<pollfd> fds;
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < io_.size(); ++i) {
    if (io_[i].out_fd < 0) continue;
    fds.push_back({io_[i].out_fd, POLLIN, 0});
    idx.push_back(i);
  }
  // Exits are not fds: with no pipes left (or children that closed stdout) fall back to short sleeps.
  const auto wait = fds.empty() || fds.size() < alive_count() ? std::min(timeout, std::chrono::milliseconds(20))
                                                             : timeout;
  if (fds.empty()) {
    if (wait.count() > 0) std::this_thread::sleep_for(wait);
  } else {
    const int r = ::poll(fds.data(), fds.size(), static_cast<int>(wait.count()));
    if (r > 0)
      for (std::size_t k = 0; k < fds.size(); ++k)
        if (fds[k].revents != 0) drain(idx[k]);
  }
  reap();
}

bool all_ready(const std::vector<ChildInfo>& children) {
  return std::all_of(children.begin(), children.end(), [](const ChildInfo& c) { return c.replaced || c.ready(); });
}

bool all_exited(const std::vector<ChildInfo>& children) {
  return std::all_of(children.begin(), children.end(), [](const ChildInfo& c) { return !c.alive(); });
}

std::size_t alive_count(const std::vector<ChildInfo>& children) {
  return static_cast<std::size_t>(
      std::count_if(children.begin(), children.end(), [](const ChildInfo& c) { return c.alive(); }));
}

std::vector<std::string> not_ready(const std::vector<ChildInfo>& children) {
  std::vector<std::string> out;
  for (const auto& c : children)
    if (!c.replaced && !c.ready()) out.push_back(c.name);
  return out;
}

void Supervisor::signal_all(int sig) {
  reap();
  for (auto& c : children_) {
    if (!c.alive()) continue;
    c.signalled_by_us = true;
    // The child leads its own group; an un-reaped pid cannot be reused, so this is safe.
    if (::kill(-c.pid, sig) != 0) ::kill(c.pid, sig);
  }
}

bool Supervisor::wait_all_exited(std::chrono::milliseconds timeout, const std::function<bool()>& keep_going) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  reap();
  while (!all_exited()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    if (keep_going && !keep_going()) return false;
    poll(std::min(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now),
                  std::chrono::milliseconds(50)));
  }
  return true;
}

void Supervisor::terminate_all(std::chrono::milliseconds grace) {
  reap();
  if (all_exited()) return;
  signal_all(SIGTERM);
  if (wait_all_exited(grace)) return;
  signal_all(SIGKILL);
  // SIGKILL cannot be ignored: block until each is reaped.
  for (std::size_t i = 0; i < children_.size(); ++i) {
    ChildInfo& c = children_[i];
    if (c.exit) continue;
    int status = 0;
    struct rusage usage {};
    reap_with_usage(c.pid, 0, status, usage);
    drain(i);
    record_exit(c, status, usage);
  }
}

std::vector<std::string> tail_lines(const std::filesystem::path& file, std::size_t n) {
  std::ifstream in(file);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    lines.push_back(line);
    if (lines.size() > n) lines.pop_front();
  }
  return {lines.begin(), lines.end()};
}

}  // namespace teleop::process
