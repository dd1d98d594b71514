// The run-folder schema: its layouts are well formed, docs/summary.md carries its generated tables, and
// the CSV headers and loop.json keys of a real (trimmed) run folder are exactly what it declares.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <span>
#include <sstream>

#include <nlohmann/json.hpp>

#include "control/laws/law_registry.hpp"
#include "runfolder/schema.hpp"
#include "runfolder/summary_keys.hpp"

namespace teleop::runfolder {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> names(const std::vector<Column>& cols) {
  std::vector<std::string> out;
  for (const auto& c : cols) out.push_back(c.name);
  return out;
}

TEST(RunfolderSchema, EveryLayoutStartsWithTheTickAndHasUniqueNames) {
  const std::vector<std::string> links = {"command", "state"};
  for (const auto& layout : csv_layouts()) {
    const auto cols = names(columns(layout.kind, 3, {}, links));
    ASSERT_GE(cols.size(), 3u) << layout.kind;
    EXPECT_EQ(cols[0], csv::t_ns) << layout.kind;
    EXPECT_EQ(cols[1], csv::tick) << layout.kind;
    EXPECT_EQ(std::set<std::string>(cols.begin(), cols.end()).size(), cols.size()) << layout.kind;
    for (const auto& c : layout.columns) {
      EXPECT_FALSE(c.unit.empty()) << layout.kind << ": " << c.name;
      EXPECT_FALSE(c.meaning.empty()) << layout.kind << ": " << c.name;
    }
  }
}

TEST(RunfolderSchema, ExpandsPerJointPerLinkAndLawColumns) {
  const auto plant = names(columns("plant", 2));
  EXPECT_EQ(std::vector<std::string>(plant.begin() + 7, plant.begin() + 13),
            (std::vector<std::string>{"q0", "q1", "dq0", "dq1", "tau0", "tau1"}));
  const auto sf = names(columns("controller", 3, control::law_columns("state_feedback_integral")));
  EXPECT_EQ(std::vector<std::string>(sf.end() - 4, sf.end()),
            (std::vector<std::string>{csv::horizon_ms, "xi0", "xi1", "xi2"}));
  EXPECT_TRUE(control::law_columns("pd_gravity_tracking").empty());
  const std::vector<std::string> links = {"a", "b"};
  const auto est = names(columns("delay_estimator", 0, {}, links));
  ASSERT_EQ(est.size(), 2u + 2 * 7);
  EXPECT_EQ(est[2], "a.rtt_p50_ms");
  EXPECT_EQ(est[8], "a.samples");
  EXPECT_EQ(est[9], "b.rtt_p50_ms");  // all of one link's columns, then the next link's
  EXPECT_EQ(columns("delay_estimator", 0, {}, links)[8].type, ColumnType::integer);
}

TEST(RunfolderSchema, UnknownKindIsNamed) {
  try {
    csv_layout("teleporter");
    FAIL() << "no throw";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("'teleporter'"), std::string::npos) << e.what();
  }
}

TEST(RunfolderSchema, JsonDumpHasEveryLayoutLawAndField) {
  const auto j = nlohmann::json::parse(to_json_text(control::law_columns()));
  for (const auto& layout : csv_layouts()) {
    const auto& cols = j["csv"][std::string(layout.kind)];
    ASSERT_EQ(cols.size(), layout.columns.size()) << layout.kind;
    EXPECT_EQ(cols[0]["name"], csv::t_ns);
    EXPECT_EQ(cols[0]["unit"], "ns");
    EXPECT_EQ(cols[0]["type"], "integer");
  }
  EXPECT_EQ(j["laws"]["state_feedback_integral"][0]["repeat"], "per_joint");
  EXPECT_EQ(j["loop_json"].size(), loop_fields().size());
}

// The drift test: docs/summary.md holds exactly the generated tables (regenerate with
// `build/bin/teleop_runfolder_schema --update-doc docs/summary.md`), and documents no other column.
TEST(RunfolderSchema, SummaryDocMatchesTheSchema) {
  const std::string doc = read_text(teleop::test_paths::source_dir() / "docs/summary.md");
  EXPECT_EQ(with_markdown_tables(doc, control::law_columns()), doc)
      << "docs/summary.md differs from the schema: run build/bin/teleop_runfolder_schema --update-doc docs/summary.md";
  for (const auto& layout : csv_layouts())
    for (const auto& c : layout.columns) {
      const std::string n(c.name);
      const std::string shown = c.repeat == Repeat::per_joint  ? n + "0.." + n + "{n-1}"
                                : c.repeat == Repeat::per_link ? "<link>" + n
                                                               : n;
      EXPECT_NE(doc.find("| `" + shown + "` | " + std::string(c.unit) + " |"), std::string::npos) << shown;
    }
  for (const auto& f : loop_fields()) EXPECT_NE(doc.find("`" + std::string(f.path) + "`"), std::string::npos) << f.path;
  EXPECT_THROW(with_markdown_tables("no markers here", {}), std::invalid_argument);
}

// The results page reads the schema from a committed dump (no build needed to make the page).
TEST(RunfolderSchema, ResultsPageDumpMatchesTheSchema) {
  const auto file = teleop::test_paths::source_dir() / "deploy/results_page/teleop_results/runfolder_schema.json";
  EXPECT_EQ(read_text(file), to_json_text(control::law_columns()))
      << "run build/bin/teleop_runfolder_schema > deploy/results_page/teleop_results/runfolder_schema.json";
}

/// The loop.json paths of `j` ("a.b"), with keys under received/rejected/links/estimates/
/// rejected_by_reason replaced by their placeholder, and the objects the schema declares whole
/// (design, probe_responder, measured_delay_ms, the estimator's statistics) not descended into.
bool declared_path(const std::string& path) {
  for (const auto& f : loop_fields())
    if (f.path == path) return true;
  return false;
}

void paths(const nlohmann::json& j, const std::string& prefix, std::set<std::string>& out) {
  static const std::set<std::string> by_topic = {"received", "rejected", "links", "rejected_by_reason", "inputs"};
  for (const auto& [k, v] : j.items()) {
    std::string key = k;
    if (by_topic.count(prefix)) key = "<topic>";
    if (prefix == "estimates") key = "<link>";
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (v.is_object() && !declared_path(path)) {
      paths(v, path, out);
    } else {
      out.insert(path);
    }
  }
}

/// Every committed fixture run folder (tests/fixtures/run_folders/: real runs, rows trimmed) against the schema.
TEST(RunfolderSchema, FixtureRunFoldersWriteExactlyTheDeclaredColumnsAndFields) {
  std::set<std::string> declared;
  for (const auto& f : loop_fields()) declared.insert(std::string(f.path));
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(teleop::test_paths::source_dir() / "tests/fixtures/run_folders")) {
  const fs::path dir = entry.path();
  const auto summary = nlohmann::json::parse(read_text(dir / "summary.json"));
  for (const auto& [name, svc] : summary["scenario"]["services"].items()) {
    // CSV header: the kind's layout for the robot's joint count (the fixture robots have 3).
    std::string kind = svc["kind"];
    if (kind == "station" && svc["reference"].value("space", std::string()) == "joint") kind = "joint_station";
    std::vector<std::string> links;
    if (kind == "delay_estimator")
      for (const auto& [link, _] : svc["links"].items()) links.push_back(link);
    std::span<const ColumnSpec> law;
    if (kind == "controller") law = control::law_columns(svc["control"].value("law", std::string()));
    std::string expected;
    for (const auto& c : columns(kind, kind == "delay_estimator" ? 0 : 3, law, links))
      expected += (expected.empty() ? "" : ",") + c.name;
    std::ifstream csv(dir / (name + ".csv"));
    std::string header;
    std::getline(csv, header);
    EXPECT_EQ(header, expected) << name;
    // loop.json: every key is declared.
    std::set<std::string> found;
    paths(nlohmann::json::parse(read_text(dir / (name + ".loop.json"))), "", found);
    for (const auto& p : found) EXPECT_TRUE(declared.count(p)) << name << ".loop.json: " << p << " is not in the schema";
    ++checked;
  }
  }
  EXPECT_GE(checked, 6);  // services of both fixture runs
}

/// Each top-level summary.json key has one built-in analyser, and the fixture summaries write no other.
TEST(RunfolderSchema, SummaryKeysHaveOneAnalyserEachAndCoverTheFixtureSummaries) {
  std::map<std::string, std::string> owner;
  for (const auto& a : summary_keys())
    for (const auto& k : a.keys)
      if (k.path.find('.') == std::string_view::npos)
        EXPECT_TRUE(owner.emplace(std::string(k.path), std::string(a.analyser)).second) << k.path << " twice";
  EXPECT_EQ(owner.at(summary::host_load), "host_load");
  EXPECT_EQ(summary_keys("host_load").size(), 8u);
  EXPECT_THROW(summary_keys("no_such_analyser"), std::out_of_range);
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(teleop::test_paths::source_dir() / "tests/fixtures/run_folders")) {
    for (const auto& [key, _] : nlohmann::json::parse(read_text(entry.path() / "summary.json")).items())
      EXPECT_TRUE(owner.count(key)) << entry.path().filename() << ": summary.json key " << key << " is not declared";
    ++checked;
  }
  EXPECT_EQ(checked, 2);
}

}  // namespace
}  // namespace teleop::runfolder
