#include "run_lookup.hpp"

#include <signal.h>

#include <algorithm>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace teleop::cli {

namespace fs = std::filesystem;

RunLocation read_run(const fs::path& runs_root, const std::string& run_id) {
  const fs::path file = runs_root / run_id / "run.json";
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open (no such run under " + runs_root.string() + "?)");
  try {
    const auto j = nlohmann::json::parse(in);
    RunLocation r;
    r.run_id = j.at("run_id").get<std::string>();
    r.domain = j.at("domain").get<int>();
    r.partition = j.at("partition").get<std::string>();
    r.scenario = j.value("scenario", "");
    r.time_mode = j.value("time_mode", "");
    r.launcher_pid = j.value("launcher_pid", 0L);
    r.finished = fs::exists(runs_root / run_id / "summary.json");
    r.launcher_alive = r.launcher_pid > 0 && ::kill(static_cast<pid_t>(r.launcher_pid), 0) == 0;
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
}

std::vector<RunLocation> local_runs(const fs::path& runs_root) {
  std::vector<std::pair<fs::file_time_type, RunLocation>> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(runs_root, ec)) {
    if (!fs::exists(entry.path() / "run.json")) continue;
    try {
      found.emplace_back(fs::last_write_time(entry.path() / "run.json"), read_run(runs_root, entry.path().filename()));
    } catch (const std::exception&) {
      // a folder being written or damaged: not listed
    }
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<RunLocation> out;
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

}  // namespace teleop::cli
