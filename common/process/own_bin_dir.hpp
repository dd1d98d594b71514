#pragma once
/// Where the running executable lies: the launcher and the host agents start the services from that
/// folder, and an installed tree finds its data beside it (P/bin -> P/share/teleop).
#include <filesystem>

namespace teleop::process {

/// Folder of the running executable (/proc/self/exe); the current folder if that cannot be read.
std::filesystem::path own_bin_dir();

}  // namespace teleop::process
