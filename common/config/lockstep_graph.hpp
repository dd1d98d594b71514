#pragma once
/// The lockstep dependency graph of a scenario (docs/time.md): which service waits for which
/// service's samples on which topic, and how far ahead (lookahead) each link lets the reader run.
#include <cstdint>
#include <string>
#include <vector>

#include "config/scenario.hpp"

namespace teleop::config {

/// Topic names of the delay-estimation traffic (their own topics: never mixed with control data).
inline constexpr const char* kProbeTopic = "delay/probe";
inline constexpr const char* kReplyTopic = "delay/reply";
inline constexpr const char* kEstimateTopic = "delay/estimate";
/// Topic of the lockstep clocks (docs/time.md).
inline constexpr const char* kLockstepClockTopic = "lockstep/clock";

/// Every topic `svc` may write in a run of `s`: its data topics, the lockstep clock, and the delay
/// traffic it takes part in (probes and estimates of an estimator, replies of a responder). What
/// its DDS Security permissions grant it (docs/security.md).
std::vector<std::string> published_topics(const Scenario& s, const ServiceConfig& svc);

/// One link a reader waits on in lockstep: tick t of `reader` needs every sample `writer` wrote
/// on `topic` with a time stamp <= t - min_delay_ns.
struct LockstepInput {
  std::string reader;    ///< the reading service
  std::string writer;    ///< the writing service
  std::string topic;
  std::string field;     ///< the scenario field that makes the link, e.g. "services.plant.command"
  int64_t min_delay_ns;  ///< smallest injected delay of a sample on the link [ns]: its lookahead
};

/// Every link of the scenario a reader waits on in lockstep: the data links (reader -> the topic's
/// one writer), the probes (estimator -> responder) and replies (responder -> estimator) of the
/// delay estimators, and the estimates a predictor reads. Probe and reply links have no lookahead:
/// clock probes take no injected delay.
std::vector<LockstepInput> lockstep_inputs(const Scenario& s);

/// A service's loop period [ns], as every loop computes it: llround(1e9 / rate_hz).
int64_t period_ns(const ServiceConfig& svc);
/// The service's phase [ns]: llround(phase_s * 1e9).
int64_t phase_ns(const ServiceConfig& svc);

/// Refuses (ScenarioError) a lockstep scenario that could deadlock: a cycle of links without
/// lookahead (no injected delay) between services that tick on a common instant, where each would
/// wait for the other's sample of that instant. The message names the links of the cycle.
void check_lockstep(const Scenario& s);

}  // namespace teleop::config
