#pragma once
/// The delay each sample of a link really had, as a fixed-size histogram (no allocation per sample).
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

namespace teleop::dds {

/// Histogram of delays [ns]: 10 us bins up to 100 ms, then 1 ms bins up to 10 s (one overflow bin
/// above). Percentiles are the upper edge of the bin holding the nearest-rank sample, so they
/// over-estimate by at most one bin width; mean, min and max are exact.
class DelayMeter {
 public:
  void record(int64_t delay_ns) {
    if (delay_ns < 0) delay_ns = 0;  // clocks of writer and reader disagree by more than the delay
    ++bins_[bin_of(delay_ns)];
    ++count_;
    sum_ns_ += static_cast<double>(delay_ns);
    max_ns_ = std::max(max_ns_, delay_ns);
    min_ns_ = std::min(min_ns_, delay_ns);
  }
  [[nodiscard]] uint64_t count() const noexcept { return count_; }
  [[nodiscard]] double mean_ms() const noexcept { return count_ ? sum_ns_ / count_ * 1e-6 : 0.0; }
  [[nodiscard]] double max_ms() const noexcept { return count_ ? max_ns_ * 1e-6 : 0.0; }
  [[nodiscard]] double min_ms() const noexcept { return count_ ? min_ns_ * 1e-6 : 0.0; }
  /// p in [0, 100] [ms]; 0 without samples.
  [[nodiscard]] double percentile_ms(double p) const noexcept {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<uint64_t>(std::max(1.0, p / 100.0 * static_cast<double>(count_) + 0.5));
    uint64_t seen = 0;
    for (std::size_t i = 0; i < bins_.size(); ++i) {
      seen += bins_[i];
      if (seen >= rank) return std::min(static_cast<double>(upper_edge_ns(i)), static_cast<double>(max_ns_)) * 1e-6;
    }
    return max_ms();
  }

 private:
  static constexpr int64_t kFineNs = 10'000, kFineEnd = 100'000'000;      // 10 us bins to 100 ms
  static constexpr int64_t kCoarseNs = 1'000'000, kCoarseEnd = 10'000'000'000;  // 1 ms bins to 10 s
  static constexpr std::size_t kFineBins = kFineEnd / kFineNs;
  static constexpr std::size_t kBins = kFineBins + (kCoarseEnd - kFineEnd) / kCoarseNs + 1;
  static std::size_t bin_of(int64_t ns) {
    if (ns < kFineEnd) return static_cast<std::size_t>(ns / kFineNs);
    if (ns < kCoarseEnd) return kFineBins + static_cast<std::size_t>((ns - kFineEnd) / kCoarseNs);
    return kBins - 1;
  }
  static int64_t upper_edge_ns(std::size_t i) {
    if (i < kFineBins) return static_cast<int64_t>(i + 1) * kFineNs;
    if (i < kBins - 1) return kFineEnd + static_cast<int64_t>(i - kFineBins + 1) * kCoarseNs;
    return std::numeric_limits<int64_t>::max();
  }

  std::array<uint32_t, kBins> bins_{};
  uint64_t count_ = 0;
  double sum_ns_ = 0;
  int64_t max_ns_ = 0;
  int64_t min_ns_ = std::numeric_limits<int64_t>::max();
};

}  // namespace teleop::dds
