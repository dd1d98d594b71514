#pragma once
/// `teleop replay FILE`: the samples of a recording (an MCAP file of teleop_record) published again on
/// a domain and partition at their recorded pace (or `speed` times it), each restamped to the time it
/// is published (its DDS source stamp and its own source_time_ns), so a live run's readers take them
/// as fresh. The run's machinery (run/control, the lockstep clocks, the host agents) is never
/// replayed. In lockstep a recording is replayed by a station (`replay:`, docs/recording.md#replay):
/// a lockstep run's ticks wait on its services, and this tool is none of them.
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "topic_commands.hpp"

namespace teleop::cli {

struct ReplayOptions {
  std::vector<std::string> topics;  ///< the topics to replay; empty: every recorded topic of ours
  double speed = 1.0;               ///< pace against the recording's (> 0)
  double wait_readers_s = 2.0;      ///< wait up to this long for a reader on every topic before the first sample [s]
  std::string qos = "telemetry";    ///< the writers' QoS profile
};

/// Replays `file` into `target`; prints what it replays, then one line "replay: summary {json}"
/// (per topic the samples written, the recording's span, the wall time). Returns the exit code:
/// 0, or 1 when the file holds none of the topics asked for (naming those it holds). Throws
/// std::runtime_error naming the file for what is not a readable recording.
int replay_recording(const std::filesystem::path& file, const RunTarget& target, const ReplayOptions& opt,
                     std::ostream& out);

}  // namespace teleop::cli
