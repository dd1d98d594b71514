#include "test_paths.hpp"

namespace teleop::test_paths {

const std::filesystem::path& source_dir() {
  static const std::filesystem::path dir{TELEOP_SOURCE_DIR};
  return dir;
}

const std::filesystem::path& bin_dir() {
  static const std::filesystem::path dir{TELEOP_BIN_DIR};
  return dir;
}

std::filesystem::path build_dir() { return bin_dir().parent_path(); }

}  // namespace teleop::test_paths
