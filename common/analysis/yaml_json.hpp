#pragma once
/// YAML text to JSON, so summary.json can carry the scenario exactly as it was run.
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace teleop::analysis {

/// Parses YAML `text` and converts it to JSON: maps -> objects, sequences -> arrays, plain scalars
/// -> null/bool/integer/number when they read as such, quoted scalars and everything else -> string.
/// Throws AnalysisError if the text is not valid YAML.
nlohmann::json yaml_to_json(const std::string& text);

}  // namespace teleop::analysis
