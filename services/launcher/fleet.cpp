#include "fleet.hpp"

#include <algorithm>
#include <csignal>

namespace teleop::launcher {

void Fleet::refresh() {
  all_ = local_.children();
  if (remote_) all_.insert(all_.end(), remote_->children().begin(), remote_->children().end());
}

const ChildInfo& Fleet::spawn(const ProcessSpec& spec) {
  const ChildInfo& c = local_.spawn(spec);
  refresh();
  return c;
}

const ChildInfo& Fleet::restart_local(ProcessSpec spec) {
  const auto& children = local_.children();
  for (std::size_t i = children.size(); i-- > 0;) {
    if (children[i].name == spec.name && !children[i].replaced) {
      local_.mark_replaced(i);
      break;
    }
  }
  spec.append_log = true;
  spec.args.emplace_back("--rejoin");
  return spawn(spec);
}

void Fleet::poll(std::chrono::milliseconds timeout) {
  if (remote_) {
    // Both are watched: the local children without waiting, the agents for the timeout.
    local_.poll(std::chrono::milliseconds(0));
    remote_->poll(timeout);
  } else {
    local_.poll(timeout);
  }
  refresh();
}

bool Fleet::wait_all_exited(std::chrono::milliseconds timeout, const std::function<bool()>& keep_going) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  poll(std::chrono::milliseconds(0));
  while (!all_exited()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    if (keep_going && !keep_going()) return false;
    poll(std::min(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now),
                  std::chrono::milliseconds(50)));
  }
  return true;
}

void Fleet::terminate_all(std::chrono::milliseconds grace) {
  if (remote_) {
    // SIGTERM everywhere first, so the hosts' services stop together with the local ones.
    local_.signal_all(SIGTERM);
    remote_->stop(grace);
  }
  local_.terminate_all(grace);
  refresh();
}

}  // namespace teleop::launcher
