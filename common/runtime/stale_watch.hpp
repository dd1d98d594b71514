#pragma once
/// Freshness of one input stream in the reading service's own tick time: the input is stale once no
/// valid sample has been taken for longer than its max age (config::LinkConfig::max_age_s). Counts
/// the stale episodes and keeps the first of them for the report. DDS-free; never allocates after
/// construction.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace teleop::runtime {

class StaleWatch {
 public:
  /// One stale episode: from when the input turned stale to when a valid sample came back [s].
  struct Episode {
    double from_s = 0;  ///< tick time of the last valid sample + max age [s]
    double to_s = -1;   ///< tick time of the first valid sample after it [s]; < 0 while still stale
  };
  /// Episodes kept for the report (the count goes on beyond).
  static constexpr std::size_t kKeptEpisodes = 16;

  /// @param max_age_s  longest gap between valid samples [s], > 0
  explicit StaleWatch(double max_age_s) : max_age_s_(max_age_s) {}

  /// A valid sample was taken at tick time `now_s` [s].
  void accepted(double now_s) {
    last_s_ = now_s;
    update(now_s);
  }

  /// Re-evaluates at tick time `now_s` [s]; returns fresh(). Before the first valid sample the input
  /// is not fresh, and not counted as stale either (nothing has been lost yet).
  bool update(double now_s) {
    if (!last_s_) return false;
    // Within 1 ns of the max age is still fresh: tick times are sums of floating-point periods.
    const bool fresh = now_s - *last_s_ <= max_age_s_ + 1e-9;
    if (fresh == fresh_) return fresh_;
    fresh_ = fresh;
    change_ = fresh;
    if (!fresh) {
      stale_since_s_ = *last_s_ + max_age_s_;
      if (episodes_ < static_cast<int64_t>(kKeptEpisodes)) kept_[static_cast<std::size_t>(episodes_)] = {stale_since_s_, -1};
      ++episodes_;
    } else if (episodes_ > 0) {
      const double length = now_s - stale_since_s_;
      stale_s_ += length;
      longest_s_ = std::max(longest_s_, length);
      if (episodes_ <= static_cast<int64_t>(kKeptEpisodes)) kept_[static_cast<std::size_t>(episodes_ - 1)].to_s = now_s;
    }
    return fresh_;
  }

  [[nodiscard]] bool fresh() const { return fresh_; }
  /// True once a valid sample was taken.
  [[nodiscard]] bool ever_received() const { return last_s_.has_value(); }
  /// True while stale after having had a valid sample.
  [[nodiscard]] bool stale() const { return last_s_.has_value() && !fresh_; }
  /// The last transition, once: true = fresh again, false = turned stale.
  std::optional<bool> take_change() {
    auto c = change_;
    change_.reset();
    return c;
  }
  [[nodiscard]] double max_age_s() const { return max_age_s_; }
  /// Tick time of the last valid sample [s].
  [[nodiscard]] std::optional<double> last_sample_s() const { return last_s_; }
  [[nodiscard]] int64_t episodes() const { return episodes_; }
  /// Total and longest length of the ended episodes [s].
  [[nodiscard]] double stale_s() const { return stale_s_; }
  [[nodiscard]] double longest_s() const { return longest_s_; }
  /// The first min(episodes(), kKeptEpisodes) episodes.
  [[nodiscard]] const std::array<Episode, kKeptEpisodes>& kept() const { return kept_; }

 private:
  double max_age_s_;
  std::optional<double> last_s_;
  bool fresh_ = false;
  std::optional<bool> change_;
  double stale_since_s_ = 0;
  int64_t episodes_ = 0;
  double stale_s_ = 0;
  double longest_s_ = 0;
  std::array<Episode, kKeptEpisodes> kept_{};
};

}  // namespace teleop::runtime
