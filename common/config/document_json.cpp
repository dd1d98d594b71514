#include "config/document_json.hpp"

#include <charconv>
#include <cmath>

#include "config/scenario.hpp"

namespace teleop::config {
namespace {

nlohmann::json scalar_to_json(const YAML::Node& node) {
  const std::string& s = node.Scalar();
  if (node.Tag() == "!") return s;  // quoted: always a string
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") return nullptr;
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  {
    long long v = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc() && p == s.data() + s.size()) return v;
  }
  {
    double v = 0;
    const char* b = s.data();
    if (*b == '+') ++b;
    const auto [p, ec] = std::from_chars(b, s.data() + s.size(), v);
    if (ec == std::errc() && p == s.data() + s.size() && std::isfinite(v)) return v;
  }
  return s;
}

/// `node` as JSON; `budget`: nodes left to convert (negative: too many, the result is cut short).
nlohmann::json node_to_json(const YAML::Node& node, long& budget, int depth) {
  if (--budget < 0 || depth > 64) {
    budget = -1;
    return nullptr;
  }
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json j = nlohmann::json::object();
      for (const auto& kv : node) j[kv.first.as<std::string>()] = node_to_json(kv.second, budget, depth + 1);
      return j;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& item : node) j.push_back(node_to_json(item, budget, depth + 1));
      return j;
    }
    case YAML::NodeType::Scalar:
      return scalar_to_json(node);
    default:
      return nullptr;
  }
}

}  // namespace

nlohmann::json document_json(const YAML::Node& root, const std::string& file) {
  long budget = kMaxDocumentNodes;
  nlohmann::json j = node_to_json(root, budget, 0);
  if (budget < 0)
    throw ScenarioError(file + ": holds more than " + std::to_string(kMaxDocumentNodes) +
                        " nodes or is nested deeper than 64 (aliases?); a scenario file holds a few hundred");
  return j;
}

}  // namespace teleop::config
