#pragma once
// Private to the DDS layer: seconds to whole nanoseconds exactly as they are handed to Cyclone, with
// no Cyclone header, so the QoS matching rule (qos_match.cpp) compares what the middleware compares.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

namespace teleop::dds::detail {

/// Cyclone's DDS_INFINITY (INT64_MAX nanoseconds).
inline constexpr int64_t kInfiniteNs = std::numeric_limits<int64_t>::max();

/// `seconds` [s] as nanoseconds, rounded to nearest; not finite or beyond the range: infinite.
inline int64_t duration_ns(double seconds) {
  if (!std::isfinite(seconds) || seconds * 1e9 >= static_cast<double>(kInfiniteNs)) return kInfiniteNs;
  return static_cast<int64_t>(std::llround(seconds * 1e9));
}

/// An optional duration: empty is infinite.
inline int64_t duration_ns(const std::optional<double>& seconds) {
  return seconds ? duration_ns(*seconds) : kInfiniteNs;
}

}  // namespace teleop::dds::detail
