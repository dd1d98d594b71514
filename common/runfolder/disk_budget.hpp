#pragma once
/// How many bytes a run writes to its run folder at most, and whether the folder's filesystem has
/// them: the launcher refuses to start a run that cannot be recorded (docs/summary.md, "Disk space").
///
/// Each service's `<name>.csv` is bounded from its columns (service_columns.hpp) and the recorder's
/// number format (schema.hpp's max_row_bytes): the header plus one row per tick of the run, every
/// cell at its longest. The other files get fixed allowances: a service's `.log` (which the launcher
/// reserves on disk when it starts the service, so its last words reach the file even on a full disk)
/// and `.loop.json`, and in the launcher's folder scenario.yaml, summary.json and a host's Cyclone
/// configuration. A margin covers the filesystem's block rounding and the atomic writes' temporary
/// files. DDS-free.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/scenario.hpp"

namespace teleop::runfolder {

/// What a service's `.log` may hold, reserved when the service starts [bytes].
inline constexpr std::uint64_t kLogAllowanceBytes = 64 * 1024;
/// What a service's `.loop.json` may hold [bytes] (a few kB in practice).
inline constexpr std::uint64_t kLoopJsonAllowanceBytes = 64 * 1024;
/// summary.json: this much plus kSummaryPerServiceBytes per service [bytes].
inline constexpr std::uint64_t kSummaryBaseBytes = 64 * 1024;
inline constexpr std::uint64_t kSummaryPerServiceBytes = 16 * 1024;
/// A Cyclone DDS configuration the launcher writes into the folder of a run over hosts [bytes].
inline constexpr std::uint64_t kHostConfigAllowanceBytes = 16 * 1024;
/// run.json (run id, domain, partition: how `teleop` finds a live run) [bytes].
inline constexpr std::uint64_t kRunJsonAllowanceBytes = 4 * 1024;
/// With `record: true`: traffic.mcap at most this per message, uncompressed (the largest sample a
/// service writes every tick, JointState's 220 B, plus the Message record and its index entry), and
/// at most this many messages per service tick (the LockstepClock's 8 topics a service counts, and its
/// clock sample) [bytes, count]. A bound, loose by the zstd compression (seed002_exp2: 5.3 MB on disk).
inline constexpr std::uint64_t kRecordedBytesPerMessage = 300;
inline constexpr std::uint64_t kRecordedMessagesPerTick = 9;
/// recorder.log and the MCAP summary section of a recording [bytes].
inline constexpr std::uint64_t kRecordingAllowanceBytes = 1024 * 1024;
/// The margin: this much plus kMarginShare of the files' bytes.
inline constexpr std::uint64_t kMarginBytes = 1024 * 1024;
inline constexpr double kMarginShare = 0.05;

/// One file of the run folder and the most bytes it takes.
struct FileEstimate {
  std::string file;      ///< its name in the run folder
  std::uint64_t bytes;   ///< at most [bytes]
  std::string how;       ///< how the figure came about, e.g. "10002 rows x 412 B + 180 B header"
};

/// The most a run writes to one run folder.
struct DiskBudget {
  std::vector<FileEstimate> files;
  std::uint64_t margin_bytes = 0;
  /// The files' bytes, without the margin [bytes].
  [[nodiscard]] std::uint64_t files_bytes() const;
  /// What the folder's filesystem must have free: files plus margin [bytes].
  [[nodiscard]] std::uint64_t needed_bytes() const;
  /// The bytes of the files whose name ends in `suffix` (".csv") [bytes].
  [[nodiscard]] std::uint64_t bytes_of(const std::string& suffix) const;
};

/// The rows a service at `rate_hz` [Hz] writes in a run of `duration_s` [s] at most: one per tick,
/// ticks 0..rate x duration, plus one for rounding.
std::uint64_t max_rows(double rate_hz, double duration_s);

/// The budget of a run folder that holds the files of `services` (the launcher's: every service,
/// the other hosts' fetched at the end; a host agent's: the services it runs). `launcher_folder`:
/// also scenario.yaml, summary.json and, for a scenario with hosts, the launcher host's Cyclone
/// configuration.
DiskBudget estimate_run_bytes(const config::Scenario& scenario, const std::vector<const config::ServiceConfig*>& services,
                              bool launcher_folder);

/// The free space of the filesystem that is to hold a folder.
struct FreeSpace {
  std::filesystem::path checked;      ///< the folder, or its nearest existing parent, that statvfs saw
  std::uint64_t available_bytes = 0;  ///< what an unprivileged writer may still use (f_bavail x f_frsize)
};
/// The free space for `dir` (which need not exist yet); nothing if statvfs fails (`error` says why).
std::optional<FreeSpace> free_space(const std::filesystem::path& dir, std::string& error);

/// "12.3 MB" (decimal units: kB, MB, GB) of `bytes`.
std::string format_bytes(std::uint64_t bytes);

/// What is wrong with running `budget` in `dir`: not enough space ("... needs 12.6 MB (CSV logs
/// 11.9 MB, other files 0.5 MB, margin 0.2 MB) but the filesystem of <dir> has 0.6 MB available"),
/// or statvfs failed; nothing if the space is there.
std::optional<std::string> check_disk_space(const DiskBudget& budget, const std::filesystem::path& dir);

}  // namespace teleop::runfolder
