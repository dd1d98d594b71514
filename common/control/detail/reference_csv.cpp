#include "control/detail/reference_csv.hpp"

#include <cctype>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace teleop::control::detail {
namespace {

std::string trimmed(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

/// The cells of `line` if each is one complete finite number, else nothing.
std::optional<std::vector<double>> numbers(const std::string& line) {
  std::vector<double> values;
  std::istringstream row(line);
  for (std::string cell; std::getline(row, cell, ',');) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(cell, &used);
    } catch (const std::exception&) {
      return std::nullopt;
    }
    while (used < cell.size() && std::isspace(static_cast<unsigned char>(cell[used]))) ++used;
    if (used != cell.size() || !std::isfinite(v)) return std::nullopt;
    values.push_back(v);
  }
  // getline drops an empty last cell: "1,2," must not pass as two numbers.
  if (!line.empty() && line.back() == ',') return std::nullopt;
  return values;
}

}  // namespace

ReferenceRows read_reference_csv(const std::filesystem::path& file, const std::vector<std::string>& columns,
                                 bool require_header) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open reference CSV");
  const std::string where = file.string() + ":";
  std::string line;
  const bool has_first_line = static_cast<bool>(std::getline(in, line));
  if (require_header) {
    std::vector<std::string> header;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) header.push_back(trimmed(cell));
    if (!has_first_line || header != columns)
      throw std::runtime_error(where + "1: expected the header row " + joined(columns) + " (got '" + trimmed(line) +
                               "')");
  }
  ReferenceRows rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    // Exactly the expected number of complete numeric cells: an empty or trailing-garbage cell must
    // not shift the others into its column.
    const auto values = numbers(line);
    if (!values || values->size() != columns.size())
      throw std::runtime_error(where + std::to_string(line_no) + ": expected " + std::to_string(columns.size()) +
                               " finite numbers " + joined(columns));
    const double t = values->front();
    if (!rows.t_s.empty() && t <= rows.t_s.back())
      throw std::runtime_error(where + std::to_string(line_no) + ": t_s must increase (got " + std::to_string(t) + ")");
    rows.t_s.push_back(t);
    rows.values.emplace_back(values->begin() + 1, values->end());
    rows.line.push_back(line_no);
  }
  if (rows.t_s.empty()) throw std::runtime_error(file.string() + ": reference CSV has no rows");
  return rows;
}

}  // namespace teleop::control::detail
