#include "runtime/loop_stats.hpp"

#include <algorithm>
#include <cstdlib>

namespace teleop::runtime {

namespace {
// Bins of the wake-up histograms, by value v [us] (HdrHistogram's layout with 64 sub-bins): exact
// 1 us bins below 1024 us, then 64 bins per octave (1.6 % wide) up to 100 ms, where larger values
// land. 1442 bins (5.8 KiB) instead of 100 000 1 us bins (400 KiB, all of it written at the loop's
// start).
constexpr int kExactOctave = 10;                           // exact below 2^10 us
constexpr int64_t kExactBelowUs = int64_t{1} << kExactOctave;  // 1024 us
constexpr int kSubBinBits = 6;                             // 64 bins per octave
constexpr int64_t kCapUs = 100'000;      // 100 ms

std::size_t bin_of(int64_t us) {
  if (us < kExactBelowUs) return static_cast<std::size_t>(us);
  const int octave = 63 - __builtin_clzll(static_cast<unsigned long long>(us));  // >= kExactOctave
  const int64_t sub = (us >> (octave - kSubBinBits)) - (int64_t{1} << kSubBinBits);
  return static_cast<std::size_t>(kExactBelowUs + (octave - kExactOctave) * (int64_t{1} << kSubBinBits) + sub);
}

/// The smallest value [us] of `bin`.
int64_t lower_edge_us(std::size_t bin) {
  if (bin < static_cast<std::size_t>(kExactBelowUs)) return static_cast<int64_t>(bin);
  const auto k = static_cast<int64_t>(bin) - kExactBelowUs;
  const int octave = kExactOctave + static_cast<int>(k >> kSubBinBits);
  return ((int64_t{1} << kSubBinBits) + (k & ((int64_t{1} << kSubBinBits) - 1))) << (octave - kSubBinBits);
}

const std::size_t kHistogramBins = bin_of(kCapUs) + 1;

void add(std::vector<uint32_t>& histogram, int64_t value_ns) {
  ++histogram[bin_of(std::min<int64_t>(std::max<int64_t>(value_ns, 0) / 1000, kCapUs))];
}

/// Percentile `p` of a histogram: the lower edge of the bin holding that rank [us].
double percentile_us(const std::vector<uint32_t>& histogram, double p) {
  uint64_t total = 0;
  for (auto c : histogram) total += c;
  if (total == 0) return 0.0;
  const auto rank = static_cast<uint64_t>(std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(total - 1));
  uint64_t seen = 0;
  for (std::size_t bin = 0; bin < histogram.size(); ++bin) {
    seen += histogram[bin];
    if (seen > rank) return static_cast<double>(lower_edge_us(bin));
  }
  return static_cast<double>(lower_edge_us(histogram.size() - 1));
}
}  // namespace

LoopStats::LoopStats(int64_t nominal_period_ns)
    : nominal_ns_(nominal_period_ns), histogram_us_(kHistogramBins, 0), latency_us_(kHistogramBins, 0) {}

void LoopStats::record_wake(int64_t wake_ns, int64_t deadline_ns) {
  if (deadline_ns >= 0) {
    const int64_t latency = std::max<int64_t>(0, wake_ns - deadline_ns);
    max_latency_ns_ = std::max(max_latency_ns_, latency);
    add(latency_us_, latency);
  }
  if (ticks_ > 0) {
    const int64_t jitter = std::llabs((wake_ns - last_wake_ns_) - nominal_ns_);
    max_jitter_ns_ = std::max(max_jitter_ns_, jitter);
    add(histogram_us_, jitter);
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

double LoopStats::jitter_percentile_us(double p) const { return percentile_us(histogram_us_, p); }

double LoopStats::wake_latency_percentile_us(double p) const { return percentile_us(latency_us_, p); }

}  // namespace teleop::runtime
