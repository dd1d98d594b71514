// The Cyclone calls behind ForeignReader: a reader in the participant's implicit subscriber (the
// default partition) taking loaned samples (dds_take with null buffers, dds_return_loan).
#include "dds/foreign_reader.hpp"

#include <dds/dds.h>

#include "core/run_clock.hpp"
#include "dds/error.hpp"
#include "qos_internal.hpp"

namespace teleop::dds {

ForeignReaderCore::ForeignReaderCore(const Participant& participant, const dds_topic_descriptor_t* descriptor,
                                     const std::string& topic, const QosProfile& profile)
    : topic_name_(topic), topic_(detail::create_topic(participant, descriptor, topic)) {
  const detail::QosPtr qos = detail::make_qos(profile);
  reader_ = detail::Handle(check(dds_create_reader(participant.handle(), topic_.get(), qos.get(), nullptr),
                                 "dds_create_reader(foreign topic '" + topic + "', profile '" + profile.name + "')"));
}

std::size_t ForeignReaderCore::take_each(Callback fn, void* context) {
  constexpr std::size_t kBatch = detail::kMaxTakeBatch;
  std::size_t count = 0;
  for (;;) {
    void* samples[kBatch] = {};  // null: Cyclone lends its own buffers
    dds_sample_info_t infos[kBatch];
    const dds_return_t n = dds_take(reader_.get(), samples, infos, kBatch, kBatch);
    if (n < 0) check(n, "dds_take(foreign topic '" + topic_name_ + "')");
    const int64_t now = run_clock_now_ns();
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      SampleMeta meta;
      meta.source_timestamp_ns = infos[i].source_timestamp;
      meta.take_time_ns = now;
      meta.available_time_ns = now;
      meta.writer_handle = infos[i].publication_handle;
      fn(context, samples[i], meta);
      ++count;
    }
    if (n > 0) (void)dds_return_loan(reader_.get(), samples, n);
    if (static_cast<std::size_t>(n) < kBatch) return count;
  }
}

int ForeignReaderCore::matched_writers() const {
  dds_subscription_matched_status_t status{};
  check(dds_get_subscription_matched_status(reader_.get(), &status), "dds_get_subscription_matched_status('" + topic_name_ + "')");
  return static_cast<int>(status.current_count);
}

}  // namespace teleop::dds
