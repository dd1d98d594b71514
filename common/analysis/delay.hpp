#pragma once
/// Injected versus measured and estimated delay of each impaired reader link (summary.json `delay`).
#include <string>

#include <nlohmann/json.hpp>

#include "dds/link_impairment.hpp"

namespace teleop::analysis {

/// Injected versus measured delay of one reader link that has a `latency:` block.
struct DelayEntry {
  std::string service;          ///< the reading service
  std::string topic;
  dds::LinkImpairment injected;  ///< the scenario's latency block
  /// `links.<topic>.measured_delay_ms` of the service's loop.json ({samples, mean, p50, p99, max}
  /// [ms]: release time minus DDS source time stamp); null if absent.
  nlohmann::json measured_ms;
  /// The delay estimator's estimate whose (responder, topic) is this link, plus "service" (the
  /// estimator's name); null if no delay_estimator loop.json in the run folder has one.
  nlohmann::json estimator;
};

}  // namespace teleop::analysis
