#include "process.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace teleop::itest {

CommandResult run_command(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error("popen failed: " + command);
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::string executable(const std::string& name) { return std::string(TELEOP_BIN_DIR) + "/" + name; }

std::string source_path(const std::string& relative) { return std::string(TELEOP_SOURCE_DIR) + "/" + relative; }

std::filesystem::path fresh_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("teleop-itest-" + name + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  return nlohmann::json::parse(in);
}

Run launch(const std::string& scenario_file, const std::string& name) {
  Run run;
  run.dir = fresh_dir(name) / "run";
  run.launcher = run_command(executable("teleop_launch") + " " + scenario_file + " --no-progress --run-dir " +
                             run.dir.string());
  if (std::filesystem::exists(run.dir / "summary.json")) run.summary = read_json(run.dir / "summary.json");
  return run;
}

Run launch_seed(const std::string& scenario) {
  return launch(source_path("deploy/scenarios/" + scenario + ".yaml"), scenario);
}

nlohmann::json control_figures(const nlohmann::json& summary) {
  nlohmann::json f = {{"tracking", summary["tracking"]}, {"delay", summary["delay"]}, {"samples", summary["samples"]}};
  for (const auto& [name, loop] : summary["loops"].items()) {
    nlohmann::json l = loop;
    for (const char* key : {"wall_time_s", "speed", "lockstep_wait_s", "lockstep_waits", "start_time_ns", "host",
                            "run_clock_shift_ms"})
      l.erase(key);
    f["loops"][name] = l;
  }
  return f;
}

}  // namespace teleop::itest
