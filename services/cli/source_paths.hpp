#pragma once
/// The folders `teleop` finds beside it or in the source tree it was built from. Their absolute
/// source paths are compile definitions of source_paths.cpp alone, so that no other object of a
/// clone at another path misses ccache (docs/testing.md, "What makes a clone's build miss ccache").
#include <filesystem>

namespace teleop::cli {

/// tools/live_view: P/share/teleop/live_view when installed (beside P/bin), else the source tree's.
std::filesystem::path live_view_dir();
/// The source tree's deploy/hosts (not installed).
std::filesystem::path hosts_script();

}  // namespace teleop::cli
