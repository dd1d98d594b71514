#pragma once
/// The responder side of the delay estimator's probes, run by any service that a delay_estimator
/// names as the owner of a probed link (services.<estimator>.links.<link>.service).
///
/// It answers DelayProbe with DelayReply on its own thread, so a probe is answered at the moment
/// its injected latency elapses, not at the next control tick, and the control loop never waits
/// for it. A link probe first goes through a DelayLine with the same LinkImpairment as the
/// service's reader of that topic (its own random stream: seed + 1, so probes draw delays from
/// the same distribution without changing the data's draws); a clock probe is answered at once.
/// t2 and t3 are on the service's application clock (CLOCK_REALTIME + clock_offset_s); t2 of a
/// link probe is its release time (when the simulated network delivered it), t3 the reply's send.
///
/// In lockstep there is no thread: the service calls answer() after each tick with the tick's
/// simulated time, so replies go out at the responder's ticks (t3 = the tick's time) and every
/// time stamp is simulated time (docs/time.md).
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json_fwd.hpp>

#include "config/lockstep_graph.hpp"
#include "config/scenario.hpp"
#include "dds/impaired_reader.hpp"
#include "dds/link_impairment.hpp"
#include "dds/participant.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "dds/wait.hpp"
#include "dds/writer.hpp"
#include "teleop.h"

namespace teleop::runtime {

/// Topic names of the delay-estimation traffic (config/lockstep_graph.hpp: the lockstep graph names them too).
inline constexpr const char* kProbeTopic = config::kProbeTopic;
inline constexpr const char* kReplyTopic = config::kReplyTopic;
inline constexpr const char* kEstimateTopic = config::kEstimateTopic;

class ProbeResponder {
 public:
  /// True if some delay_estimator of `scenario` probes a reader of service `self`.
  static bool needed(const config::Scenario& scenario, const config::ServiceConfig& self);

  /// Creates the probe reader, the reply writer and one delay line per probed topic.
  ProbeResponder(dds::Participant& participant, const config::Scenario& scenario, const config::ServiceConfig& self);
  ~ProbeResponder();
  ProbeResponder(const ProbeResponder&) = delete;
  ProbeResponder& operator=(const ProbeResponder&) = delete;

  /// The probe reader must see the estimators' writers before the run starts.
  void require_matches(dds::MatchWaiter& waiter) const;
  /// Starts the answering thread (idempotent). Real time only.
  void start();
  /// Lockstep: answers every probe released by `now_ns` (the tick's simulated time, run clock).
  void answer(int64_t now_ns);
  /// The probe reader (lockstep registers it as an input of the service).
  dds::ImpairedReader<teleop_msg_DelayProbe>& probe_reader() { return probe_reader_; }
  /// Stops and joins it.
  void stop();
  /// {"answered", "answered_clock", "ignored" (for other services), "unknown_topic", "dropped", "overflow"}.
  nlohmann::json report() const;

 private:
  void run();
  /// Writes the reply; `t2_ns` on the application clock, `now_ns` on the run clock (t3 = now + offset).
  void reply(const teleop_msg_DelayProbe& probe, int64_t t2_ns, int64_t now_ns);
  /// Offers a probe taken from the reader at `now_ns`: a clock probe is answered at once, a link
  /// probe goes into its topic's delay line.
  void take(const teleop_msg_DelayProbe& probe, const dds::SampleMeta& meta, int64_t now_ns);
  void release_due(int64_t now_ns);

  std::string self_;
  int64_t clock_offset_ns_;
  dds::Topic<teleop_msg_DelayProbe> probe_topic_;
  dds::Topic<teleop_msg_DelayReply> reply_topic_;
  dds::ImpairedReader<teleop_msg_DelayProbe> probe_reader_;
  dds::Writer<teleop_msg_DelayReply> reply_writer_;
  /// Probed reader topic -> delay line with that reader's impairment (pass-through if none).
  /// Transparent comparator: looking up a probe's topic (a char array) makes no std::string, which
  /// allocated for every link probe whose topic is longer than the small-string buffer.
  std::map<std::string, std::unique_ptr<dds::DelayLine<teleop_msg_DelayProbe>>, std::less<>> lines_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::atomic<int64_t> answered_{0}, answered_clock_{0}, ignored_{0}, unknown_topic_{0};
};

}  // namespace teleop::runtime
