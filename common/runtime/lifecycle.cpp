#include "runtime/lifecycle.hpp"

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "runfolder/schema.hpp"

namespace teleop::runtime {

void Lifecycle::require(State expected, const char* transition) const {
  if (state_ != expected)
    throw std::logic_error(std::string("lifecycle: ") + transition + " needs state " +
                           std::string(to_name(expected)) + " (got '" + std::string(to_name(state_)) + "')");
}

ServiceNode& Lifecycle::configure(const NodeMaker& make_node) {
  require(State::unconfigured, "configure");
  auto node = make_node();
  if (!node) throw std::logic_error("lifecycle: configure: the node maker returned no node");
  node_ = std::move(node);
  state_ = State::inactive;
  return *node_;
}

ServiceNode& Lifecycle::node() const {
  if (!node_) throw std::logic_error("lifecycle: no node before configure");
  return *node_;
}

void Lifecycle::activate(const RunWindow& run) {
  require(State::inactive, "activate");
  node_->activate(run);
  state_ = State::active;
}

bool Lifecycle::tick(const Tick& tick) {
  // Checked without throwing: this is the loop's path.
  if (state_ != State::active || ended_by_node_) return false;
  switch (node_->tick(tick)) {
    case TickStatus::ok: ++ok_ticks_; return true;
    case TickStatus::error:
      ++error_ticks_;
      if (!first_error_tick_) first_error_tick_ = tick.index;
      return true;
    case TickStatus::deactivate: ended_by_node_ = true; return false;
  }
  return true;
}

void Lifecycle::deactivate() {
  require(State::active, "deactivate");
  node_->deactivate();
  state_ = State::inactive;
}

nlohmann::json Lifecycle::finish() {
  require(State::inactive, "finish");
  nlohmann::json report = node_->finish();
  state_ = State::finished;
  report[runfolder::loop::ticks_by_status] = {{std::string(to_name(TickStatus::ok)), ok_ticks_},
                               {std::string(to_name(TickStatus::error)), error_ticks_},
                               {std::string(to_name(TickStatus::deactivate)), ended_by_node_ ? 1 : 0}};
  if (first_error_tick_) report[runfolder::loop::first_error_tick] = *first_error_tick_;
  report[runfolder::loop::ended_by_node] = ended_by_node_;
  return report;
}

int64_t Lifecycle::run(TickLoop& loop, const RunWindow& run, const std::atomic<bool>& stop) {
  activate(run);
  // The loop polls one flag: it is set by the outside stop (signal, RUN_STOP) or by a DEACTIVATE tick.
  std::atomic<bool> end{stop.load()};
  const int64_t ran = loop.run(run.start_time_ns, run.duration_s, end, [&](const Tick& t) {
    if (!tick(t) || stop.load(std::memory_order_relaxed)) end.store(true, std::memory_order_relaxed);
  });
  deactivate();
  return ran;
}

}  // namespace teleop::runtime
