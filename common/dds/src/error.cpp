#include "dds/error.hpp"

#include <dds/dds.h>

#include <string>

namespace teleop::dds {
namespace {

std::string_view base_name(std::string_view path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string_view::npos ? path : path.substr(slash + 1);
}

std::string format_message(dds_return_t code, const std::string& operation,
                           const std::source_location& location) {
  std::string msg = operation;
  msg += " failed: ";
  msg += return_code_name(code);
  msg += " (rc=" + std::to_string(code) + ") at ";
  msg += base_name(location.file_name());
  msg += ":" + std::to_string(location.line());
  return msg;
}

}  // namespace

DdsError::DdsError(dds_return_t code, std::string operation, std::source_location location)
    : std::runtime_error(format_message(code, operation, location)),
      code_(code),
      operation_(std::move(operation)) {}

dds_return_t check(dds_return_t rc, std::string_view operation, std::source_location location) {
  if (rc < 0) throw DdsError(rc, std::string(operation), location);
  return rc;
}

std::string return_code_name(dds_return_t rc) {
  const char* name = dds_strretcode(rc);
  return name != nullptr ? std::string(name) : std::string("unknown return code");
}

}  // namespace teleop::dds
