#pragma once
/// Waiting for discovery: "every reader has a writer, every writer has a reader" with a timeout.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dds/detail/entity.hpp"
#include "dds/participant.hpp"
#include "dds/reader.hpp"
#include "dds/writer.hpp"

namespace teleop::dds {

/// Waits on ONE waitset for several readers and writers (of any participants) to reach their
/// matched counts (Cyclone publication/subscription-matched status conditions: wakes on discovery
/// events, never polls).
///
///     MatchWaiter waiter;
///     waiter.add(state_reader).add(command_writer);
///     if (!waiter.wait(5s)) throw std::runtime_error("not matched: " + waiter.describe_unmatched());
class MatchWaiter {
 public:
  MatchWaiter();
  /// Same as MatchWaiter(); the participant is not needed (kept for call sites that pass it).
  explicit MatchWaiter(const Participant& participant);
  ~MatchWaiter();
  MatchWaiter(MatchWaiter&&) noexcept;
  MatchWaiter& operator=(MatchWaiter&&) noexcept;
  MatchWaiter(const MatchWaiter&) = delete;
  MatchWaiter& operator=(const MatchWaiter&) = delete;

  /// Requires `reader` to have at least `min_writers` matched writers. The reader must outlive the waiter.
  template <class T>
  MatchWaiter& add(const Reader<T>& reader, int min_writers = 1) {
    add_entity(reader.handle(), /*is_reader=*/true, min_writers, reader.topic_name());
    return *this;
  }
  /// Requires `writer` to have at least `min_readers` matched readers. The writer must outlive the waiter.
  template <class T>
  MatchWaiter& add(const Writer<T>& writer, int min_readers = 1) {
    add_entity(writer.handle(), /*is_reader=*/false, min_readers, writer.topic_name());
    return *this;
  }

  /// Requires the writer `writer` (a Writer's handle(), e.g. from Participant::writes()) of
  /// `topic_name` to have at least `min_readers` matched readers.
  MatchWaiter& add_writer(dds_entity_t writer, int min_readers, const std::string& topic_name) {
    add_entity(writer, /*is_reader=*/false, min_readers, topic_name);
    return *this;
  }

  /// Blocks until every added endpoint reaches its count or `timeout` passes; true if all reached.
  bool wait(std::chrono::nanoseconds timeout);
  /// Endpoints below their count right now, e.g. "reader 'master/measured_js' (0/1 writers)".
  [[nodiscard]] std::vector<std::string> unmatched() const;
  /// unmatched() joined with ", " (empty if all matched).
  [[nodiscard]] std::string describe_unmatched() const;

 private:
  struct Target {
    dds_entity_t entity;
    bool is_reader;
    int min_count;
    std::string topic_name;
  };
  void add_entity(dds_entity_t entity, bool is_reader, int min_count, const std::string& topic_name);
  [[nodiscard]] bool all_matched() const;

  detail::Handle waitset_;
  std::vector<Target> targets_;
};

/// Waits until any of several readers has a sample in its cache, so a loop that needs input from
/// many readers sleeps until one of them has data. It wakes the way Reader::wait_for_data() does:
/// from each reader's DATA_AVAILABLE listener raising one signal (detail::DataNotifier).
class DataWaiter {
 public:
  DataWaiter();
  ~DataWaiter();
  DataWaiter(const DataWaiter&) = delete;
  DataWaiter& operator=(const DataWaiter&) = delete;
  /// Wakes wait() while `reader` (a Reader's or RawReader's handle()) holds samples. The reader must
  /// outlive the waiter. A reader that is not a Reader's (RawReader) gets its DATA_AVAILABLE listener
  /// from this waiter, so it may be in one DataWaiter at a time (std::logic_error otherwise).
  /// Throws DdsError on failure.
  void add(dds_entity_t reader, const std::string& topic_name);
  /// Blocks until some added reader holds a sample (true) or `timeout` passes (false); false at
  /// once if no reader was added. Does not allocate.
  bool wait(std::chrono::nanoseconds timeout);

 private:
  [[nodiscard]] bool any_data() const;
  detail::DataSignal signal_;  // not movable: the notifiers hold its address
  std::vector<detail::DataNotifier*> notifiers_;               // of the added readers
  std::vector<std::unique_ptr<detail::DataNotifier>> owned_;  // installed by add(): removed before signal_ goes
};

/// Calls `predicate` every `poll_period` until it returns true (then returns true) or `timeout`
/// passes (returns false). For conditions without a DDS status; prefer MatchWaiter for matching.
bool wait_until(const std::function<bool()>& predicate, std::chrono::nanoseconds timeout,
                std::chrono::nanoseconds poll_period = std::chrono::milliseconds(5));

}  // namespace teleop::dds
