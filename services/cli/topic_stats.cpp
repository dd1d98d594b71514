#include "topic_stats.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::cli {

WindowFigures Window::figures() const {
  WindowFigures f;
  f.samples = values_.size();
  if (values_.empty()) return f;
  double sum = 0;
  f.min = f.max = values_.front();
  for (double v : values_) {
    sum += v;
    f.min = std::min(f.min, v);
    f.max = std::max(f.max, v);
  }
  f.mean = sum / static_cast<double>(values_.size());
  double var = 0;
  for (double v : values_) var += (v - f.mean) * (v - f.mean);
  f.stddev = std::sqrt(var / static_cast<double>(values_.size()));
  return f;
}

void RateMeter::add(int64_t source_ns, int64_t arrival_ns, std::optional<uint64_t> sequence) {
  ++samples_;
  if (last_source_) source_periods_.add(static_cast<double>(source_ns - *last_source_) * 1e-9);
  if (last_arrival_) arrival_periods_.add(static_cast<double>(arrival_ns - *last_arrival_) * 1e-9);
  if (sequence && last_sequence_ && *sequence > *last_sequence_ + 1) gaps_ += *sequence - *last_sequence_ - 1;
  last_source_ = source_ns;
  last_arrival_ = arrival_ns;
  if (sequence) last_sequence_ = sequence;
}

}  // namespace teleop::cli
