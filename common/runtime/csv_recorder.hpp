#pragma once
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "runfolder/schema.hpp"

namespace teleop::runtime {

/// Records one CSV row per loop tick without blocking the loop on file I/O.
///
/// The loop fills rows into a preallocated chunk; a full chunk is handed to a writer thread that
/// formats and writes it, and comes back empty to a free list. The loop takes the mutex once per
/// chunk (not per row) and never allocates after construction unless every chunk is in flight.
/// Integer columns (time stamps, sequence numbers) are kept exactly; the rest are doubles.
class CsvRecorder {
 public:
  enum class Type { integer, real };
  struct Column {
    std::string name;
    Type type = Type::real;
  };

  /// How an existing file is treated.
  enum class Open {
    truncate,  ///< start it anew with the header row
    append,    ///< keep its rows and add to them (a restarted service); a file that is missing, empty or
               ///< has another header is started anew
  };
  /// Opens `file` for writing and writes the header row (unless appending to a file that has it).
  /// Throws std::runtime_error if it cannot.
  CsvRecorder(const std::filesystem::path& file, std::vector<Column> columns, std::size_t rows_per_chunk = 1000,
              Open open = Open::truncate);
  ~CsvRecorder();
  CsvRecorder(const CsvRecorder&) = delete;
  CsvRecorder& operator=(const CsvRecorder&) = delete;

  /// Starts a row; then call set() for the columns (unset cells are written as empty) and commit().
  void begin_row();
  void set(std::size_t column, double value);
  void set_int(std::size_t column, int64_t value);
  /// Sets the column after the last one set by push()/push_int() (the first after begin_row()).
  void push(double value) { set(cursor_++, value); }
  void push_int(int64_t value) { set_int(cursor_++, value); }
  /// push() of each entry of an Eigen vector.
  template <class V>
  void push_all(const V& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) push(v(i));
  }
  void commit_row();
  /// Flushes every pending row and closes the file.
  void close();

  std::size_t column_count() const { return columns_.size(); }
  /// Index of a column by name; throws std::out_of_range naming it if absent.
  std::size_t index(const std::string& name) const;

 private:
  union Cell {
    double real;
    int64_t integer;
  };
  struct Chunk {
    std::vector<Cell> cells;
    std::vector<uint8_t> present;
    std::size_t rows = 0;
  };

  void hand_over_current();
  void writer_main();
  void write_chunk(const Chunk& chunk);

  std::vector<Column> columns_;
  std::size_t rows_per_chunk_;
  std::ofstream out_;
  Chunk current_;
  std::size_t row_base_ = 0;
  std::size_t cursor_ = 0;

  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Chunk> full_;
  std::vector<Chunk> free_;
  bool closing_ = false;
  bool closed_ = false;
  std::thread writer_;
};

/// The recorder columns of run-folder schema columns (runfolder::columns()), same names and types.
std::vector<CsvRecorder::Column> recorder_columns(const std::vector<runfolder::Column>& columns);

}  // namespace teleop::runtime
