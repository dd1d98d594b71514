// `teleop view` in a real browser: seed002_exp2 for 5 s, in real time and in paced lockstep (time.paced:
// simulated time kept at the wall clock's pace, so a person can watch it), the live page served beside
// it, and Debian's headless Chromium (`chromium --headless --dump-dom`) opening it while the run lasts.
// The master's tip the page shows, with its sequence number, is checked against station.csv after
// the run, and the page's clock is the run's (wall time, or simulated time in lockstep); a second
// Chromium takes a screenshot of the page. Timed on the host clock: in the serial suite.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "process.hpp"

namespace teleop::itest {
namespace {

using namespace std::chrono_literals;

/// The value of attribute `attr` of the first element whose start tag matches `tag_regex` in `dom`.
std::optional<std::string> attribute(const std::string& dom, const std::string& tag_regex, const std::string& attr) {
  std::smatch tag;
  if (!std::regex_search(dom, tag, std::regex("<" + tag_regex + "[^>]*>"))) return std::nullopt;
  const std::string t = tag.str();
  std::smatch a;
  if (!std::regex_search(t, a, std::regex(" " + attr + "=\"([^\"]*)\""))) return std::nullopt;
  return a[1].str();
}

/// The text of the element with id `id` (no nested elements).
std::string text_of(const std::string& dom, const std::string& id) {
  std::smatch m;
  return std::regex_search(dom, m, std::regex("id=\"" + id + "\"[^>]*>([^<]*)<")) ? m[1].str() : "";
}

/// seed002_exp2 for 5 s, in `mode` ("realtime" or "lockstep", paced), as a scenario file in `dir`.
std::filesystem::path exp2_for_viewing(const std::filesystem::path& dir, const std::string& mode) {
  std::ifstream in(source_path("deploy/scenarios/seed002_exp2.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  yaml = with_duration(yaml, 5);
  const auto time = yaml.find("\ntime:\n");
  yaml.erase(time + 1);
  yaml += mode == "lockstep" ? "time:\n  mode: lockstep\n  paced: true\n" : "time:\n  mode: realtime\n";
  const auto file = dir / ("exp2_" + mode + ".yaml");
  std::ofstream(file) << yaml;
  return file;
}

void check_live_page(const std::string& mode) {
  ASSERT_EQ(run_command("command -v chromium").exit_code, 0)
      << "no chromium on the PATH: deploy/setup installs Debian's chromium (test_packages)";
  ASSERT_TRUE(std::filesystem::exists(source_path("tools/live_view/node_modules/ws")))
      << "tools/live_view/node_modules is missing: deploy/setup runs npm ci there";
  const auto root = fresh_dir("teleop_live_view_" + mode);
  const std::string teleop = executable("teleop");
  Background run(teleop + " run " + exp2_for_viewing(root, mode).string() + " --no-progress --runs-root " + root.string(),
                 root / "launcher.out");
  const std::string run_id = wait_for_run_json(root, 5s);
  ASSERT_FALSE(run_id.empty()) << run.log();
  ASSERT_TRUE(run.wait_for("started plant", 10s)) << run.log();
  const int port = 18000 + static_cast<int>(::getpid() % 2000);
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";
  Background view(teleop + " view --run " + run_id + " --runs-root " + root.string() + " --port " +
                      std::to_string(port) + " --discovery 0.5 --linger 4",
                  root / "view.out");
  ASSERT_TRUE(view.wait_for("teleop view: " + url, 10s)) << view.log();

  // The browser, while the run lasts: a page that has the master's tip (retried if it came too early).
  const std::string chromium = "timeout 30 chromium --headless --disable-gpu --no-sandbox --hide-scrollbars "
                               "--window-size=1200,800 --virtual-time-budget=1500 ";
  std::string dom;
  for (int attempt = 0; attempt < 4; ++attempt) {
    std::this_thread::sleep_for(1s);
    dom = run_command(chromium + "--dump-dom " + url + " 2>/dev/null").output;
    if (attribute(dom, "tr id=\"master\"", "data-seq")) break;
  }
  const auto screenshot = root / "live_view.png";
  const auto shot = run_command(chromium + "--screenshot=" + screenshot.string() + " " + url + " 2>&1");
  ASSERT_EQ(run.wait_exit(60s), 0) << run.log();
  ASSERT_EQ(view.wait_exit(20s), 0) << view.log();
  std::ofstream(root / "dom.html") << dom;

  const auto seq_text = attribute(dom, "tr id=\"master\"", "data-seq");
  ASSERT_TRUE(seq_text) << "the page shows no master tip; its DOM (" << (root / "dom.html").string() << "):\n"
                        << dom.substr(0, 3000) << "\nview:\n" << view.log();
  // Seen during the run: live, before its end, with fresh inputs.
  EXPECT_EQ(text_of(dom, "status"), "live") << dom;
  EXPECT_EQ(attribute(dom, "span id=\"time-kind\"", "data-kind").value_or(""), mode == "lockstep" ? "simulated" : "wall");
  const double time_s = std::stod(attribute(dom, "span id=\"time-s\"", "data-value").value_or("nan"));
  EXPECT_GT(time_s, 0.5);
  EXPECT_LT(time_s, 5.5);
  EXPECT_TRUE(attribute(dom, "tr data-topic=\"master/measured_cp\"", "data-stale")) << dom;
  EXPECT_GT(std::stol(attribute(dom, "tr data-topic=\"master/measured_cp\"", "data-taken").value_or("0")), 0);
  EXPECT_NE(dom.find("data-topic=\"slave/servo_jf\""), std::string::npos) << "every topic of the run is listed";
  EXPECT_NE(dom.find("not on the wire"), std::string::npos);
  const double error_mm = std::stod(attribute(dom, "span id=\"error-mm\"", "data-value").value_or("nan"));
  EXPECT_GT(error_mm, 0);

  // The master's tip against station.csv: the sample of sequence number n is tick n - 1, later by
  // the deadlines the station skipped before it (a skipped tick publishes nothing).
  const uint64_t seq = std::stoull(*seq_text);
  const double shown[3] = {std::stod(attribute(dom, "tr id=\"master\"", "data-x").value()),
                           std::stod(attribute(dom, "tr id=\"master\"", "data-y").value()),
                           std::stod(attribute(dom, "tr id=\"master\"", "data-z").value())};
  const CsvFile station = read_csv(root / run_id / "station.csv");
  const auto loop = read_json(root / run_id / "station.loop.json");
  const auto skipped = loop.value("skipped_deadlines", 0L);
  std::optional<long> matched;
  for (std::size_t r = 0; r < station.rows.size() && !matched; ++r) {
    const auto tick = static_cast<long>(station.number(r, "tick"));
    if (tick < static_cast<long>(seq) - 1 || tick > static_cast<long>(seq) - 1 + skipped) continue;
    bool same = true;
    for (int i = 0; i < 3; ++i) {
      const double logged = station.number(r, std::string("tip_") + "xyz"[i]);
      same = same && std::abs(logged - shown[i]) <= 1e-9 * std::max(1e-3, std::abs(shown[i]));
    }
    if (same) matched = tick;
  }
  EXPECT_TRUE(matched) << "no station.csv row of tick " << seq - 1 << " .. " << seq - 1 + skipped
                       << " has the tip the page shows for sequence number " << seq << ": " << shown[0] << " "
                       << shown[1] << " " << shown[2];
  EXPECT_EQ(shot.exit_code, 0) << shot.output;
  EXPECT_TRUE(std::filesystem::exists(screenshot)) << shot.output;
  std::cout << mode << ": the page at " << time_s << " s (" << (mode == "lockstep" ? "simulated" : "wall")
            << " time): master tip " << shown[0] << " " << shown[1] << " "
            << shown[2] << " of sequence number " << seq << " = station.csv tick " << matched.value_or(-1)
            << " (skipped deadlines " << skipped << "); raw |slave - master| " << error_mm << " mm; screenshot "
            << screenshot.string() << "\n";
}

TEST(LiveView, ChromiumShowsTheMastersTipAsTheStationLoggedItInRealTime) { check_live_page("realtime"); }

TEST(LiveView, ChromiumShowsTheMastersTipAsTheStationLoggedItInSimulatedTimeInLockstep) { check_live_page("lockstep"); }

}  // namespace
}  // namespace teleop::itest
