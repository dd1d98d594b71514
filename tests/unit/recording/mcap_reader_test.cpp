#include "recording/mcap_reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "recording/crc32.hpp"
#include "recording/mcap_writer.hpp"
#include "temp_dir.hpp"  // tests/unit/common

namespace teleop::recording {
namespace {

/// `n` bytes from `seed`: random (zstd cannot shrink them) or a compressible ramp.
std::vector<std::byte> bytes(std::size_t n, uint32_t seed, bool random) {
  std::mt19937 gen(seed);
  std::vector<std::byte> b(n);
  for (std::size_t k = 0; k < n; ++k) b[k] = static_cast<std::byte>(random ? gen() & 0xFF : (seed + k / 4) & 0xFF);
  return b;
}

std::vector<std::byte> file_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> b(raw.size());
  std::memcpy(b.data(), raw.data(), raw.size());
  return b;
}

void write_bytes(const std::filesystem::path& file, const std::vector<std::byte>& b) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

struct Written {
  uint16_t channel;
  uint32_t sequence;
  uint64_t log_time, publish_time;
  std::vector<std::byte> data;
  bool operator==(const Written&) const = default;
};

/// Every message of `file`, in file order, and the channels as on_channel saw them.
struct ReadAll {
  McapReadResult result;
  std::vector<McapChannelInfo> channels;
  std::vector<Written> messages;
};

ReadAll read_all(const std::filesystem::path& file) {
  ReadAll r;
  r.result = read_mcap(
      file, [&](const McapChannelInfo& c) { r.channels.push_back(c); },
      [&](const McapChannelInfo& c, const McapMessageView& m) {
        EXPECT_EQ(c.id, m.channel_id);
        r.messages.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time, {m.data.begin(), m.data.end()}});
      });
  return r;
}

struct ChunkPlace {
  uint64_t at = 0;   ///< the Chunk record's offset in the file [bytes]
  uint64_t end = 0;  ///< the end of the Chunk record, where its MessageIndex begins [bytes]
};

/// Writes `file` with one channel ("t", no schema) and one zstd chunk of `n` messages of `size`
/// bytes (every fourth one random, the others compressible); returns where the chunk is.
ChunkPlace write_one_chunk(const std::filesystem::path& file, uint32_t n, std::size_t size) {
  McapWriter w(file);
  const uint16_t c = w.add_channel(0, "t", "cdr", {});
  ChunkPlace place{w.bytes_written()};
  for (uint32_t i = 0; i < n; ++i) w.write_message(c, i, i, i, bytes(size, i, i % 4 == 0));
  w.flush_chunk();
  place.end = w.bytes_written() - (9 + 6 + 16 * n);  // its one MessageIndex: 9 + 2 + 4 + 16 bytes a message
  return place;
}

/// The exception read_mcap() throws for `file` ("" if none).
std::string read_error(const std::filesystem::path& file) {
  try {
    read_mcap(file, {}, {});
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(McapReader, ReadsBackWhatTheWriterWroteFieldForFieldAcrossChunks) {
  const test::TempDir dir;
  const auto file = dir.path() / "round.mcap";
  std::vector<Written> written;
  std::vector<McapChannelInfo> channels;
  uint32_t chunk_count = 0;
  {
    McapWriter w(file, {.chunk_size = 4'000});
    const uint16_t s1 = w.add_schema("teleop::msg::TaskState", "omgidl", "module teleop { struct TaskState {}; };");
    const uint16_t s2 = w.add_schema("teleop::msg::Clock", "omgidl", std::string("a\0b", 3));
    channels.push_back({0, "master/measured_cp", "cdr", {{"writer_guid", "01.02"}, {"qos", "reliable"}}, s1,
                        "teleop::msg::TaskState", "omgidl", "module teleop { struct TaskState {}; };"});
    channels.push_back({1, "lockstep/clock", "cdr", {}, s2, "teleop::msg::Clock", "omgidl", std::string("a\0b", 3)});
    channels.push_back({2, "raw", "", {{"k", ""}}, 0, "", "", ""});
    for (const auto& c : channels) ASSERT_EQ(w.add_channel(c.schema_id, c.topic, c.message_encoding, c.metadata), c.id);
    for (uint32_t i = 0; i < 600; ++i) {
      const auto ch = static_cast<uint16_t>(i % 3);
      // Every field distinct per message, a payload of 0 to 120 bytes, random or not.
      written.push_back({ch, 7 * i + ch, 1'700'000'000'000'000'000ULL + 1000ULL * i, 1'600'000'000'000'000'000ULL + i,
                         bytes(i % 121, i, i % 2 == 0)});
      const auto& m = written.back();
      w.write_message(m.channel, m.sequence, m.log_time, m.publish_time, m.data);
    }
    w.close();
    chunk_count = w.statistics().chunk_count;
  }
  ASSERT_GT(chunk_count, 5U);
  const auto r = read_all(file);
  EXPECT_TRUE(r.result.complete);
  EXPECT_EQ(r.result.stopped, "");
  EXPECT_EQ(r.result.chunks, chunk_count);
  EXPECT_EQ(r.result.messages, 600U);
  EXPECT_EQ(r.result.library, "teleop recorder");
  EXPECT_EQ(r.result.profile, "");
  EXPECT_EQ(r.channels, channels);
  ASSERT_EQ(r.messages.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) EXPECT_EQ(r.messages[i], written[i]) << "message " << i;
  // Top-level records: the summary repeats the schemas and channels; a chunk index per chunk.
  EXPECT_EQ(r.result.records.at(Opcode::header), 1U);
  EXPECT_EQ(r.result.records.at(Opcode::schema), 4U);
  EXPECT_EQ(r.result.records.at(Opcode::channel), 6U);
  EXPECT_EQ(r.result.records.at(Opcode::chunk), chunk_count);
  EXPECT_EQ(r.result.records.at(Opcode::chunk_index), chunk_count);
  EXPECT_EQ(r.result.records.at(Opcode::footer), 1U);
}

TEST(McapReader, AFileWithoutMessagesIsCompleteAndStillNamesItsChannels) {
  const test::TempDir dir;
  const auto bare = dir.path() / "bare.mcap";
  const auto quiet = dir.path() / "quiet.mcap";
  McapWriter(bare).close();
  {
    McapWriter w(quiet);
    w.add_channel(w.add_schema("T", "omgidl", "x"), "t", "cdr", {{"a", "b"}});
  }
  const auto b = read_all(bare);
  EXPECT_TRUE(b.result.complete);
  EXPECT_EQ(b.result.messages + b.result.chunks + b.channels.size(), 0U);
  const auto q = read_all(quiet);
  EXPECT_TRUE(q.result.complete);
  EXPECT_EQ(q.result.messages + q.result.chunks, 0U);
  ASSERT_EQ(q.channels.size(), 1U);
  EXPECT_EQ(q.channels[0].topic, "t");
  EXPECT_EQ(q.channels[0].schema_name, "T");
  EXPECT_EQ(q.channels[0].metadata.at("a"), "b");
}

// A recorder killed at any byte: no throw, and exactly the messages of the chunks whose record is
// whole come back, in order.
TEST(McapReader, AFileCutAtAnyOffsetGivesTheMessagesOfItsWholeChunks) {
  const test::TempDir dir;
  const auto file = dir.path() / "whole.mcap";
  std::vector<std::pair<uint64_t, std::size_t>> chunk_ends;  // (end of the Chunk record, messages so far)
  std::vector<Written> written;
  {
    McapWriter w(file);
    const uint16_t c = w.add_channel(w.add_schema("T", "omgidl", "x"), "t", "cdr", {});
    for (uint32_t i = 0; i < 360; ++i) {
      written.push_back({c, i, 10 + i, 5 + i, bytes(60, i, i % 3 != 0)});
      w.write_message(c, i, 10 + i, 5 + i, written.back().data);
      const uint32_t n = 20 + i / 60;  // chunks of 20 to 25 messages, the last one shorter
      if ((i + 1) % n != 0 && i + 1 != 360) continue;
      const std::size_t in_chunk = written.size() - (chunk_ends.empty() ? 0 : chunk_ends.back().second);
      w.flush_chunk();
      // A chunk is followed by its one MessageIndex record: 9 + 2 + 4 + 16 bytes a message.
      chunk_ends.emplace_back(w.bytes_written() - (9 + 6 + 16 * in_chunk), written.size());
    }
    w.close();
  }
  ASSERT_GT(chunk_ends.size(), 10U);
  const auto whole = file_bytes(file);
  const auto cut = dir.path() / "cut.mcap";
  write_bytes(cut, whole);
  std::vector<uint64_t> offsets;
  for (uint64_t at = 0; at < whole.size(); at += 7) offsets.push_back(at);
  for (const auto& [end, n] : chunk_ends)
    for (uint64_t at = end - 2; at <= end + 1; ++at) offsets.push_back(at);
  for (uint64_t at = 0; at < 40; ++at) offsets.push_back(at);  // the magic and the Header
  std::sort(offsets.rbegin(), offsets.rend());  // shrink the one copy step by step
  for (const uint64_t at : offsets) {
    std::filesystem::resize_file(cut, at);
    std::size_t expected = 0;
    for (const auto& [end, n] : chunk_ends)
      if (end <= at) expected = n;
    ReadAll r;
    ASSERT_NO_THROW(r = read_all(cut)) << "cut at " << at;
    ASSERT_FALSE(r.result.complete) << "cut at " << at;
    ASSERT_FALSE(r.result.stopped.empty()) << "cut at " << at;
    ASSERT_EQ(r.messages.size(), expected) << "cut at " << at << ": " << r.result.stopped;
    for (std::size_t i = 0; i < expected; ++i) ASSERT_EQ(r.messages[i], written[i]) << "cut at " << at;
  }
  write_bytes(cut, whole);
  std::filesystem::resize_file(cut, chunk_ends[3].first + 1);
  EXPECT_EQ(read_all(cut).result.stopped, "truncated record at byte " + std::to_string(chunk_ends[3].first));
  EXPECT_TRUE(read_all(file).result.complete);
}

// Any one byte of a chunk's compressed data flipped: a zstd error or a CRC mismatch, never wrong
// messages. (A few bits of a zstd stream are slack, e.g. in its entropy tables: flipping one of
// those decodes to the same records, which then read back right.)
TEST(McapReader, AFlippedByteInACompressedChunkThrowsNamingTheFileAndTheChunk) {
  const test::TempDir dir;
  const auto file = dir.path() / "flip.mcap";
  const auto [chunk_at, chunk_end] = write_one_chunk(file, 40, 50);
  // The compressed bytes follow the record head (9), the times, size and CRC (28), "zstd" (8) and
  // their uint64 length (8).
  const uint64_t data_at = chunk_at + 9 + 28 + 8 + 8;
  ASSERT_GT(chunk_end, data_at + 100);
  const auto good = file_bytes(file);
  const auto original = read_all(file).messages;
  const std::string where = "at byte " + std::to_string(chunk_at);
  int flips = 0, thrown = 0;
  for (uint64_t at = data_at; at < chunk_end; ++at) {
    for (const auto flip : {std::byte{0x01}, std::byte{0x80}}) {
      auto bad = good;
      bad[at] ^= flip;
      write_bytes(file, bad);
      ++flips;
      try {
        ASSERT_EQ(read_all(file).messages, original) << "byte " << at << " flipped reads back wrong, silently";
      } catch (const std::runtime_error& e) {
        ++thrown;
        const std::string what = e.what();
        ASSERT_NE(what.find("MCAP '" + file.string() + "': "), std::string::npos) << what;
        ASSERT_NE(what.find(where), std::string::npos) << "byte " << at << ": " << what;
      }
    }
  }
  EXPECT_GT(thrown, flips * 99 / 100) << thrown << " of " << flips << " flips thrown";
}

// Whatever byte of a file is corrupt (lengths, ids, strings, the summary), reading returns or throws
// std::runtime_error: never another exception, never a read out of bounds (run it under ASan).
TEST(McapReader, AnyCorruptByteOfAFileReadsOrThrowsARuntimeError) {
  const test::TempDir dir;
  const auto file = dir.path() / "any.mcap";
  {
    McapWriter w(file);
    const uint16_t c = w.add_channel(w.add_schema("T", "omgidl", "x"), "t", "cdr", {{"k", "v"}});
    for (uint32_t i = 0; i < 6; ++i) w.write_message(c, i, i, i, bytes(10, i, false));
  }
  const auto good = file_bytes(file);
  for (std::size_t at = 0; at < good.size(); ++at) {
    for (const auto value : {std::byte{0xFF}, std::byte{0x7F}, std::byte{0x00}}) {
      auto bad = good;
      bad[at] = value;
      write_bytes(file, bad);
      try {
        read_mcap(file, [](const McapChannelInfo&) {}, [](const McapChannelInfo&, const McapMessageView&) {});
      } catch (const std::runtime_error&) {  // NOLINT(bugprone-empty-catch): a readable verdict
      } catch (const std::exception& e) {
        ADD_FAILURE() << "byte " << at << " = " << static_cast<int>(value) << ": " << e.what();
      }
    }
  }
}

TEST(McapReader, BadMagicThrowsNamingTheFile) {
  const test::TempDir dir;
  const auto file = dir.path() / "magic.mcap";
  McapWriter(file).close();
  auto b = file_bytes(file);
  b[5] = std::byte{'1'};  // major version 1
  write_bytes(file, b);
  EXPECT_EQ(read_error(file), "MCAP '" + file.string() + "': bad magic (not an MCAP file) at byte 0");
  const auto text = dir.write("notes.mcap", "plain text, not a recording\n");
  EXPECT_NE(read_error(text).find("'" + text.string() + "': bad magic"), std::string::npos);
  const auto two = dir.write("two.mcap", "\x89M");  // a file cut right after its creation
  const auto r = read_all(two);
  EXPECT_FALSE(r.result.complete);
  EXPECT_EQ(r.result.stopped, "truncated magic at byte 0");
  EXPECT_NE(read_error(dir.path() / "absent.mcap").find("absent.mcap"), std::string::npos);
}

TEST(McapReader, AMessageOnAChannelWithoutItsChannelRecordThrows) {
  const test::TempDir dir;
  const auto file = dir.path() / "orphan.mcap";
  uint64_t from = 0, to = 0;
  {
    McapWriter w(file);
    const uint16_t a = w.add_channel(0, "a", "cdr", {});
    from = w.bytes_written();
    const uint16_t b = w.add_channel(0, "b", "cdr", {});
    to = w.bytes_written();
    w.write_message(a, 0, 1, 1, bytes(8, 1, false));
    w.write_message(b, 0, 2, 2, bytes(8, 2, false));
  }
  auto bytes_of = file_bytes(file);
  ASSERT_TRUE(read_error(file).empty());
  bytes_of.erase(bytes_of.begin() + static_cast<long>(from), bytes_of.begin() + static_cast<long>(to));  // b's Channel
  write_bytes(file, bytes_of);
  const std::string e = read_error(file);
  EXPECT_NE(e.find(file.string()), std::string::npos) << e;
  EXPECT_NE(e.find("a Message on unknown channel 1 at byte "), std::string::npos) << e;
}

// A corrupt uncompressed_size in a zstd chunk: the reader decodes what is there, then throws (it
// never allocates the size it was told).
TEST(McapReader, AChunkWhoseUncompressedSizeIsWrongThrows) {
  const test::TempDir dir;
  const auto file = dir.path() / "size.mcap";
  const uint64_t chunk_at = write_one_chunk(file, 10, 30).at;
  const auto good = file_bytes(file);
  const uint64_t size_at = chunk_at + 9 + 16;  // after the record head and the two times
  uint64_t size = 0;
  std::memcpy(&size, good.data() + size_at, 8);
  ASSERT_EQ(size, 10U * (9 + 22 + 30));
  for (const uint64_t wrong : {uint64_t{1} << 62, UINT64_MAX, size - 1, size + 1, uint64_t{0}}) {
    auto bad = good;
    std::memcpy(bad.data() + size_at, &wrong, 8);
    write_bytes(file, bad);
    EXPECT_NE(read_error(file).find("not its uncompressed_size " + std::to_string(wrong) + " at byte " +
                                    std::to_string(chunk_at)),
              std::string::npos)
        << read_error(file);
  }
}

template <class T>
void put(std::vector<std::byte>& b, T v) {
  const auto* p = reinterpret_cast<const std::byte*>(&v);
  b.insert(b.end(), p, p + sizeof v);
}

void put_str(std::vector<std::byte>& b, std::string_view s) {
  put(b, static_cast<uint32_t>(s.size()));
  const auto* p = reinterpret_cast<const std::byte*>(s.data());
  b.insert(b.end(), p, p + s.size());
}

void put_record(std::vector<std::byte>& b, Opcode op, const std::vector<std::byte>& content) {
  put(b, static_cast<uint8_t>(op));
  put(b, static_cast<uint64_t>(content.size()));
  b.insert(b.end(), content.begin(), content.end());
}

/// Channel 0 (`topic`, no schema) and a Message on `channel` with `payload`, as chunk records.
std::vector<std::byte> channel_and_message(uint16_t channel, std::string_view payload, std::string_view topic = "t") {
  std::vector<std::byte> ch, m, out;
  put(ch, uint16_t{0});
  put(ch, uint16_t{0});
  put_str(ch, topic);
  put_str(ch, "cdr");
  put(ch, uint32_t{0});
  put(m, channel);
  put(m, uint32_t{5});
  put(m, uint64_t{1000});
  put(m, uint64_t{900});
  for (const char c : payload) m.push_back(static_cast<std::byte>(c));
  put_record(out, Opcode::channel, ch);
  put_record(out, Opcode::message, m);
  return out;
}

/// What McapWriter never writes: magic, Header, one Chunk of `records` as they are (so uncompressed
/// unless `compression` lies), a top-level Message on channel 0, DataEnd, Footer, magic.
std::vector<std::byte> handmade(std::string_view compression, const std::vector<std::byte>& records, uint32_t crc) {
  std::vector<std::byte> out(reinterpret_cast<const std::byte*>(kMcapMagic.data()),
                             reinterpret_cast<const std::byte*>(kMcapMagic.data()) + kMcapMagic.size());
  std::vector<std::byte> header, chunk, data_end, footer;
  put_str(header, "");
  put_str(header, "hand");
  put_record(out, Opcode::header, header);
  for (const uint64_t t : {uint64_t{1000}, uint64_t{1000}, uint64_t{records.size()}}) put(chunk, t);
  put(chunk, crc);
  put_str(chunk, compression);
  put(chunk, uint64_t{records.size()});
  chunk.insert(chunk.end(), records.begin(), records.end());
  put_record(out, Opcode::chunk, chunk);
  const auto top = channel_and_message(0, "top");
  out.insert(out.end(), top.begin() + static_cast<long>(top.size() - (9 + 22 + 3)), top.end());
  put(data_end, uint32_t{0});
  put_record(out, Opcode::data_end, data_end);
  for (int i = 0; i < 20; ++i) footer.push_back(std::byte{0});
  put_record(out, Opcode::footer, footer);
  out.insert(out.end(), out.begin(), out.begin() + static_cast<long>(kMcapMagic.size()));
  return out;
}

TEST(McapReader, ReadsAnUncompressedChunkAndATopLevelMessage) {
  const test::TempDir dir;
  const auto file = dir.path() / "plain.mcap";
  const auto records = channel_and_message(0, "in chunk");
  for (const uint32_t crc : {crc32_update(0, records.data(), records.size()), uint32_t{0}}) {
    write_bytes(file, handmade("", records, crc));
    const auto r = read_all(file);
    EXPECT_TRUE(r.result.complete) << r.result.stopped;
    EXPECT_EQ(r.result.library, "hand");
    EXPECT_EQ(r.result.chunks, 1U);
    ASSERT_EQ(r.channels.size(), 1U);
    ASSERT_EQ(r.messages.size(), 2U);
    const auto text = [](const Written& m) { return std::string(reinterpret_cast<const char*>(m.data.data()), m.data.size()); };
    EXPECT_EQ(text(r.messages[0]), "in chunk");
    EXPECT_EQ(text(r.messages[1]), "top");
    EXPECT_EQ(r.messages[0], (Written{0, 5, 1000, 900, r.messages[0].data}));
  }
  // The Channel record again, as other writers repeat it in every chunk: reported once.
  auto twice = records;
  twice.insert(twice.end(), records.begin(), records.end());
  write_bytes(file, handmade("", twice, 0));
  const auto r = read_all(file);
  EXPECT_EQ(r.channels.size(), 1U);
  EXPECT_EQ(r.messages.size(), 3U);
}

TEST(McapReader, AChunkThatIsNotReadableThrowsSayingWhy) {
  const test::TempDir dir;
  const auto file = dir.path() / "bad.mcap";
  const auto records = channel_and_message(0, "payload");
  const uint32_t crc = crc32_update(0, records.data(), records.size());
  const std::string chunk_at = "at byte " + std::to_string(kMcapMagic.size() + 9 + 12);  // after the Header
  const auto error = [&](std::string_view compression, const std::vector<std::byte>& recs, uint32_t c) {
    write_bytes(file, handmade(compression, recs, c));
    return read_error(file);
  };
  EXPECT_EQ(error("", records, crc + 1), "MCAP '" + file.string() + "': a chunk whose records fail its CRC " + chunk_at);
  EXPECT_NE(error("lz4", records, crc).find("unsupported chunk compression 'lz4' " + chunk_at), std::string::npos);
  EXPECT_NE(error("zstd", records, crc).find("zstd: "), std::string::npos);
  auto cut = records;
  cut.pop_back();  // the Message's length now runs one byte past the chunk
  EXPECT_NE(error("", cut, 0).find("a record that runs past its chunk at byte 29 of the records of the chunk " + chunk_at),
            std::string::npos)
      << error("", cut, 0);
  const auto short_message = channel_and_message(0, "");
  auto shorter = std::vector<std::byte>(short_message.begin(), short_message.end() - 1);
  shorter[29 + 1] = std::byte{21};  // the Message's length: one byte short of its fixed fields
  EXPECT_NE(error("", shorter, 0).find("a malformed Message record"), std::string::npos) << error("", shorter, 0);
  auto long_topic = records;
  long_topic[9 + 4] = std::byte{0xFF};  // the topic's length: past the Channel record
  EXPECT_NE(error("", long_topic, 0).find("a malformed Channel record (a field runs past its end) at byte 0 of"),
            std::string::npos);
  EXPECT_NE(error("", channel_and_message(3, "x"), 0).find("a Message on unknown channel 3"), std::string::npos);
  auto redefined = records;
  const auto other = channel_and_message(0, "payload", "u");
  redefined.insert(redefined.end(), other.begin(), other.end());
  EXPECT_NE(error("", redefined, 0).find("a second Channel record of id 0 that differs at byte 67 of"), std::string::npos)
      << error("", redefined, 0);
}

}  // namespace
}  // namespace teleop::recording
