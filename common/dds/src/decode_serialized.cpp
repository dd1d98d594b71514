// decode_serialized and encode_serialized (dds/topic_types.hpp) on Cyclone's CDR stream functions
// (ddsi_cdrstream.h): the normaliser checks and byte-swaps a serialized sample against the type's
// ops, the stream reader fills the C struct, the stream writer serializes one. No DDS entity is
// involved.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <cstring>
#include <stdexcept>
#include <vector>

#include "dds/topic_types.hpp"

namespace teleop::dds {

std::optional<std::string> decode_serialized(const TopicType& type, std::span<const std::byte> serialized,
                                             void* sample) {
  if (serialized.size() < 4) return "an encapsulation header of 4 bytes is missing";
  // The identifier is big-endian on the wire (RTPS 9.4.2.12): 0/1 CDR, 2/3 PL_CDR (XCDR1); 6/7
  // CDR2, 8/9 D_CDR2, 10/11 PL_CDR2 (XCDR2); odd is little-endian.
  const auto id = static_cast<uint16_t>((std::to_integer<unsigned>(serialized[0]) << 8) |
                                        std::to_integer<unsigned>(serialized[1]));
  if (id > 0x000b || id == 4 || id == 5)
    return "encapsulation identifier 0x" + std::to_string(id) + " is not CDR, PL_CDR, CDR2, D_CDR2 or PL_CDR2";
  const bool little_endian = (id & 1U) != 0;
  const uint32_t xcdr_version = id >= 6 ? 2 : 1;
  const std::size_t body_size = serialized.size() - 4;
  if (body_size > UINT32_MAX) return "larger than 4 GiB";
  // The normaliser works in place (it byte-swaps): on a copy, 8-byte aligned like a received buffer.
  std::vector<uint64_t> buffer((body_size + 7) / 8);
  std::memcpy(buffer.data(), serialized.data() + 4, body_size);
  auto* body = reinterpret_cast<char*>(buffer.data());
  uint32_t end = 0;
  const bool swap = little_endian != (DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN);
  if (dds_stream_normalize_data(body, &end, static_cast<uint32_t>(body_size), swap, xcdr_version,
                                type.descriptor->m_ops) == nullptr)
    return "not a valid " + std::string(type.name) + " sample (" + std::to_string(body_size) + " bytes of XCDR" +
           std::to_string(xcdr_version) + ")";
  dds_istream_t in{reinterpret_cast<const unsigned char*>(body), static_cast<uint32_t>(body_size), 0, xcdr_version};
  dds_stream_read(&in, static_cast<char*>(sample), type.descriptor->m_ops);
  return std::nullopt;
}

std::vector<std::byte> encode_serialized(const TopicType& type, const void* sample) {
  const uint32_t* ops = type.descriptor->m_ops;
  enum ddsi_sertype_extensibility ext = DDSI_SERTYPE_EXT_FINAL;
  if (!dds_stream_extensibility(ops, &ext)) throw std::logic_error(std::string(type.name) + ": no extensibility in its ops");
  // XCDR2 little-endian, as Cyclone writes it: CDR2 (final), D_CDR2 (appendable), PL_CDR2 (mutable).
  const unsigned id = (ext == DDSI_SERTYPE_EXT_FINAL ? 6U : ext == DDSI_SERTYPE_EXT_APPENDABLE ? 8U : 10U) + 1U;
  dds_ostream_t os;
  dds_ostream_init(&os, static_cast<uint32_t>(type.sample_size), 2);
  dds_stream_write(&os, static_cast<const char*>(sample), ops);
  const uint32_t padding = (4 - os.m_index % 4) % 4;  // the body is padded to 4 bytes; options say by how much
  std::vector<std::byte> out(4 + os.m_index + padding, std::byte{0});
  out[1] = static_cast<std::byte>(id);
  out[3] = static_cast<std::byte>(padding);
  std::memcpy(out.data() + 4, os.m_buffer, os.m_index);
  dds_ostream_fini(&os);
  return out;
}

}  // namespace teleop::dds
