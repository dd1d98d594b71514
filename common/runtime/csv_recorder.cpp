#include "runtime/csv_recorder.hpp"

#include <pthread.h>
#include <sched.h>

#include <cinttypes>
#include <cstdio>
#include <stdexcept>

namespace teleop::runtime {

namespace {
constexpr std::size_t kPreallocatedChunks = 4;
}

CsvRecorder::CsvRecorder(const std::filesystem::path& file, std::vector<Column> columns, std::size_t rows_per_chunk,
                         Open open)
    : columns_(std::move(columns)), rows_per_chunk_(rows_per_chunk > 0 ? rows_per_chunk : 1) {
  std::string header;
  for (std::size_t i = 0; i < columns_.size(); ++i) header += (i ? "," : "") + columns_[i].name;
  bool keep = false;
  if (open == Open::append) {
    std::ifstream existing(file);
    std::string first;
    keep = existing && std::getline(existing, first) && first == header;
  }
  out_.open(file, keep ? std::ios::app : std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot open log file for writing: " + file.string());
  if (!keep) out_ << header << '\n';
  auto make_chunk = [this] {
    Chunk c;
    c.cells.resize(rows_per_chunk_ * columns_.size());
    c.present.resize(rows_per_chunk_ * columns_.size());
    return c;
  };
  current_ = make_chunk();
  for (std::size_t i = 0; i < kPreallocatedChunks; ++i) free_.push_back(make_chunk());
  // Room for every preallocated chunk in the hand-over queue: the loop's first hand-over must not
  // grow the vector (it did, once per log, on the tick that filled the first chunk).
  full_.reserve(kPreallocatedChunks + 1);
  writer_ = std::thread([this] { writer_main(); });
}

CsvRecorder::~CsvRecorder() { close(); }

std::size_t CsvRecorder::index(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i].name == name) return i;
  throw std::out_of_range("CsvRecorder: no column named '" + name + "'");
}

void CsvRecorder::begin_row() {
  row_base_ = current_.rows * columns_.size();
  cursor_ = 0;
  std::fill(current_.present.begin() + static_cast<std::ptrdiff_t>(row_base_),
            current_.present.begin() + static_cast<std::ptrdiff_t>(row_base_ + columns_.size()), 0);
}

void CsvRecorder::set(std::size_t column, double value) {
  current_.cells[row_base_ + column].real = value;
  current_.present[row_base_ + column] = 1;
}

void CsvRecorder::set_int(std::size_t column, int64_t value) {
  current_.cells[row_base_ + column].integer = value;
  current_.present[row_base_ + column] = 1;
}

void CsvRecorder::commit_row() {
  if (++current_.rows == rows_per_chunk_) hand_over_current();
}

void CsvRecorder::hand_over_current() {
  std::unique_lock lock(mutex_);
  full_.push_back(std::move(current_));
  if (!free_.empty()) {
    current_ = std::move(free_.back());
    free_.pop_back();
  } else {  // the writer fell behind: grow rather than drop rows
    current_ = Chunk{};
    current_.cells.resize(rows_per_chunk_ * columns_.size());
    current_.present.resize(rows_per_chunk_ * columns_.size());
  }
  current_.rows = 0;
  lock.unlock();
  cv_.notify_one();
}

void CsvRecorder::writer_main() {
  // Formatting a chunk takes milliseconds: never at the loop's (possibly real-time) priority, where
  // SCHED_FIFO would let it hold a core the loop needs.
  sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return closing_ || !full_.empty(); });
    while (!full_.empty()) {
      Chunk chunk = std::move(full_.front());
      full_.erase(full_.begin());
      lock.unlock();
      write_chunk(chunk);
      chunk.rows = 0;
      lock.lock();
      free_.push_back(std::move(chunk));
    }
    if (closing_) return;
  }
}

void CsvRecorder::write_chunk(const Chunk& chunk) {
  char buf[40];
  const std::size_t n = columns_.size();
  for (std::size_t r = 0; r < chunk.rows; ++r) {
    for (std::size_t c = 0; c < n; ++c) {
      if (c) out_.put(',');
      const std::size_t i = r * n + c;
      if (!chunk.present[i]) continue;
      int len = columns_[c].type == Type::integer ? std::snprintf(buf, sizeof buf, "%" PRId64, chunk.cells[i].integer)
                                                  : std::snprintf(buf, sizeof buf, "%.10g", chunk.cells[i].real);
      out_.write(buf, len);
    }
    out_.put('\n');
  }
}

void CsvRecorder::close() {
  {
    std::unique_lock lock(mutex_);
    if (closed_) return;
    closed_ = true;
    if (current_.rows > 0) full_.push_back(std::move(current_));
    closing_ = true;
  }
  cv_.notify_one();
  if (writer_.joinable()) writer_.join();
  out_.flush();
  out_.close();
}

std::vector<CsvRecorder::Column> recorder_columns(const std::vector<runfolder::Column>& columns) {
  std::vector<CsvRecorder::Column> out;
  out.reserve(columns.size());
  for (const auto& c : columns)
    out.push_back({c.name, c.type == runfolder::ColumnType::integer ? CsvRecorder::Type::integer : CsvRecorder::Type::real});
  return out;
}

}  // namespace teleop::runtime
