#pragma once
/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the checksum of MCAP's records.
#include <cstddef>
#include <cstdint>

namespace teleop::recording {

/// Continues the CRC-32 `crc` (0 to start) over `size` bytes at `data`.
uint32_t crc32_update(uint32_t crc, const void* data, std::size_t size) noexcept;

}  // namespace teleop::recording
