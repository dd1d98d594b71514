#pragma once
/// A CSV file with a header row, loaded column-wise (the per-tick logs of every service).
///
/// Columns are looked up by header name, so services may add columns freely. Every cell is kept as
/// double and, for exact time stamps and sequence numbers, as int64.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace teleop::analysis {

/// A run folder or one of its files cannot be used. what() names the file.
class AnalysisError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Column-wise contents of one CSV file.
class CsvTable {
 public:
  /// Reads `path`. Throws AnalysisError ("<path>: ...") if it is missing, empty, has no header or
  /// its header is cut (no newline after it). Rows whose field count differs from the header's are
  /// skipped and counted in skipped_rows(); so is a last line without its newline (a service killed
  /// while writing it), whatever its field count, since its last cell may be cut short (see
  /// cut_last_line()).
  static CsvTable read(const std::filesystem::path& path);

  /// Builds a table from memory (tests). Every row must have header.size() cells.
  CsvTable(std::vector<std::string> header, const std::vector<std::vector<double>>& rows);

  const std::filesystem::path& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  std::size_t rows() const { return rows_; }
  std::size_t skipped_rows() const { return skipped_rows_; }
  /// Whether the file's last line had no newline, i.e. was cut while being written (skipped).
  bool cut_last_line() const { return cut_last_line_; }
  bool has(const std::string& name) const { return index_.count(name) != 0; }

  /// Column `name` as double (NaN where a cell was empty or not a number).
  /// Throws AnalysisError naming the file and the column if it does not exist.
  const std::vector<double>& col(const std::string& name) const;
  /// Column `name` as int64 (exact for time stamps in ns; 0 where a cell was not a number).
  const std::vector<std::int64_t>& col_i64(const std::string& name) const;

 private:
  CsvTable() = default;
  std::size_t column_index(const std::string& name) const;

  std::filesystem::path path_;
  std::vector<std::string> header_;
  std::unordered_map<std::string, std::size_t> index_;
  std::vector<std::vector<double>> d_;
  std::vector<std::vector<std::int64_t>> i_;
  std::size_t rows_ = 0;
  std::size_t skipped_rows_ = 0;
  bool cut_last_line_ = false;
};

}  // namespace teleop::analysis
