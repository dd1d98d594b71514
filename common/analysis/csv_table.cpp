#include "analysis/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <string_view>

namespace teleop::analysis {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = line.find(',', begin);
    if (comma == std::string_view::npos) {
      out.push_back(trim(line.substr(begin)));
      return;
    }
    out.push_back(trim(line.substr(begin, comma - begin)));
    begin = comma + 1;
  }
}

double parse_double(std::string_view s) {
  double v = std::numeric_limits<double>::quiet_NaN();
  if (s.empty()) return v;
  if (s.front() == '+') s.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::numeric_limits<double>::quiet_NaN();
  return v;
}

std::int64_t parse_i64(std::string_view s, double as_double) {
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc() && ptr == s.data() + s.size()) return v;
  // "1.0e9" or "12.0": fall back to the double value when it is an integer in range.
  if (std::isfinite(as_double) && std::fabs(as_double) < 9.2e18) return static_cast<std::int64_t>(as_double);
  return 0;
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw AnalysisError(path.string() + ": cannot open (missing file?)");
  CsvTable t;
  t.path_ = path;
  std::string line;
  if (!std::getline(in, line) || trim(line).empty())
    throw AnalysisError(path.string() + ": empty file, expected a header row");
  if (in.eof()) throw AnalysisError(path.string() + ": header row cut short (no newline after it)");
  std::vector<std::string_view> cells;
  split(line, cells);
  for (const auto c : cells) {
    const std::string name(c);
    if (name.empty()) throw AnalysisError(path.string() + ": empty column name in header");
    t.index_.emplace(name, t.header_.size());
    t.header_.push_back(name);
  }
  t.d_.resize(t.header_.size());
  t.i_.resize(t.header_.size());
  while (std::getline(in, line)) {
    if (in.eof()) {  // no newline after it: the writer was killed inside this row
      t.cut_last_line_ = true;
      ++t.skipped_rows_;
      break;
    }
    if (trim(line).empty()) continue;
    split(line, cells);
    if (cells.size() != t.header_.size()) {
      ++t.skipped_rows_;
      continue;
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const double v = parse_double(cells[c]);
      t.d_[c].push_back(v);
      t.i_[c].push_back(parse_i64(cells[c], v));
    }
    ++t.rows_;
  }
  return t;
}

CsvTable::CsvTable(std::vector<std::string> header, const std::vector<std::vector<double>>& rows)
    : header_(std::move(header)) {
  d_.resize(header_.size());
  i_.resize(header_.size());
  for (std::size_t c = 0; c < header_.size(); ++c) index_.emplace(header_[c], c);
  for (const auto& r : rows) {
    if (r.size() != header_.size()) throw AnalysisError("CsvTable: row size differs from header size");
    for (std::size_t c = 0; c < r.size(); ++c) {
      d_[c].push_back(r[c]);
      i_[c].push_back(std::isfinite(r[c]) ? static_cast<std::int64_t>(r[c]) : 0);
    }
    ++rows_;
  }
}

std::size_t CsvTable::column_index(const std::string& name) const {
  const auto it = index_.find(name);
  if (it == index_.end()) throw AnalysisError(path_.string() + ": no column '" + name + "'");
  return it->second;
}

const std::vector<double>& CsvTable::col(const std::string& name) const { return d_[column_index(name)]; }

const std::vector<std::int64_t>& CsvTable::col_i64(const std::string& name) const {
  return i_[column_index(name)];
}

}  // namespace teleop::analysis
