// The real teleop_launch on bad input: exit code 2 and a message naming file and field, before any
// process or run folder exists.
#include "test_paths.hpp"
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "config/schema.hpp"
#include "test_util.hpp"

using namespace teleop::launcher::test;
namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr
};

Result run_launch(const std::string& args) {
  Result r;
  const std::string cmd = (teleop::test_paths::bin_dir() / "teleop_launch").string() + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class BadScenario : public ::testing::Test {
 protected:
  /// Runs teleop_launch on a scenario with `text`; expects exit 2 and an untouched runs root.
  Result expect_rejected(const std::string& text, const std::string& extra_args = "") {
    const fs::path file = tmp_.path() / "bad.yaml";
    std::ofstream(file) << text;
    const fs::path runs = tmp_.path() / "runs";
    const Result r = run_launch(file.string() + " --no-progress --runs-root " + runs.string() + " " + extra_args);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(file.string()), std::string::npos) << "message must name the file: " << r.output;
    EXPECT_FALSE(fs::exists(runs)) << "a run folder was created, so the launcher got past validation";
    return r;
  }
  TempDir tmp_;
};

}  // namespace

TEST_F(BadScenario, NotYaml) { expect_rejected("scenario: [unclosed\n"); }

TEST_F(BadScenario, MissingField) {
  const auto r = expect_rejected("scenario: bad\n");
  EXPECT_NE(r.output.find("duration_s"), std::string::npos) << r.output;
}

TEST_F(BadScenario, WrongType) {
  const auto r = expect_rejected("scenario: bad\nduration_s: ten\n");
  EXPECT_NE(r.output.find("duration_s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ten"), std::string::npos) << r.output;
}

TEST_F(BadScenario, NegativeValue) {
  const auto r = expect_rejected("scenario: bad\nduration_s: -5\n");
  EXPECT_NE(r.output.find("duration_s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("-5"), std::string::npos) << r.output;
}

TEST_F(BadScenario, CheckModeAlsoRejects) { expect_rejected("scenario: bad\n", "--check"); }

TEST(LaunchCli, MissingFileIsAConfigError) {
  TempDir tmp;
  const auto r = run_launch((tmp.path() / "absent.yaml").string() + " --runs-root " + (tmp.path() / "runs").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("absent.yaml"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp.path() / "runs"));
}

TEST(LaunchCli, HelpAndBadOptions) {
  const auto help = run_launch("--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.output.find("--ready-timeout"), std::string::npos) << help.output;
  EXPECT_EQ(run_launch("x.yaml --domain 999").code, 2);
  EXPECT_EQ(run_launch("").code, 2);
}

// teleop_launch --fetch RUN_FOLDER (docs/hosts.md#files-that-did-not-come-back) on folders it cannot use or
// that miss nothing; the fetch itself is in tests/integration/hosts_test.cpp.
TEST(LaunchCli, FetchRefusesWhatIsNoRunFolderAndFetchesNothingWhenNothingIsMissing) {
  TempDir tmp;
  const auto summary = tmp.path() / "summary.json";
  auto r = run_launch("--fetch " + tmp.path().string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(summary.string() + ": cannot read it"), std::string::npos) << r.output;
  std::ofstream(summary) << R"({"run": {"run_id": "x", "start_time_ns": 1}})";
  r = run_launch("--fetch " + tmp.path().string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(summary.string() + ": run.domain is missing"), std::string::npos) << r.output;
  std::ofstream(summary) << "[1, 2";
  EXPECT_EQ(run_launch("--fetch " + tmp.path().string()).code, 2);
  std::ofstream(summary) << R"({"run": {"run_id": "x", "domain": 3, "start_time_ns": 1,
                                       "hosts": {"h2": {"fetched": "3 files, 10 bytes"}}}})";
  r = run_launch("--fetch " + tmp.path().string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("nothing to fetch"), std::string::npos) << r.output;
  EXPECT_EQ(run_launch("x.yaml --fetch " + tmp.path().string()).code, 2) << "a scenario and --fetch at once";
}

TEST(LaunchCli, SchemaPrintsTheScenariosJsonSchema) {
  const auto r = run_launch("--schema");  // no scenario needed
  EXPECT_EQ(r.code, 0) << r.output;
  const auto printed = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_FALSE(printed.is_discarded()) << r.output.substr(0, 500);
  EXPECT_EQ(printed, teleop::config::schema::json_schema());
  EXPECT_EQ(printed["$schema"], "https://json-schema.org/draft/2020-12/schema");
}

TEST(LaunchCli, CheckAcceptsTheShippedScenarios) {
  const fs::path dir = teleop::test_paths::source_dir() / "deploy" / "scenarios";
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {  // examples/ too
    if (e.path().extension() != ".yaml") continue;
    ++n;
    const auto r = run_launch(e.path().string() + " --check");
    EXPECT_EQ(r.code, 0) << e.path() << ": " << r.output;
    EXPECT_NE(r.output.find("scenario OK"), std::string::npos) << r.output;
  }
  EXPECT_GE(n, 5) << "expected the seed002 scenarios and the examples in " << dir;
}

namespace {
/// deploy/scenarios/<name>.yaml with the one occurrence of `from` replaced by `to`.
std::string shipped_with(const std::string& name, const std::string& from, const std::string& to) {
  std::ifstream in(teleop::test_paths::source_dir() / "deploy" / "scenarios" / (name + ".yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(s.find(from, at + 1), std::string::npos) << from << " occurs twice";
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}
}  // namespace

// Issue 21, finding 6: --check passed a scenario whose controller then refused its design at start,
// after the launcher had started services. Now the design runs in --check and before any spawn.
TEST_F(BadScenario, CheckRunsTheControllersDesign) {
  // Poles of a 10 ms settling time are too fast for the 1 kHz loop: the design's closed loop is unstable.
  const auto text = shipped_with("seed000_exp1", "settling_time_s: 2.5", "settling_time_s: 0.01");
  for (const char* mode : {"--check", ""}) {
    const auto r = expect_rejected(text, mode);
    EXPECT_NE(r.output.find("services.controller.control"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("unstable"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("started "), std::string::npos) << "a service was started: " << r.output;
  }
}

// Issue 21, finding 7: absurd values ran to "completed"; the loader now holds every number to its range.
TEST_F(BadScenario, AbsurdScaleIsRefusedNamingItsRange) {
  const auto r = expect_rejected(shipped_with("seed002_exp2", "scale: 1.0", "scale: 1e308"), "--check");
  EXPECT_NE(r.output.find("services.controller.reference.scale: must be in (0, 100] (got '1e+308')"), std::string::npos)
      << r.output;
}

// Issue 21, finding 8: a scenario's own name reached the terminal with its control bytes.
TEST(LaunchCli, CheckPrintsTheScenariosNameWithoutControlBytes) {
  TempDir tmp;
  const fs::path file = tmp.path() / "evil.yaml";
  std::ofstream(file) << shipped_with("seed002_exp2", "scenario: seed002_exp2\n", "scenario: \"evil\\e[31mRED\\a\"\n");
  const auto r = run_launch(file.string() + " --check");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("(evil\\x1b[31mRED\\x07, "), std::string::npos) << r.output;
  for (char c : r.output) EXPECT_FALSE(c != '\n' && static_cast<unsigned char>(c) < 0x20) << "a control byte was printed";
}
