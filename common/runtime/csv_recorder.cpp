#include "runtime/csv_recorder.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <stdexcept>

namespace teleop::runtime {

namespace {
/// Chunks made at construction: 0.4 s of rows at 100 ms a chunk before the loop would allocate (the
/// writer hands a chunk back within milliseconds; a disk that stalls longer makes a real-time loop
/// grow one, counted in loop.json csv_chunks_grown, and a lockstep one wait). A seed002 service's
/// 16 chunks of 1.6 s were 330-400 KiB of its ~15 MiB resident.
constexpr std::size_t kPreallocatedChunks = 4;
/// Characters of one formatted cell at most (the run folder's number format) plus its comma.
constexpr std::size_t kMaxCellChars =
    std::max(runfolder::max_cell_chars(runfolder::ColumnType::integer), runfolder::max_cell_chars(runfolder::ColumnType::real)) + 1;
}  // namespace

std::size_t CsvRecorder::rows_per_chunk_for_rate(double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) return 1;
  const double rows = std::floor(rate_hz * kMaxUnwrittenS + 1e-9);
  return rows < 1 ? 1 : static_cast<std::size_t>(rows);
}

namespace {
/// Bytes of `file` up to and including its last newline if its first line is `header`: where a
/// restarted service appends (a row its killed predecessor left cut is dropped). Nothing otherwise.
std::optional<off_t> whole_rows_end(const std::filesystem::path& file, const std::string& header) {
  std::ifstream in(file, std::ios::binary);
  std::string first;
  if (!in || !std::getline(in, first) || first != header) return std::nullopt;
  in.clear();
  in.seekg(0, std::ios::end);
  off_t end = static_cast<off_t>(in.tellg());
  char c = 0;
  while (end > 0) {
    in.seekg(end - 1);
    in.get(c);
    if (c == '\n') break;
    --end;
  }
  return end;
}
}  // namespace

CsvRecorder::CsvRecorder(const std::filesystem::path& file, std::vector<Column> columns, std::size_t rows_per_chunk,
                         Open open, std::vector<int> writer_cpus, WhenBehind when_behind)
    : file_(file),
      columns_(std::move(columns)),
      rows_per_chunk_(rows_per_chunk > 0 ? rows_per_chunk : 1),
      writer_cpus_(std::move(writer_cpus)),
      when_behind_(when_behind) {
  std::string header;
  for (std::size_t i = 0; i < columns_.size(); ++i) (header += (i ? "," : "")) += columns_[i].name;
  const auto keep = open == Open::append ? whole_rows_end(file, header) : std::nullopt;
  fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | (keep ? 0 : O_TRUNC) | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error("cannot open log file for writing: " + file.string() + ": " + std::strerror(errno));
  text_.reserve(rows_per_chunk_ * (columns_.size() * kMaxCellChars + 1));
  if (keep) {
    if (::ftruncate(fd_, *keep) != 0 || ::lseek(fd_, *keep, SEEK_SET) != *keep) {
      ::close(fd_);
      throw std::runtime_error("cannot append to log file " + file.string() + ": " + std::strerror(errno));
    }
    file_size_ = *keep;
  } else {
    text_.assign(header);  // keeps the capacity reserved above
    text_ += '\n';
  }
  write_text();
  if (write_failed_) {
    ::close(fd_);
    throw std::runtime_error("cannot write the header of log file: " + failure_);
  }
  current_ = make_chunk();
  for (std::size_t i = 0; i < kPreallocatedChunks; ++i) free_.push_back(make_chunk());
  // Room for every chunk in the hand-over queue: a hand-over must not grow the vector.
  full_.reserve(kPreallocatedChunks + 1);
  writer_ = std::thread([this] { writer_main(); });
}

CsvRecorder::~CsvRecorder() { close(); }

CsvRecorder::Chunk CsvRecorder::make_chunk() const {
  Chunk c;
  c.cells.resize(rows_per_chunk_ * columns_.size());
  c.present.resize(rows_per_chunk_ * columns_.size());
  return c;
}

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
  if (free_.empty() && when_behind_ == WhenBehind::wait) {
    waits_for_writer_.fetch_add(1, std::memory_order_relaxed);
    cv_.notify_one();
    chunk_freed_.wait(lock, [this] { return !free_.empty(); });
  }
  if (!free_.empty()) {
    current_ = std::move(free_.back());
    free_.pop_back();
  } else {  // the writer fell behind: grow rather than drop rows
    chunks_grown_.fetch_add(1, std::memory_order_relaxed);
    current_ = make_chunk();
  }
  current_.rows = 0;
  lock.unlock();
  cv_.notify_one();
}

void CsvRecorder::writer_main() {
  // Formatting a chunk takes time: never at the loop's (possibly real-time) priority, where
  // SCHED_FIFO would let it hold a core the loop needs.
  sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  if (!writer_cpus_.empty()) {  // e.g. away from the CPU the loop is pinned to (cpu_affinity)
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int cpu : writer_cpus_) CPU_SET(cpu, &set);
    pthread_setaffinity_np(pthread_self(), sizeof(set), &set);  // best effort: the service checked the CPUs exist
  }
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
      chunk_freed_.notify_one();
    }
    if (closing_) return;
  }
}

void CsvRecorder::write_chunk(const Chunk& chunk) {
  // std::to_chars writes what snprintf's "%" PRId64 and "%.10g" write, about three times faster: a
  // writer that falls behind under load makes the loop grow chunks (resident memory, page faults).
  char buf[kMaxCellChars];
  const std::size_t n = columns_.size();
  text_.clear();
  for (std::size_t r = 0; r < chunk.rows; ++r) {
    for (std::size_t c = 0; c < n; ++c) {
      if (c) text_ += ',';
      const std::size_t i = r * n + c;
      if (!chunk.present[i]) continue;
      const std::to_chars_result out =
          columns_[c].type == Type::integer
              ? std::to_chars(buf, buf + sizeof buf, chunk.cells[i].integer)
              : std::to_chars(buf, buf + sizeof buf, chunk.cells[i].real, std::chars_format::general, runfolder::kRealDigits);
      text_.append(buf, out.ptr);
    }
    text_ += '\n';
  }
  write_text();
  if (!write_failed_) rows_written_.fetch_add(chunk.rows, std::memory_order_release);
}

void CsvRecorder::write_text() {
  if (write_failed_ || text_.empty()) return;
  std::size_t done = 0;
  while (done < text_.size()) {
    const ssize_t w = ::write(fd_, text_.data() + done, text_.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = w < 0 ? errno : ENOSPC;
      // Back to the last row boundary, so that the file never ends in a partial row.
      if (::ftruncate(fd_, file_size_) == 0) ::lseek(fd_, file_size_, SEEK_SET);
      failure_ = "cannot write " + file_.string() + ": " + std::strerror(err);
      write_failed_ = true;
      failed_.store(true, std::memory_order_release);
      return;
    }
    done += static_cast<std::size_t>(w);
  }
  file_size_ += static_cast<off_t>(done);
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
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::vector<CsvRecorder::Column> recorder_columns(const std::vector<runfolder::Column>& columns) {
  std::vector<CsvRecorder::Column> out;
  out.reserve(columns.size());
  for (const auto& c : columns)
    out.push_back({c.name, c.type == runfolder::ColumnType::integer ? CsvRecorder::Type::integer : CsvRecorder::Type::real});
  return out;
}

}  // namespace teleop::runtime
