#pragma once
/// The recorder's core, without DDS: serialized samples in, MCAP records out. One Schema per IDL
/// type (encoding "omgidl", data = the whole IDL text), one Channel per topic and writer (message
/// encoding "cdr", metadata: the writer's GUID, partition and type), one Message per sample
/// (log_time = arrival, publish_time = source timestamp, sequence counted per channel).
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <tuple>

#include <nlohmann/json_fwd.hpp>

#include "recording/mcap_writer.hpp"

namespace teleop::recorder {

/// Who wrote a channel's samples.
struct ChannelSpec {
  std::string topic;      ///< DDS topic name, "master/measured_cp"
  std::string type_name;  ///< scoped IDL name, "teleop::msg::TaskState"
  std::string writer_guid;  ///< 32 hex digits
  std::string partition;
};

class RecorderCore {
 public:
  /// Records into `writer` (which must outlive this), with `idl_text` as every schema's data.
  RecorderCore(recording::McapWriter& writer, std::string idl_text);

  /// The channel of `spec`'s topic and writer, written on first use (and its type's schema).
  uint16_t channel(const ChannelSpec& spec);
  /// One sample of `channel_id`: `data` is the serialized sample (encapsulation header + CDR).
  /// @param arrival_ns  when the recorder took it [ns since the Unix epoch]
  /// @param source_ns   its DDS source timestamp [ns since the Unix epoch]
  void record(uint16_t channel_id, int64_t arrival_ns, int64_t source_ns, std::span<const std::byte> data);

  /// Per topic: "messages", "channels", "bytes" (payload), "bytes_per_s" (over the recorded
  /// span of arrival times), and the file's "messages", "chunks", "span_s".
  [[nodiscard]] nlohmann::json summary() const;

 private:
  recording::McapWriter* writer_;
  std::string idl_text_;
  std::map<std::string, uint16_t, std::less<>> schemas_;  // IDL type -> schema id
  std::map<std::tuple<std::string, std::string>, uint16_t> channels_;  // (topic, guid) -> channel id
  std::map<uint16_t, std::string> channel_topic_;
  std::map<uint16_t, uint32_t> sequence_;
};

}  // namespace teleop::recorder
