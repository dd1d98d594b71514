#pragma once
/// The figures of `teleop topic hz` and `teleop topic delay`, without DDS: a sliding window of
/// sample times (like `ros2 topic hz` and `ros2 topic delay`).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

namespace teleop::cli {

/// Mean, min, max and standard deviation of a window of values.
struct WindowFigures {
  std::size_t samples = 0;
  double mean = 0, min = 0, max = 0, stddev = 0;
};

/// The newest `capacity` values of a series.
class Window {
 public:
  explicit Window(std::size_t capacity) : capacity_(capacity) {}
  void add(double v) {
    values_.push_back(v);
    if (values_.size() > capacity_) values_.pop_front();
  }
  [[nodiscard]] WindowFigures figures() const;
  [[nodiscard]] std::size_t size() const { return values_.size(); }

 private:
  std::size_t capacity_;
  std::deque<double> values_;
};

/// Rate, period and gaps of one topic's samples, by their source stamps (the writer's clock:
/// simulated time in lockstep) and by their arrival (this process's clock).
class RateMeter {
 public:
  explicit RateMeter(std::size_t window) : source_periods_(window), arrival_periods_(window) {}
  /// One sample: its source stamp and arrival [ns], its sequence number if its type has one.
  void add(int64_t source_ns, int64_t arrival_ns, std::optional<uint64_t> sequence);
  /// Periods between consecutive samples by source stamp [s].
  [[nodiscard]] WindowFigures source_periods() const { return source_periods_.figures(); }
  /// Periods between consecutive arrivals [s].
  [[nodiscard]] WindowFigures arrival_periods() const { return arrival_periods_.figures(); }
  /// Samples missing by sequence number (a jump of k + 1 counts k) since the start.
  [[nodiscard]] uint64_t sequence_gaps() const { return gaps_; }
  [[nodiscard]] uint64_t samples() const { return samples_; }

 private:
  Window source_periods_, arrival_periods_;
  std::optional<int64_t> last_source_, last_arrival_;
  std::optional<uint64_t> last_sequence_;
  uint64_t gaps_ = 0, samples_ = 0;
};

}  // namespace teleop::cli
