#pragma once
/// Shared by the task- and joint-space CSV references: reading a reference CSV and sampling it.
#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace teleop::control::detail {

/// The data rows of a reference CSV file.
struct ReferenceRows {
  std::vector<double> t_s;                  ///< strictly increasing [s]
  std::vector<std::vector<double>> values;  ///< per row, the cells after t_s
  std::vector<int> line;                    ///< per row, its line number in the file (the header is line 1)
};

/// Reads a CSV file of a header row, then rows of exactly columns.size() finite numbers whose first
/// cell (t_s) strictly increases; blank lines are skipped (and counted in the line numbers).
/// @param columns         the column names, e.g. {"t_s", "x", "y", "z"}; named in the errors
/// @param require_header  the first row must be exactly `columns` (cells compared without
///                        surrounding blanks); otherwise it is skipped whatever it holds
/// Throws std::runtime_error "<file>[:<line>]: <problem>".
ReferenceRows read_reference_csv(const std::filesystem::path& file, const std::vector<std::string>& columns,
                                 bool require_header);

/// Linear interpolation of the breakpoints (t[k], p[k]) at t_s (t strictly increasing, not empty):
/// `velocity` is the slope of the segment t_s lies in, [t[k], t[k+1]); before the first and from the
/// last breakpoint on, p is held with zero velocity. V: an Eigen vector type. Does not allocate.
template <class V>
void sample_linear(const std::vector<double>& t, const std::vector<V>& p, double t_s, V& position, V& velocity) {
  if (t_s <= t.front() || t_s >= t.back()) {
    position = t_s <= t.front() ? p.front() : p.back();
    velocity.setZero(position.size());
    return;
  }
  const auto hi = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t_s) - t.begin());
  const std::size_t lo = hi - 1;
  const double span = t[hi] - t[lo];
  const double a = (t_s - t[lo]) / span;
  position = (1 - a) * p[lo] + a * p[hi];
  velocity = (p[hi] - p[lo]) / span;
}

}  // namespace teleop::control::detail
