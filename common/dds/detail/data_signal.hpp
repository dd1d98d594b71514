#pragma once
// How a thread waiting for data wakes: Reader::wait_for_data() and DataWaiter share this path.
// Not for direct use by services.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dds/ddsc/dds_basic_types.h"  // dds_entity_t (plain typedef; no Cyclone API)

namespace teleop::dds::detail {

/// now + `timeout_ns` (negative: now) on the steady clock, or time_point::max() for a timeout of
/// about DDS_INFINITY (e.g. nanoseconds::max()): so long a wait waits forever, as dds_waitset_wait does.
std::chrono::steady_clock::time_point deadline_after(int64_t timeout_ns);

/// A wake-up flag that DataNotifier raises on Cyclone's receive thread and one thread waits for:
/// a futex word, so a raise is one atomic exchange (a system call only when the waiter sleeps) and
/// the woken thread returns without taking a lock. It wakes to no lock held by the receive thread:
/// a Cyclone guard condition or waitset is signalled under its locks, and the woken thread's first
/// calls (the waitset's own lock, resetting the guard) wait for that thread once more (median wake
/// 19-21 us against 8-12 us here, benchmarks/hop_latency's pong "wake-up" stage). The flag stays
/// raised until a wait consumes it, so a raise before the wait is not lost. One waiter at a time.
class DataSignal {
 public:
  /// Raises the flag and wakes the waiter. Does not allocate.
  void raise() noexcept;
  /// Blocks until the flag is raised or `deadline` passes (time_point::max(): no deadline), then
  /// lowers it. Returns whether it was raised. Does not allocate.
  bool wait_until(std::chrono::steady_clock::time_point deadline);

 private:
  static constexpr uint32_t kLowered = 0, kRaised = 1, kSleeping = 2;  // kSleeping: lowered, waiter in futex
  std::atomic<uint32_t> state_{kLowered};
};

/// The DATA_AVAILABLE listener of one reader (Cyclone calls it on the thread that delivered the
/// data, after releasing the reader cache): calls the on-data callback if one is set, otherwise
/// raises the reader's own DataSignal; raises every subscribed DataWaiter signal in both cases.
/// Also holds the reader's read condition, unattached, for has_data(). Heap-allocated: its address
/// is the listener's argument.
class DataNotifier {
 public:
  /// Function of a data listener: called with `context` on Cyclone's thread that delivered data.
  using Callback = void (*)(void* context);

  /// Installs itself as `reader`'s DATA_AVAILABLE listener (replacing any listener the reader had;
  /// enables that status in its status mask) with `own` (may be null) as the signal raised when no
  /// callback is set. Throws DdsError.
  DataNotifier(dds_entity_t reader, std::string topic_name, DataSignal* own);
  /// Removes the listener unless the reader is gone; returns once no call of it runs.
  ~DataNotifier();
  DataNotifier(const DataNotifier&) = delete;
  DataNotifier& operator=(const DataNotifier&) = delete;

  /// The notifier this library installed on `reader`, or null (a reader with no or another listener).
  static DataNotifier* of(dds_entity_t reader);

  /// Makes `callback(context)` what an arrival does instead of raising the own signal (null:
  /// raise it again); returns once a running call of the previous callback has returned.
  void set_callback(Callback callback, void* context);
  /// Raises `signal` on every arrival from now on (a DataWaiter's), until unsubscribed.
  void subscribe(DataSignal* signal);
  /// Stops raising `signal`; returns once no raise of it is in progress.
  void unsubscribe(DataSignal* signal);

  /// Whether it raises a reader's own signal (a Reader's notifier) rather than only subscribers'.
  [[nodiscard]] bool has_own_signal() const noexcept { return own_ != nullptr; }
  /// Whether the reader cache holds a sample (the read condition's state; takes no cache lock).
  [[nodiscard]] bool has_data() const;
  /// When the listener last ran [ns since the Unix epoch, run clock]: the latest arrival (Cyclone
  /// 0.10 has no reception time stamp); 0 before the first.
  [[nodiscard]] int64_t last_arrival_ns() const noexcept { return arrival_ns_.load(std::memory_order_relaxed); }

 private:
  static void on_data_available(dds_entity_t reader, void* self);
  void notify();

  dds_entity_t reader_;
  std::string topic_name_;
  dds_entity_t read_condition_;
  DataSignal* own_;
  std::mutex mutex_;  // held while a call runs: set_callback/unsubscribe wait for it
  Callback callback_ = nullptr;
  void* context_ = nullptr;
  std::vector<DataSignal*> subscribers_;
  std::atomic<int64_t> arrival_ns_{0};
};

}  // namespace teleop::dds::detail
