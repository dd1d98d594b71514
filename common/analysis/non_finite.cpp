#include "analysis/non_finite.hpp"

#include <cmath>

namespace teleop::analysis {
namespace {

/// `key` as one reference token of a JSON pointer (RFC 6901: "~" as "~0", "/" as "~1").
std::string token(const std::string& key) {
  std::string out;
  for (char c : key) out += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
  return out;
}

void collect(const nlohmann::json& j, const std::string& at, std::vector<std::string>& out) {
  if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>())) out.push_back(at.empty() ? "/" : at);
    return;
  }
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) collect(value, at + "/" + token(key), out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) collect(j[i], at + "/" + std::to_string(i), out);
  }
}

}  // namespace

std::vector<std::string> non_finite_figures(const nlohmann::json& summary) {
  std::vector<std::string> out;
  if (!summary.is_object()) {
    collect(summary, "", out);
    return out;
  }
  for (const auto& [key, value] : summary.items())
    if (key != "scenario") collect(value, "/" + token(key), out);  // the scenario file's own text, not a figure
  return out;
}

}  // namespace teleop::analysis
