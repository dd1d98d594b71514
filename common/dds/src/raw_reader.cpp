// The Cyclone calls behind RawReader (dds_takecdr, ddsi_serdata) and PublicationDiscovery
// (DCPSPublication).
#include "dds/raw_reader.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <cstdio>

#include "core/run_clock.hpp"
#include "dds/error.hpp"
#include "qos_internal.hpp"

namespace teleop::dds {

namespace {

std::string guid_hex(const dds_guid_t& guid) {
  std::string s(32, '0');
  for (int i = 0; i < 16; ++i) std::snprintf(&s[static_cast<std::size_t>(2 * i)], 3, "%02x", guid.v[i]);
  return s;
}

PublicationInfo to_info(const dds_builtintopic_endpoint_t& e, uint64_t handle) {
  PublicationInfo p;
  p.handle = handle;
  p.guid = guid_hex(e.key);
  p.topic_name = e.topic_name != nullptr ? e.topic_name : "";
  p.type_name = e.type_name != nullptr ? e.type_name : "";
  if (e.qos != nullptr) {
    uint32_t n = 0;
    char** names = nullptr;
    if (dds_qget_partition(e.qos, &n, &names)) {
      for (uint32_t i = 0; i < n; ++i) {
        p.partitions.emplace_back(names[i]);
        dds_free(names[i]);
      }
      dds_free(static_cast<void*>(names));
    }
    dds_reliability_kind_t kind = DDS_RELIABILITY_BEST_EFFORT;
    dds_duration_t blocking = 0;
    if (dds_qget_reliability(e.qos, &kind, &blocking))
      p.reliability = kind == DDS_RELIABILITY_RELIABLE ? Reliability::reliable : Reliability::best_effort;
    dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
    if (dds_qget_durability(e.qos, &durability))
      p.durability = durability == DDS_DURABILITY_VOLATILE ? Durability::volatile_kind : Durability::transient_local;
  }
  return p;
}

}  // namespace

RawReader::RawReader(const Participant& participant, const TopicType& type, const std::string& topic,
                     const QosProfile& profile)
    : type_(&type), topic_name_(topic), topic_(detail::create_topic(participant, type.descriptor, topic)) {
  const detail::QosPtr qos = detail::make_qos(profile);
  reader_ = detail::Handle(check(dds_create_reader(participant.subscriber(), topic_.get(), qos.get(), nullptr),
                                 "dds_create_reader(raw, topic '" + topic + "', profile '" + profile.name + "')"));
}

std::size_t RawReader::take_batch() {
  struct ddsi_serdata* serdata[kBatch];
  dds_sample_info_t infos[kBatch];
  const dds_return_t rc = dds_takecdr(reader_.get(), serdata, kBatch, infos, DDS_ANY_STATE);
  if (rc < 0) check(rc, "dds_takecdr(topic '" + topic_name_ + "')");
  const int64_t now = run_clock_now_ns();
  for (dds_return_t i = 0; i < rc; ++i) {
    auto& buffer = buffers_[static_cast<std::size_t>(i)];
    const uint32_t size = ddsi_serdata_size(serdata[i]);  // the encapsulation header included
    buffer.resize(size);
    ddsi_serdata_to_ser(serdata[i], 0, size, buffer.data());
    ddsi_serdata_unref(serdata[i]);
    auto& v = batch_[static_cast<std::size_t>(i)];
    v.data = std::span<const std::byte>(buffer.data(), buffer.size());
    v.source_timestamp_ns = infos[i].source_timestamp;
    v.arrival_ns = now;
    v.writer_handle = infos[i].publication_handle;
    v.valid_data = infos[i].valid_data;
  }
  return static_cast<std::size_t>(rc);
}

std::optional<PublicationInfo> RawReader::describe_writer(uint64_t writer_handle) const {
  dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader_.get(), writer_handle);
  if (e == nullptr) return std::nullopt;
  PublicationInfo p = to_info(*e, writer_handle);
  dds_builtintopic_free_endpoint(e);
  return p;
}

int RawReader::matched_writers() const {
  dds_subscription_matched_status_t status{};
  check(dds_get_subscription_matched_status(reader_.get(), &status),
        "dds_get_subscription_matched_status(raw, topic '" + topic_name_ + "')");
  return static_cast<int>(status.current_count);
}

PublicationDiscovery::PublicationDiscovery(const Participant& participant)
    : reader_(check(dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
                    "dds_create_reader(DCPSPublication)")),
      waitset_(check(dds_create_waitset(participant.handle()), "dds_create_waitset(DCPSPublication)")),
      condition_(check(dds_create_readcondition(reader_.get(), DDS_NOT_READ_SAMPLE_STATE),
                       "dds_create_readcondition(DCPSPublication)")) {
  check(dds_waitset_attach(waitset_.get(), condition_.get(), 0), "dds_waitset_attach(DCPSPublication)");
}

std::vector<PublicationInfo> PublicationDiscovery::take_new() {
  std::vector<PublicationInfo> found;
  for (;;) {
    constexpr int kN = 16;
    void* samples[kN] = {};
    dds_sample_info_t infos[kN];
    // Read (not take) the unread ones: the instances stay, so a writer is not reported again.
    const dds_return_t n = dds_read_mask(reader_.get(), samples, infos, kN, kN, DDS_NOT_READ_SAMPLE_STATE);
    if (n < 0) check(n, "dds_read(DCPSPublication)");
    for (dds_return_t i = 0; i < n; ++i)
      if (infos[i].valid_data && infos[i].instance_state == DDS_ALIVE_INSTANCE_STATE)
        found.push_back(to_info(*static_cast<const dds_builtintopic_endpoint_t*>(samples[i]), infos[i].instance_handle));
    if (n > 0) (void)dds_return_loan(reader_.get(), samples, n);
    if (n < kN) return found;
  }
}

bool PublicationDiscovery::wait(std::chrono::nanoseconds timeout) {
  const dds_return_t n = dds_waitset_wait(waitset_.get(), nullptr, 0, timeout.count() < 0 ? 0 : timeout.count());
  check(n, "dds_waitset_wait(DCPSPublication)");
  return n > 0;
}

}  // namespace teleop::dds
