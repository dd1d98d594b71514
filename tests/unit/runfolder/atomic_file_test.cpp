// Run-folder files are written whole or not at all (runfolder/atomic_file.hpp).
#include "runfolder/atomic_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

namespace teleop::runfolder {
namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("teleop-atomic-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, ReplacesTheFileWholeAndLeavesNoTemporary) {
  const auto dir = fresh("replace");
  const auto file = dir / "summary.json";
  std::ofstream(file) << "old";
  EXPECT_FALSE(write_file_atomically(file, "{\"new\": true}\n"));
  EXPECT_EQ(read(file), "{\"new\": true}\n");
  EXPECT_FALSE(fs::exists(dir / "summary.json.tmp"));
  fs::remove_all(dir);
}

TEST(AtomicFile, AFailureNamesTheFileAndKeepsTheOldOne) {
  const auto dir = fresh("fail");
  const auto file = dir / "loop.json";
  std::ofstream(file) << "old";
  fs::create_directory(dir / "loop.json.tmp");  // the temporary cannot be created: a folder is in the way
  const auto problem = write_file_atomically(file, "new");
  ASSERT_TRUE(problem);
  EXPECT_NE(problem->find("loop.json.tmp"), std::string::npos) << *problem;
  EXPECT_EQ(read(file), "old");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace teleop::runfolder
