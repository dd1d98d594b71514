#pragma once
// A small MCAP reader of the tests' own (top-level records, zstd chunks opened): to count what the
// writer wrote and what survives a truncation. The npm reader of tests/integration/mcap_reader is
// the independent check.
#include <zstd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace teleop::recording::test {

struct ReadBack {
  std::map<uint8_t, int> records;             // top-level records by opcode
  std::map<uint16_t, int> messages;           // messages per channel (inside chunks)
  std::map<uint16_t, std::vector<uint32_t>> sequences;
  std::vector<std::vector<std::byte>> payloads;
  bool magic_at_end = false;
  bool truncated = false;                     // the last record was incomplete
};

inline uint64_t le(const std::vector<std::byte>& b, std::size_t at, int n) {
  uint64_t v = 0;
  std::memcpy(&v, b.data() + at, static_cast<std::size_t>(n));
  return v;
}

inline void read_messages(const std::vector<std::byte>& recs, ReadBack& out) {
  std::size_t at = 0;
  while (at + 9 <= recs.size()) {
    const auto op = static_cast<uint8_t>(recs[at]);
    const uint64_t len = le(recs, at + 1, 8);
    if (op == 0x05) {
      const auto ch = static_cast<uint16_t>(le(recs, at + 9, 2));
      ++out.messages[ch];
      out.sequences[ch].push_back(static_cast<uint32_t>(le(recs, at + 11, 4)));
      out.payloads.emplace_back(recs.begin() + static_cast<long>(at + 9 + 22), recs.begin() + static_cast<long>(at + 9 + len));
    }
    at += 9 + len;
  }
}

inline ReadBack read_back(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> b(raw.size());
  std::memcpy(b.data(), raw.data(), raw.size());
  ReadBack out;
  std::size_t at = 8;  // after the magic
  while (at < b.size()) {
    if (at + 9 > b.size()) { out.truncated = true; break; }
    const auto op = static_cast<uint8_t>(b[at]);
    const uint64_t len = le(b, at + 1, 8);
    if (at + 9 + len > b.size()) { out.truncated = true; break; }
    ++out.records[op];
    if (op == 0x06) {  // chunk: start, end, uncompressed size, crc, compression, records
      std::size_t p = at + 9 + 8 + 8;
      const uint64_t usize = le(b, p, 8);
      p += 8 + 4;
      const uint64_t clen = le(b, p, 4);
      p += 4 + clen;
      const uint64_t rlen = le(b, p, 8);
      p += 8;
      std::vector<std::byte> recs(usize);
      ZSTD_decompress(recs.data(), recs.size(), b.data() + p, rlen);
      read_messages(recs, out);
    }
    at += 9 + len;
    if (op == 0x02) {
      out.magic_at_end = at + 8 == b.size() && std::memcmp(b.data() + at, "\x89MCAP0\r\n", 8) == 0;
      break;
    }
  }
  return out;
}

}  // namespace teleop::recording::test
