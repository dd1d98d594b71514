#pragma once
/// A streaming MCAP reader (https://mcap.dev/spec, major version 0), no DDS: the counterpart of
/// McapWriter, and of any other writer's files.
///
/// It reads the file front to back, one record at a time, and never needs the summary section
/// (absent in a file cut by a crash): the data section's Schema and Channel records give the
/// channels, its chunks (zstd or uncompressed) and top-level Message records the messages. The
/// summary section is framed (so its records are counted) but not interpreted. Every length read
/// from the file is checked against what remains before it is used: the files come from users.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <span>
#include <string>

#include "recording/mcap_writer.hpp"  // Opcode, kMcapMagic

namespace teleop::recording {

/// A Channel record joined with its Schema record.
struct McapChannelInfo {
  uint16_t id = 0;
  std::string topic;
  std::string message_encoding;  ///< e.g. "cdr"
  std::map<std::string, std::string> metadata;
  uint16_t schema_id = 0;  ///< 0: no schema
  std::string schema_name, schema_encoding, schema_data;  ///< empty when schema_id == 0
  bool operator==(const McapChannelInfo&) const = default;
};

/// One Message record; `data` points into the reader's buffer and is valid only during the callback.
struct McapMessageView {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;      ///< [ns]
  uint64_t publish_time = 0;  ///< [ns]
  std::span<const std::byte> data;
};

/// What read_mcap() found.
struct McapReadResult {
  bool complete = false;  ///< the Footer and the closing magic were read
  /// Why reading stopped before the end ("" if complete), e.g. "truncated record at byte 123456"
  /// for a crash-cut file.
  std::string stopped;
  uint64_t messages = 0;  ///< Message records delivered (top level and in chunks)
  uint64_t chunks = 0;    ///< Chunk records read
  std::string profile, library;  ///< the Header's fields
  /// Top-level records read, by opcode, the Header, the summary section and the Footer included
  /// (records inside chunks are not counted here).
  std::map<Opcode, uint64_t> records;
};

/// Streams `file`'s data section in file order: on_channel once per Channel record (with its schema),
/// before any of its messages; on_message per Message (top level or inside a chunk, chunks
/// decompressed: zstd or uncompressed ""). A file cut by a crash is read up to its last whole record
/// (complete = false, `stopped` says where; a file shorter than the magic that agrees with it is
/// one cut at once). Throws std::runtime_error naming the file and the byte
/// offset for what is not a readable MCAP: bad magic, a chunk compression other than "zstd"/"",
/// a zstd error, a chunk whose uncompressed CRC (when non-zero) does not match, a record whose
/// length runs past its chunk, a message on an unknown channel (likewise a Channel of an unknown
/// schema, a malformed Header/Schema/Channel/Chunk record, a second Channel or Schema record of one
/// id that differs from the first). A repeated identical Channel record is reported once.
/// Exceptions thrown by the callbacks pass through.
McapReadResult read_mcap(const std::filesystem::path& file,
                         const std::function<void(const McapChannelInfo&)>& on_channel,
                         const std::function<void(const McapChannelInfo&, const McapMessageView&)>& on_message);

}  // namespace teleop::recording
