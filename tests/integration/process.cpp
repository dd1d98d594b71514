#include "test_paths.hpp"
#include "process.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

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

std::string executable(const std::string& name) { return (teleop::test_paths::bin_dir() / name).string(); }

std::string source_path(const std::string& relative) { return (teleop::test_paths::source_dir() / relative).string(); }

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

std::size_t CsvFile::col(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw std::out_of_range("no CSV column '" + name + "'");
  return static_cast<std::size_t>(it - header.begin());
}

CsvFile read_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  CsvFile csv;
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) csv.header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::stringstream rs(line);
    for (std::string cell; std::getline(rs, cell, ',');) row.push_back(cell);
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

Run launch(const std::string& scenario_file, const std::string& name) {
  Run run;
  run.dir = fresh_dir(name) / "run";
  run.launcher = run_command(executable("teleop_launch") + " " + scenario_file + " --no-progress --run-dir " +
                             run.dir.string());
  if (std::filesystem::exists(run.dir / "summary.json")) run.summary = read_json(run.dir / "summary.json");
  return run;
}

std::string with_duration(const std::string& yaml, double duration_s) {
  static const std::regex top_level("(^|\n)duration_s: *[0-9.]+");
  if (!std::regex_search(yaml, top_level)) throw std::invalid_argument("scenario text has no top-level duration_s");
  std::ostringstream value;
  value << duration_s;
  return std::regex_replace(yaml, top_level, "$1duration_s: " + value.str(), std::regex_constants::format_first_only);
}

std::filesystem::path seed_with_duration(const std::string& seed, const std::filesystem::path& dir, double duration_s) {
  std::ifstream in(source_path("deploy/scenarios/" + seed + ".yaml"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ostringstream name;
  std::string stem = seed;
  std::replace(stem.begin(), stem.end(), '/', '_');
  name << stem << "_" << duration_s << "s.yaml";
  const auto file = dir / name.str();
  std::ofstream(file) << with_duration(text, duration_s);
  return file;
}

Run launch_seed(const std::string& scenario) {
  return launch(source_path("deploy/scenarios/" + scenario + ".yaml"), scenario);
}

Background::Background(const std::string& command, std::filesystem::path log) : log_(std::move(log)) {
  pid_ = fork();
  if (pid_ == 0) {
    setpgid(0, 0);
    execl("/bin/sh", "sh", "-c", ("exec " + command + " > " + log_.string() + " 2>&1").c_str(), nullptr);
    _exit(127);
  }
}

Background::~Background() { stop(SIGTERM); }

std::string Background::log() const {
  std::ifstream in(log_);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool Background::wait_for(const std::string& text, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (log().find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

int Background::stop(int sig) {
  if (pid_ <= 0) return -1;
  kill(pid_, sig);
  int status = 0;
  for (int i = 0; i < 100; ++i) {
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return status;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid_, SIGKILL);
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return status;
}

std::optional<int> Background::wait_exit(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return std::nullopt;
}

nlohmann::json control_figures(const nlohmann::json& summary) {
  nlohmann::json f = {{"tracking", summary["tracking"]}, {"delay", summary["delay"]}, {"samples", summary["samples"]}};
  for (const auto& [name, loop] : summary["loops"].items()) {
    nlohmann::json l = loop;
    // Wall-clock figures, and the process's memory (loop.json memory: pages, waits for the CSV writer).
    for (const char* key : {"wall_time_s", "speed", "lockstep_wait_s", "lockstep_waits", "start_time_ns", "host",
                            "run_clock_shift_ms", "clock_uncertainty_ms", "memory"})
      l.erase(key);
    f["loops"][name] = l;
  }
  return f;
}

void expect_completed_on_three_hosts(const Run& run) {
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  ASSERT_EQ(run.summary["run"]["status"], "completed") << run.summary["run"].dump(2);
  const auto& services = run.summary["run"]["services"];
  EXPECT_EQ(services["station"]["host"], "h1");
  EXPECT_EQ(services["controller"]["host"], "h2");
  EXPECT_EQ(services["plant"]["host"], "h3");
  // The other hosts' files came back: the analysis read them (their loops are in the summary).
  for (const char* svc : {"controller", "plant"}) {
    EXPECT_TRUE(std::filesystem::exists(run.dir / (std::string(svc) + ".csv"))) << svc;
    EXPECT_TRUE(std::filesystem::exists(run.dir / (std::string(svc) + ".log"))) << svc;
    EXPECT_TRUE(run.summary["loops"].contains(svc)) << svc;
  }
  EXPECT_EQ(run.summary["loops"]["plant"]["host"], "h3");
  // The remote services' figures came with their agents' exit reports.
  EXPECT_EQ(service_usage_problems(run.summary), "");
}

std::string service_usage_problems(const nlohmann::json& summary) {
  std::string problems;
  const auto& services = summary["run"]["services"];
  if (!services.is_object() || services.empty()) return "run.services is empty\n";
  for (const auto& [name, svc] : services.items())
    for (const char* key : {"ready_after_s", "cpu_s", "cpu_share", "max_rss_kib", "wall_s"}) {
      const auto it = svc.find(key);
      if (it == svc.end() || !it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() <= 0.0)
        problems += "run.services." + name + "." + key + " = " + (it == svc.end() ? "(missing)" : it->dump()) + "\n";
    }
  return problems;
}

std::string wait_for_run_json(const std::filesystem::path& runs_root, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(runs_root, ec))
      if (std::filesystem::exists(e.path() / "run.json")) return e.path().filename();
    if (std::chrono::steady_clock::now() >= end) return "";
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

}  // namespace teleop::itest
