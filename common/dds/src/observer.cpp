#include "dds/observer.hpp"

#include <array>
#include <cstdio>

#include <dds/dds.h>

#include "dds/error.hpp"

namespace teleop::dds {

namespace {

std::string guid_text(const dds_guid_t& g) {
  std::string s = "0x";
  char b[3];
  for (unsigned char v : g.v) {
    std::snprintf(b, sizeof b, "%02x", v);
    s += b;
  }
  return s;
}

/// A reader of the built-in DCPSPublication topic, deleted with this.
struct BuiltinReader {
  explicit BuiltinReader(const Participant& p)
      : handle(dds_create_reader(p.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr)) {
    if (handle < 0) throw DdsError(handle, "dds_create_reader(DCPSPublication)");
  }
  ~BuiltinReader() { dds_delete(handle); }
  BuiltinReader(const BuiltinReader&) = delete;
  BuiltinReader& operator=(const BuiltinReader&) = delete;
  dds_entity_t handle;
};

}  // namespace

std::vector<PublicationInfo> publications(const Participant& participant) {
  BuiltinReader reader(participant);
  std::vector<PublicationInfo> out;
  constexpr std::size_t kMax = 4096;  // writers in one domain: a tool's view, far above a run's
  std::vector<void*> samples(kMax, nullptr);  // null buffers: Cyclone loans its own
  std::vector<dds_sample_info_t> infos(kMax);
  const dds_return_t n = dds_read(reader.handle, samples.data(), infos.data(), kMax, kMax);
  if (n < 0) throw DdsError(n, "dds_read(DCPSPublication)");
  for (int i = 0; i < n; ++i) {
    if (!infos[i].valid_data || infos[i].instance_state != DDS_IST_ALIVE) continue;
    const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
    PublicationInfo info{e->topic_name ? e->topic_name : "", e->type_name ? e->type_name : "", {}, guid_text(e->key)};
    uint32_t count = 0;
    char** names = nullptr;
    if (e->qos && dds_qget_partition(e->qos, &count, &names)) {
      for (uint32_t k = 0; k < count; ++k) {
        info.partitions.emplace_back(names[k]);
        dds_free(names[k]);
      }
      dds_free(names);
    }
    out.push_back(std::move(info));
  }
  if (n > 0) dds_return_loan(reader.handle, samples.data(), n);
  return out;
}

DynamicReader::DynamicReader(const Participant& participant, const TopicType& type, std::string topic,
                             const QosProfile& profile)
    : type_(type),
      topic_(detail::create_topic(participant, type.descriptor, topic)),
      core_(participant, topic_.get(), topic, profile),
      storage_((type.sample_size * detail::kMaxTakeBatch + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t)) {}

std::size_t DynamicReader::take_each(const std::function<void(const void*, const SampleMeta&)>& fn) {
  constexpr std::size_t kBatch = detail::kMaxTakeBatch;
  std::array<void*, kBatch> buffers;
  std::array<bool, kBatch> valid;
  std::array<SampleMeta, kBatch> meta;
  auto* base = reinterpret_cast<unsigned char*>(storage_.data());
  // Each sample at a multiple of its size: the generated structs need no more than their own alignment,
  // which divides their size.
  for (std::size_t i = 0; i < kBatch; ++i) buffers[i] = base + i * type_.sample_size;
  std::size_t count = 0;
  for (;;) {
    const std::size_t n = core_.take_batch(buffers.data(), valid.data(), meta.data(), kBatch);
    for (std::size_t i = 0; i < n; ++i)
      if (valid[i]) {
        ++count;
        fn(buffers[i], meta[i]);
      }
    if (n < kBatch) return count;
  }
}

}  // namespace teleop::dds
