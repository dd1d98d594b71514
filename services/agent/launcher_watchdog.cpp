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
  killed_ = false;
}

void LauncherWatchdog::heard() {
  std::lock_guard lock(m_);
  last_heard_ = Clock::now();
}

void LauncherWatchdog::watch(pid_t pid) {
  const int fd = pidfd_open(pid);
  if (fd < 0) return;  // already gone, or a kernel without pidfds: the agent's loop still stops it
  std::lock_guard lock(m_);
  pidfds_.push_back(fd);
}

std::optional<LauncherWatchdog::Clock::duration> LauncherWatchdog::disarm() {
  std::lock_guard lock(m_);
  armed_ = false;
  for (const int fd : pidfds_) ::close(fd);
  pidfds_.clear();
  if (!fired_at_) return std::nullopt;
  return fired_silence_;
}

bool LauncherWatchdog::fired() {
  std::lock_guard lock(m_);
  return fired_at_.has_value();
}

void LauncherWatchdog::signal_all(int sig) {
  for (const int fd : pidfds_) pidfd_send_signal(fd, sig);  // ESRCH for one that has ended
}

void LauncherWatchdog::loop() {
  std::unique_lock lock(m_);
  while (!quit_) {
    cv_.wait_for(lock, kPeriod);
    if (!armed_ || quit_) continue;
    const auto now = Clock::now();
    if (!fired_at_ && now - last_heard_ > timeout_) {
      signal_all(SIGTERM);
      fired_at_ = now;
      fired_silence_ = now - last_heard_;
    } else if (fired_at_ && !killed_ && now - *fired_at_ > grace_) {
      signal_all(SIGKILL);
      killed_ = true;
    }
  }
}

}  // namespace teleop::agent
