#include "recorder/recorder_node.hpp"

#include <sys/resource.h>

#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/raw_reader.hpp"
#include "dds/topic_types.hpp"
#include "dds/wait.hpp"
#include "recorder/recorder_core.hpp"
#include "recording/mcap_writer.hpp"
#include "runtime/signals.hpp"

namespace teleop::recorder {

namespace {

using Clock = std::chrono::steady_clock;

/// The readers' QoS: "agent" (reliable, keep all, volatile, no deadline: the cache never drops a
/// sample) with the writer's own reliability and durability: a reader requesting reliable does not
/// match a best-effort "control" writer, and a transient-local writer's history is wanted.
dds::QosProfile reader_qos(const dds::PublicationInfo& w) {
  dds::QosOverrides o;
  o.reliability = w.reliability;
  o.durability = w.durability;
  return dds::with_overrides(dds::qos_profile("agent"), o);
}

struct TopicReader {
  std::unique_ptr<dds::RawReader> reader;
  std::map<uint64_t, uint16_t> channels;  // writer handle -> MCAP channel
};

}  // namespace

nlohmann::json record_run(const RecorderOptions& options) {
  const auto start = Clock::now();
  const auto deadline = options.duration_s ? start + std::chrono::duration_cast<Clock::duration>(
                                                         std::chrono::duration<double>(*options.duration_s))
                                           : Clock::time_point::max();
  dds::Participant discovery_participant(options.domain);
  dds::PublicationDiscovery discovery(discovery_participant);
  std::string partition = options.partition;
  std::unique_ptr<dds::Participant> participant;
  recording::McapWriter writer(options.out);
  RecorderCore core(writer, std::string(dds::idl_text()));
  std::map<std::string, TopicReader> readers;  // by topic
  auto waiter = std::make_unique<dds::DataWaiter>();
  uint64_t invalid = 0;

  auto follow = [&](const dds::PublicationInfo& w) {
    const dds::TopicType* type = dds::find_topic_type(w.type_name);
    if (type == nullptr || readers.contains(w.topic_name)) return;
    if (!options.topics.empty() && !options.topics.contains(w.topic_name)) return;
    if (partition.empty()) {
      if (w.partitions.empty() || w.partitions.front().empty()) return;
      partition = w.partitions.front();
      std::cout << "recorder: following partition " << partition << "\n" << std::flush;
    }
    bool in_partition = false;
    for (const auto& p : w.partitions) in_partition = in_partition || p == partition;
    if (!in_partition) return;
    if (!participant) participant = std::make_unique<dds::Participant>(options.domain, partition);
    auto& r = readers[w.topic_name];
    r.reader = std::make_unique<dds::RawReader>(*participant, *type, w.topic_name, reader_qos(w));
    waiter->add(r.reader->handle(), w.topic_name);
    std::cout << "recorder: topic " << w.topic_name << " (" << w.type_name << ", "
              << (w.reliability == dds::Reliability::reliable ? "reliable" : "best_effort") << ")\n"
              << std::flush;
  };
  auto drain = [&] {
    for (auto& [topic, r] : readers) {
      r.reader->take_each([&](const dds::RawSampleView& s) {
        if (!s.valid_data) {
          ++invalid;
          return;
        }
        auto it = r.channels.find(s.writer_handle);
        if (it == r.channels.end()) {
          ChannelSpec spec{topic, std::string(r.reader->type().name), "", partition};
          if (auto w = r.reader->describe_writer(s.writer_handle)) spec.writer_guid = w->guid;
          else spec.writer_guid = "handle:" + std::to_string(s.writer_handle);
          it = r.channels.emplace(s.writer_handle, core.channel(spec)).first;
        }
        core.record(it->second, s.arrival_ns, s.source_timestamp_ns, s.data);
      });
    }
  };

  std::cout << "recorder: recording domain " << options.domain << " into " << options.out.string() << "\n"
            << std::flush;
  auto last_flush = Clock::now();
  while (!runtime::stop_requested() && Clock::now() < deadline) {
    for (const auto& w : discovery.take_new()) follow(w);
    // Before the first topic the waiter has nothing to wait on (it returns at once): wait for a writer.
    if (readers.empty()) discovery.wait(std::chrono::milliseconds(20));
    else waiter->wait(std::chrono::milliseconds(20));
    drain();
    // An idle recorder still writes what it holds once a second (a crash loses at most that).
    if (Clock::now() - last_flush > std::chrono::seconds(1)) {
      writer.flush_chunk();
      last_flush = Clock::now();
    }
  }
  drain();
  writer.close();
  nlohmann::json summary = core.summary();
  summary["partition"] = partition;
  summary["invalid_samples"] = invalid;
  summary["file_bytes"] = writer.bytes_written();
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  summary["cpu_s"] = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                     static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
  summary["max_rss_kib"] = usage.ru_maxrss;
  summary["wall_s"] = std::chrono::duration<double>(Clock::now() - start).count();
  waiter.reset();  // before the readers
  return summary;
}

}  // namespace teleop::recorder
