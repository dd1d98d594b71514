#include "process/realtime_priority.hpp"

#include <dirent.h>
#include <sched.h>
#include <sys/types.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace teleop::process {
namespace {

std::vector<pid_t> own_threads() {
  std::vector<pid_t> tids;
  if (DIR* d = ::opendir("/proc/self/task")) {
    while (const dirent* e = ::readdir(d))
      if (e->d_name[0] != '.') tids.push_back(static_cast<pid_t>(std::atoi(e->d_name)));
    ::closedir(d);
  }
  return tids;
}

/// Sets `policy` at `priority` on every thread; the first failure, or nothing. A thread that ended
/// meanwhile (ESRCH) is not a failure.
std::optional<std::string> set_all_threads(int policy, int priority) {
  sched_param param{};
  param.sched_priority = priority;
  for (pid_t tid : own_threads()) {
    if (::sched_setscheduler(tid, policy, &param) == 0 || errno == ESRCH) continue;
    return "sched_setscheduler(thread " + std::to_string(tid) + ", " +
           (policy == SCHED_FIFO ? "SCHED_FIFO, " + std::to_string(priority) : std::string("SCHED_OTHER")) +
           "): " + std::strerror(errno);
  }
  return std::nullopt;
}

}  // namespace

int supervisor_priority(int highest_service_priority) {
  return highest_service_priority <= 0 ? 0 : std::min(highest_service_priority + 1, 99);
}

ScopedRealtimePriority::ScopedRealtimePriority(int priority) : priority_(priority) {
  if (priority_ <= 0) return;
  problem_ = set_all_threads(SCHED_FIFO, priority_);
  granted_ = !problem_;
  if (problem_) set_all_threads(SCHED_OTHER, 0);  // not half raised
}

ScopedRealtimePriority::~ScopedRealtimePriority() {
  if (granted_) set_all_threads(SCHED_OTHER, 0);
}

}  // namespace teleop::process
