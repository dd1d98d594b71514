// The Cyclone C calls behind Participant, Topic<T>, Writer<T> and Reader<T>.
#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <type_traits>

#include "core/run_clock.hpp"
#include "dds/detail/entity.hpp"
#include "dds/error.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/writer_filter.hpp"
#include "qos_internal.hpp"

namespace teleop::dds {

static_assert(std::is_same_v<dds_entity_t, std::int32_t>);

namespace detail {

void Handle::reset() noexcept {
  if (h_ > 0) {
    // Fails harmlessly (DDS_RETCODE_BAD_PARAMETER / ALREADY_DELETED) if a parent deleted it already.
    (void)dds_delete(h_);
  }
  h_ = 0;
}

namespace {

std::string in_quotes(const std::string& s) { return "'" + s + "'"; }

}  // namespace

dds_entity_t create_topic(const Participant& participant, const dds_topic_descriptor_t* descriptor,
                          const std::string& name) {
  return check(dds_create_topic(participant.handle(), descriptor, name.c_str(), nullptr, nullptr),
               "dds_create_topic(" + in_quotes(name) + " type " + descriptor->m_typename + ")");
}

// ---- WriterCore ---------------------------------------------------------------------------------

WriterCore::WriterCore(const Participant& participant, dds_entity_t topic,
                       const std::string& topic_name, const QosProfile& profile, bool in_run)
    : topic_name_(topic_name) {
  const QosPtr qos = make_qos(profile);
  if (const auto& identity = participant.writer_identity()) {
    const std::string user_data = identity->to_user_data();
    dds_qset_userdata(qos.get(), user_data.data(), user_data.size());
  }
  writer_ = Handle(check(dds_create_writer(in_run ? participant.publisher() : participant.handle(), topic, qos.get(), nullptr),
                         "dds_create_writer(topic " + in_quotes(topic_name_) + ", profile " +
                             in_quotes(profile.name) + ")"));
  check(dds_set_status_mask(writer_.get(), DDS_PUBLICATION_MATCHED_STATUS),
        "dds_set_status_mask(writer of " + in_quotes(topic_name_) + ")");
  if (!in_run) {
    uncounted_ = std::make_unique<std::atomic<uint64_t>>(0);
    written_ = uncounted_.get();
    return;
  }
  auto& tally = participant.topic_writes(topic_name_);
  tally.writers.push_back(writer_.get());
  written_ = &tally.written;
}

// The source time stamp is the run clock (CLOCK_REALTIME shifted on a host of a multi-host run).
void WriterCore::write(const void* sample) {
  const dds_return_t rc = dds_write_ts(writer_.get(), sample, run_clock_now_ns());
  if (rc < 0) check(rc, "dds_write_ts(topic " + in_quotes(topic_name_) + ")");  // builds the text only on failure
  written_->fetch_add(1, std::memory_order_relaxed);
}

void WriterCore::write(const void* sample, int64_t source_timestamp_ns) {
  const dds_return_t rc = dds_write_ts(writer_.get(), sample, source_timestamp_ns);
  if (rc < 0) check(rc, "dds_write_ts(topic " + in_quotes(topic_name_) + ")");
  written_->fetch_add(1, std::memory_order_relaxed);
}

bool WriterCore::try_write(const void* sample) {
  const dds_return_t rc = dds_write_ts(writer_.get(), sample, run_clock_now_ns());
  if (rc == DDS_RETCODE_TIMEOUT) return false;
  if (rc < 0) check(rc, "dds_write_ts(topic " + in_quotes(topic_name_) + ")");
  written_->fetch_add(1, std::memory_order_relaxed);
  return true;
}

int WriterCore::matched_readers() const {
  dds_publication_matched_status_t status{};
  const dds_return_t rc = dds_get_publication_matched_status(writer_.get(), &status);
  if (rc < 0) check(rc, "dds_get_publication_matched_status(topic " + in_quotes(topic_name_) + ")");
  return static_cast<int>(status.current_count);
}

bool WriterCore::wait_for_acks(int64_t timeout_ns) const {
  const dds_return_t rc = dds_wait_for_acks(writer_.get(), timeout_ns < 0 ? 0 : timeout_ns);
  if (rc == DDS_RETCODE_TIMEOUT) return false;
  check(rc, "dds_wait_for_acks(topic " + in_quotes(topic_name_) + ")");
  return true;
}

// ---- ReaderCore ---------------------------------------------------------------------------------

ReaderCore::ReaderCore(const Participant& participant, dds_entity_t topic,
                       const std::string& topic_name, const QosProfile& profile)
    : topic_name_(topic_name), participant_(participant.handle()), signal_(std::make_unique<DataSignal>()) {
  const QosPtr qos = make_qos(profile);
  reader_ = Handle(check(dds_create_reader(participant.subscriber(), topic, qos.get(), nullptr),
                         "dds_create_reader(topic " + in_quotes(topic_name_) + ", profile " +
                             in_quotes(profile.name) + ")"));
  // Only the matched status may trigger the reader's status condition, which match waits attach
  // (a deadline-missed status nobody reads would make them spin); the notifier adds DATA_AVAILABLE,
  // which its listener resets on each call.
  check(dds_set_status_mask(reader_.get(), DDS_SUBSCRIPTION_MATCHED_STATUS),
        "dds_set_status_mask(reader of " + in_quotes(topic_name_) + ")");
  // Samples that arrive before the listener is in place are seen by wait_for_data()'s has_data().
  notifier_ = std::make_unique<DataNotifier>(reader_.get(), topic_name_, signal_.get());
}

std::size_t ReaderCore::take_batch(void** buffers, bool* valid, SampleMeta* meta, std::size_t n) {
  if (n > kMaxTakeBatch) n = kMaxTakeBatch;
  dds_sample_info_t infos[kMaxTakeBatch];
  const dds_return_t rc =
      dds_take(reader_.get(), buffers, infos, n, static_cast<uint32_t>(n));
  if (rc < 0) check(rc, "dds_take(topic " + in_quotes(topic_name_) + ")");
  if (rc == 0) return 0;
  const int64_t now = run_clock_now_ns();
  for (dds_return_t i = 0; i < rc; ++i) {
    valid[i] = infos[i].valid_data;
    meta[i].source_timestamp_ns = infos[i].source_timestamp;
    meta[i].take_time_ns = now;
    meta[i].available_time_ns = now;
    meta[i].writer_handle = infos[i].publication_handle;
  }
  return static_cast<std::size_t>(rc);
}

bool ReaderCore::wait_for_data(int64_t timeout_ns) {
  if (notifier_->has_data()) return true;
  const auto deadline = deadline_after(timeout_ns);
  for (;;) {
    // A raise may be stale (its sample was taken before this wait): hence the look, and the loop.
    const bool raised = signal_->wait_until(deadline);
    if (notifier_->has_data()) return true;
    if (!raised) return false;
  }
}

namespace {

/// Printable bytes of `data` (USER_DATA is octets; what is announced goes into logs and JSON).
std::string printable(const void* data, std::size_t size) {
  std::string text(static_cast<const char*>(data), size);
  for (auto& c : text)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  return text;
}

std::string property(const dds_qos_t* qos, const char* name) {
  char* value = nullptr;
  if (qos == nullptr || !dds_qget_prop(qos, name, &value) || value == nullptr) return {};
  std::string text = printable(value, std::strlen(value));
  dds_free(value);
  return text;
}

}  // namespace

WriterAnnouncement ReaderCore::describe_writer(uint64_t writer_handle) const {
  WriterAnnouncement a;
  dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader_.get(), writer_handle);
  if (endpoint == nullptr) return a;  // no longer matched: nothing to go by, so not the expected writer
  void* user_data = nullptr;
  std::size_t size = 0;
  if (endpoint->qos != nullptr && dds_qget_userdata(endpoint->qos, &user_data, &size) && size > 0) {
    a.user_data = printable(user_data, size);
    a.identity = parse_writer_identity(a.user_data);
  }
  dds_free(user_data);
  const dds_instance_handle_t participant = endpoint->participant_instance_handle;
  dds_builtintopic_free_endpoint(endpoint);
  // The writer's participant announces its host, process name and pid (Cyclone's properties).
  if (participants_reader_.get() <= 0) {
    const dds_entity_t rd = dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);
    if (rd < 0) return a;
    participants_reader_ = Handle(rd);
  }
  void* samples[1] = {nullptr};
  dds_sample_info_t info[1];
  if (dds_read_instance(participants_reader_.get(), samples, info, 1, 1, participant) > 0 && info[0].valid_data) {
    const auto* p = static_cast<const dds_builtintopic_participant_t*>(samples[0]);
    a.host = property(p->qos, "__Hostname");
    a.process = property(p->qos, "__ProcessName");
    const std::string pid = property(p->qos, "__Pid");
    a.pid = std::strtoll(pid.c_str(), nullptr, 10);
  }
  if (samples[0] != nullptr) (void)dds_return_loan(participants_reader_.get(), samples, 1);
  return a;
}

int ReaderCore::matched_writers() const {
  dds_subscription_matched_status_t status{};
  const dds_return_t rc = dds_get_subscription_matched_status(reader_.get(), &status);
  if (rc < 0) check(rc, "dds_get_subscription_matched_status(topic " + in_quotes(topic_name_) + ")");
  return static_cast<int>(status.current_count);
}

}  // namespace detail

// ---- Participant --------------------------------------------------------------------------------

Participant::Participant(uint32_t domain_id) : Participant(domain_id, std::string()) {}

Participant::TopicWrites& Participant::topic_writes(const std::string& topic) const {
  return (*writes_)[topic];
}

// ---- Participant --------------------------------------------------------------------------------

/// The refused matches of a participant's endpoints, written by Cyclone's listener threads.
struct Participant::Refusals {
  mutable std::mutex mutex;
  std::vector<std::string> kept;
  uint64_t count = 0;

  void add(dds_entity_t endpoint, bool is_writer, uint32_t change, dds_qos_policy_id_t policy) {
    char topic[256] = "?";
    (void)dds_get_name(dds_get_topic(endpoint), topic, sizeof topic);
    const std::string line = std::string(is_writer ? "writer '" : "reader '") + topic + "' refused " +
                             (change == 1 ? std::string(is_writer ? "a reader" : "a writer")
                                          : std::to_string(change) + (is_writer ? " readers" : " writers")) +
                             ": incompatible " + detail::incompatible_policy(policy) + " (policy " +
                             std::to_string(static_cast<int>(policy)) + ")";
    std::fprintf(stderr, "dds: %s\n", line.c_str());  // one call: whole lines even beside other threads
    const std::lock_guard lock(mutex);
    count += change;
    if (kept.size() < kMaxRefusalsKept) kept.push_back(line);
  }
};

Participant::~Participant() = default;
Participant::Participant(Participant&&) noexcept = default;
Participant& Participant::operator=(Participant&&) noexcept = default;

std::vector<std::string> Participant::refused_matches() const {
  const std::lock_guard lock(refusals_->mutex);
  return refusals_->kept;
}

uint64_t Participant::refused_match_count() const {
  const std::lock_guard lock(refusals_->mutex);
  return refusals_->count;
}

Participant::Participant(uint32_t domain_id, std::string partition)
    : domain_id_(domain_id), partition_(std::move(partition)), refusals_(std::make_unique<Refusals>()) {
  const std::string where = "domain " + std::to_string(domain_id_) +
                            (partition_.empty() ? "" : ", partition '" + partition_ + "'");
  const char* uri = std::getenv("CYCLONEDDS_URI");
  // On the participant: its writers and readers inherit these callbacks (their own listeners leave
  // them unset), so a match refused at any time of the run is reported, not only those waited for.
  dds_listener_t* listener = dds_create_listener(refusals_.get());
  dds_lset_offered_incompatible_qos(listener, [](dds_entity_t writer, const dds_offered_incompatible_qos_status_t s,
                                                 void* arg) {
    static_cast<Refusals*>(arg)->add(writer, true, s.total_count_change, static_cast<dds_qos_policy_id_t>(s.last_policy_id));
  });
  dds_lset_requested_incompatible_qos(listener, [](dds_entity_t reader, const dds_requested_incompatible_qos_status_t s,
                                                   void* arg) {
    static_cast<Refusals*>(arg)->add(reader, false, s.total_count_change, static_cast<dds_qos_policy_id_t>(s.last_policy_id));
  });
  const dds_entity_t handle = dds_create_participant(domain_id_, nullptr, listener);
  dds_delete_listener(listener);
  participant_ = detail::Handle(
      check(handle, "dds_create_participant(" + where + ", CYCLONEDDS_URI=" + (uri ? uri : "<unset>") + ")"));
  detail::QosPtr qos = detail::make_empty_qos();
  if (!partition_.empty()) dds_qset_partition1(qos.get(), partition_.c_str());
  publisher_ = detail::Handle(check(dds_create_publisher(participant_.get(), qos.get(), nullptr),
                                    "dds_create_publisher(" + where + ")"));
  subscriber_ = detail::Handle(check(dds_create_subscriber(participant_.get(), qos.get(), nullptr),
                                     "dds_create_subscriber(" + where + ")"));
}

}  // namespace teleop::dds
