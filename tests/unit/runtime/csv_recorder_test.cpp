// CsvRecorder: header and rows exactly as recorded, across many chunks (more than are preallocated),
// exact 64-bit integers, doubles that parse back, empty unset cells; and what a SIGKILL leaves: the
// rows handed to the writer, whole, and nothing of the chunk the loop was filling; a write that fails
// (a full disk) is reported with the file and the error and leaves only whole rows; no row is longer
// than the run folder's bound for its columns (runfolder::max_row_bytes, the disk budget's row size).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "runtime/csv_recorder.hpp"
#include "temp_dir.hpp"  // tests/unit/common

namespace teleop::runtime {
namespace {

using teleop::test::TempDir;
using Col = CsvRecorder::Column;
using T = CsvRecorder::Type;

std::vector<std::string> read_lines(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// Splits on ',' keeping empty fields ("a,,b," -> {"a", "", "b", ""}).
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',') out.emplace_back();
    else out.back() += c;
  }
  return out;
}

std::vector<Col> four_columns() { return {{"t_ns", T::integer}, {"seq", T::integer}, {"x", T::real}, {"y", T::real}}; }

/// Row `i` of four_columns(): a large time stamp, i, i / 8 and -1/3.
void record_row(CsvRecorder& rec, int i) {
  rec.begin_row();
  rec.push_int(1797206925630482585 + i);
  rec.push_int(i);
  rec.push(0.125 * i);
  rec.push(-1.0 / 3.0);
  rec.commit_row();
}

TEST(CsvRecorder, HeaderOnlyWhenNoRows) {
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  { CsvRecorder rec(file, four_columns()); }
  EXPECT_EQ(read_lines(file), (std::vector<std::string>{"t_ns,seq,x,y"}));
}

TEST(CsvRecorder, AppendKeepsTheWholeRowsOfTheFileAndDropsARowCutByAKill) {
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  auto write_rows = [&](int first, int count, CsvRecorder::Open open) {
    CsvRecorder rec(file, four_columns(), 100, open);
    for (int i = first; i < first + count; ++i) {
      rec.begin_row();
      rec.push_int(i);
      rec.push_int(i);
      rec.push(0.5);
      rec.push(1.5);
      rec.commit_row();
    }
  };
  write_rows(0, 3, CsvRecorder::Open::truncate);
  { std::ofstream(file, std::ios::app) << "3,3,0.2"; }  // the previous life was killed mid-row
  write_rows(10, 2, CsvRecorder::Open::append);     // the restarted service
  EXPECT_EQ(read_lines(file), (std::vector<std::string>{"t_ns,seq,x,y", "0,0,0.5,1.5", "1,1,0.5,1.5", "2,2,0.5,1.5",
                                                        "10,10,0.5,1.5", "11,11,0.5,1.5"}));
  // Another header (another service's columns) or truncate: started anew.
  { CsvRecorder rec(file, {{"t_ns", T::integer}}, 100, CsvRecorder::Open::append); }
  EXPECT_EQ(read_lines(file), (std::vector<std::string>{"t_ns"}));
  write_rows(5, 1, CsvRecorder::Open::truncate);
  EXPECT_EQ(read_lines(file), (std::vector<std::string>{"t_ns,seq,x,y", "5,5,0.5,1.5"}));
}

TEST(CsvRecorder, IntegersAreExact) {
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  const std::vector<int64_t> values = {1797206925630482585, std::numeric_limits<int64_t>::max(),
                                       std::numeric_limits<int64_t>::min(), -1, 0};
  {
    CsvRecorder rec(file, {{"t_ns", T::integer}});
    for (auto v : values) {
      rec.begin_row();
      rec.push_int(v);
      rec.commit_row();
    }
  }
  const auto lines = read_lines(file);
  ASSERT_EQ(lines.size(), values.size() + 1);
  EXPECT_EQ(lines[1], "1797206925630482585");
  EXPECT_EQ(lines[2], "9223372036854775807");
  EXPECT_EQ(lines[3], "-9223372036854775808");
  EXPECT_EQ(lines[4], "-1");
  EXPECT_EQ(lines[5], "0");
}

TEST(CsvRecorder, DoublesParseBack) {
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  const std::vector<double> values = {0.035, -1234.5678, 1e-12, M_PI, -0.0, 6.02214076e23, 1.0 / 3.0};
  {
    CsvRecorder rec(file, {{"v", T::real}});
    for (auto v : values) {
      rec.begin_row();
      rec.push(v);
      rec.commit_row();
    }
  }
  const auto lines = read_lines(file);
  ASSERT_EQ(lines.size(), values.size() + 1);
  EXPECT_EQ(lines[1], "0.035");
  EXPECT_EQ(std::stod(lines[1]), 0.035);  // short decimals come back exactly
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double back = std::stod(lines[i + 1]);
    EXPECT_NEAR(back, values[i], 1e-9 * std::abs(values[i])) << lines[i + 1];
  }
}

// The run folder's number format (runfolder::kRealDigits) is printf's "%.10g", and integers are
// "%" PRId64: the recorder's cells are exactly what snprintf writes, also at the extremes.
TEST(CsvRecorder, CellsAreTheTextPrintfWrites) {
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  const std::vector<double> reals = {0.1, -1.234567891e-308, 5e-324, 1e21, 123456789012.0, 1e-5, -0.0, 0.0001,
                                     std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::max(),
                                     std::numeric_limits<double>::quiet_NaN()};
  const std::vector<int64_t> ints = {0, -1, std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max()};
  {
    CsvRecorder rec(file, {{"v", T::real}, {"n", T::integer}});
    for (std::size_t i = 0; i < reals.size(); ++i) {
      rec.begin_row();
      rec.push(reals[i]);
      rec.push_int(ints[i % ints.size()]);
      rec.commit_row();
    }
  }
  const auto lines = read_lines(file);
  ASSERT_EQ(lines.size(), reals.size() + 1);
  for (std::size_t i = 0; i < reals.size(); ++i) {
    char expected[64];
    std::snprintf(expected, sizeof expected, "%.10g,%" PRId64, reals[i], ints[i % ints.size()]);
    EXPECT_EQ(lines[i + 1], expected);
  }
}

TEST(CsvRecorder, ManyRowsAcrossManyChunksInOrder) {
  // 16 rows per chunk, 1000 rows: 63 chunks, far more than the preallocated ones.
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  constexpr int kRows = 1000;
  const int64_t t0 = 1797206925630482585;
  {
    CsvRecorder rec(file, four_columns(), 16);
    for (int i = 0; i < kRows; ++i) {
      rec.begin_row();
      rec.push_int(t0 + i * 1'000'000);
      rec.push_int(i);
      rec.push(0.5 * i);
      rec.push(std::sin(0.01 * i));
      rec.commit_row();
    }
    rec.close();
  }
  const auto lines = read_lines(file);
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kRows) + 1);
  EXPECT_EQ(lines[0], "t_ns,seq,x,y");
  for (int i = 0; i < kRows; ++i) {
    const auto cells = split(lines[i + 1]);
    ASSERT_EQ(cells.size(), 4u) << lines[i + 1];
    EXPECT_EQ(std::stoll(cells[0]), t0 + i * 1'000'000) << "row " << i;
    EXPECT_EQ(cells[1], std::to_string(i));
    EXPECT_DOUBLE_EQ(std::stod(cells[2]), 0.5 * i);
    EXPECT_NEAR(std::stod(cells[3]), std::sin(0.01 * i), 1e-9);
  }
}

TEST(CsvRecorder, ALoopThatOutrunsTheWriterWaitsForItsChunksInsteadOfGrowingWhenAskedTo) {
  // One row per chunk and 5000 rows as fast as the loop can: the writer (a write(2) per row) falls
  // behind the 4 preallocated chunks. WhenBehind::wait (lockstep) keeps the memory as made and
  // every row in order; WhenBehind::grow never waits.
  TempDir dir;
  constexpr int kRows = 5000;
  for (auto mode : {CsvRecorder::WhenBehind::wait, CsvRecorder::WhenBehind::grow}) {
    const auto file = dir.path() / (mode == CsvRecorder::WhenBehind::wait ? "wait.csv" : "grow.csv");
    CsvRecorder rec(file, four_columns(), 1, CsvRecorder::Open::truncate, {}, mode);
    for (int i = 0; i < kRows; ++i) record_row(rec, i);
    rec.close();
    if (mode == CsvRecorder::WhenBehind::wait) EXPECT_EQ(rec.chunks_grown(), 0u);
    else EXPECT_EQ(rec.waits_for_writer(), 0u);
    const auto lines = read_lines(file);
    ASSERT_EQ(lines.size(), static_cast<std::size_t>(kRows) + 1) << file;
    for (int i = 0; i < kRows; ++i) ASSERT_EQ(split(lines[i + 1])[1], std::to_string(i)) << file << " row " << i;
    std::cout << "[ csv ] " << file.filename().string() << ": " << rec.chunks_grown() << " chunks grown, "
              << rec.waits_for_writer() << " waits for the writer\n";
  }
}

TEST(CsvRecorder, UnsetCellsAreEmptyAlsoInReusedChunks) {
  // Chunks of 2 rows: after 20 full rows the chunks come back from the writer with old contents.
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  {
    CsvRecorder rec(file, four_columns(), 2);
    for (int i = 0; i < 20; ++i) {
      rec.begin_row();
      rec.push_int(i);
      rec.push_int(i);
      rec.push(1.5);
      rec.push(2.5);
      rec.commit_row();
    }
    for (int i = 0; i < 6; ++i) {
      rec.begin_row();
      rec.set_int(0, 100 + i);
      rec.set(2, 0.25);
      rec.commit_row();
    }
    rec.begin_row();  // nothing set at all
    rec.commit_row();
  }
  const auto lines = read_lines(file);
  ASSERT_EQ(lines.size(), 1u + 20 + 6 + 1);
  EXPECT_EQ(lines[1], "0,0,1.5,2.5");
  for (int i = 0; i < 6; ++i) EXPECT_EQ(lines[21 + i], std::to_string(100 + i) + ",,0.25,");
  EXPECT_EQ(lines[27], ",,,");
}

TEST(CsvRecorder, SetByIndexAndPushAll) {
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  {
    CsvRecorder rec(file, {{"t_ns", T::integer}, {"q0", T::real}, {"q1", T::real}, {"q2", T::real}});
    EXPECT_EQ(rec.column_count(), 4u);
    EXPECT_EQ(rec.index("q1"), 2u);
    EXPECT_THROW(rec.index("q3"), std::out_of_range);
    rec.begin_row();
    rec.push_int(7);
    Eigen::Vector3d v(0.125, -2.0, 3.0);
    rec.push_all(v);
    rec.commit_row();
    rec.begin_row();
    rec.set(rec.index("q2"), 9.0);  // out of order, by name
    rec.set_int(0, 8);
    rec.commit_row();
  }
  EXPECT_EQ(read_lines(file), (std::vector<std::string>{"t_ns,q0,q1,q2", "7,0.125,-2,3", "8,,,9"}));
}

TEST(CsvRecorder, CloseIsIdempotentAndFlushes) {
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  CsvRecorder rec(file, {{"a", T::integer}}, 1000);
  rec.begin_row();
  rec.push_int(42);
  rec.commit_row();
  rec.close();  // partial chunk written here, not only in the destructor
  EXPECT_EQ(read_lines(file), (std::vector<std::string>{"a", "42"}));
  rec.close();
  EXPECT_EQ(read_lines(file), (std::vector<std::string>{"a", "42"}));
}

TEST(CsvRecorder, ChunksHoldAHundredMillisecondsOfTheLoopsRows) {
  EXPECT_EQ(CsvRecorder::rows_per_chunk_for_rate(1000.0), 100u);
  EXPECT_EQ(CsvRecorder::rows_per_chunk_for_rate(20000.0), 2000u);
  EXPECT_EQ(CsvRecorder::rows_per_chunk_for_rate(250.0), 25u);
  EXPECT_EQ(CsvRecorder::rows_per_chunk_for_rate(15.0), 1u);  // 1.5 rows: every row at once
  EXPECT_EQ(CsvRecorder::rows_per_chunk_for_rate(1.0), 1u);
  EXPECT_EQ(CsvRecorder::rows_per_chunk_for_rate(0.0), 1u);
}

/// In a forked child: a recorder of 10-row chunks commits `handed` rows (whole chunks), waits until
/// the writer has written them, commits `pending` more (not handed over), tells the parent through
/// `ready` and sleeps until killed.
/// Any failure ends the child with a non-zero exit (never back into the test runner).
[[noreturn]] void record_then_wait_for_kill(const std::filesystem::path& file, int handed, int pending, int ready) try {
  CsvRecorder rec(file, four_columns(), 10);
  auto row = [&](int i) { record_row(rec, i); };
  int i = 0;
  for (; i < handed; ++i) row(i);
  for (int ms = 0; rec.rows_written() < static_cast<std::size_t>(handed); ++ms) {
    if (ms > 10000) ::_exit(2);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (; i < handed + pending; ++i) row(i);
  const char c = 'k';
  (void)!::write(ready, &c, 1);
  for (;;) ::pause();
} catch (...) {
  ::_exit(1);
}

TEST(CsvRecorder, SigkillLeavesEveryHandedOverRowWholeAndNoPartialRow) {
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(fds[0]);
    record_then_wait_for_kill(file, 30, 7, fds[1]);
  }
  ::close(fds[1]);
  char c = 0;
  ASSERT_EQ(::read(fds[0], &c, 1), 1) << "the child died before it was ready";
  ::close(fds[0]);
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "the file ends inside a row";
  const auto lines = read_lines(file);
  // The three chunks handed over, not the 7 rows of the chunk being filled.
  ASSERT_EQ(lines.size(), 1u + 30) << text;
  EXPECT_EQ(lines[0], "t_ns,seq,x,y");
  for (int i = 0; i < 30; ++i) {
    const auto cells = split(lines[i + 1]);
    ASSERT_EQ(cells.size(), 4u) << lines[i + 1];
    EXPECT_EQ(std::stoll(cells[0]), 1797206925630482585 + i);
    EXPECT_EQ(cells[1], std::to_string(i));
    EXPECT_DOUBLE_EQ(std::stod(cells[2]), 0.125 * i);
    EXPECT_EQ(cells[3], "-0.3333333333");
  }
}

TEST(CsvRecorder, RowsWrittenCountsWholeChunksAndClose) {
  TempDir dir;
  CsvRecorder rec(dir.path() / "log.csv", {{"a", T::integer}}, 4);
  for (int i = 0; i < 9; ++i) {
    rec.begin_row();
    rec.push_int(i);
    rec.commit_row();
  }
  for (int k = 0; k < 5000 && rec.rows_written() < 8; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(rec.rows_written(), 8u);  // two chunks of 4; the ninth row waits for its chunk
  rec.close();
  EXPECT_EQ(rec.rows_written(), 9u);
  EXPECT_EQ(read_lines(dir.path() / "log.csv").size(), 10u);
}

TEST(CsvRecorder, UnwritableFileThrows) {
  TempDir dir;
  EXPECT_THROW(CsvRecorder(dir.path() / "no_such_folder" / "log.csv", four_columns()), std::runtime_error);
}

TEST(CsvRecorder, AHeaderThatCannotBeWrittenThrowsNamingTheFileAndTheError) {
  try {
    CsvRecorder rec("/dev/full", four_columns());  // every write: ENOSPC
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write /dev/full: No space left on device"), std::string::npos) << e.what();
  }
}

/// This process may write no regular file past `bytes` while it lives (writes then fail with EFBIG
/// instead of raising SIGXFSZ): a full disk without root.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &old_);
    old_handler_ = ::signal(SIGXFSZ, SIG_IGN);
    rlimit lim = old_;
    lim.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &lim);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    ::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  sighandler_t old_handler_ = SIG_DFL;
};

TEST(CsvRecorder, AFailedWriteIsReportedWithTheFileAndTheErrorAndLeavesOnlyWholeRows) {
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  std::size_t committed = 0;
  std::string failure;
  {
    const FileSizeLimit limit(1000);  // the header and some rows fit, then a write fails midway
    CsvRecorder rec(file, four_columns(), 8);
    EXPECT_FALSE(rec.failed());
    EXPECT_EQ(rec.failure(), "");
    for (int k = 0; k < 20000 && !rec.failed(); ++k) {
      record_row(rec, k);
      ++committed;
      if (committed % 8 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    ASSERT_TRUE(rec.failed()) << "no write failed within " << committed << " rows";
    failure = rec.failure();
    rec.close();
    EXPECT_LT(rec.rows_written(), committed);
  }
  EXPECT_EQ(failure, "cannot write " + file.string() + ": File too large");
  // Cut back to the last whole row: every line parses, none is partial.
  const auto lines = read_lines(file);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_LE(std::filesystem::file_size(file), 1000u);
  EXPECT_EQ(lines.front(), "t_ns,seq,x,y");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto cells = split(lines[i]);
    ASSERT_EQ(cells.size(), 4u) << lines[i];
    EXPECT_EQ(std::stoll(cells[1]), static_cast<long long>(i - 1));
    EXPECT_EQ(cells[3], "-0.3333333333");
  }
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.back(), '\n');
}

TEST(CsvRecorder, NoRowIsLongerThanTheRunFoldersBoundForItsColumns) {
  TempDir dir;
  const auto file = dir.path() / "log.csv";
  const std::vector<runfolder::Column> schema = {
      {"i", runfolder::ColumnType::integer}, {"r", runfolder::ColumnType::real}, {"s", runfolder::ColumnType::real}};
  const auto bound = runfolder::max_row_bytes(schema);
  const double reals[] = {-1.2345678912345e-308, -std::numeric_limits<double>::max(), -4.9e-324,
                          -0.000123456789123, -std::numeric_limits<double>::quiet_NaN(),
                          -std::numeric_limits<double>::infinity(), -123456789.123456789};
  {
    CsvRecorder rec(file, recorder_columns(schema), 4);
    for (const double r : reals) {
      rec.begin_row();
      rec.push_int(std::numeric_limits<int64_t>::min());
      rec.push(r);
      rec.push(r);
      rec.commit_row();
    }
  }
  const auto lines = read_lines(file);
  ASSERT_EQ(lines.size(), 1 + std::size(reals));
  std::size_t longest = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) longest = std::max(longest, lines[i].size() + 1);  // + newline
  EXPECT_LE(longest, bound);
  EXPECT_EQ(longest, bound) << "the bound is the longest cell of each type: it is reached";
  EXPECT_EQ(lines[0].size() + 1, runfolder::header_bytes(schema));
}

}  // namespace
}  // namespace teleop::runtime
