#pragma once
/// DDS domain participant plus the publisher and subscriber every writer/reader of it uses.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <optional>

#include "dds/detail/entity.hpp"
#include "dds/writer_identity.hpp"

namespace teleop::dds {

/// A DDS domain participant (RAII, move-only) with one publisher and one subscriber carrying the
/// run's partition, so runs sharing a domain stay isolated. Deleting it deletes every entity created
/// from it; destroy Writers/Readers/Topics first (declare the Participant before them).
///
/// Call use_default_config_if_unset() before the first Participant of a process.
class Participant {
 public:
  /// Joins `domain_id` (0..232 with the default port mapping) in the default partition.
  /// Throws DdsError (e.g. for an invalid domain id or a rejected CYCLONEDDS_URI configuration).
  explicit Participant(uint32_t domain_id);
  /// Joins `domain_id` in `partition` (empty = the default partition ""). Only writers and readers of
  /// the same partition match. No wildcards ('*', '?'): they would match other runs' partitions.
  Participant(uint32_t domain_id, std::string partition);

  Participant(Participant&&) noexcept;
  Participant& operator=(Participant&&) noexcept;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  ~Participant();

  /// Cyclone participant handle (for diagnostics; services never call dds_* themselves).
  [[nodiscard]] dds_entity_t handle() const noexcept { return participant_.get(); }
  /// Publisher every Writer of this participant is created in.
  [[nodiscard]] dds_entity_t publisher() const noexcept { return publisher_.get(); }
  /// Subscriber every Reader of this participant is created in.
  [[nodiscard]] dds_entity_t subscriber() const noexcept { return subscriber_.get(); }
  [[nodiscard]] uint32_t domain_id() const noexcept { return domain_id_; }
  [[nodiscard]] const std::string& partition() const noexcept { return partition_; }

  /// Makes `identity` the USER_DATA of every writer created from now on, and the run whose writers
  /// this participant's readers created from now on accept (writer_filter.hpp; docs/security.md).
  /// A service process sets it once, right after creating its participant. Without one, writers
  /// announce nothing and readers take every writer's samples.
  void set_writer_identity(WriterIdentity identity) { identity_ = std::move(identity); }
  [[nodiscard]] const std::optional<WriterIdentity>& writer_identity() const noexcept { return identity_; }

  /// What this participant's writers of one topic wrote so far, and which writers they are.
  struct TopicWrites {
    std::atomic<uint64_t> written{0};   ///< samples written (successful writes)
    std::vector<dds_entity_t> writers;  ///< the writers' handles, in creation order
  };
  using WriteTally = std::map<std::string, TopicWrites, std::less<>>;
  /// Per topic, every sample this participant's writers wrote. A lockstep service reports these
  /// counts after each tick, so its readers know how many samples to wait for (docs/time.md).
  [[nodiscard]] const WriteTally& writes() const noexcept { return *writes_; }
  /// The entry of `topic`, made on first use; every Writer registers itself here at creation.
  TopicWrites& topic_writes(const std::string& topic) const;

  /// Every match with a peer endpoint that DDS refused for one of this participant's writers or
  /// readers, at any time of its life (a foreign vendor's reader, another build's writer, a tool
  /// with other QoS), one line each: "writer 'slave/measured_js' refused a reader: incompatible
  /// data representation (...)". Each is also written to stderr (the service's log) as it happens;
  /// the first kMaxRefusalsKept are kept here. DDS names the policy, not the peer.
  [[nodiscard]] std::vector<std::string> refused_matches() const;
  static constexpr std::size_t kMaxRefusalsKept = 32;
  /// How many refusals there were (also those no longer kept).
  [[nodiscard]] uint64_t refused_match_count() const;

 private:
  struct Refusals;
  uint32_t domain_id_;
  std::string partition_;
  std::optional<WriterIdentity> identity_;
  std::unique_ptr<Refusals> refusals_;  // the listener's argument: declared before the participant, deleted after it
  detail::Handle participant_;  // declared first: deleted last (deleting it deletes the children)
  detail::Handle publisher_;
  detail::Handle subscriber_;
  std::unique_ptr<WriteTally> writes_ = std::make_unique<WriteTally>();  // a stable address: writers point into it
};

}  // namespace teleop::dds
