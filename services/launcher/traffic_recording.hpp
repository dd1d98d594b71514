#pragma once
/// `record: true` (docs/recording.md): the launcher runs teleop_record beside the services, as its
/// own process and DDS participant in the run's domain and partition, started before the services
/// (so it matches their writers before RUN_START) and stopped after them, when it writes the file's
/// summary. DDS-free: only the child process is handled here.
#include <chrono>
#include <filesystem>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "process/supervisor.hpp"

namespace teleop::launcher {

class TrafficRecording {
 public:
  /// Starts `bin_dir`/teleop_record into `run_dir`/traffic.mcap (its log: `run_dir`/recorder.log).
  /// Throws process::SupervisorError if it cannot be started.
  TrafficRecording(const std::filesystem::path& bin_dir, const std::filesystem::path& run_dir, int domain,
                   const std::string& partition);
  /// SIGINT, then waits up to `wait` for it to close the file (SIGKILL after that). summary.json's
  /// run.recording: the file, the recorder's exit and the summary it printed (messages, bytes and
  /// bytes per second per topic, its CPU and memory).
  nlohmann::json finish(std::chrono::milliseconds wait);
  /// Whether the recorder is still running (it should be, until finish()).
  [[nodiscard]] bool alive() { sup_.poll(std::chrono::milliseconds(0)); return sup_.alive_count() > 0; }

 private:
  process::Supervisor sup_;
  std::filesystem::path file_;
  nlohmann::json printed_;  ///< the "recorder: summary {...}" line's JSON
};

}  // namespace teleop::launcher
