#pragma once
/// The lifecycle of a service node (after ros2_control's controller lifecycle), and the state
/// machine that drives a node through it. DDS-free: the DDS wiring of a service lives in its node,
/// the process around it in service_main.
///
///   configure   make the node: its constructor creates its entities and core from the scenario and
///               throws ScenarioError / std::invalid_argument for bad configuration (the state stays
///               unconfigured); the process then asks it which endpoints must match (require_matches)
///   activate    the run starts: called once, before the first tick, with the run's window
///   tick        once per loop period; returns a TickStatus (below) and never throws or allocates
///   deactivate  the loop ended (duration over, RUN_STOP, signal, or a DEACTIVATE tick)
///   finish      closes the node's log and returns its counters for <name>.loop.json
///
///   unconfigured --configure--> inactive --activate--> active --deactivate--> inactive --finish--> finished
///   (finish is also allowed from inactive without a run: stopped before START)
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include <nlohmann/json_fwd.hpp>

#include "core/enum_names.hpp"
#include "runtime/periodic_loop.hpp"

namespace teleop::dds {
class MatchWaiter;
}  // namespace teleop::dds

namespace teleop::runtime {

/// What a tick tells the loop (ros2_control's return_type of update()).
enum class TickStatus {
  ok,          ///< the tick did its work
  error,       ///< the tick could not do its work (counted and reported in loop.json); the run goes on
  deactivate,  ///< the node asks to end the run: the loop stops cleanly after this tick
};

constexpr auto enum_names(TickStatus) {
  return std::array{EnumName{TickStatus::ok, "ok"}, EnumName{TickStatus::error, "error"},
                    EnumName{TickStatus::deactivate, "deactivate"}};
}

/// Where a node is in its lifecycle.
enum class LifecycleState { unconfigured, inactive, active, finished };
constexpr auto enum_names(LifecycleState) {
  return std::array{EnumName{LifecycleState::unconfigured, "unconfigured"},
                    EnumName{LifecycleState::inactive, "inactive"}, EnumName{LifecycleState::active, "active"},
                    EnumName{LifecycleState::finished, "finished"}};
}

/// The run a node is activated for.
struct RunWindow {
  int64_t start_time_ns = 0;  ///< CLOCK_REALTIME of the run's start [ns]
  double duration_s = 0;      ///< run length [s]
};

/// The DDS-facing part of a service: owns its readers, writers, core and CSV log.
class ServiceNode {
 public:
  virtual ~ServiceNode() = default;
  /// Adds every endpoint that must be matched before the run starts (readers need their writers).
  virtual void require_matches(dds::MatchWaiter& waiter) = 0;
  /// The run is about to start (before the first tick). Default: nothing to do.
  virtual void activate(const RunWindow& /*run*/) {}
  /// One loop tick: take inputs, step the core, publish, record a CSV row. Must not throw for bad
  /// input samples (they are rejected and counted) and must not allocate.
  virtual TickStatus tick(const Tick& tick) = 0;
  /// The loop has ended (no more ticks). Default: nothing to do.
  virtual void deactivate() {}
  /// Closes the log and returns the service's counters for <name>.loop.json
  /// ("received", "rejected", and anything service-specific).
  virtual nlohmann::json finish() = 0;
};

/// Drives one node through its lifecycle, refusing out-of-order transitions (std::logic_error), and
/// acts on each tick's status: ERROR ticks are counted, a DEACTIVATE tick ends the run.
class Lifecycle {
 public:
  using State = LifecycleState;

  using NodeMaker = std::function<std::unique_ptr<ServiceNode>()>;

  /// unconfigured -> inactive: makes the node. What the maker throws (bad configuration) passes
  /// through and the state stays unconfigured.
  ServiceNode& configure(const NodeMaker& make_node);
  /// inactive -> active.
  void activate(const RunWindow& run);
  /// Runs one tick of the active node. Returns false once the node asked to end the run
  /// (DEACTIVATE); later calls do not tick the node again. Does not allocate.
  bool tick(const Tick& tick);
  /// active -> inactive (the loop ended).
  void deactivate();
  /// inactive -> finished: the node's report plus "ticks_by_status" {"ok", "error", "deactivate"},
  /// "first_error_tick" (index, if any) and "ended_by_node" (true if a DEACTIVATE ended the run).
  nlohmann::json finish();

  /// Runs the active phase on `loop`: activate, tick on the loop's deadlines until the duration ends,
  /// `stop` is set or the node returns DEACTIVATE, deactivate. Returns the number of ticks run.
  int64_t run(TickLoop& loop, const RunWindow& run, const std::atomic<bool>& stop);

  State state() const { return state_; }
  /// The configured node (std::logic_error before configure).
  ServiceNode& node() const;
  int64_t ok_ticks() const { return ok_ticks_; }
  int64_t error_ticks() const { return error_ticks_; }
  bool ended_by_node() const { return ended_by_node_; }
  std::optional<int64_t> first_error_tick() const { return first_error_tick_; }

 private:
  void require(State expected, const char* transition) const;

  std::unique_ptr<ServiceNode> node_;
  State state_ = State::unconfigured;
  int64_t ok_ticks_ = 0;
  int64_t error_ticks_ = 0;
  bool ended_by_node_ = false;
  std::optional<int64_t> first_error_tick_;
};

}  // namespace teleop::runtime
