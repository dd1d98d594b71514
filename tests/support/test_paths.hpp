#pragma once
/// Where the tests find the source tree and the programs the build made.
///
/// Only test_paths.cpp holds the absolute paths (as compile definitions): ccache's base_dir does
/// not rewrite -D values, so every object compiled with one would miss the cache in each new clone
/// folder. Tests call these functions instead.
#include <filesystem>

namespace teleop::test_paths {

/// The root of the source tree (the folder holding the top CMakeLists.txt).
const std::filesystem::path& source_dir();

/// The build's program folder (CMAKE_RUNTIME_OUTPUT_DIRECTORY: services, tools, test helpers).
const std::filesystem::path& bin_dir();

/// The build folder (the parent of bin_dir()).
std::filesystem::path build_dir();

}  // namespace teleop::test_paths
