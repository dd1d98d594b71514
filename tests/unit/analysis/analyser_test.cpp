// The analyser registry: a lab's analyser joins summary.json and the printout as the built-ins do;
// taken names, taken keys and undeclared keys are refused.
#include "test_paths.hpp"
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analysis/run_analysis.hpp"
#include "config/scenario.hpp"

namespace fs = std::filesystem;
using namespace teleop;
using namespace teleop::analysis;

namespace {

const fs::path kRunDir = teleop::test_paths::source_dir() / "tests/fixtures/run_folders/seed002_exp4-20261217T051429-22186";

/// A lab's analyser, as its plugin would declare it: the CSV rows of every service, in total.
constexpr runfolder::SummaryKeySpec kRowKeys[] = {
    {"csv_rows_total", "count", "rows of every service's CSV, together"},
};
constexpr const char* kOrigin = "/opt/lab/liblab_analysers.so";

AnalyserEntry rows_analyser(std::string name = "csv_rows_total") {
  return {std::move(name), {std::begin(kRowKeys), std::end(kRowKeys)},
          [](const RunData& run, Summary& s) {
            std::size_t total = 0;
            for (const auto& [svc, table] : run.csv) total += table.rows();
            s.added["csv_rows_total"] = total;
          },
          [](const Summary& s, nlohmann::json& out) { out["csv_rows_total"] = s.added.at("csv_rows_total"); },
          [](const Summary& s, std::ostream& o) { o << "csv rows in total: " << s.added.at("csv_rows_total") << "\n"; }};
}

std::int64_t start_ns() {
  std::ifstream in(kRunDir / "summary.json");
  return nlohmann::json::parse(in)["run"]["start_time_ns"].get<std::int64_t>();
}

TEST(AnalyserRegistry, BuiltInsAreRegisteredInTheOrderOfThePrintout) {
  std::vector<std::string> declared;  // the run-folder schema's analysers, in its order
  for (const auto& a : runfolder::summary_keys()) declared.emplace_back(a.analyser);
  ASSERT_EQ(declared.size(), 13u);
  EXPECT_EQ(analyser_registry().names(), declared);
  EXPECT_EQ(declared.front(), "run");
  EXPECT_EQ(declared.back(), "errors") << "the warnings come last";
  EXPECT_EQ(analyser_registry().origin("tracking"), core::kBuiltIn);
}

TEST(AnalyserRegistry, ALabsAnalyserWritesItsKeysAndPrintsItsLine) {
  core::Registry<AnalyserEntry> registry("analyser");
  add_builtin_analysers(registry);
  add_analyser(registry, rows_analyser(), kOrigin);
  const auto scenario = config::load_scenario(kRunDir / "scenario.yaml");
  const Summary s = analyse_run(scenario, kRunDir, start_ns(), registry);
  const nlohmann::json j = to_json(s);

  std::size_t rows = 0;  // the same figure from the built-in samples analyser's csv_rows
  for (const auto& [svc, smp] : j["samples"].items()) rows += smp["csv_rows"].get<std::size_t>();
  ASSERT_GT(rows, 0u);
  EXPECT_EQ(j["csv_rows_total"], rows);
  EXPECT_TRUE(j.contains("tracking") && j.contains("host_load")) << "the built-ins still write theirs";

  const std::string text = format_summary(s);
  const std::string line = "csv rows in total: " + std::to_string(rows) + "\n";
  ASSERT_NE(text.find(line), std::string::npos) << text;
  EXPECT_EQ(text.substr(text.size() - line.size()), line) << "registered last, printed last";
  EXPECT_EQ(to_json(analyse_run(scenario, kRunDir, start_ns())).count("csv_rows_total"), 0u)
      << "the process's registry does not have the lab's analyser";
}

TEST(AnalyserRegistry, ATakenNameIsRefusedNamingBothOrigins) {
  core::Registry<AnalyserEntry> registry("analyser");
  add_builtin_analysers(registry);
  try {
    add_analyser(registry, rows_analyser("tracking"), kOrigin);
    FAIL() << "a second 'tracking' was accepted";
  } catch (const core::RegistryError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'tracking'"), std::string::npos) << what;
    EXPECT_NE(what.find(kOrigin), std::string::npos) << what;
    EXPECT_NE(what.find("already registered by built-in"), std::string::npos) << what;
  }
  add_analyser(registry, rows_analyser(), kOrigin);
  EXPECT_THROW(add_analyser(registry, rows_analyser(), "/elsewhere/libother.so"), core::RegistryError);
  EXPECT_EQ(registry.size(), 14u);
}

TEST(AnalyserRegistry, AKeyAnotherAnalyserWritesIsRefused) {
  core::Registry<AnalyserEntry> registry("analyser");
  add_builtin_analysers(registry);
  AnalyserEntry entry = rows_analyser("my_tracking");
  entry.keys = {{"tracking", "object", "my own tracking figures"}};
  try {
    add_analyser(registry, std::move(entry), kOrigin);
    FAIL() << "a second writer of 'tracking' was accepted";
  } catch (const core::RegistryError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'my_tracking'"), std::string::npos) << what;
    EXPECT_NE(what.find("key 'tracking' is already written by analyser 'tracking' of built-in"), std::string::npos)
        << what;
  }
  AnalyserEntry keyless = rows_analyser("keyless");
  keyless.keys = {{"tracking.my_field", "1", "a field of another analyser's key"}};
  EXPECT_THROW(add_analyser(registry, std::move(keyless), kOrigin), core::RegistryError);
  AnalyserEntry unprintable = rows_analyser("unprintable");
  unprintable.print = nullptr;
  EXPECT_THROW(add_analyser(registry, std::move(unprintable), kOrigin), std::invalid_argument);
}

TEST(AnalyserRegistry, AKeyTheAnalyserDidNotDeclareIsNotWritten) {
  core::Registry<AnalyserEntry> registry("analyser");
  AnalyserEntry entry = rows_analyser();
  entry.write = [](const Summary&, nlohmann::json& out) { out["undeclared"] = 1; };
  add_analyser(registry, std::move(entry), kOrigin);
  const auto scenario = config::load_scenario(kRunDir / "scenario.yaml");
  const Summary s = analyse_run(scenario, kRunDir, start_ns(), registry);
  try {
    (void)to_json(s);
    FAIL() << "an undeclared key was written";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("'csv_rows_total' wrote summary.json key 'undeclared'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
