// The run's disk budget (runfolder/disk_budget.hpp): each CSV is bounded by its service's columns
// (service_columns.hpp) at the recorder's longest cells, one row per tick; the committed fixture run
// folders (real runs, rows trimmed) stay within it file by file and row by row; the space check names
// the folder and both numbers. tests/integration/disk_full_test.cpp checks a whole real run's bytes.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "config/scenario.hpp"
#include "runfolder/disk_budget.hpp"
#include "runfolder/service_columns.hpp"
#include "temp_dir.hpp"  // tests/unit/common

namespace teleop::runfolder {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = teleop::test_paths::source_dir();

std::vector<const config::ServiceConfig*> all_services(const config::Scenario& s) {
  std::vector<const config::ServiceConfig*> out;
  for (const auto& svc : s.services) out.push_back(&svc);
  return out;
}

const FileEstimate& entry(const DiskBudget& b, const std::string& file) {
  const auto it = std::find_if(b.files.begin(), b.files.end(), [&](const FileEstimate& f) { return f.file == file; });
  if (it == b.files.end()) throw std::out_of_range("no budget entry for " + file);
  return *it;
}

TEST(DiskBudget, EachCsvIsItsHeaderPlusOneRowPerTickAtTheLongestCells) {
  const auto s = config::load_scenario(kSource / "deploy/scenarios/seed002_exp2.yaml");
  const auto b = estimate_run_bytes(s, all_services(s), true);
  EXPECT_EQ(max_rows(1000.0, 10.0), 10002u);  // ticks 0..10000, one more for rounding
  for (const auto& svc : s.services) {
    const auto cols = service_columns(s, svc);
    const auto& csv = entry(b, svc.name + ".csv");
    EXPECT_EQ(csv.bytes, header_bytes(cols) + max_rows(svc.rate_hz, s.duration_s) * max_row_bytes(cols)) << svc.name;
    EXPECT_EQ(entry(b, svc.name + ".log").bytes, kLogAllowanceBytes);
    EXPECT_EQ(entry(b, svc.name + ".loop.json").bytes, kLoopJsonAllowanceBytes);
  }
  EXPECT_EQ(entry(b, "scenario.yaml").bytes, fs::file_size(s.file));
  EXPECT_EQ(entry(b, "summary.json").bytes, kSummaryBaseBytes + kSummaryPerServiceBytes * s.services.size());
  EXPECT_EQ(entry(b, "run.json").bytes, kRunJsonAllowanceBytes);
  EXPECT_EQ(b.bytes_of(".csv") + 3 * (kLogAllowanceBytes + kLoopJsonAllowanceBytes) + fs::file_size(s.file) +
                entry(b, "summary.json").bytes + kRunJsonAllowanceBytes,
            b.files_bytes());
  EXPECT_EQ(std::count_if(b.files.begin(), b.files.end(), [](const auto& f) { return f.file == "traffic.mcap"; }), 0)
      << "no recording without record: true";
  EXPECT_GE(b.margin_bytes, kMarginBytes);
  EXPECT_EQ(b.needed_bytes(), b.files_bytes() + b.margin_bytes);
  // A host agent's folder: only its services' files.
  const auto agent = estimate_run_bytes(s, {&s.service("plant")}, false);
  EXPECT_EQ(agent.files.size(), 3u);
  EXPECT_THROW(entry(agent, "summary.json"), std::out_of_range);
}

TEST(DiskBudget, ColumnsFollowTheServicesLayoutJointsLawAndLinks) {
  const auto s = config::load_scenario(kSource / "deploy/scenarios/seed002_exp4.yaml");
  for (const auto& svc : s.services) {
    const auto cols = service_columns(s, svc);
    ASSERT_GE(cols.size(), 2u);
    EXPECT_EQ(cols[0].name, "t_ns");
    if (svc.kind() == config::ServiceKind::delay_estimator) {
      EXPECT_EQ(cols.size(), 2 + 7 * svc.delay_estimator().links.size()) << svc.name;
    }
    if (svc.kind() == config::ServiceKind::plant) {  // t_ns, tick, 5 command, 3 x 3 joint, 6 tip, 1 singularity
      EXPECT_EQ(cols.size(), 2u + 5 + 9 + 6 + 1) << svc.name;
    }
  }
  const auto integral = config::load_scenario(kSource / "deploy/scenarios/seed000_exp1.yaml");
  for (const auto& svc : integral.services) {
    if (svc.kind() == config::ServiceKind::controller) {
      EXPECT_EQ(service_columns(integral, svc).back().name, "xi2") << "the law's integrator columns come last";
    }
  }
}

TEST(DiskBudget, TheFixtureRunFoldersStayWithinTheirBudgetFileByFileAndRowByRow) {
  int checked = 0;
  for (const auto& dir : fs::directory_iterator(kSource / "tests/fixtures/run_folders")) {
    const std::string run = dir.path().filename().string();
    const auto s = config::load_scenario(kSource / "deploy/scenarios" / (run.substr(0, run.find('-')) + ".yaml"));
    const auto b = estimate_run_bytes(s, all_services(s), true);
    std::set<std::string> budgeted;
    for (const auto& f : b.files) budgeted.insert(f.file);
    for (const auto& file : fs::directory_iterator(dir.path())) {
      const std::string name = file.path().filename().string();
      ASSERT_TRUE(budgeted.count(name)) << run << ": " << name << " has no budget entry";
      EXPECT_LE(fs::file_size(file.path()), entry(b, name).bytes) << run << "/" << name;
    }
    for (const auto& svc : s.services) {
      const auto cols = service_columns(s, svc);
      std::ifstream csv(dir.path() / (svc.name + ".csv"));
      std::string line;
      ASSERT_TRUE(std::getline(csv, line)) << run << "/" << svc.name;
      EXPECT_EQ(line.size() + 1, header_bytes(cols));
      std::size_t rows = 0;
      for (; std::getline(csv, line); ++rows) ASSERT_LE(line.size() + 1, max_row_bytes(cols)) << svc.name << ": " << line;
      EXPECT_GT(rows, 0u);
      ++checked;
    }
  }
  EXPECT_GE(checked, 6);
}

TEST(DiskBudget, TheSpaceCheckNamesTheFolderAndBothNumbers) {
  test::TempDir tmp;
  const auto dir = tmp.path() / "runs" / "not-made-yet";  // checked on its nearest existing parent
  DiskBudget small{{{"a.csv", 1000, ""}}, 0};
  EXPECT_EQ(check_disk_space(small, dir), std::nullopt);
  std::string error;
  const auto space = free_space(dir, error);
  ASSERT_TRUE(space) << error;
  EXPECT_EQ(space->checked, tmp.path());
  DiskBudget huge{{{"a.csv", space->available_bytes + 1'000'000'000'000ull, ""}}, 5};
  const auto problem = check_disk_space(huge, dir);
  ASSERT_TRUE(problem);
  EXPECT_NE(problem->find("run folder " + dir.string()), std::string::npos) << *problem;
  EXPECT_NE(problem->find(std::to_string(huge.needed_bytes()) + " bytes"), std::string::npos) << *problem;
  EXPECT_NE(problem->find("has " + format_bytes(space->available_bytes)), std::string::npos) << *problem;
  EXPECT_FALSE(fs::exists(dir)) << "checking makes no folder";
  EXPECT_EQ(format_bytes(600 * 1024), "614.4 kB");
  EXPECT_EQ(format_bytes(12'345'678), "12.3 MB");
}

}  // namespace
}  // namespace teleop::runfolder
