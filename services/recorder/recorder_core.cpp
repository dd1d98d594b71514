#include "recorder/recorder_core.hpp"

#include <nlohmann/json.hpp>

namespace teleop::recorder {

RecorderCore::RecorderCore(recording::McapWriter& writer, std::string idl_text)
    : writer_(&writer), idl_text_(std::move(idl_text)) {}

uint16_t RecorderCore::channel(const ChannelSpec& spec) {
  const auto key = std::make_tuple(spec.topic, spec.writer_guid);
  if (auto it = channels_.find(key); it != channels_.end()) return it->second;
  auto schema = schemas_.find(spec.type_name);
  if (schema == schemas_.end())
    schema = schemas_.emplace(spec.type_name, writer_->add_schema(spec.type_name, "omgidl", idl_text_)).first;
  const uint16_t id = writer_->add_channel(
      schema->second, spec.topic, "cdr",
      {{"writer_guid", spec.writer_guid}, {"partition", spec.partition}, {"type", spec.type_name}});
  channels_.emplace(key, id);
  channel_topic_[id] = spec.topic;
  return id;
}

void RecorderCore::record(uint16_t channel_id, int64_t arrival_ns, int64_t source_ns,
                          std::span<const std::byte> data) {
  uint32_t& seq = sequence_[channel_id];
  writer_->write_message(channel_id, seq++, static_cast<uint64_t>(arrival_ns), static_cast<uint64_t>(source_ns), data);
}

nlohmann::json RecorderCore::summary() const {
  const auto& s = writer_->statistics();
  const double span_s = s.message_count > 1 ? static_cast<double>(s.message_end_time - s.message_start_time) * 1e-9 : 0.0;
  nlohmann::json topics = nlohmann::json::object();
  for (const auto& [id, topic] : channel_topic_) {
    auto& t = topics[topic];
    if (t.is_null()) t = {{"messages", 0}, {"channels", 0}, {"bytes", 0}};
    t["messages"] = t["messages"].get<uint64_t>() + s.channel_message_counts.at(id);
    t["bytes"] = t["bytes"].get<uint64_t>() + s.channel_bytes.at(id);
    t["channels"] = t["channels"].get<int>() + 1;
  }
  for (auto& [topic, t] : topics.items())
    t["bytes_per_s"] = span_s > 0 ? t["bytes"].get<double>() / span_s : 0.0;
  return {{"messages", s.message_count}, {"chunks", s.chunk_count}, {"span_s", span_s}, {"topics", topics}};
}

}  // namespace teleop::recorder
