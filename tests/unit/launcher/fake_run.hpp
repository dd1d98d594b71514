#pragma once
// The launcher tests' fake run: fake services (the test child behind teleop_<kind> symlinks, its mode
// taken from the service name) and a RunControl publisher that only counts.
#include "test_paths.hpp"
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "launcher.hpp"
#include "runtime/signals.hpp"
#include "test_util.hpp"

namespace teleop::launcher::test {

namespace fs = std::filesystem;

struct PublisherLog {
  int starts = 0;
  int stops = 0;
  std::int64_t start_time_ns = 0;
  double duration_s = 0;
  std::string run_id;
};

class FakePublisher final : public RunControlPublisher {
 public:
  explicit FakePublisher(PublisherLog& log) : log_(log) {}
  void start(const std::string& run_id, std::int64_t start_time_ns, double duration_s) override {
    ++log_.starts;
    log_.run_id = run_id;
    log_.start_time_ns = start_time_ns;
    log_.duration_s = duration_s;
  }
  void stop(const std::string&) override { ++log_.stops; }

 private:
  PublisherLog& log_;
};

/// A scenario of fake services (added with add()) in a temporary folder, run with a FakePublisher.
class LauncherRun : public ::testing::Test {
 protected:
  void SetUp() override {
    runtime::clear_stop();
    bin_ = tmp_.path() / "bin";
    fs::create_directories(bin_);
    for (const char* kind : {"station", "plant", "controller"})
      fs::create_symlink(teleop::test_paths::bin_dir() / "launcher_test_child", bin_ / (std::string("teleop_") + kind));
    scenario_.name = "fake";
    scenario_.file = tmp_.path() / "fake.yaml";
    std::ofstream(scenario_.file) << "scenario: fake\nduration_s: 0.5\n";
    // What load_scenario would keep of that file (summary.json's `scenario` is this document).
    scenario_.document =
        std::make_shared<const nlohmann::json>(nlohmann::json{{"scenario", "fake"}, {"duration_s", 0.5}});
    scenario_.duration_s = 0.5;
    scenario_.analysis.settle_s = 0.0;
    opt_.run_dir = tmp_.path() / "run";
    opt_.bin_dir = bin_;
    opt_.progress = false;
    opt_.ready_timeout_s = 10;
    opt_.stop_grace_s = 3.0;
    opt_.stop_wait_s = 0.3;
    opt_.kill_grace_s = 1.0;
  }
  void TearDown() override { runtime::clear_stop(); }

  /// A service of `role`'s kind (config::StationConfig{}, ...) on `robot`.
  template <typename Role>
  void add(const std::string& name, Role role, const std::string& robot) {
    config::ServiceConfig s;
    s.name = name;
    s.role = std::move(role);
    s.robot = robot;
    scenario_.services.push_back(s);
    scenario_.robots[robot].name = robot;
  }

  /// Makes a FakePublisher that records into pub_ and keeps the run's setup in setup_.
  PublisherFactory fake_publisher() {
    return [this](const RunSetup& s) {
      setup_ = s;
      return std::make_unique<FakePublisher>(pub_);
    };
  }

  int run() {
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = run_scenario(scenario_, opt_, fake_publisher(), out_, err_);
    elapsed_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rc;
  }

  /// pid a fake service wrote at start (-1 if it never ran).
  pid_t pid_of(const std::string& name) const {
    std::ifstream in(*opt_.run_dir / (name + ".pid"));
    pid_t pid = -1;
    in >> pid;
    return pid;
  }

  void expect_all_gone() const {
    for (const auto& s : scenario_.services) {
      const pid_t pid = pid_of(s.name);
      if (pid > 0) {
        EXPECT_TRUE(gone(pid)) << s.name << " (pid " << pid << ") is still running";
      }
    }
  }

  TempDir tmp_;
  fs::path bin_;
  config::Scenario scenario_;
  LaunchOptions opt_;
  PublisherLog pub_;
  RunSetup setup_;
  std::ostringstream out_, err_;
  double elapsed_s_ = 0;
};


}  // namespace teleop::launcher::test
