#pragma once
/// Small helpers for integration tests that start the real executables.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace teleop::itest {

/// Result of a finished command.
struct CommandResult {
  int exit_code = -1;  ///< exit status, or 128 + signal
  std::string output;  ///< stdout and stderr, interleaved
};

/// Runs `command` through /bin/sh, capturing stdout and stderr.
CommandResult run_command(const std::string& command);

/// Path of one of the project's executables (teleop_launch, teleop_plant, ...).
std::string executable(const std::string& name);
/// Path of a file in the source tree.
std::string source_path(const std::string& relative);
/// A fresh, empty folder under the system's temp dir.
std::filesystem::path fresh_dir(const std::string& name);
nlohmann::json read_json(const std::filesystem::path& file);

/// Scenario text `yaml` with its top-level `duration_s` made `duration_s` [s]; throws
/// std::invalid_argument if it has none (a test must not run the old duration unknowingly).
std::string with_duration(const std::string& yaml, double duration_s);
/// deploy/scenarios/<seed>.yaml with its duration made `duration_s` [s] (with_duration), written into
/// `dir` as <seed>_<duration>s.yaml: a real-time test runs only as long as its checks need.
std::filesystem::path seed_with_duration(const std::string& seed, const std::filesystem::path& dir, double duration_s);

/// A finished launcher run.
struct Run {
  CommandResult launcher;
  std::filesystem::path dir;  ///< the run folder
  nlohmann::json summary;     ///< its summary.json (null if the launcher wrote none)
};

/// Runs `teleop_launch <scenario_file> --no-progress` into a fresh folder named after `name`.
Run launch(const std::string& scenario_file, const std::string& name);
/// launch() of deploy/scenarios/<scenario>.yaml.
Run launch_seed(const std::string& scenario);

/// The id of the first run folder under `runs_root` to have its run.json (the launcher writes it
/// before any service starts), waiting up to `timeout`; empty if none appeared.
std::string wait_for_run_json(const std::filesystem::path& runs_root, std::chrono::milliseconds timeout);

/// A process started in the background through /bin/sh (stdout and stderr to `log`); stopped
/// (SIGTERM, then SIGKILL) when this goes.
class Background {
 public:
  Background(const std::string& command, std::filesystem::path log);
  ~Background();
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  /// What it wrote so far.
  [[nodiscard]] std::string log() const;
  /// Waits up to `timeout` until the log holds `text`.
  bool wait_for(const std::string& text, std::chrono::milliseconds timeout) const;
  /// Sends `sig`, waits up to 5 s, then SIGKILL; returns the wait status (-1 if not running).
  int stop(int sig);
  /// Waits up to `timeout` for it to exit by itself: its exit code (128 + signal), or nothing.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout);

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
};

/// A CSV file's header and rows, as text cells.
struct CsvFile {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// Index of column `name` (throws std::out_of_range naming it if absent).
  [[nodiscard]] std::size_t col(const std::string& name) const;
  /// Column `name` of row `row` as a number.
  [[nodiscard]] double number(std::size_t row, const std::string& name) const { return std::stod(rows.at(row).at(col(name))); }
};
/// Reads a CSV file with a header row (throws std::runtime_error if it cannot be read).
CsvFile read_csv(const std::filesystem::path& file);

/// What a run computed, without what the host's clock measured (wall time, speed, waits, start) or
/// where it ran (host, run clock shift and uncertainty): equal for two lockstep runs of one scenario.
nlohmann::json control_figures(const nlohmann::json& summary);

/// Asserts (gtest) that `run` completed with the station on h1, the controller on h2 and the plant on
/// h3, the remote hosts' CSV and log files fetched into its folder and their figures in the summary:
/// a run of the three-host placement of hosts_test.cpp and containers_test.cpp.
void expect_completed_on_three_hosts(const Run& run);

/// "" if every service of run.services has positive, finite `ready_after_s`, `cpu_s`, `cpu_share`,
/// `max_rss_kib` and `wall_s`; else one line per figure that is missing or not positive.
std::string service_usage_problems(const nlohmann::json& summary);

}  // namespace teleop::itest
