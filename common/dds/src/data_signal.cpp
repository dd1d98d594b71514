// The wake-up path of Reader::wait_for_data() and DataWaiter: a reader's DATA_AVAILABLE listener
// raising DataSignals.
#include "dds/detail/data_signal.hpp"

#include <dds/dds.h>

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <ctime>
#include <utility>

#include "core/run_clock.hpp"
#include "dds/error.hpp"

namespace teleop::dds::detail {

std::chrono::steady_clock::time_point deadline_after(int64_t timeout_ns) {
  if (timeout_ns >= DDS_INFINITY / 2) return std::chrono::steady_clock::time_point::max();
  return std::chrono::steady_clock::now() + std::chrono::nanoseconds(std::max<int64_t>(timeout_ns, 0));
}

namespace {

/// futex(2) on `word`, FUTEX_WAIT_BITSET with an absolute CLOCK_MONOTONIC deadline (steady_clock's
/// clock; null: none) or FUTEX_WAKE; private to this process.
long futex_wait(std::atomic<uint32_t>& word, uint32_t expected, const timespec* deadline) {
  return ::syscall(SYS_futex, reinterpret_cast<uint32_t*>(&word), FUTEX_WAIT_BITSET_PRIVATE, expected, deadline,
                   nullptr, FUTEX_BITSET_MATCH_ANY);
}
void futex_wake_one(std::atomic<uint32_t>& word) {
  ::syscall(SYS_futex, reinterpret_cast<uint32_t*>(&word), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);
}

timespec to_timespec(std::chrono::steady_clock::time_point t) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

}  // namespace

void DataSignal::raise() noexcept {
  // One atomic exchange; a system call only when the waiter sleeps.
  if (state_.exchange(kRaised, std::memory_order_release) == kSleeping) futex_wake_one(state_);
}

bool DataSignal::wait_until(std::chrono::steady_clock::time_point deadline) {
  const bool forever = deadline == std::chrono::steady_clock::time_point::max();
  const timespec at = forever ? timespec{} : to_timespec(deadline);
  for (;;) {
    uint32_t seen = state_.load(std::memory_order_acquire);
    if (seen == kRaised) {
      if (state_.compare_exchange_weak(seen, kLowered, std::memory_order_acquire)) return true;
      continue;
    }
    // Announce the sleep (kLowered -> kSleeping); a raise in between makes the exchange fail.
    if (seen == kLowered && !state_.compare_exchange_weak(seen, kSleeping, std::memory_order_acquire)) continue;
    // Sleeps only while the word still says kSleeping: a raise before the call returns at once.
    if (futex_wait(state_, kSleeping, forever ? nullptr : &at) == -1 && errno == ETIMEDOUT) {
      uint32_t sleeping = kSleeping;
      if (state_.compare_exchange_strong(sleeping, kLowered, std::memory_order_acquire)) return false;
      // Raised just as the deadline passed: the next pass takes it.
    }
  }
}

namespace {

std::string of_topic(const std::string& topic_name) { return "reader of '" + topic_name + "'"; }

}  // namespace

DataNotifier::DataNotifier(dds_entity_t reader, std::string topic_name, DataSignal* own)
    : reader_(reader), topic_name_(std::move(topic_name)), own_(own) {
  read_condition_ = check(dds_create_readcondition(reader_, DDS_ANY_STATE),
                          "dds_create_readcondition(" + of_topic(topic_name_) + ")");
  dds_listener_t* listener = dds_create_listener(nullptr);
  // reset_on_invoke: the call resets DATA_AVAILABLE, so a status condition of the reader (a match
  // wait) is not left triggered by data nobody reads as a status.
  dds_lset_data_available_arg(listener, &DataNotifier::on_data_available, this, /*reset_on_invoke=*/true);
  const dds_return_t rc = dds_set_listener(reader_, listener);
  dds_delete_listener(listener);
  check(rc, "dds_set_listener(data available, " + of_topic(topic_name_) + ")");
  // Cyclone calls a DATA_AVAILABLE listener only while that status is enabled.
  uint32_t mask = 0;
  check(dds_get_status_mask(reader_, &mask), "dds_get_status_mask(" + of_topic(topic_name_) + ")");
  check(dds_set_status_mask(reader_, mask | DDS_DATA_AVAILABLE_STATUS), "dds_set_status_mask(" + of_topic(topic_name_) + ")");
}

DataNotifier::~DataNotifier() {
  // Returns once no call of the listener is in progress; fails harmlessly if the reader is gone.
  (void)dds_set_listener(reader_, nullptr);
  (void)dds_delete(read_condition_);
}

DataNotifier* DataNotifier::of(dds_entity_t reader) {
  dds_listener_t* listener = dds_create_listener(nullptr);
  dds_on_data_available_fn fn = nullptr;
  void* arg = nullptr;
  const bool got = dds_get_listener(reader, listener) == DDS_RETCODE_OK &&
                   dds_lget_data_available_arg(listener, &fn, &arg, nullptr) == DDS_RETCODE_OK;
  dds_delete_listener(listener);
  return got && fn == &DataNotifier::on_data_available ? static_cast<DataNotifier*>(arg) : nullptr;
}

void DataNotifier::on_data_available(dds_entity_t /*reader*/, void* self) { static_cast<DataNotifier*>(self)->notify(); }

void DataNotifier::notify() {
  arrival_ns_.store(run_clock_now_ns(), std::memory_order_relaxed);
  const std::lock_guard lock(mutex_);
  if (callback_ != nullptr) callback_(context_);
  else if (own_ != nullptr) own_->raise();
  for (DataSignal* s : subscribers_) s->raise();
}

void DataNotifier::set_callback(Callback callback, void* context) {
  const std::lock_guard lock(mutex_);
  callback_ = callback;
  context_ = context;
}

void DataNotifier::subscribe(DataSignal* signal) {
  const std::lock_guard lock(mutex_);
  subscribers_.push_back(signal);
}

void DataNotifier::unsubscribe(DataSignal* signal) {
  const std::lock_guard lock(mutex_);
  subscribers_.erase(std::remove(subscribers_.begin(), subscribers_.end(), signal), subscribers_.end());
}

bool DataNotifier::has_data() const {
  const dds_return_t rc = dds_triggered(read_condition_);  // its own lock, not the cache's
  if (rc < 0) check(rc, "dds_triggered(read condition of " + of_topic(topic_name_) + ")");  // text only on failure
  return rc > 0;
}

}  // namespace teleop::dds::detail
