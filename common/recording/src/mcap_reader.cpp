#include "recording/mcap_reader.hpp"

#include <zstd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "recording/crc32.hpp"

namespace teleop::recording {

static_assert(std::endian::native == std::endian::little, "MCAP is little-endian; so is this reader's host");

namespace {

constexpr uint64_t kRecordHead = 1 + 8;          // opcode, uint64 content length
constexpr uint64_t kMessageHead = 2 + 4 + 8 + 8;  // channel id, sequence, log time, publish time
constexpr uint64_t kTopLevel = UINT64_MAX;

/// Where a record starts: at a byte of the file, or at a byte of a chunk's uncompressed records.
struct Where {
  uint64_t at = 0;
  uint64_t chunk = kTopLevel;  ///< the chunk's offset in the file, kTopLevel for a top-level record
  [[nodiscard]] std::string str() const {
    if (chunk == kTopLevel) return "byte " + std::to_string(at);
    return "byte " + std::to_string(at) + " of the records of the chunk at byte " + std::to_string(chunk);
  }
};

[[noreturn]] void fail_at(const std::filesystem::path& file, const std::string& what, const Where& where) {
  throw std::runtime_error("MCAP '" + file.string() + "': " + what + " at " + where.str());
}

template <class T>
T load(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

/// Reads the spec's primitive fields from one record's content, in order; a field that runs past
/// the content throws (a malformed record, never a read out of bounds).
class Cursor {
 public:
  Cursor(std::span<const std::byte> content, const std::filesystem::path& file, const char* record, Where where)
      : rest_(content), file_(file), record_(record), where_(where) {}
  template <class T>
  T num() {
    return load<T>(take(sizeof(T)).data());
  }
  /// String, or Bytes with a uint32 length prefix.
  std::string str() {
    const auto b = take(num<uint32_t>());
    return {reinterpret_cast<const char*>(b.data()), b.size()};
  }
  /// Bytes with a uint64 length prefix.
  std::span<const std::byte> bytes64() { return take(num<uint64_t>()); }
  /// Map<string, string>: uint32 byte length of the entries, then key, value, ...
  std::map<std::string, std::string> string_map() {
    Cursor entries(take(num<uint32_t>()), file_, record_, where_);
    std::map<std::string, std::string> m;
    while (!entries.rest_.empty()) {
      std::string key = entries.str();
      m[std::move(key)] = entries.str();
    }
    return m;
  }
  std::span<const std::byte> take(uint64_t n) {
    if (n > rest_.size()) fail_at(file_, std::string("a malformed ") + record_ + " record (a field runs past its end)", where_);
    const auto b = rest_.first(static_cast<std::size_t>(n));
    rest_ = rest_.subspan(static_cast<std::size_t>(n));
    return b;
  }

 private:
  std::span<const std::byte> rest_;
  const std::filesystem::path& file_;
  const char* record_;
  Where where_;
};

struct SchemaInfo {
  std::string name, encoding, data;
  bool operator==(const SchemaInfo&) const = default;
};

/// One read_mcap() call: the file, the channels and schemas seen so far, and buffers reused across
/// records and chunks.
class Reader {
 public:
  Reader(const std::filesystem::path& file, const std::function<void(const McapChannelInfo&)>& on_channel,
         const std::function<void(const McapChannelInfo&, const McapMessageView&)>& on_message)
      : file_(file), on_channel_(on_channel), on_message_(on_message) {}
  ~Reader() { ZSTD_freeDCtx(zstd_); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  McapReadResult run();

 private:
  /// Reads one top-level record; false once reading ends (after the Footer, or where the file stops).
  bool next();
  bool read_magic();
  bool read(void* out, uint64_t n);
  void skip(uint64_t n);
  bool closing_magic();
  void header(std::span<const std::byte> content);
  void data_record(Opcode op, std::span<const std::byte> content, Where where);
  void schema(std::span<const std::byte> content, Where where);
  void channel(std::span<const std::byte> content, Where where);
  void message(std::span<const std::byte> content, Where where);
  void chunk(std::span<const std::byte> content, uint64_t at);
  std::span<const std::byte> unzstd(std::span<const std::byte> in, uint64_t size, const Where& where);
  [[noreturn]] void fail(const std::string& what, const Where& where) const { fail_at(file_, what, where); }
  bool stop(const std::string& why) {
    result_.stopped = why;
    return false;
  }

  const std::filesystem::path& file_;
  const std::function<void(const McapChannelInfo&)>& on_channel_;
  const std::function<void(const McapChannelInfo&, const McapMessageView&)>& on_message_;
  std::ifstream in_;
  uint64_t size_ = 0;  // the file's size when it was opened [bytes]
  uint64_t pos_ = 0;   // the next byte to read
  bool data_section_ = true;  // until DataEnd; the summary after it repeats Schema and Channel records
  std::unordered_map<uint16_t, SchemaInfo> schemas_;
  std::unordered_map<uint16_t, McapChannelInfo> channels_;
  std::vector<std::byte> body_;     // the current top-level record's content
  std::vector<std::byte> records_;  // the current chunk's decompressed records
  ZSTD_DCtx* zstd_ = nullptr;
  McapReadResult result_;
};

bool Reader::read(void* out, uint64_t n) {
  in_.read(static_cast<char*>(out), static_cast<std::streamsize>(n));
  pos_ += static_cast<uint64_t>(in_.gcount());
  return static_cast<uint64_t>(in_.gcount()) == n;
}

void Reader::skip(uint64_t n) {
  in_.seekg(static_cast<std::streamoff>(n), std::ios::cur);
  pos_ += n;
}

/// False when the file is shorter than the magic but agrees with it: a file cut at once.
bool Reader::read_magic() {
  std::array<unsigned char, kMcapMagic.size()> magic{};
  const uint64_t n = std::min<uint64_t>(size_, magic.size());
  if (!read(magic.data(), n)) fail("cannot read the magic", {0});
  if (std::memcmp(magic.data(), kMcapMagic.data(), n) != 0) fail("bad magic (not an MCAP file)", {0});
  return n == magic.size() || stop("truncated magic at byte 0");
}

bool Reader::closing_magic() {
  const Where where{pos_};
  std::array<unsigned char, kMcapMagic.size()> magic{};
  if (size_ - pos_ < magic.size() || !read(magic.data(), magic.size())) return stop("truncated closing magic at " + where.str());
  if (magic != kMcapMagic) fail("bad closing magic", where);
  return true;
}

McapReadResult Reader::run() {
  in_.open(file_, std::ios::binary);
  if (!in_) throw std::runtime_error("MCAP '" + file_.string() + "': cannot open: " + std::strerror(errno));
  in_.seekg(0, std::ios::end);
  const std::streamoff size = in_.tellg();
  if (size < 0) throw std::runtime_error("MCAP '" + file_.string() + "': cannot tell its size");
  size_ = static_cast<uint64_t>(size);
  in_.seekg(0);
  if (read_magic())
    while (next()) {
    }
  return result_;
}

bool Reader::next() {
  const Where where{pos_};
  if (pos_ == size_) return stop("no Footer: the file ends at " + where.str());
  std::array<std::byte, kRecordHead> head{};
  if (size_ - pos_ < kRecordHead || !read(head.data(), head.size())) return stop("truncated record at " + where.str());
  const auto length = load<uint64_t>(head.data() + 1);
  if (length > size_ - pos_) return stop("truncated record at " + where.str());
  const auto op = static_cast<Opcode>(head[0]);
  const bool first = where.at == kMcapMagic.size();
  if (first && op != Opcode::header) fail("the first record is not a Header", where);
  ++result_.records[op];
  if (op == Opcode::footer) {
    skip(length);
    result_.complete = closing_magic();
    return false;
  }
  if (op == Opcode::data_end) data_section_ = false;
  // Read: the Header, and the data section's records that carry channels and messages; the
  // summary's copies and the indexes are skipped (a streaming read needs none of them).
  const bool carries = op == Opcode::schema || op == Opcode::channel || op == Opcode::message || op == Opcode::chunk;
  if (!(op == Opcode::header ? first : data_section_ && carries)) {
    skip(length);
    return true;
  }
  body_.resize(length);
  if (!read(body_.data(), length)) return stop("truncated record at " + where.str());  // it shrank meanwhile
  const std::span<const std::byte> content(body_.data(), length);
  if (op == Opcode::header) header(content);
  else if (op == Opcode::chunk) chunk(content, where.at);
  else data_record(op, content, where);
  return true;
}

void Reader::header(std::span<const std::byte> content) {
  Cursor c(content, file_, "Header", {kMcapMagic.size()});
  result_.profile = c.str();
  result_.library = c.str();
}

void Reader::data_record(Opcode op, std::span<const std::byte> content, Where where) {
  if (op == Opcode::message) message(content, where);
  else if (op == Opcode::channel) channel(content, where);
  else if (op == Opcode::schema) schema(content, where);
}

void Reader::schema(std::span<const std::byte> content, Where where) {
  Cursor c(content, file_, "Schema", where);
  const auto id = c.num<uint16_t>();
  SchemaInfo s;
  s.name = c.str();
  s.encoding = c.str();
  s.data = c.str();
  if (id == 0) return;  // the spec: an invalid id, to be ignored
  const auto [it, added] = schemas_.try_emplace(id, std::move(s));
  if (!added && !(it->second == s)) fail("a second Schema record of id " + std::to_string(id) + " that differs", where);
}

void Reader::channel(std::span<const std::byte> content, Where where) {
  Cursor c(content, file_, "Channel", where);
  McapChannelInfo ch;
  ch.id = c.num<uint16_t>();
  ch.schema_id = c.num<uint16_t>();
  ch.topic = c.str();
  ch.message_encoding = c.str();
  ch.metadata = c.string_map();
  if (ch.schema_id != 0) {
    const auto s = schemas_.find(ch.schema_id);
    if (s == schemas_.end())
      fail("Channel " + std::to_string(ch.id) + " of unknown schema " + std::to_string(ch.schema_id), where);
    ch.schema_name = s->second.name;
    ch.schema_encoding = s->second.encoding;
    ch.schema_data = s->second.data;
  }
  const auto [it, added] = channels_.try_emplace(ch.id, ch);
  if (!added && !(it->second == ch)) fail("a second Channel record of id " + std::to_string(ch.id) + " that differs", where);
  if (added && on_channel_) on_channel_(it->second);
}

void Reader::message(std::span<const std::byte> content, Where where) {
  if (content.size() < kMessageHead) fail("a malformed Message record (shorter than its fixed fields)", where);
  const auto* p = content.data();
  McapMessageView m{load<uint16_t>(p), load<uint32_t>(p + 2), load<uint64_t>(p + 6), load<uint64_t>(p + 14),
                    content.subspan(kMessageHead)};
  const auto ch = channels_.find(m.channel_id);
  if (ch == channels_.end()) fail("a Message on unknown channel " + std::to_string(m.channel_id), where);
  ++result_.messages;
  if (on_message_) on_message_(ch->second, m);
}

void Reader::chunk(std::span<const std::byte> content, uint64_t at) {
  const Where where{at};
  Cursor c(content, file_, "Chunk", where);
  c.num<uint64_t>();  // message start time
  c.num<uint64_t>();  // message end time
  const auto size = c.num<uint64_t>();
  const auto crc = c.num<uint32_t>();
  const std::string compression = c.str();
  std::span<const std::byte> records = c.bytes64();
  if (compression == "zstd") records = unzstd(records, size, where);
  else if (!compression.empty()) fail("unsupported chunk compression '" + compression + "'", where);
  if (records.size() != size)
    fail("a chunk of " + std::to_string(records.size()) + " bytes of records, not its uncompressed_size " +
             std::to_string(size), where);
  if (crc != 0 && crc32_update(0, records.data(), records.size()) != crc) fail("a chunk whose records fail its CRC", where);
  for (uint64_t i = 0; i < records.size();) {
    const Where inner{i, at};
    const uint64_t left = records.size() - i;
    uint64_t length = 0;
    if (left < kRecordHead || (length = load<uint64_t>(records.data() + i + 1)) > left - kRecordHead)
      fail("a record that runs past its chunk", inner);
    data_record(static_cast<Opcode>(records[i]), records.subspan(i + kRecordHead, length), inner);
    i += kRecordHead + length;
  }
  ++result_.chunks;
}

/// Decompresses `in` into records_, growing it only as output arrives: a corrupt uncompressed
/// `size` must not make the reader allocate more than the data really holds.
std::span<const std::byte> Reader::unzstd(std::span<const std::byte> in, uint64_t size, const Where& where) {
  if (zstd_ == nullptr && (zstd_ = ZSTD_createDCtx()) == nullptr) throw std::runtime_error("MCAP: ZSTD_createDCtx failed");
  ZSTD_DCtx_reset(zstd_, ZSTD_reset_session_only);
  ZSTD_inBuffer src{in.data(), in.size(), 0};
  // One byte more than announced shows the chunk holds more.
  const uint64_t limit = size < UINT64_MAX ? size + 1 : size;
  std::size_t produced = 0;
  while (true) {
    const auto room = static_cast<std::size_t>(std::min<uint64_t>(records_.size(), limit));
    if (produced == room) {
      if (room == limit) break;
      records_.resize(static_cast<std::size_t>(std::min<uint64_t>(limit, std::max<uint64_t>(2 * room, 1U << 16))));
      continue;
    }
    ZSTD_outBuffer out{records_.data(), room, produced};
    const std::size_t r = ZSTD_decompressStream(zstd_, &out, &src);
    if (ZSTD_isError(r) != 0U) fail(std::string("zstd: ") + ZSTD_getErrorName(r) + ", in the chunk", where);
    produced = out.pos;
    if (src.pos == src.size && (r == 0 || out.pos < out.size)) {
      if (r != 0) fail("zstd: the chunk's data ends inside a frame", where);
      break;
    }
  }
  return {records_.data(), produced};
}

}  // namespace

McapReadResult read_mcap(const std::filesystem::path& file,
                         const std::function<void(const McapChannelInfo&)>& on_channel,
                         const std::function<void(const McapChannelInfo&, const McapMessageView&)>& on_message) {
  return Reader(file, on_channel, on_message).run();
}

}  // namespace teleop::recording
