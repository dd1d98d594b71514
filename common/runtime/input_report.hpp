#pragma once
/// What a node derives from and reports of the samples its readers take: a sample's SampleTime for
/// the cores' age check, and the rejection counts by reason for its loop.json.
#include <cstdint>

#include <nlohmann/json.hpp>

#include "dds/detail/entity.hpp"
#include "runtime/messages.hpp"

namespace teleop::runtime {

/// The SampleTime of a sample taken at the tick time `now_ns` [ns, run clock]: sent at its DDS
/// source stamp plus the delay the reader injected (docs/topics.md, "Stale inputs").
inline SampleTime sample_time(const dds::SampleMeta& meta, int64_t now_ns) {
  return {now_ns, meta.source_timestamp_ns + meta.injected_delay_ns};
}

/// {"wrong_robot", "joint_count", "non_finite", "out_of_range", "too_old"}: the rejected samples of
/// one input by reason.
inline nlohmann::json rejected_by_reason_json(const RejectionCounters& c) {
  return {{"wrong_robot", c.wrong_robot}, {"joint_count", c.joint_count}, {"non_finite", c.non_finite},
          {"out_of_range", c.out_of_range}, {"too_old", c.too_old}};
}

}  // namespace teleop::runtime
