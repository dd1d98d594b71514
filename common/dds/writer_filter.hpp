#pragma once
/// Which writers a reader takes samples from (docs/security.md, "Only the expected writers count"):
/// the one the scenario says feeds it, identified once per writer from what it announces
/// (writer_identity.hpp), and, per writer, only samples whose sequence number goes forward.
/// DDS-free (library teleop_dds_policies): ImpairedReader feeds it each sample's writer handle and
/// resolves a handle it has not seen through Cyclone (ReaderCore::describe_writer).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dds/writer_identity.hpp"

namespace teleop::dds {

/// What a reader learned about one writer at its first sample: its USER_DATA and what its
/// participant announces of itself (Cyclone's __Hostname, __ProcessName and __Pid properties).
struct WriterAnnouncement {
  std::optional<WriterIdentity> identity;  ///< the parsed USER_DATA; nothing if it is not an identity
  std::string user_data;                   ///< the USER_DATA as announced (printable bytes only), "" if none
  std::string host;                        ///< the participant's host name, "" if not announced
  std::string process;                     ///< the participant's process name, "" if not announced
  int64_t pid = 0;                         ///< the participant's process id, 0 if not announced
};

/// Who may feed a reader.
struct ExpectedWriter {
  /// The run whose writers count (the reader's own run id); "" turns the filter off (a reader of a
  /// process without an identity, e.g. a tool or a unit test, takes every writer's samples).
  std::string run;
  /// The service that writes the topic in the scenario; "" accepts any service of the run (topics
  /// several services write, e.g. the delay probes).
  std::string service;
  /// Whether each writer's samples carry a sequence number that increases by sample (the control
  /// links' JointState, TaskState and JointEffortCommand); a sample whose number goes back or repeats
  /// is then rejected as a regression.
  bool increasing_sequence = false;
};

/// Why the writer of `announced` may not feed a reader expecting `expected`, or nothing if it may.
std::optional<std::string> why_foreign(const ExpectedWriter& expected, const WriterAnnouncement& announced);

/// One writer whose samples were rejected because it is not the expected one.
struct ForeignWriter {
  WriterAnnouncement announced;
  std::string reason;    ///< why_foreign's text
  uint64_t samples = 0;  ///< its samples rejected so far
};

/// The per-reader filter. Fixed storage after construction: admit() allocates only on the first
/// sample of a writer it has not seen (the resolution and, for a foreign writer, its record).
/// Not thread-safe (one thread per reader, as ImpairedReader).
class WriterFilter {
 public:
  /// Writers tracked at once; the least recently seen is forgotten when a new one comes (it is
  /// resolved again if it writes again, and its sequence check starts over).
  static constexpr std::size_t kTrackedWriters = 16;
  /// Foreign writers recorded individually (for the log and loop.json); the samples of any further
  /// ones are still rejected and counted.
  static constexpr std::size_t kRecordedForeignWriters = 8;

  enum class Verdict : uint8_t { accepted, foreign, regression };

  explicit WriterFilter(ExpectedWriter expected) : expected_(std::move(expected)) {
    foreign_writers_.reserve(kRecordedForeignWriters);
  }

  /// The verdict on one sample of the writer `writer` (its DDS instance handle) with `sequence`
  /// (ignored unless increasing_sequence). `resolve(writer)` returns its WriterAnnouncement; it is
  /// called once per writer. `on_new_foreign(const ForeignWriter&)` is called once per recorded
  /// foreign writer, at its first sample (the caller logs it).
  template <class Resolve, class OnNewForeign>
  Verdict admit(uint64_t writer, uint64_t sequence, Resolve&& resolve, OnNewForeign&& on_new_foreign) {
    if (!active()) return Verdict::accepted;
    Slot& slot = find_or_resolve(writer, resolve, on_new_foreign);
    slot.last_seen = ++clock_;
    if (slot.foreign) {
      ++foreign_samples_;
      if (slot.record < foreign_writers_.size()) ++foreign_writers_[slot.record].samples;
      return Verdict::foreign;
    }
    if (expected_.increasing_sequence) {
      if (slot.have_sequence && sequence <= slot.last_sequence) {
        ++sequence_regressions_;
        return Verdict::regression;
      }
      slot.last_sequence = sequence;
      slot.have_sequence = true;
    }
    return Verdict::accepted;
  }

  /// Whether the filter looks at writers at all (ExpectedWriter::run set).
  [[nodiscard]] bool active() const noexcept { return !expected_.run.empty(); }
  [[nodiscard]] const ExpectedWriter& expected() const noexcept { return expected_; }
  /// Samples rejected because their writer is not the expected one.
  [[nodiscard]] uint64_t foreign_samples() const noexcept { return foreign_samples_; }
  /// Samples of an accepted writer rejected because their sequence number went back or repeated.
  [[nodiscard]] uint64_t sequence_regressions() const noexcept { return sequence_regressions_; }
  /// The foreign writers seen, at most kRecordedForeignWriters, in order of their first sample.
  [[nodiscard]] const std::vector<ForeignWriter>& foreign_writers() const noexcept { return foreign_writers_; }
  /// Foreign writers seen beyond those recorded.
  [[nodiscard]] uint64_t unrecorded_foreign_writers() const noexcept { return unrecorded_foreign_; }

 private:
  struct Slot {
    uint64_t writer = 0;
    uint64_t last_seen = 0;  // clock_ at its latest sample; 0: free
    uint64_t last_sequence = 0;
    bool have_sequence = false;
    bool foreign = false;
    std::size_t record = kRecordedForeignWriters;  // index in foreign_writers_, if recorded
  };

  template <class Resolve, class OnNewForeign>
  Slot& find_or_resolve(uint64_t writer, Resolve& resolve, OnNewForeign& on_new_foreign) {
    Slot* oldest = &slots_[0];
    for (auto& s : slots_) {
      if (s.last_seen != 0 && s.writer == writer) return s;
      if (s.last_seen < oldest->last_seen) oldest = &s;
    }
    *oldest = Slot{};
    oldest->writer = writer;
    WriterAnnouncement announced = resolve(writer);
    if (auto why = why_foreign(expected_, announced)) {
      oldest->foreign = true;
      if (foreign_writers_.size() < kRecordedForeignWriters) {
        oldest->record = foreign_writers_.size();
        foreign_writers_.push_back(ForeignWriter{std::move(announced), std::move(*why), 0});
        on_new_foreign(static_cast<const ForeignWriter&>(foreign_writers_.back()));
      } else {
        ++unrecorded_foreign_;
      }
    }
    return *oldest;
  }

  ExpectedWriter expected_;
  std::array<Slot, kTrackedWriters> slots_{};
  uint64_t clock_ = 0;
  uint64_t foreign_samples_ = 0;
  uint64_t sequence_regressions_ = 0;
  uint64_t unrecorded_foreign_ = 0;
  std::vector<ForeignWriter> foreign_writers_;
};

/// One line naming a foreign writer of `topic`: its host, process, what it announced and why it is
/// not the expected one (for the reading service's stderr).
std::string describe_foreign_writer(const std::string& topic, const ForeignWriter& w);

}  // namespace teleop::dds
