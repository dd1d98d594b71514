#include "launcher_watchdog.hpp"

#include <signal.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace teleop::agent {

namespace {
/// How often the silence is checked: small against the 2 s of --launcher-timeout.
constexpr auto kPeriod = std::chrono::milliseconds(20);

// Through syscall(): Debian 12's glibc 2.36 declares these in <sys/pidfd.h> without extern "C".
int pidfd_open(pid_t pid) { return static_cast<int>(::syscall(SYS_pidfd_open, pid, 0)); }
void pidfd_send_signal(int pidfd, int sig) { ::syscall(SYS_pidfd_send_signal, pidfd, sig, nullptr, 0); }
}  // namespace

LauncherWatchdog::LauncherWatchdog(Clock::duration timeout, Clock::duration grace)
    : timeout_(timeout), grace_(grace), thread_([this] { loop(); }) {}

LauncherWatchdog::~LauncherWatchdog() {
  {
    std::lock_guard lock(m_);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
  disarm();
}

void LauncherWatchdog::arm() {
  std::lock_guard lock(m_);
  armed_ = true;
  last_heard_ = Clock::now();
  fired_at_.reset();
}

void LauncherWatchdog::heard() {
  std::lock_guard lock(m_);
  last_heard_ = Clock::now();
}

void LauncherWatchdog::watch(pid_t pid, std::filesystem::path last_file) {
  const int fd = pidfd_open(pid);
  if (fd < 0) return;  // already gone, or a kernel without pidfds: the agent's loop still stops it
  std::lock_guard lock(m_);
  services_.push_back({fd, std::move(last_file), false});
}

std::optional<LauncherWatchdog::Clock::duration> LauncherWatchdog::disarm() {
  std::lock_guard lock(m_);
  armed_ = false;
  for (const auto& s : services_) ::close(s.pidfd);
  services_.clear();
  if (!fired_at_) return std::nullopt;
  return fired_silence_;
}

bool LauncherWatchdog::fired() {
  std::lock_guard lock(m_);
  return fired_at_.has_value();
}

void LauncherWatchdog::signal_all(int sig) {
  for (auto& s : services_) {
    if (s.killed) continue;
    pidfd_send_signal(s.pidfd, sig);  // ESRCH for one that has ended
    s.killed = sig == SIGKILL;
  }
}

void LauncherWatchdog::kill_finished() {
  for (auto& s : services_) {
    std::error_code ec;
    const auto written = std::filesystem::last_write_time(s.last_file, ec);
    // File times are coarse (the kernel's tick, a few ms behind): a file stamped up to a second before
    // the SIGTERM was written for it, or at the service's own end just before, either way its last.
    if (s.killed || ec || written < fired_file_time_ - std::chrono::seconds(1)) continue;
    pidfd_send_signal(s.pidfd, SIGKILL);
    s.killed = true;
  }
}

void LauncherWatchdog::loop() {
  std::unique_lock lock(m_);
  while (!quit_) {
    cv_.wait_for(lock, kPeriod);
    if (!armed_ || quit_) continue;
    const auto now = Clock::now();
    if (!fired_at_ && now - last_heard_ > timeout_) {
      fired_file_time_ = std::filesystem::file_time_type::clock::now();
      signal_all(SIGTERM);
      fired_at_ = now;
      fired_silence_ = now - last_heard_;
    } else if (fired_at_ && now - *fired_at_ > grace_) {
      signal_all(SIGKILL);
    } else if (fired_at_) {
      kill_finished();
    }
  }
}

}  // namespace teleop::agent
