#include "replay_command.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/run_clock.hpp"
#include "dds/dynamic_reader.hpp"
#include "dds/env.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic_types.hpp"
#include "recording/mcap_reader.hpp"
#include "runtime/signals.hpp"

namespace teleop::cli {

namespace {

using Clock = std::chrono::steady_clock;

/// The run's own machinery: replaying it would start, stop or stall a live run.
bool is_machinery(std::string_view type) {
  return type == "teleop::msg::RunControl" || type == "teleop::msg::LockstepClock" ||
         type == "teleop::msg::AgentMessage";
}

/// A recorded sample, decoded, with its recorded publication time.
struct Item {
  int64_t published_ns;
  std::size_t topic;  // index into Recording::topics
  std::vector<std::max_align_t> sample;
};

struct Recording {
  std::vector<std::string> topics;  // replayed, in order of first appearance
  std::vector<const dds::TopicType*> types;
  std::set<std::string> held;       // every topic the file holds
  std::vector<Item> items;
  std::map<std::string, uint64_t> undecodable;
};

Recording load(const std::filesystem::path& file, const ReplayOptions& opt) {
  Recording rec;
  std::map<uint16_t, std::size_t> channel_topic;
  const auto on_channel = [&](const recording::McapChannelInfo& c) {
    rec.held.insert(c.topic);
    const auto* type = dds::find_topic_type(c.schema_name);
    if (type == nullptr || is_machinery(type->name)) return;
    if (!opt.topics.empty() && std::find(opt.topics.begin(), opt.topics.end(), c.topic) == opt.topics.end()) return;
    auto at = std::find(rec.topics.begin(), rec.topics.end(), c.topic);
    if (at == rec.topics.end()) {
      rec.topics.push_back(c.topic);
      rec.types.push_back(type);
      at = rec.topics.end() - 1;
    } else if (rec.types[static_cast<std::size_t>(at - rec.topics.begin())] != type) {
      throw std::runtime_error(file.string() + ": topic " + c.topic + " is recorded with two types");
    }
    channel_topic[c.id] = static_cast<std::size_t>(at - rec.topics.begin());
  };
  const auto on_message = [&](const recording::McapChannelInfo& c, const recording::McapMessageView& m) {
    const auto it = channel_topic.find(c.id);
    if (it == channel_topic.end()) return;
    const auto& type = *rec.types[it->second];
    Item item{static_cast<int64_t>(m.publish_time), it->second,
              std::vector<std::max_align_t>((type.sample_size + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t))};
    if (dds::decode_serialized(type, m.data, item.sample.data())) {
      ++rec.undecodable[c.topic];  // counted and never published
      return;
    }
    rec.items.push_back(std::move(item));
  };
  recording::read_mcap(file, on_channel, on_message);
  std::stable_sort(rec.items.begin(), rec.items.end(),
                   [](const Item& a, const Item& b) { return a.published_ns < b.published_ns; });
  return rec;
}

std::string joined(const auto& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "nothing" : s;
}

}  // namespace

int replay_recording(const std::filesystem::path& file, const RunTarget& target, const ReplayOptions& opt,
                     std::ostream& out) {
  if (!(opt.speed > 0)) throw std::invalid_argument("--speed must be > 0");
  const Recording rec = load(file, opt);
  if (rec.items.empty()) {
    std::cerr << "teleop replay: " << file.string() << " holds no sample of "
              << (opt.topics.empty() ? std::string("our topics") : joined(opt.topics)) << " (it holds: " << joined(rec.held)
              << ")\n";
    return 1;
  }
  dds::use_default_config_if_unset();
  dds::Participant participant(static_cast<uint32_t>(target.domain), target.partition);
  std::vector<std::unique_ptr<dds::DynamicWriter>> writers;
  for (std::size_t i = 0; i < rec.topics.size(); ++i)
    writers.push_back(std::make_unique<dds::DynamicWriter>(participant, *rec.types[i], rec.topics[i], dds::qos_profile(opt.qos)));
  const auto readers_by = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt.wait_readers_s));
  for (std::size_t i = 0; i < writers.size(); ++i) {
    const auto left = std::max<int64_t>(0, std::chrono::duration_cast<std::chrono::nanoseconds>(readers_by - Clock::now()).count());
    const bool matched = writers[i]->wait_for_readers(1, left);
    out << "replay: topic " << rec.topics[i] << " (" << rec.types[i]->name << ")"
        << (matched ? "" : ", no reader yet") << "\n";
  }
  out << std::flush;
  runtime::install_stop_signal_handlers();
  std::map<std::string, uint64_t> written;
  const int64_t first = rec.items.front().published_ns;
  const auto start = Clock::now();
  std::vector<std::max_align_t> buffer;
  for (const auto& item : rec.items) {
    if (runtime::stop_requested()) break;
    const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(static_cast<double>(item.published_ns - first) * 1e-9 / opt.speed));
    std::this_thread::sleep_until(due);
    const auto& type = *rec.types[item.topic];
    buffer = item.sample;
    const int64_t now = run_clock_now_ns();
    if (type.source_time_offset >= 0)
      std::memcpy(reinterpret_cast<std::byte*>(buffer.data()) + type.source_time_offset, &now, sizeof now);
    writers[item.topic]->write(buffer.data(), now);
    ++written[rec.topics[item.topic]];
  }
  for (const auto& w : writers) w->wait_for_acks(1'000'000'000);
  nlohmann::json summary;
  summary["file"] = file.string();
  summary["written"] = written;
  summary["undecodable"] = rec.undecodable;
  summary["recorded_s"] = static_cast<double>(rec.items.back().published_ns - first) * 1e-9;
  summary["wall_s"] = std::chrono::duration<double>(Clock::now() - start).count();
  summary["speed"] = opt.speed;
  out << "replay: summary " << summary.dump() << "\n" << std::flush;
  return 0;
}

}  // namespace teleop::cli
