#include "recording/mcap_writer.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <vector>

#include "recording/mcap_reader.hpp"

namespace teleop::recording {
namespace {

/// What the reader gives back of `file`: its counts, and each channel's sequences and the payloads.
struct ReadBack {
  McapReadResult result;
  std::map<uint16_t, std::vector<uint32_t>> sequences;
  std::vector<std::vector<std::byte>> payloads;
};

ReadBack read_back(const std::filesystem::path& file) {
  ReadBack r;
  r.result = read_mcap(file, {}, [&](const McapChannelInfo&, const McapMessageView& m) {
    r.sequences[m.channel_id].push_back(m.sequence);
    r.payloads.emplace_back(m.data.begin(), m.data.end());
  });
  return r;
}

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("teleop_mcap_" + name + "_" + std::to_string(::getpid()) + ".mcap");
}

std::vector<std::byte> payload(int i) {
  std::vector<std::byte> p(100);
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = static_cast<std::byte>((i + static_cast<int>(k)) & 0xFF);
  return p;
}

/// Bytes that zstd cannot shrink, so a chunk's size on disk is about its uncompressed size.
std::vector<std::byte> noise(int i) {
  std::vector<std::byte> p(100);
  uint32_t x = 2463534242U + static_cast<uint32_t>(i) * 7919U;
  for (auto& b : p) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    b = static_cast<std::byte>(x & 0xFF);
  }
  return p;
}

TEST(McapWriter, WritesEveryRecordOfTheLayoutAndEveryMessageReadsBack) {
  const auto file = temp_file("layout");
  {
    McapWriter w(file, {.chunk_size = 10'000});
    const uint16_t s = w.add_schema("teleop::msg::TaskState", "omgidl", "module teleop {};");
    const uint16_t a = w.add_channel(s, "master/measured_cp", "cdr", {{"writer_guid", "01"}});
    const uint16_t b = w.add_channel(s, "slave/measured_cp", "cdr", {});
    for (int i = 0; i < 1000; ++i) w.write_message(i % 3 == 0 ? b : a, static_cast<uint32_t>(i), 1000 + i, 900 + i, payload(i));
    w.close();
    EXPECT_EQ(w.statistics().message_count, 1000U);
    EXPECT_GT(w.statistics().chunk_count, 5U);  // ~122 bytes a message, 10 kB chunks
  }
  const auto r = read_back(file);
  const auto& records = r.result.records;
  EXPECT_TRUE(r.result.complete);  // the Footer and the closing magic
  EXPECT_EQ(records.at(Opcode::header), 1U);
  EXPECT_EQ(records.at(Opcode::schema), 2U);   // data section and summary
  EXPECT_EQ(records.at(Opcode::channel), 4U);  // 2 channels, twice
  EXPECT_EQ(records.at(Opcode::data_end), 1U);
  EXPECT_EQ(records.at(Opcode::statistics), 1U);
  EXPECT_EQ(records.at(Opcode::chunk_index), records.at(Opcode::chunk));  // a chunk index per chunk
  EXPECT_EQ(records.at(Opcode::message_index), 2 * records.at(Opcode::chunk));  // per channel and chunk
  EXPECT_EQ(records.at(Opcode::summary_offset), 4U);  // the schema, channel, statistics, chunk index groups
  EXPECT_EQ(r.sequences.at(0).size() + r.sequences.at(1).size(), 1000U);
  EXPECT_EQ(r.sequences.at(1).size(), 334U);
  ASSERT_EQ(r.payloads.size(), 1000U);
  EXPECT_EQ(r.payloads[7], payload(7));
  std::filesystem::remove(file);
}

TEST(McapWriter, AChunkClosesAfterItsIntervalOfLogTime) {
  const auto file = temp_file("interval");
  McapWriter w(file, {.chunk_interval_ns = 100});
  const uint16_t c = w.add_channel(0, "t", "cdr", {});
  for (int i = 0; i < 1000; ++i) w.write_message(c, 0, static_cast<uint64_t>(i) * 10, 0, payload(i));
  EXPECT_GE(w.statistics().chunk_count, 90U);  // one per 100 ns of log time
  w.close();
  std::filesystem::remove(file);
}

// A recorder killed mid-run: the file ends inside a chunk. Every whole chunk before it reads back.
TEST(McapWriter, AFileCutMidChunkKeepsEveryMessageOfItsWholeChunks) {
  const auto file = temp_file("cut");
  uint64_t after_chunks = 0;
  {
    McapWriter w(file, {.chunk_size = 5'000});
    const uint16_t c = w.add_channel(w.add_schema("T", "omgidl", "x"), "t", "cdr", {});
    for (int i = 0; i < 400; ++i) w.write_message(c, static_cast<uint32_t>(i), 10 + i, 10 + i, noise(i));
    w.flush_chunk();
    after_chunks = w.bytes_written();
    w.close();
  }
  const auto whole = read_back(file);
  ASSERT_EQ(whole.sequences.at(0).size(), 400U);
  // Cut in the middle of the last chunk's record.
  const auto chunks = whole.result.chunks;
  std::filesystem::resize_file(file, after_chunks - 2000);
  const auto cut = read_back(file);
  EXPECT_FALSE(cut.result.complete);
  EXPECT_EQ(cut.result.stopped.rfind("truncated record at byte ", 0), 0U) << cut.result.stopped;
  EXPECT_EQ(cut.result.records.count(Opcode::footer), 0U);
  EXPECT_EQ(cut.result.chunks, chunks - 1);
  const std::size_t kept = cut.sequences.at(0).size();
  EXPECT_GT(kept, 300U);
  EXPECT_LT(kept, 400U);
  // ... and they are the first `kept` messages, in order.
  for (std::size_t i = 0; i < kept; ++i) EXPECT_EQ(cut.sequences.at(0)[i], static_cast<uint32_t>(i));
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace teleop::recording
