#pragma once
/// Figures of a run that came out NaN or infinite: a diverged slave, an unstable law. summary.json
/// would hold them as null (JSON has no NaN) and a printout as "inf"; the launcher names them instead
/// and the run does not end "completed" (docs/summary.md).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace teleop::analysis {

/// The JSON pointers ("/tracking/slave/rms_mm") of every non-finite number in `summary` (summary.json
/// before it is written), outside its copy of the scenario; in document order.
std::vector<std::string> non_finite_figures(const nlohmann::json& summary);

}  // namespace teleop::analysis
