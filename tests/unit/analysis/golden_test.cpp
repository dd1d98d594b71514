// summary.json and the printed summary of the committed fixture run folders against golden files
// (tests/fixtures/analysis_golden/): the analysis gives the same keys, values and text as the code
// that wrote the golden files. TELEOP_UPDATE_GOLDEN=1 rewrites them (only for a deliberate change).
#include "test_paths.hpp"
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analysis/run_analysis.hpp"
#include "config/scenario.hpp"

namespace fs = std::filesystem;
using namespace teleop;

namespace {

const fs::path kFixtures = teleop::test_paths::source_dir() / "tests/fixtures/run_folders";
const fs::path kGolden = teleop::test_paths::source_dir() / "tests/fixtures/analysis_golden";

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json read_json(const fs::path& path) { return nlohmann::json::parse(read_text(path)); }

void write_json(const fs::path& path, const nlohmann::json& j) { std::ofstream(path) << j.dump(2) << "\n"; }

/// `text` with every occurrence of `from` replaced by `to` (the run folder's temporary path).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

/// What a run folder can go through besides a clean run: a lost loop.json, a cut last line, rejected
/// samples and a foreign writer on the plant's command link, a host that made a real-time loop skip
/// deadlines. Each branch of the figures and of the printout that the committed folders do not reach.
void damage(const fs::path& dir) {
  fs::remove(dir / "station.loop.json");
  {
    std::string csv = read_text(dir / "controller.csv");
    std::ofstream(dir / "controller.csv", std::ios::binary) << csv.substr(0, csv.size() - 7);
  }
  nlohmann::json plant = read_json(dir / "plant.loop.json");
  const std::string topic = plant["rejected"].begin().key();
  plant["rejected"][topic] = 3;
  plant["rejected_by_reason"][topic] = {{"non_finite", 1}, {"too_old", 2}, {"wrong_robot", 0}};
  plant["links"][topic]["foreign"] = 2;
  plant["links"][topic]["sequence_regressions"] = 1;
  plant["links"][topic]["foreign_writers"] = {
      {{"host", "intruder"}, {"process", "teleop_controller"}, {"pid", 4242}, {"reason", "another run"}, {"samples", 2}}};
  plant["time_mode"] = "realtime";
  plant["skipped_deadlines"] = 500;
  plant["wake_latency_p99_us"] = 250.0;
  write_json(dir / "plant.loop.json", plant);
}

/// A plant that died at a third of the run: its log ends early, so the figures over it are refused.
void cut_plant(const fs::path& dir) {
  std::istringstream in(read_text(dir / "plant.csv"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::ofstream out(dir / "plant.csv", std::ios::binary);
  for (std::size_t i = 0; i < 1 + (lines.size() - 1) / 3; ++i) out << lines[i] << "\n";
}

struct Variant {
  const char* name;
  std::function<void(const fs::path&)> apply;
};
const Variant kVariants[] = {{"as_committed", [](const fs::path&) {}}, {"damaged", damage}, {"cut", cut_plant}};

class GoldenSummary : public ::testing::Test {
 protected:
  void SetUp() override {
    tmp_ = fs::temp_directory_path() / ("teleop_golden_" + std::to_string(::getpid()));
    fs::remove_all(tmp_);
  }
  void TearDown() override { fs::remove_all(tmp_); }
  fs::path tmp_;
};

TEST_F(GoldenSummary, FixtureRunFoldersGiveTheGoldenSummaryAndPrintout) {
  const bool update = std::getenv("TELEOP_UPDATE_GOLDEN") != nullptr;
  int compared = 0;
  for (const auto& entry : fs::directory_iterator(kFixtures)) {
    for (const Variant& v : kVariants) {
      const std::string label = entry.path().filename().string() + "." + v.name;
      SCOPED_TRACE(label);
      const fs::path dir = tmp_ / label;
      fs::create_directories(dir);
      fs::copy(entry.path(), dir, fs::copy_options::recursive);
      v.apply(dir);
      const auto scenario = config::load_scenario(dir / "scenario.yaml");
      const auto start_ns = read_json(dir / "summary.json")["run"]["start_time_ns"].get<std::int64_t>();
      const analysis::Summary s = analysis::analyse_run(scenario, dir, start_ns);
      const std::string json = replaced(analysis::to_json(s).dump(2) + "\n", dir.string(), "<run_dir>");
      const std::string text = replaced(analysis::format_summary(s), dir.string(), "<run_dir>");
      if (update) {
        fs::create_directories(kGolden);
        std::ofstream(kGolden / (label + ".summary.json"), std::ios::binary) << json;
        std::ofstream(kGolden / (label + ".summary.txt"), std::ios::binary) << text;
      }
      EXPECT_EQ(json, read_text(kGolden / (label + ".summary.json")));
      EXPECT_EQ(text, read_text(kGolden / (label + ".summary.txt")));
      ++compared;
    }
  }
  EXPECT_EQ(compared, 6) << "two committed run folders, three variants each";
}

}  // namespace
