#pragma once
/// Who a DDS writer says it is: the USER_DATA QoS every writer of a service carries (written once,
/// by WriterIdentity::to_user_data, parsed once per matched writer by parse_writer_identity), so a
/// reader can tell the writer the scenario says feeds it from any other (docs/security.md).
/// Plain C++ (library teleop_dds_policies): no Cyclone header.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace teleop::dds {

/// The identity of a service's writers: `teleop/1 run=<run id> service=<name> host=<host> pid=<pid>`.
/// A claim, not a proof: anyone on the domain can announce it (only DDS Security authenticates).
struct WriterIdentity {
  std::string run;      ///< the run id (teleop_launch's run, the service's --run-id)
  std::string service;  ///< the writing service's name in the scenario
  std::string host;     ///< the host it runs on (its host name)
  int64_t pid = 0;      ///< its process id

  /// The USER_DATA text. Fields hold no spaces (run ids, service and host names never do); a space
  /// in one is replaced by '_' so the text always parses back.
  [[nodiscard]] std::string to_user_data() const;
};

/// The identity announced in `user_data`, or nothing if it is not one (no "teleop/1 " prefix, a
/// field missing or empty, a pid that is not a number). Unknown `key=value` fields are ignored, so a
/// later version may add some.
std::optional<WriterIdentity> parse_writer_identity(std::string_view user_data);

}  // namespace teleop::dds
