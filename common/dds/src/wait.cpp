// Discovery waits: status conditions of readers/writers attached to a waitset.
#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "dds/error.hpp"
#include "dds/wait.hpp"
#include "qos_internal.hpp"

namespace teleop::dds {
namespace {

int current_matched(dds_entity_t entity, bool is_reader, const std::string& topic_name) {
  // Reading the status also resets its "changed" flag, so the status condition re-arms.
  if (is_reader) {
    dds_subscription_matched_status_t s{};
    check(dds_get_subscription_matched_status(entity, &s),
          "dds_get_subscription_matched_status(topic '" + topic_name + "')");
    return static_cast<int>(s.current_count);
  }
  dds_publication_matched_status_t s{};
  check(dds_get_publication_matched_status(entity, &s),
        "dds_get_publication_matched_status(topic '" + topic_name + "')");
  return static_cast<int>(s.current_count);
}

using Clock = std::chrono::steady_clock;

int64_t remaining_ns(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now());
  return left.count() > 0 ? left.count() : 0;
}

using detail::deadline_after;

/// Single-entity wait with a temporary waitset.
bool wait_matched(dds_entity_t entity, bool is_reader, int min_count, int64_t timeout_ns,
                  const std::string& topic_name) {
  const auto deadline = deadline_after(timeout_ns);
  if (current_matched(entity, is_reader, topic_name) >= min_count) return true;
  const dds_entity_t participant = check(dds_get_participant(entity), "dds_get_participant(topic '" + topic_name + "')");
  detail::Handle ws(check(dds_create_waitset(participant), "dds_create_waitset(match of '" + topic_name + "')"));
  check(dds_waitset_attach(ws.get(), entity, 0), "dds_waitset_attach(match of '" + topic_name + "')");
  for (;;) {
    if (current_matched(entity, is_reader, topic_name) >= min_count) return true;
    const int64_t left = remaining_ns(deadline);
    if (left == 0) return false;
    check(dds_waitset_wait(ws.get(), nullptr, 0, left), "dds_waitset_wait(match of '" + topic_name + "')");
  }
}

}  // namespace

namespace detail {

bool WriterCore::wait_for_readers(int min_count, int64_t timeout_ns) const {
  return wait_matched(writer_.get(), false, min_count, timeout_ns, topic_name_);
}

bool ReaderCore::wait_for_writers(int min_count, int64_t timeout_ns) const {
  return wait_matched(reader_.get(), true, min_count, timeout_ns, topic_name_);
}

}  // namespace detail

// Owned by the library root rather than a participant, so entities of every participant attach.
MatchWaiter::MatchWaiter()
    : waitset_(check(dds_create_waitset(DDS_CYCLONEDDS_HANDLE), "dds_create_waitset(match waiter)")) {}

MatchWaiter::MatchWaiter(const Participant& /*participant*/) : MatchWaiter() {}

MatchWaiter::~MatchWaiter() = default;
MatchWaiter::MatchWaiter(MatchWaiter&&) noexcept = default;
MatchWaiter& MatchWaiter::operator=(MatchWaiter&&) noexcept = default;

void MatchWaiter::add_entity(dds_entity_t entity, bool is_reader, int min_count,
                             const std::string& topic_name) {
  // Added twice (the node and the lockstep loop both ask): one target with the larger count.
  for (auto& t : targets_)
    if (t.entity == entity) {
      t.min_count = std::max(t.min_count, min_count);
      return;
    }
  check(dds_waitset_attach(waitset_.get(), entity, static_cast<dds_attach_t>(targets_.size())),
        "dds_waitset_attach(match waiter, topic '" + topic_name + "')");
  targets_.push_back(Target{entity, is_reader, min_count, topic_name});
}

bool MatchWaiter::all_matched() const {
  bool all = true;
  // No early exit: reading every status re-arms every status condition.
  for (const auto& t : targets_) {
    if (current_matched(t.entity, t.is_reader, t.topic_name) < t.min_count) all = false;
  }
  return all;
}

bool MatchWaiter::wait(std::chrono::nanoseconds timeout) {
  const auto deadline = deadline_after(timeout.count());
  for (;;) {
    if (all_matched()) return true;
    const int64_t left = remaining_ns(deadline);
    if (left == 0) return false;
    check(dds_waitset_wait(waitset_.get(), nullptr, 0, left), "dds_waitset_wait(match waiter)");
  }
}

namespace {

/// What DDS says about peers it refused to match with `entity`: "" if none, else e.g.
/// "; refused 1 peer: incompatible deadline". Most often a QoS profile mismatch; the type policies
/// mean the peer's message type differs (another build's idl/teleop.idl, docs/hosts.md#builds).
std::string refused_peers(dds_entity_t entity, bool is_reader) {
  uint32_t total = 0;
  dds_qos_policy_id_t policy = DDS_INVALID_QOS_POLICY_ID;
  if (is_reader) {
    dds_requested_incompatible_qos_status_t s{};
    if (dds_get_requested_incompatible_qos_status(entity, &s) < 0) return "";
    total = s.total_count;
    policy = static_cast<dds_qos_policy_id_t>(s.last_policy_id);
  } else {
    dds_offered_incompatible_qos_status_t s{};
    if (dds_get_offered_incompatible_qos_status(entity, &s) < 0) return "";
    total = s.total_count;
    policy = static_cast<dds_qos_policy_id_t>(s.last_policy_id);
  }
  if (total == 0) return "";
  const std::string what = detail::incompatible_policy(policy);
  return "; refused " + std::to_string(total) + (total == 1 ? " peer" : " peers") + ": incompatible " + what +
         " (policy " + std::to_string(static_cast<int>(policy)) + ")";
}

}  // namespace

std::vector<std::string> MatchWaiter::unmatched() const {
  std::vector<std::string> out;
  for (const auto& t : targets_) {
    const int n = current_matched(t.entity, t.is_reader, t.topic_name);
    if (n < t.min_count) {
      out.push_back(std::string(t.is_reader ? "reader" : "writer") + " '" + t.topic_name + "' (" +
                    std::to_string(n) + "/" + std::to_string(t.min_count) + (t.is_reader ? " writers" : " readers") +
                    refused_peers(t.entity, t.is_reader) + ")");
    }
  }
  return out;
}

std::string MatchWaiter::describe_unmatched() const {
  std::string s;
  for (const auto& u : unmatched()) s += (s.empty() ? "" : ", ") + u;
  return s;
}

DataWaiter::DataWaiter() = default;

DataWaiter::~DataWaiter() {
  // A raise in progress returns before unsubscribe() does; owned_ then removes its listeners.
  for (detail::DataNotifier* n : notifiers_) n->unsubscribe(&signal_);
}

void DataWaiter::add(dds_entity_t reader, const std::string& topic_name) {
  detail::DataNotifier* notifier = detail::DataNotifier::of(reader);
  if (notifier != nullptr && !notifier->has_own_signal()) {
    // Installed by a DataWaiter: this one (added again: nothing to do) or another, whose end would remove it.
    for (const auto& o : owned_)
      if (o.get() == notifier) return;
    throw std::logic_error("DataWaiter::add: the reader of '" + topic_name + "' is in another DataWaiter already");
  }
  if (notifier == nullptr) {
    // A reader without a Reader's notifier (a RawReader): this waiter installs one on it.
    owned_.push_back(std::make_unique<detail::DataNotifier>(reader, topic_name, nullptr));
    notifier = owned_.back().get();
  }
  notifier->subscribe(&signal_);
  notifiers_.push_back(notifier);
}

bool DataWaiter::any_data() const {
  return std::any_of(notifiers_.begin(), notifiers_.end(), [](const detail::DataNotifier* n) { return n->has_data(); });
}

bool DataWaiter::wait(std::chrono::nanoseconds timeout) {
  if (notifiers_.empty()) return false;  // nothing to wait on: at once, as a waitset with no attachment
  const auto deadline = deadline_after(timeout.count());
  for (;;) {
    if (any_data()) return true;
    if (!signal_.wait_until(deadline)) return any_data();  // a stale raise only loops
  }
}

bool wait_until(const std::function<bool()>& predicate, std::chrono::nanoseconds timeout,
                std::chrono::nanoseconds poll_period) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (predicate()) return true;
    const auto now = Clock::now();
    if (now >= deadline) return false;
    std::this_thread::sleep_for(std::min<std::chrono::nanoseconds>(poll_period, deadline - now));
  }
}

}  // namespace teleop::dds
