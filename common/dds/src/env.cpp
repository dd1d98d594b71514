#include "dds/env.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "process/own_bin_dir.hpp"

namespace teleop::dds {

const std::string& default_config_path() {
  // An installed executable (P/bin) finds the copy installed under P/share/teleop; in the build tree
  // no such file lies beside build/bin, and the repository's is used.
  static const std::string path = [] {
    const std::filesystem::path installed = process::own_bin_dir() / TELEOP_INSTALLED_CYCLONEDDS_CONFIG;
    std::error_code ec;
    return std::filesystem::is_regular_file(installed, ec) ? installed.lexically_normal().string()
                                                           : std::string(TELEOP_DEFAULT_CYCLONEDDS_CONFIG);
  }();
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

std::string service_sizing_config(std::size_t stack_bytes) {
  // The thread names Cyclone 0.10's configuration accepts (any other name is an error that fails
  // the participant). Its other threads (recvUC, recvMC: the extra receive threads) get the
  // process's default stack, which runtime::prepare_process_memory() sets to the same size.
  static constexpr const char* kThreads[] = {"gc", "recv", "tev", "dq.builtins", "dq.user", "lease"};
  std::string xml = "<Threads>";
  for (const char* name : kThreads)
    xml += std::string("<Thread name=\"") + name + "\"><StackSize>" + std::to_string(stack_bytes) + "B</StackSize></Thread>";
  return xml + "</Threads><Sizing><ReceiveBufferSize>" + std::to_string(kReceiveBufferBytes) +
         "B</ReceiveBufferSize></Sizing>";
}

bool use_service_sizing(std::size_t stack_bytes) {
  const char* current = std::getenv("CYCLONEDDS_URI");
  std::string uri = service_sizing_config(stack_bytes);
  if (current != nullptr && *current != '\0') uri += std::string(",") + current;
  return ::setenv("CYCLONEDDS_URI", uri.c_str(), 1) == 0;
}

std::string config_uri() {
  const char* current = std::getenv("CYCLONEDDS_URI");
  return current != nullptr ? current : "";
}

}  // namespace teleop::dds
