#pragma once
/// Helpers for the fixed-size string fields of the generated message structs (robot_id, run_id).
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

namespace teleop::dds {

/// Copies `src` into the NUL-terminated char array field `dst` (e.g. msg.robot_id), zero-filling
/// the rest. Throws std::invalid_argument if `src` does not fit (N - 1 characters): a silently
/// truncated id would never match. Prepare such fields once at configure time, not per sample.
template <std::size_t N>
void set_string(char (&dst)[N], std::string_view src) {
  if (src.size() >= N) {
    throw std::invalid_argument("string '" + std::string(src) + "' is longer than the " +
                                std::to_string(N - 1) + " characters of its message field");
  }
  std::memset(dst, 0, N);
  std::memcpy(dst, src.data(), src.size());
}

/// View of a NUL-terminated char array field (at most N characters even if not terminated).
template <std::size_t N>
std::string_view get_string(const char (&src)[N]) noexcept {
  return std::string_view(src, strnlen(src, N));
}

}  // namespace teleop::dds
