#pragma once
/// The built-in analysers' entries (internal to teleop_analysis): add_builtin_analysers() registers
/// them. Each is defined beside the figures it computes.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/analyser.hpp"

namespace teleop::analysis {

/// The keys the run-folder schema declares for built-in analyser `name` (runfolder/summary_keys.hpp).
std::vector<runfolder::SummaryKeySpec> builtin_keys(std::string_view name);

/// The JSON of `path`, or empty with `error` set ("<path>: cannot open ..." / "not valid JSON").
std::optional<nlohmann::json> read_json_file(const std::filesystem::path& path, std::string& error);
/// `j[key]` if j is an object that has it, else null (so chains of look-ups never throw).
nlohmann::json member(const nlohmann::json& j, const std::string& key);

AnalyserEntry run_analyser();              ///< run, scenario_file, scenario (loop_analysers.cpp)
AnalyserEntry tracking_analyser();         ///< tracking (tracking.cpp)
AnalyserEntry delay_analyser();            ///< delay (delay.cpp)
AnalyserEntry tick_latency_analyser();     ///< latency (response_analysers.cpp)
AnalyserEntry log_extents_analyser();      ///< services (log_extent.cpp)
AnalyserEntry step_response_analyser();    ///< step_response (response_analysers.cpp)
AnalyserEntry loops_analyser();            ///< loops (loop_analysers.cpp)
AnalyserEntry samples_analyser();          ///< samples (loop_analysers.cpp)
AnalyserEntry foreign_writers_analyser();  ///< foreign_writers (loop_analysers.cpp)
AnalyserEntry host_load_analyser();        ///< host_load (host_load.cpp)
AnalyserEntry bilateral_analyser();        ///< bilateral (bilateral.cpp)
AnalyserEntry mechanism_analyser();        ///< mechanism (mechanism.cpp)
AnalyserEntry errors_analyser();           ///< errors (loop_analysers.cpp)

}  // namespace teleop::analysis
