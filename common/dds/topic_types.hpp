#pragma once
/// Every topic type of idl/teleop.idl as data, for the tools that handle any of our topics without
/// knowing it at compile time (`teleop topic echo`, the traffic recorder, replay): its IDL name, its
/// idlc descriptor, its sample size, a JSON writer, and the decoder of its serialized samples. Generated at build time from the IDL by
/// tools/idl_codegen/idl_types.py (library teleop_dds_types), so a type added to the IDL is here
/// without another line of code.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

struct dds_topic_descriptor;

namespace teleop::dds {

/// One struct of the IDL with a @key member (the ones topics are made of).
struct TopicType {
  std::string_view name;                        ///< scoped IDL name, "teleop::msg::JointState"
  const struct dds_topic_descriptor* descriptor;  ///< idlc's teleop_msg_X_desc
  std::size_t sample_size;                      ///< sizeof(teleop_msg_X) [bytes]
  /// The sample at `sample` (a teleop_msg_X) as a JSON object: members by their IDL names, bounded
  /// strings as strings, enums by their enumerator names, arrays whole (an octet payload of more
  /// than 64 bytes as "<N bytes>").
  nlohmann::json (*to_json)(const void* sample);
  /// Byte offset of its `long long source_time_ns` member (the sample's own stamp), or -1 if it has
  /// none: what a replay moves to the time it publishes the sample at.
  std::ptrdiff_t source_time_offset = -1;
};

/// Every topic type, in the IDL's order.
std::span<const TopicType> topic_types();
/// The type named `name` ("teleop::msg::JointState"), or nullptr.
const TopicType* find_topic_type(std::string_view name);
/// idl/teleop.idl as built in: the `omgidl` schema of a recorded topic.
std::string_view idl_text();

/// Decodes `serialized` (the 4-byte encapsulation header, then the CDR body: XCDR1 or XCDR2, either
/// byte order; a sample as on the wire or in a recording) into `sample`, a zeroed
/// `type.sample_size`-byte teleop_msg_X. The body is validated against the type first (Cyclone's
/// normaliser: lengths, bounds, enum values, string terminators), so a corrupt sample never reaches
/// `sample`. Returns std::nullopt on success, otherwise what is wrong. An @appendable sample with
/// fewer members than the type decodes, the missing ones 0 (the IDL's evolution rule).
std::optional<std::string> decode_serialized(const TopicType& type, std::span<const std::byte> serialized,
                                             void* sample);
/// `sample` (a teleop_msg_X of `type`) serialized as Cyclone puts it on the wire: the encapsulation
/// header (XCDR2 little-endian; D_CDR2 for an @appendable struct) and the CDR body padded to 4 bytes.
std::vector<std::byte> encode_serialized(const TopicType& type, const void* sample);

}  // namespace teleop::dds
