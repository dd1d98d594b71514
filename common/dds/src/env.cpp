#include "dds/env.hpp"

#include <cstdlib>
#include <filesystem>

namespace teleop::dds {

const std::string& default_config_path() {
  static const std::string path = TELEOP_DEFAULT_CYCLONEDDS_CONFIG;
  return path;
}

std::string config_path() {
  if (const char* env = std::getenv("TELEOP_CYCLONEDDS_CONFIG"); env && *env)
    return std::filesystem::absolute(env).string();
  return default_config_path();
}

bool use_default_config_if_unset(const std::string& path) {
  const char* current = std::getenv("CYCLONEDDS_URI");
  if (current != nullptr && *current != '\0') return false;
  const std::string uri = path.rfind("file://", 0) == 0 ? path : "file://" + path;
  return ::setenv("CYCLONEDDS_URI", uri.c_str(), 1) == 0;
}

std::string config_uri() {
  const char* current = std::getenv("CYCLONEDDS_URI");
  return current != nullptr ? current : "";
}

}  // namespace teleop::dds
