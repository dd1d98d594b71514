#include "dds/dynamic_reader.hpp"

#include <array>

namespace teleop::dds {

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

DynamicWriter::DynamicWriter(const Participant& participant, const TopicType& type, const std::string& topic,
                             const QosProfile& profile)
    : type_(&type), topic_(detail::create_topic(participant, type.descriptor, topic)),
      core_(participant, topic_.get(), topic, profile) {}

}  // namespace teleop::dds
