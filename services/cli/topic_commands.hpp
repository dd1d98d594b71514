#pragma once
/// `teleop runs` and `teleop topic list | echo | hz | delay`: a participant of their own in a live
/// run's domain (and partition) that discovers its writers and reads any of its topics, decoded by
/// the topic-type table generated from the IDL (dds/topic_types.hpp). Nothing is written to the run.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace teleop::cli {

/// Which run a command looks at.
struct RunTarget {
  int domain = 0;
  std::string partition;  ///< the run id
  std::string time_mode;  ///< "lockstep" or "realtime" when found by --run (its run.json), else ""
};

/// Options every topic command shares.
struct TopicOptions {
  double discovery_s = 1.0;  ///< how long to wait for the run's writers to be discovered [s]
  double duration_s = 0;     ///< hz, delay, echo: stop after this long [s]; 0: until SIGINT (echo: or count)
  long count = 0;            ///< echo: stop after this many samples (printed, all topics); 0: no limit
  long every = 1;            ///< echo: print one sample in this many, per topic (the first one included)
  std::size_t window = 1000; ///< hz, delay: samples in the sliding window
  double report_s = 1.0;     ///< hz, delay: a line every this long [s]
};

/// The runs on `domain` (one per partition with writers of our types), or, without a domain, the
/// run folders under `runs_root` with their run.json (live or finished). Returns the exit code.
int list_runs(std::optional<int> domain, const std::filesystem::path& runs_root, const TopicOptions& opt,
              std::ostream& out);
/// Every topic of the run: name, type, writers.
int topic_list(const RunTarget& run, const TopicOptions& opt, std::ostream& out);
/// Each sample of `topics` as one JSON line: {"topic", "source_time_ns", "arrival_ns", "writer",
/// "sample": {the IDL type's members}}. One topic: it must have a writer within opt.discovery_s.
/// Several (or opt.every > 1): a topic without a writer yet is waited for while the others are
/// echoed, each read with its writer's reliability and durability (a transient-local writer's
/// latest sample reaches a late tool); one sample in opt.every per topic is printed.
int topic_echo(const RunTarget& run, const std::vector<std::string>& topics, const TopicOptions& opt,
               std::ostream& out);
/// Rate, period spread and sequence gaps of `topic`, by source stamp and by arrival.
int topic_hz(const RunTarget& run, const std::string& topic, const TopicOptions& opt, std::ostream& out);
/// Arrival minus source stamp of `topic`'s samples.
int topic_delay(const RunTarget& run, const std::string& topic, const TopicOptions& opt, std::ostream& out);

}  // namespace teleop::cli
