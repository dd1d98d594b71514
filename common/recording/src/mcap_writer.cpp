#include "recording/mcap_writer.hpp"

#include <zstd.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>

#include "recording/crc32.hpp"

namespace teleop::recording {

static_assert(std::endian::native == std::endian::little, "MCAP is little-endian; so is this writer's host");

namespace {

/// Little-endian field encoders of the spec's primitive types.
class Fields {
 public:
  explicit Fields(std::vector<std::byte>& out) : out_(out) {}
  template <class T>
  Fields& num(T v) {
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    out_.insert(out_.end(), p, p + sizeof v);
    return *this;
  }
  Fields& u8(uint8_t v) { return num(v); }
  Fields& u16(uint16_t v) { return num(v); }
  Fields& u32(uint32_t v) { return num(v); }
  Fields& u64(uint64_t v) { return num(v); }
  /// String: uint32 length, then the UTF-8 bytes.
  Fields& str(std::string_view s) {
    u32(static_cast<uint32_t>(s.size()));
    return raw(s.data(), s.size());
  }
  Fields& raw(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::byte*>(data);
    out_.insert(out_.end(), p, p + size);
    return *this;
  }
  /// Map<string, string>: uint32 byte length of the entries, then key, value, ...
  Fields& string_map(const std::map<std::string, std::string>& m) {
    const std::size_t at = out_.size();
    u32(0);
    for (const auto& [k, v] : m) str(k).str(v);
    patch_u32(at, out_.size() - at - 4);
    return *this;
  }
  /// Map<uint16, uint64>.
  Fields& u16_u64_map(const std::map<uint16_t, uint64_t>& m) {
    u32(static_cast<uint32_t>(m.size() * 10));
    for (const auto& [k, v] : m) u16(k).u64(v);
    return *this;
  }
  void patch_u32(std::size_t at, std::size_t v) {
    const auto x = static_cast<uint32_t>(v);
    std::memcpy(out_.data() + at, &x, 4);
  }

 private:
  std::vector<std::byte>& out_;
};

/// One whole record (opcode, uint64 content length, content) appended to `out`.
void append_record(std::vector<std::byte>& out, Opcode op, const std::vector<std::byte>& body) {
  Fields f(out);
  f.u8(static_cast<uint8_t>(op)).u64(body.size()).raw(body.data(), body.size());
}

}  // namespace

McapWriter::McapWriter(const std::filesystem::path& file, McapWriterOptions options)
    : path_(file), options_(std::move(options)) {
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("MCAP: cannot create '" + path_.string() + "': " + std::strerror(errno));
  zstd_ = ZSTD_createCCtx();
  if (zstd_ == nullptr) throw std::runtime_error("MCAP: ZSTD_createCCtx failed");
  write_raw(kMcapMagic.data(), kMcapMagic.size());
  std::vector<std::byte> body;
  Fields(body).str("").str(options_.library);  // profile "": no well-known profile fits DDS/CDR
  write_record(Opcode::header, body);
  std::fflush(file_);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): the destructor cannot report; close() does
  }
  if (file_ != nullptr) std::fclose(file_);
  ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
}

void McapWriter::write_raw(const void* data, std::size_t size) {
  if (size > 0 && std::fwrite(data, 1, size, file_) != size)
    throw std::runtime_error("MCAP: writing '" + path_.string() + "' failed: " + std::strerror(errno));
  offset_ += size;
}

void McapWriter::write_record(Opcode op, const std::vector<std::byte>& body) {
  std::vector<std::byte> record;
  record.reserve(body.size() + 9);
  append_record(record, op, body);
  write_raw(record.data(), record.size());
}

uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  if (file_ == nullptr) throw std::logic_error("MCAP: add_schema after close");
  const auto id = static_cast<uint16_t>(schemas_.size() + 1);  // 0 means "no schema"
  std::vector<std::byte> body;
  Fields(body).u16(id).str(name).str(encoding).str(data);  // data: uint32 length prefixed bytes
  write_record(Opcode::schema, body);
  schemas_.push_back({id, std::string(name), std::string(encoding), std::string(data)});
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  if (file_ == nullptr) throw std::logic_error("MCAP: add_channel after close");
  if (channels_.size() >= 0xFFFF) throw std::runtime_error("MCAP: more than 65535 channels");
  const auto id = static_cast<uint16_t>(channels_.size());
  std::vector<std::byte> body;
  Fields(body).u16(id).u16(schema_id).str(topic).str(message_encoding).string_map(metadata);
  write_record(Opcode::channel, body);
  channels_.push_back({id, schema_id, std::string(topic), std::string(message_encoding), metadata});
  stats_.channel_message_counts[id] = 0;
  stats_.channel_bytes[id] = 0;
  return id;
}

void McapWriter::write_message(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                               std::span<const std::byte> data) {
  if (file_ == nullptr) throw std::logic_error("MCAP: write_message after close");
  if (channel_id >= channels_.size()) throw std::invalid_argument("MCAP: unknown channel " + std::to_string(channel_id));
  if (chunk_index_.empty()) chunk_start_ = chunk_end_ = log_time;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  Fields f(chunk_);
  f.u8(static_cast<uint8_t>(Opcode::message)).u64(2 + 4 + 8 + 8 + data.size());
  f.u16(channel_id).u32(sequence).u64(log_time).u64(publish_time).raw(data.data(), data.size());
  if (stats_.message_count == 0) stats_.message_start_time = stats_.message_end_time = log_time;
  stats_.message_start_time = std::min(stats_.message_start_time, log_time);
  stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  stats_.channel_bytes[channel_id] += data.size();
  if (chunk_.size() >= options_.chunk_size ||
      static_cast<int64_t>(chunk_end_ - chunk_start_) >= options_.chunk_interval_ns)
    flush_chunk();
}

void McapWriter::flush_chunk() {
  if (file_ == nullptr || chunk_index_.empty()) return;
  compressed_.resize(ZSTD_compressBound(chunk_.size()));
  const std::size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), compressed_.data(), compressed_.size(),
                                          chunk_.data(), chunk_.size(), options_.zstd_level);
  if (ZSTD_isError(n) != 0U) throw std::runtime_error(std::string("MCAP: zstd: ") + ZSTD_getErrorName(n));
  std::vector<std::byte> body;
  body.reserve(n + 64);
  Fields(body)
      .u64(chunk_start_)
      .u64(chunk_end_)
      .u64(chunk_.size())
      .u32(crc32_update(0, chunk_.data(), chunk_.size()))
      .str("zstd")
      .u64(n)  // records: uint64 length prefixed (compressed) bytes
      .raw(compressed_.data(), n);
  ChunkIndexRecord index{chunk_start_, chunk_end_, offset_, 0, {}, 0, n, chunk_.size()};
  write_record(Opcode::chunk, body);
  index.chunk_length = offset_ - index.chunk_offset;
  const uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::vector<std::byte> mi;
    Fields f(mi);
    f.u16(channel).u32(static_cast<uint32_t>(entries.size() * 16));  // Array<Tuple<uint64, uint64>>
    for (const auto& [time, at] : entries) f.u64(time).u64(at);
    index.index_offsets[channel] = offset_;
    write_record(Opcode::message_index, mi);
  }
  index.index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
  if (std::fflush(file_) != 0)
    throw std::runtime_error("MCAP: flushing '" + path_.string() + "' failed: " + std::strerror(errno));
}

void McapWriter::close() {
  if (file_ == nullptr || zstd_ == nullptr) return;
  flush_chunk();
  {
    std::vector<std::byte> body;
    Fields(body).u32(0);  // data_section_crc: 0 = not computed
    write_record(Opcode::data_end, body);
  }
  // The summary section, one group per record kind, and where each group is.
  std::vector<std::byte> summary;
  struct Group {
    Opcode op;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  const uint64_t summary_start = offset_;
  auto group = [&](Opcode op, auto&& fill) {
    const uint64_t start = summary_start + summary.size();
    fill();
    const uint64_t length = summary_start + summary.size() - start;
    if (length > 0) groups.push_back({op, start, length});
  };
  group(Opcode::schema, [&] {
    for (const auto& s : schemas_) {
      std::vector<std::byte> b;
      Fields(b).u16(s.id).str(s.name).str(s.encoding).str(s.data);
      append_record(summary, Opcode::schema, b);
    }
  });
  group(Opcode::channel, [&] {
    for (const auto& c : channels_) {
      std::vector<std::byte> b;
      Fields(b).u16(c.id).u16(c.schema_id).str(c.topic).str(c.message_encoding).string_map(c.metadata);
      append_record(summary, Opcode::channel, b);
    }
  });
  group(Opcode::statistics, [&] {
    std::vector<std::byte> b;
    Fields(b)
        .u64(stats_.message_count)
        .u16(static_cast<uint16_t>(schemas_.size()))
        .u32(static_cast<uint32_t>(channels_.size()))
        .u32(0)  // attachments
        .u32(0)  // metadata
        .u32(stats_.chunk_count)
        .u64(stats_.message_start_time)
        .u64(stats_.message_end_time)
        .u16_u64_map(stats_.channel_message_counts);
    append_record(summary, Opcode::statistics, b);
  });
  group(Opcode::chunk_index, [&] {
    for (const auto& c : chunk_indexes_) {
      std::vector<std::byte> b;
      Fields(b)
          .u64(c.start_time)
          .u64(c.end_time)
          .u64(c.chunk_offset)
          .u64(c.chunk_length)
          .u16_u64_map(c.index_offsets)
          .u64(c.index_length)
          .str("zstd")
          .u64(c.compressed_size)
          .u64(c.uncompressed_size);
      append_record(summary, Opcode::chunk_index, b);
    }
  });
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& g : groups) {
    std::vector<std::byte> b;
    Fields(b).u8(static_cast<uint8_t>(g.op)).u64(g.start).u64(g.length);
    append_record(summary, Opcode::summary_offset, b);
  }
  // Footer: summary_crc covers the summary and summary-offset sections and the footer up to the crc.
  Fields f(summary);
  f.u8(static_cast<uint8_t>(Opcode::footer)).u64(8 + 8 + 4).u64(summary_start).u64(summary_offset_start);
  f.u32(crc32_update(0, summary.data(), summary.size()));
  f.raw(kMcapMagic.data(), kMcapMagic.size());
  write_raw(summary.data(), summary.size());
  std::FILE* file = file_;
  file_ = nullptr;
  if (std::fclose(file) != 0)
    throw std::runtime_error("MCAP: closing '" + path_.string() + "' failed: " + std::strerror(errno));
}

}  // namespace teleop::recording
