#pragma once
/// Where a live run is: its domain and partition, from `<runs-root>/<run id>/run.json` (the launcher
/// writes it before any service starts). DDS-free.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace teleop::cli {

/// A run as its run.json states it.
struct RunLocation {
  std::string run_id;
  int domain = 0;
  std::string partition;
  std::string scenario;
  std::string time_mode;   ///< "lockstep" or "realtime"
  long launcher_pid = 0;
  bool finished = false;   ///< its summary.json exists
  bool launcher_alive = false;  ///< a process with the launcher's pid exists
};

/// `<runs_root>/<run_id>/run.json`. @throws std::runtime_error naming the file and what is wrong.
RunLocation read_run(const std::filesystem::path& runs_root, const std::string& run_id);
/// Every run folder under `runs_root` with a run.json, newest first.
std::vector<RunLocation> local_runs(const std::filesystem::path& runs_root);

}  // namespace teleop::cli
