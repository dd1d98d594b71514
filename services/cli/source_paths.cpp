#include "source_paths.hpp"

#include "process/own_bin_dir.hpp"

namespace teleop::cli {

std::filesystem::path live_view_dir() {
  const auto installed = process::own_bin_dir() / TELEOP_INSTALLED_LIVE_VIEW_DIR;
  std::error_code ec;
  if (std::filesystem::is_regular_file(installed / "server.mjs", ec)) return installed.lexically_normal();
  return TELEOP_SOURCE_LIVE_VIEW_DIR;
}

std::filesystem::path hosts_script() { return TELEOP_SOURCE_HOSTS_SCRIPT; }

}  // namespace teleop::cli
