#pragma once
/// The recorder's DDS side: its own participant in the run's domain and partition, the run's writers
/// followed on DCPSPublication, a RawReader per topic whose type is in dds::topic_types(), samples
/// handed to RecorderCore.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace teleop::recorder {

struct RecorderOptions {
  uint32_t domain = 0;
  /// The run's partition; empty: the partition of the first writer of one of our types that
  /// appears on the domain (a recorder started before a run whose id it cannot know).
  std::string partition;
  std::filesystem::path out;
  std::optional<double> duration_s;  ///< stop after this long [s]; else at SIGINT/SIGTERM
  std::set<std::string> topics;      ///< only these topics (empty: all)
};

/// Records until the stop flag (SIGINT/SIGTERM) or the duration, closes the file and returns the
/// summary (RecorderCore::summary() plus "partition", "cpu_s" and "max_rss_kib" of this process).
nlohmann::json record_run(const RecorderOptions& options);

}  // namespace teleop::recorder
