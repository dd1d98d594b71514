#pragma once
// Where the time of one hop goes, stage by stage, for hop_benchmark's breakdown (printed and JSON).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace teleop::bench {

/// Nearest-rank percentile of sorted `v` (q in [0, 1]); 0 if empty.
inline int64_t percentile(const std::vector<int64_t>& sorted, double q) {
  if (sorted.empty()) return 0;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

/// Durations [ns] of named stages, one row per handled sample, in storage reserved up front: add()
/// allocates nothing, and drops rows once `capacity` is reached.
class StageLog {
 public:
  StageLog(std::vector<std::string> names, std::size_t capacity) : names_(std::move(names)), rows_(names_.size()) {
    for (auto& r : rows_) r.reserve(capacity);
  }
  /// One row: a duration per stage [ns], in the order of the names.
  void add(std::initializer_list<int64_t> ns) {
    if (rows_.empty() || rows_[0].size() == rows_[0].capacity()) return;
    std::size_t i = 0;
    for (const int64_t v : ns) rows_[i++].push_back(v);
  }
  /// "name median M us, p99 P us; ..." over every row.
  [[nodiscard]] std::string text() const { return each("%s median %.2f us, p99 %.2f us", "; "); }
  /// {"name": {"median_us": M, "p99_us": P}, ...} (names as JSON keys: plain words).
  [[nodiscard]] std::string json() const {
    return "{" + each("\"%s\": {\"median_us\": %.3f, \"p99_us\": %.3f}", ", ") + "}";
  }

 private:
  static double us(int64_t ns) { return static_cast<double>(ns) / 1000.0; }
  /// Each stage as `format` (its name, median and p99 [us]) makes it, joined by `separator`.
  [[nodiscard]] std::string each(const char* format, const char* separator) const {
    std::string out;
    for (std::size_t i = 0; i < names_.size(); ++i) {
      auto v = rows_[i];
      std::sort(v.begin(), v.end());
      char buf[200];
      std::snprintf(buf, sizeof buf, format, names_[i].c_str(), us(percentile(v, 0.5)), us(percentile(v, 0.99)));
      out += (i ? separator : "") + std::string(buf);
    }
    return out;
  }
  std::vector<std::string> names_;
  std::vector<std::vector<int64_t>> rows_;
};

}  // namespace teleop::bench
