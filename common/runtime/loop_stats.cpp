#include "runtime/loop_stats.hpp"

#include <algorithm>
#include <cstdlib>

namespace teleop::runtime {

namespace {
constexpr std::size_t kHistogramBins = 100'000;  // 1 us bins up to 100 ms
}

LoopStats::LoopStats(int64_t nominal_period_ns) : nominal_ns_(nominal_period_ns), histogram_us_(kHistogramBins, 0) {}

void LoopStats::record_wake(int64_t wake_ns) {
  if (ticks_ > 0) {
    const int64_t jitter = std::llabs((wake_ns - last_wake_ns_) - nominal_ns_);
    max_jitter_ns_ = std::max(max_jitter_ns_, jitter);
    const auto bin = std::min<std::size_t>(static_cast<std::size_t>(jitter / 1000), kHistogramBins - 1);
    ++histogram_us_[bin];
  } else {
    first_wake_ns_ = wake_ns;
  }
  last_wake_ns_ = wake_ns;
  ++ticks_;
}

double LoopStats::rate_hz() const {
  if (ticks_ < 2 || last_wake_ns_ <= first_wake_ns_) return 0.0;
  return static_cast<double>(ticks_ - 1) * 1e9 / static_cast<double>(last_wake_ns_ - first_wake_ns_);
}

double LoopStats::jitter_percentile_us(double p) const {
  uint64_t total = 0;
  for (auto c : histogram_us_) total += c;
  if (total == 0) return 0.0;
  const auto rank = static_cast<uint64_t>(std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(total - 1));
  uint64_t seen = 0;
  for (std::size_t bin = 0; bin < histogram_us_.size(); ++bin) {
    seen += histogram_us_[bin];
    if (seen > rank) return static_cast<double>(bin);  // lower edge of the 1 us bin
  }
  return static_cast<double>(histogram_us_.size() - 1);
}

}  // namespace teleop::runtime
