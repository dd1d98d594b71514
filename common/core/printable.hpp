#pragma once
/// Text from a file or a peer as it may be printed: no byte of it reaches a terminal as a control code.
#include <cstddef>
#include <string>
#include <string_view>

namespace teleop {

/// `text` with control bytes, DEL and bytes >= 0x80 (so also invalid UTF-8) written as \xNN, and at
/// most `max_bytes` of it ("... (N more bytes)"). Every message and printout that quotes a scenario's
/// own text (its name, file name, description, keys and values) passes it through this.
inline std::string printable(std::string_view text, std::size_t max_bytes = 200) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  const std::size_t n = text.size() < max_bytes ? text.size() : max_bytes;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out.push_back(static_cast<char>(c));
    } else {
      out += "\\x";
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  if (text.size() > n) out += "... (" + std::to_string(text.size() - n) + " more bytes)";
  return out;
}

}  // namespace teleop
