#pragma once
/// An MCAP file writer (https://mcap.dev/spec, major version 0), no DDS: the recorder's output.
///
/// Layout written:
///
///     Magic Header(profile "")                                  -- at construction
///     { Schema | Channel }  Chunk(zstd){Message...}  MessageIndex...   ...  -- the data section
///     DataEnd  Schema... Channel... Statistics ChunkIndex...  SummaryOffset...  Footer Magic  -- close()
///
/// Schema and Channel records go to the file, outside chunks, when they are added (so before the
/// chunk holding their first message); messages are gathered into a chunk that is compressed with
/// zstd and written, followed by its MessageIndex records, once it holds `chunk_size` bytes or spans
/// `chunk_interval_ns` of log time (or on flush_chunk()). Records are only ever appended and the
/// file is flushed after each chunk: a process killed mid-run leaves a file whose every whole chunk
/// is readable by a streaming reader (no summary then).
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace teleop::recording {

/// MCAP record opcodes (spec, "Records").
enum class Opcode : uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  statistics = 0x0B,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

/// The 8 magic bytes at both ends of an MCAP file: 0x89 "MCAP" '0' "\r\n".
inline constexpr std::array<unsigned char, 8> kMcapMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

struct McapWriterOptions {
  std::size_t chunk_size = 1U << 20;               ///< uncompressed bytes that close a chunk [bytes]
  int64_t chunk_interval_ns = 1'000'000'000;       ///< log-time span that closes a chunk [ns]
  int zstd_level = 3;                              ///< zstd compression level (1 fastest .. 19)
  std::string library = "teleop recorder";         ///< the Header's library field
};

/// What a writer wrote so far.
struct McapStatistics {
  uint64_t message_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;  ///< earliest log time [ns] (0 before the first message)
  uint64_t message_end_time = 0;    ///< latest log time [ns]
  std::map<uint16_t, uint64_t> channel_message_counts;
  std::map<uint16_t, uint64_t> channel_bytes;  ///< message payload bytes per channel (not a spec field)
};

/// Writes one MCAP file (move-only; not thread-safe). Every method throws std::runtime_error naming
/// the file when a write fails.
class McapWriter {
 public:
  /// Creates (truncates) `file` and writes the magic and the Header record.
  explicit McapWriter(const std::filesystem::path& file, McapWriterOptions options = {});
  /// close() if still open; errors are swallowed (call close() to see them).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Writes a Schema record; returns its id (1, 2, ...).
  uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  /// Writes a Channel record of `schema_id` (0 = none); returns its id (0, 1, ...).
  uint16_t add_channel(uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                       const std::map<std::string, std::string>& metadata);
  /// Adds a Message record to the open chunk; writes the chunk when it is full or spans the interval.
  /// @param log_time     when the recorder received it [ns since the Unix epoch]
  /// @param publish_time when it was published (the source timestamp) [ns since the Unix epoch]
  void write_message(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                     std::span<const std::byte> data);
  /// Writes the open chunk (if it holds a message) and its MessageIndex records, and flushes the file.
  void flush_chunk();
  /// Writes the open chunk, DataEnd, the summary, the summary offsets, the Footer and the magic, and
  /// closes the file. Idempotent.
  void close();

  [[nodiscard]] const McapStatistics& statistics() const noexcept { return stats_; }
  /// Bytes written to the file so far.
  [[nodiscard]] uint64_t bytes_written() const noexcept { return offset_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  struct SchemaRecord {
    uint16_t id;
    std::string name, encoding, data;
  };
  struct ChannelRecord {
    uint16_t id, schema_id;
    std::string topic, message_encoding;
    std::map<std::string, std::string> metadata;
  };
  struct ChunkIndexRecord {
    uint64_t start_time, end_time, chunk_offset, chunk_length;
    std::map<uint16_t, uint64_t> index_offsets;
    uint64_t index_length, compressed_size, uncompressed_size;
  };
  void write_record(Opcode op, const std::vector<std::byte>& body);
  void write_raw(const void* data, std::size_t size);

  std::filesystem::path path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  uint64_t offset_ = 0;
  std::vector<SchemaRecord> schemas_;
  std::vector<ChannelRecord> channels_;
  std::vector<ChunkIndexRecord> chunk_indexes_;
  McapStatistics stats_;
  // The open chunk: its uncompressed records, time span and per-channel (log time, offset) index.
  std::vector<std::byte> chunk_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  std::vector<std::byte> compressed_;
  void* zstd_ = nullptr;  // ZSTD_CCtx*
};

}  // namespace teleop::recording
