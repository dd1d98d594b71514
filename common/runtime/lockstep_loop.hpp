#pragma once
/// Lockstep over DDS (docs/time.md): simulated time advances tick by tick, and a service computes
/// its tick t only once it holds every sample the scenario's links entitle it to at t. After each
/// tick it publishes a LockstepClock (its tick time and how many samples it wrote per topic), from
/// which its readers know when they hold everything. The decision is LockstepSchedule's (DDS-free);
/// this file is the DDS side: the readers a node registers, the clock topic, the loop.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "config/scenario.hpp"
#include "dds/impaired_reader.hpp"
#include "dds/participant.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "dds/wait.hpp"
#include "dds/writer.hpp"
#include "runtime/lockstep_schedule.hpp"
#include "config/lockstep_graph.hpp"
#include "runtime/periodic_loop.hpp"
#include "teleop.h"

namespace teleop::runtime {

/// Topic of the lockstep clocks.
inline constexpr const char* kLockstepClockTopic = config::kLockstepClockTopic;

/// The service that wrote a sample, for the types several services write on one topic; the other
/// types have one writer per topic (the scenario's topology check), so the topic names it.
inline std::string_view writing_service(const teleop_msg_DelayProbe& p) { return p.estimator; }
inline std::string_view writing_service(const teleop_msg_DelayReply& r) { return r.responder; }
inline std::string_view writing_service(const teleop_msg_DelayEstimate& e) { return e.estimator; }
template <class T>
std::string_view writing_service(const T&) {
  return {};
}

/// In lockstep, a zero impairment for readers that have none: the reader then holds every sample
/// until the simulated time of its time stamp, so a writer running ahead is never read early.
/// Realtime: nothing (a pass-through reader).
inline std::optional<dds::LinkImpairment> lockstep_hold(const config::Scenario& s) {
  if (s.time.mode == config::TimeMode::lockstep) return config::lockstep_hold();
  return std::nullopt;
}

/// The readers a lockstep service waits on, registered by its node and its probe responder. Before
/// each tick the loop drains them (into their delay lines) and counts what arrived from whom.
class LockstepInputs {
 public:
  struct Entry {
    std::string topic;
    dds_entity_t reader;          ///< for the loop's DataWaiter
    std::function<void()> drain;  ///< ImpairedReader::drain
    std::function<void(LockstepSchedule&)> count_into;  ///< installs the arrival counter
  };
  /// Registers `reader` (which must hold samples in lockstep: an impairment, see lockstep_hold).
  /// Nothing changes for it until bind(): a real-time run never counts. The reader must outlive the run.
  template <dds::MessageType T>
  void add(dds::ImpairedReader<T>& reader) {
    entries_.push_back({reader.topic_name(), reader.reader().handle(), [&reader] { reader.drain(); },
                        [&reader](LockstepSchedule& schedule) {
                          reader.on_arrival([&reader, &schedule](const T& sample) {
                            schedule.on_arrival(reader.topic_name(), writing_service(sample));
                          });
                        }});
  }
  /// From now on every registered reader counts what it takes from DDS, per writing service, into
  /// `schedule` (which must outlive the readers' use).
  void bind(LockstepSchedule& schedule) {
    for (auto& e : entries_) e.count_into(schedule);
  }
  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }

 private:
  std::vector<Entry> entries_;
};

/// Runs a service's ticks in lockstep with the other services of the scenario.
class LockstepLoop final : public TickLoop {
 public:
  /// Creates the clock topic's reader and writer. The scenario must be in lockstep mode.
  LockstepLoop(dds::Participant& participant, const config::Scenario& scenario, const config::ServiceConfig& self,
               LockstepInputs& inputs);

  /// What must be matched before READY: the clock reader and writer with every service of the
  /// scenario, and each writer of this participant with every service that waits on its topic (a
  /// sample written before its reader matched would never arrive, and its reader would wait forever).
  /// Call after every writer of the service exists.
  void require_matches(dds::MatchWaiter& waiter) const;
  /// Called after each tick, before its clock is published (the probe responder answers there).
  void set_after_tick(std::function<void(const Tick&)> fn) { after_tick_ = std::move(fn); }

  /// The ticks of the window in simulated time. Throws std::runtime_error naming what it waits for if
  /// one tick's inputs do not come within time.stall_timeout_s. Ends by publishing "finished" and
  /// waiting (up to the stall timeout) until every other service has finished too.
  int64_t run(int64_t start_wall_ns, double duration_s, const std::atomic<bool>& stop,
              const std::function<void(const Tick&)>& body) override;

  /// For loop.json: {"time_mode", "paced", "wall_time_s", "speed", "lockstep_wait_s", "lockstep_waits"}.
  nlohmann::json report() const;
  [[nodiscard]] int64_t ticks() const { return ticks_; }

 private:
  bool wait_ready(int64_t t_ns, const std::atomic<bool>& stop);
  void take_clocks();
  void publish(int64_t t_ns, bool finished);
  void await_all_finished(const std::atomic<bool>& stop);

  dds::Participant& participant_;
  const config::Scenario& scenario_;
  const config::ServiceConfig& self_;
  LockstepInputs& inputs_;
  std::vector<LockstepSchedule::Peer> peers_;
  std::vector<LockstepSchedule::Input> links_;
  std::optional<LockstepSchedule> schedule_;
  dds::Topic<teleop_msg_LockstepClock> clock_topic_;
  dds::Writer<teleop_msg_LockstepClock> clock_writer_;
  dds::Reader<teleop_msg_LockstepClock> clock_reader_;
  dds::DataWaiter waiter_;
  teleop_msg_LockstepClock clock_{};
  std::function<void(const Tick&)> after_tick_;
  int64_t ticks_ = 0;
  int64_t start_ns_of_run_ = 0;
  int64_t simulated_ns_ = 0;
  int64_t wall_ns_ = 0;
  int64_t wait_ns_ = 0;
  int64_t waits_ = 0;
};

}  // namespace teleop::runtime
