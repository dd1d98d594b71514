// Serialised size of a sample: write it to a local reader and look at the serdata Cyclone keeps.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "dds/detail/entity.hpp"
#include "dds/error.hpp"
#include "dds/serialized_size.hpp"

namespace teleop::dds::detail {

std::size_t serialized_size(const Participant& participant, const dds_topic_descriptor_t* descriptor,
                            const void* sample) {
  // A topic name of this process only, in a partition of its own: no other reader sees the sample.
  const std::string name = std::string("teleop_serialized_size_") + std::to_string(getpid());
  const std::string partition = "teleop_serialized_size_" + std::to_string(getpid());
  const std::string what = std::string("serialized_size(") + descriptor->m_typename + ")";
  dds_qos_t* qos = dds_create_qos();
  dds_qset_partition1(qos, partition.c_str());
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  Handle publisher(dds_create_publisher(participant.handle(), qos, nullptr));
  Handle subscriber(dds_create_subscriber(participant.handle(), qos, nullptr));
  dds_delete_qos(qos);
  check(publisher.get(), what + ": dds_create_publisher");
  check(subscriber.get(), what + ": dds_create_subscriber");
  Handle topic(check(dds_create_topic(participant.handle(), descriptor, name.c_str(), nullptr, nullptr),
                     what + ": dds_create_topic"));
  // Reader first: a writer delivers to the local readers matched when it writes.
  Handle reader(check(dds_create_reader(subscriber.get(), topic.get(), nullptr, nullptr), what + ": dds_create_reader"));
  Handle writer(check(dds_create_writer(publisher.get(), topic.get(), nullptr, nullptr), what + ": dds_create_writer"));
  check(dds_write(writer.get(), sample), what + ": dds_write");
  ddsi_serdata* serdata = nullptr;
  dds_sample_info_t info;
  // Local delivery happens in dds_write; the retry only guards against a slower matching.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const dds_return_t n = check(dds_takecdr(reader.get(), &serdata, 1, &info, DDS_ANY_STATE), what + ": dds_takecdr");
    if (n > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (serdata == nullptr) check(DDS_RETCODE_TIMEOUT, what + ": the local reader received nothing within 1 s");
  constexpr std::size_t kEncapsulationHeader = 4;
  const std::size_t size = ddsi_serdata_size(serdata) - kEncapsulationHeader;
  ddsi_serdata_unref(serdata);
  return size;
}

}  // namespace teleop::dds::detail
