#pragma once
/// Every topic type of idl/teleop.idl as data, for the tools that handle any of our topics without
/// knowing it at compile time (`teleop topic echo`, the traffic recorder): its IDL name, its idlc
/// descriptor, its sample size and a JSON writer. Generated at build time from the IDL by
/// tools/idl_codegen/idl_types.py (library teleop_dds_types), so a type added to the IDL is here
/// without another line of code.
#include <cstddef>
#include <span>
#include <string_view>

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
};

/// Every topic type, in the IDL's order.
std::span<const TopicType> topic_types();
/// The type named `name` ("teleop::msg::JointState"), or nullptr.
const TopicType* find_topic_type(std::string_view name);
/// idl/teleop.idl as built in: the `omgidl` schema of a recorded topic.
std::string_view idl_text();

}  // namespace teleop::dds
