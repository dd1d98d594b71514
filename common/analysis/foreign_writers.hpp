#pragma once
/// The writers the services' readers rejected (docs/security.md, "Only the expected writers count"),
/// gathered per topic from the links of every loop.json for summary.json and the printout.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace teleop::analysis {

/// By topic, for every reader link that rejected samples: {"readers": {service: {"expected_writer",
/// "foreign", "sequence_regressions"}}, "foreign": total samples of foreign writers rejected,
/// "sequence_regressions": total, "writers": [each foreign writer of the link's loop.json entry
/// plus "reader"]}. `loops`: the loop.json of each service. Topics nothing was rejected on are absent.
std::map<std::string, nlohmann::json> rejected_writers(const std::map<std::string, nlohmann::json>& loops);

/// The topics of `rejected` with foreign writers, and those with sequence regressions, for the run's
/// status ("completed, foreign writers rejected on slave/servo_jf").
std::string rejected_writers_status(const std::map<std::string, nlohmann::json>& rejected);

/// "foreign writers: none", or a line per topic naming its writers (host, process, pid, reason,
/// samples) and the regressions.
std::string format_rejected_writers(const std::map<std::string, nlohmann::json>& rejected);

}  // namespace teleop::analysis
