#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "runfolder/schema.hpp"

namespace teleop::runtime {

/// Records one CSV row per loop tick without blocking the loop on file I/O, so that a killed
/// service loses at most its last chunk of rows and never leaves a partial row.
///
/// The loop fills rows into a preallocated chunk; a full chunk is handed to a writer thread that
/// formats it into one buffer ending at a row boundary and writes it with write(2) (no stdio
/// buffer), then gives the chunk back empty to a free list. The loop takes the mutex once per
/// chunk (not per row) and never allocates after construction unless every chunk is in flight.
/// A chunk of rows_per_chunk_for_rate(rate) rows is 100 ms of a loop's rows (kMaxUnwrittenS): what
/// a SIGKILL can lose, plus the chunks the writer has not written yet (normally none).
/// Integer columns (time stamps, sequence numbers) are kept exactly; the rest are doubles.
class CsvRecorder {
 public:
  enum class Type { integer, real };
  struct Column {
    std::string name;
    Type type = Type::real;
  };

  /// Time span of rows the loop keeps before handing them to the writer [s].
  static constexpr double kMaxUnwrittenS = 0.1;
  /// Rows per chunk for a loop of `rate_hz` [Hz]: the rows of kMaxUnwrittenS, at least 1.
  static std::size_t rows_per_chunk_for_rate(double rate_hz);

  /// How an existing file is treated.
  enum class Open {
    truncate,  ///< start it anew with the header row
    append,    ///< keep its whole rows and add to them (a restarted service; a row cut by the kill of
               ///< the previous life is dropped); a missing file, or one with another header, starts anew
  };
  /// What the loop does when every preallocated chunk is in flight (the writer fell behind).
  enum class WhenBehind {
    grow,  ///< allocate another chunk: never blocks the loop (real time: a row is never dropped, and a
           ///< tick is never late for the disk; chunks_grown() counts it)
    wait,  ///< wait for the writer to free a chunk: the memory stays as preallocated (lockstep, where
           ///< the loop outruns the writer and waiting costs wall time only; waits_for_writer() counts it)
  };
  /// Creates `file` (truncated, or appended to with Open::append) and writes the header row. Throws
  /// std::runtime_error if it cannot. `rows_per_chunk`: rows handed to the writer at once
  /// (rows_per_chunk_for_rate() of the loop).
  CsvRecorder(const std::filesystem::path& file, std::vector<Column> columns, std::size_t rows_per_chunk = 100,
              Open open = Open::truncate, std::vector<int> writer_cpus = {}, WhenBehind when_behind = WhenBehind::grow);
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
  /// Ends the row; the row that fills a chunk hands the chunk to the writer.
  void commit_row();
  /// Writes every pending row and closes the file.
  void close();

  std::size_t column_count() const { return columns_.size(); }
  std::size_t rows_per_chunk() const { return rows_per_chunk_; }
  /// Index of a column by name; throws std::out_of_range naming it if absent.
  std::size_t index(const std::string& name) const;
  /// Rows the writer has passed to the kernel so far (whole rows; they survive a kill of the process).
  std::size_t rows_written() const { return rows_written_.load(std::memory_order_acquire); }
  /// True once a write failed (disk full, I/O error): no more rows reach the file. Cheap and
  /// allocation-free, so a tick can ask it (service_main.hpp's status_after_logging()).
  bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }
  /// "cannot write <file>: <errno text>" once failed(), else "".
  std::string failure() const { return failed() ? failure_ : std::string(); }
  /// Chunks allocated after construction because the writer fell behind (WhenBehind::grow).
  std::size_t chunks_grown() const { return chunks_grown_.load(std::memory_order_relaxed); }
  /// Hand-overs that waited for the writer to free a chunk (WhenBehind::wait).
  std::size_t waits_for_writer() const { return waits_for_writer_.load(std::memory_order_relaxed); }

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

  Chunk make_chunk() const;
  void hand_over_current();
  void writer_main();
  /// Formats `chunk` into text_ (whole rows) and writes it.
  void write_chunk(const Chunk& chunk);
  /// write(2) of all of text_; on failure cuts the file back to its last row boundary, records the
  /// failure (failed(), failure()) and stops writing; the loop is not blocked.
  void write_text();

  std::filesystem::path file_;
  std::vector<Column> columns_;
  std::size_t rows_per_chunk_;
  std::vector<int> writer_cpus_;  // the writer thread's CPUs; empty: the process's
  WhenBehind when_behind_;
  std::atomic<std::size_t> chunks_grown_{0};
  std::atomic<std::size_t> waits_for_writer_{0};
  int fd_ = -1;
  off_t file_size_ = 0;   // bytes written so far: always at a row boundary (writer thread only)
  bool write_failed_ = false;   // writer thread only; failed_ publishes it with failure_
  std::string failure_;         // written once by the writer before failed_ turns true
  std::atomic<bool> failed_{false};
  std::string text_;      // the writer's formatting buffer, reused
  Chunk current_;
  std::size_t row_base_ = 0;
  std::size_t cursor_ = 0;
  std::atomic<std::size_t> rows_written_{0};

  std::mutex mutex_;
  std::condition_variable cv_;
  std::condition_variable chunk_freed_;  // WhenBehind::wait: the loop waits on it for a free chunk
  std::vector<Chunk> full_;
  std::vector<Chunk> free_;
  bool closing_ = false;
  bool closed_ = false;
  std::thread writer_;
};

/// The recorder columns of run-folder schema columns (runfolder::columns()), same names and types.
std::vector<CsvRecorder::Column> recorder_columns(const std::vector<runfolder::Column>& columns);

}  // namespace teleop::runtime
