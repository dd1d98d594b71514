#pragma once
/// Error handling of the DDS layer: every Cyclone return code passes through teleop::dds::check().
#include <source_location>
#include <stdexcept>
#include <string>
#include <string_view>

#include "dds/ddsrt/retcode.h"  // dds_return_t (plain typedef; no Cyclone API)

namespace teleop::dds {

/// A Cyclone DDS call failed. what() reads
/// "<operation> failed: <dds_strretcode(rc)> (rc=N) at file:line".
class DdsError : public std::runtime_error {
 public:
  /// @param code      the negative Cyclone return code (DDS_RETCODE_*)
  /// @param operation human-readable description of the failed call, e.g. "dds_create_writer(topic 'x')"
  /// @param location  where the call was checked
  DdsError(dds_return_t code, std::string operation,
           std::source_location location = std::source_location::current());

  /// The Cyclone return code (negative, one of DDS_RETCODE_*).
  [[nodiscard]] dds_return_t code() const noexcept { return code_; }
  /// The operation named at the check site.
  [[nodiscard]] const std::string& operation() const noexcept { return operation_; }

 private:
  dds_return_t code_;
  std::string operation_;
};

/// Checks a Cyclone return value: throws DdsError if rc < 0, otherwise returns rc unchanged
/// (so entity handles returned by dds_create_* pass straight through).
/// @param operation describes the call for the error message, e.g. "dds_write(topic 'slave/servo_jf')".
dds_return_t check(dds_return_t rc, std::string_view operation,
                   std::source_location location = std::source_location::current());

/// Human-readable name of a Cyclone return code (dds_strretcode()).
std::string return_code_name(dds_return_t rc);

}  // namespace teleop::dds
