// A full disk is a failure, early and clearly (docs/summary.md#disk-space), over the real launcher and
// services:
//   - a run folder on a filesystem with less free space than the run's disk budget is refused before
//     anything starts (exit 2, the folder and both numbers named);
//   - a filesystem with room for the budget that fills up during the run: the first service whose CSV
//     cannot be written stops naming the file and the error, the launcher names the step and the service,
//     prints no "completed" and no summary path that does not exist, and exits 1;
//   - the budget is an upper bound of what a real (lockstep) run writes, file by file and on disk.
// The first two mount a tmpfs (root; CI runs as root) and unmount it in TearDown even on failure.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "config/scenario.hpp"
#include "process.hpp"
#include "runfolder/disk_budget.hpp"

namespace teleop::itest {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::vector<const config::ServiceConfig*> all_services(const config::Scenario& s) {
  std::vector<const config::ServiceConfig*> out;
  for (const auto& svc : s.services) out.push_back(&svc);
  return out;
}


/// The value of the launcher's "summary: ..." line, or "" if it printed none.
std::string summary_line(const std::string& output) {
  std::smatch m;
  return std::regex_search(output, m, std::regex("\nsummary: ([^\n]*)")) ? m[1].str() : std::string();
}

class DiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    // CI runs as root; elsewhere this test says why it cannot run rather than pass.
    ASSERT_EQ(geteuid(), 0) << "a small filesystem for the run folder needs root (mount -t tmpfs): run the "
                               "integration tests as root";
    dir_ = fresh_dir(std::string("disk-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    mnt_ = dir_ / "mnt";
    fs::create_directories(mnt_);
  }
  void TearDown() override {
    if (mounted_ && ::umount2(mnt_.c_str(), MNT_DETACH) != 0)
      ADD_FAILURE() << "umount " << mnt_ << ": " << std::strerror(errno);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  /// A tmpfs of `bytes` at mnt_.
  void mount_tmpfs(std::uint64_t bytes) {
    const std::string options = "size=" + std::to_string(bytes);
    ASSERT_EQ(::mount("tmpfs", mnt_.c_str(), "tmpfs", 0, options.c_str()), 0)
        << "mount -t tmpfs -o " << options << " " << mnt_ << ": " << std::strerror(errno);
    mounted_ = true;
  }

  fs::path dir_, mnt_;
  bool mounted_ = false;
};

TEST_F(DiskFull, ARunFolderTooSmallForTheRunIsRefusedBeforeAnythingStarts) {
  mount_tmpfs(600 * 1024);  // the finding: seed002_exp2's 10 s need about 13 MB
  const auto r = run_command(executable("teleop_launch") + " " + source_path("deploy/scenarios/seed002_exp2.yaml") +
                             " --no-progress --runs-root " + mnt_.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("teleop_launch: prepare: not enough disk space for the run folder " + mnt_.string() + "/"),
            std::string::npos)
      << r.output;
  const auto s = config::load_scenario(source_path("deploy/scenarios/seed002_exp2.yaml"));
  const auto budget = runfolder::estimate_run_bytes(s, all_services(s), true);
  EXPECT_NE(r.output.find("needs up to " + runfolder::format_bytes(budget.needed_bytes()) + " (" +
                          std::to_string(budget.needed_bytes()) + " bytes"),
            std::string::npos)
      << r.output;
  std::string error;
  const auto space = runfolder::free_space(mnt_, error);
  ASSERT_TRUE(space) << error;
  EXPECT_NE(r.output.find("the filesystem of " + mnt_.string() + " has " + runfolder::format_bytes(space->available_bytes) +
                          " (" + std::to_string(space->available_bytes) + " bytes) available"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("started "), std::string::npos) << "no service may start:\n" << r.output;
  EXPECT_EQ(r.output.find("status:"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_empty(mnt_)) << "not even the run folder is made";
}

TEST_F(DiskFull, AFilledDiskStopsTheFirstServiceThatCannotWriteAndFailsTheRun) {
  const auto scenario_file = seed_with_duration("seed002_exp2", dir_, 6.0);
  const auto s = config::load_scenario(scenario_file);
  const auto budget = runfolder::estimate_run_bytes(s, all_services(s), true);
  mount_tmpfs(budget.needed_bytes() + 1'000'000);  // the check passes
  Background launcher(executable("teleop_launch") + " " + scenario_file.string() +
                          " --no-progress --time realtime --runs-root " + mnt_.string(),
                      dir_ / "launcher.out");
  ASSERT_TRUE(launcher.wait_for("RUN_START", 30s)) << launcher.log();
  {  // Another writer takes what is left of the filesystem.
    std::ofstream filler(mnt_ / "filler", std::ios::binary);
    const std::vector<char> block(64 * 1024, 'x');
    while (filler.write(block.data(), static_cast<std::streamsize>(block.size())) && filler.flush()) {
    }
  }
  const auto code = launcher.wait_exit(60s);
  const auto out = launcher.log();
  ASSERT_TRUE(code) << out;
  EXPECT_EQ(*code, 1) << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("teleop_launch: supervise: service '([a-z_]+)' failed: exit code 1")))
      << "the launcher names the step and the service:\n" << out;
  const std::string service = m[1];
  ASSERT_TRUE(std::regex_search(out, m, std::regex("\nrun folder: ([^\n]*)"))) << out;
  const fs::path run_dir = m[1].str();
  EXPECT_NE(out.find("error: cannot write " + (run_dir / (service + ".csv")).string() + ": No space left on device"),
            std::string::npos)
      << "the service's log, shown by the launcher, names its CSV and the error:\n" << out;
  EXPECT_EQ(out.find("status: completed"), std::string::npos) << out;
  EXPECT_NE(out.find("status: failed: supervise: service '" + service + "'"), std::string::npos) << out;
  const auto summary = summary_line(out);
  ASSERT_FALSE(summary.empty()) << out;
  EXPECT_TRUE(summary == "not written" || fs::exists(summary)) << "summary: " << summary << "\n" << out;
}

TEST(DiskBudgetOfARealRun, TheEstimateBoundsEveryFileOfALockstepRunAndItsSpaceOnDisk) {
  const auto run = launch_seed("seed002_exp2");  // lockstep: 10 s of ticks, the seed's whole run
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  const auto s = config::load_scenario(source_path("deploy/scenarios/seed002_exp2.yaml"));
  const auto budget = runfolder::estimate_run_bytes(s, all_services(s), true);
  std::uint64_t files = 0, on_disk = 0, csv = 0;
  for (const auto& entry : fs::directory_iterator(run.dir)) {
    const auto name = entry.path().filename().string();
    const auto it = std::find_if(budget.files.begin(), budget.files.end(),
                                 [&](const runfolder::FileEstimate& f) { return f.file == name; });
    ASSERT_NE(it, budget.files.end()) << name << " has no budget entry";
    const auto bytes = fs::file_size(entry.path());
    EXPECT_LE(bytes, it->bytes) << name << " (" << it->how << ")";
    struct stat st {};
    ASSERT_EQ(::stat(entry.path().c_str(), &st), 0);
    files += bytes;
    on_disk += static_cast<std::uint64_t>(st.st_blocks) * 512;  // the logs' reservations included
    if (name.ends_with(".csv")) csv += bytes;
  }
  EXPECT_LE(files, budget.files_bytes());
  EXPECT_LE(on_disk, budget.needed_bytes());
  // A bound, not a guess far above it: the CSVs' bytes are within a factor 2 of it.
  EXPECT_GE(2 * csv, budget.bytes_of(".csv")) << csv << " bytes of CSV against an estimate of " << budget.bytes_of(".csv");
}

}  // namespace
}  // namespace teleop::itest
