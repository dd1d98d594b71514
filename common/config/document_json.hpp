#pragma once
/// The scenario file's document as JSON (config::Scenario::document; summary.json's `scenario`),
/// converted from the tree the loader parsed. Internal to teleop_config.
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

namespace teleop::config {

/// Most nodes document_json converts: aliases can make a small file a huge tree.
inline constexpr long kMaxDocumentNodes = 100000;

/// `root` as JSON: maps -> objects, sequences -> arrays, quoted scalars -> strings, plain scalars ->
/// null, bool, integer or finite number when they read as such, else strings. Throws ScenarioError
/// naming `file` if the tree has more than kMaxDocumentNodes nodes or is nested deeper than 64.
nlohmann::json document_json(const YAML::Node& root, const std::string& file);

}  // namespace teleop::config
