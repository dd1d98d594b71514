// Run analysis on synthetic run folders: known offsets and delays give known errors.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include <gtest/gtest.h>

#include "analysis/csv_table.hpp"
#include "analysis/run_analysis.hpp"
#include "analysis/yaml_json.hpp"

namespace fs = std::filesystem;
using namespace teleop;
using namespace teleop::analysis;

namespace {

constexpr std::int64_t kStart = 1'700'000'000'000'000'000;  // a realistic CLOCK_REALTIME stamp [ns]
constexpr std::int64_t kPeriod = 1'000'000;                 // 1 kHz
constexpr double kPi = 3.14159265358979323846;

/// The seed's circle: r = 35 mm in the X-Z plane, period 6 s.
Vector3 circle(double t) {
  const double w = 2 * kPi / 6.0;
  return Vector3(0.035 * std::cos(w * t), 0.1, 0.035 * std::sin(w * t));
}

class RunFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("teleop_analysis_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    scenario_.name = "synthetic";
    scenario_.file = dir_ / "scenario_in.yaml";
    std::ofstream(scenario_.file) << "scenario: synthetic\nduration_s: 10\nlabel: '007'\nrates: [1000, 500.5]\n";
    scenario_.duration_s = 10.0;
    scenario_.analysis.settle_s = 3.0;
  }
  void TearDown() override { fs::remove_all(dir_); }

  void add_service(const std::string& name, config::ServiceKind kind, const std::string& robot) {
    config::ServiceConfig s;
    s.name = name;
    s.kind = kind;
    s.robot = robot;
    scenario_.services.push_back(s);
    scenario_.robots[robot].name = robot;
  }

  /// Writes `<name>.csv` with `header` and one row per tick from row(i) (cells already joined).
  void write_csv(const std::string& name, const std::string& header, int ticks,
                 const std::function<std::string(int)>& row) {
    std::ofstream f(dir_ / (name + ".csv"));
    f << header << "\n";
    for (int i = 0; i < ticks; ++i) f << row(i) << "\n";
  }

  void write_loop(const std::string& name, const std::string& kind, const std::string& extra = "") {
    std::ofstream(dir_ / (name + ".loop.json"))
        << R"({"service": ")" << name << R"(", "kind": ")" << kind
        << R"(", "robot": "r", "nominal_rate_hz": 1000, "rate_hz": 999.8, "ticks": 10000,
              "jitter_p50_us": 3.5, "jitter_p99_us": 21.0, "jitter_max_us": 80.0, "overruns": 2,
              "received": {"a/measured_cp": 9990}, "rejected": {"a/measured_cp": 4})"
        << extra << "}";
  }

  static std::string num(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
  }
  static std::string vec(const Vector3& v) { return num(v.x()) + "," + num(v.y()) + "," + num(v.z()); }

  fs::path dir_;
  config::Scenario scenario_;
};

}  // namespace

TEST_F(RunFolder, StationTipWithConstantOffsetGivesThatOffsetAsRmsAndMax) {
  add_service("station", config::ServiceKind::station, "master");
  const Vector3 offset(0.0003, -0.0004, 0.0);  // 0.5 mm
  // Extra unknown columns and a different column order must not matter.
  write_csv("station", "t_ns,tick,extra,tip_x,tip_y,tip_z,ref_x,ref_y,ref_z,q0", 10000, [&](int i) {
    const double t = i * 1e-3;
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",42," + vec(circle(t) + offset) +
           "," + vec(circle(t)) + ",0.1";
  });
  write_loop("station", "station");
  const Summary s = analyse_run(scenario_, dir_, kStart);
  const auto& tr = s.tracking.at("master");
  ASSERT_TRUE(tr.stats) << tr.error;
  EXPECT_NEAR(tr.stats->rms_mm, 0.5, 1e-9);
  EXPECT_NEAR(tr.stats->max_mm, 0.5, 1e-9);
  EXPECT_EQ(tr.stats->samples, 7000u);  // ticks at t >= 3 s
  EXPECT_EQ(tr.reference_source, "station.ref");
  EXPECT_EQ(tr.tip_service, "station");
  EXPECT_TRUE(s.errors.empty());
}

TEST_F(RunFolder, SettleWindowExcludesEarlySamples) {
  add_service("station", config::ServiceKind::station, "master");
  // 10 mm error before 3 s, 1 mm after: only the 1 mm may count.
  write_csv("station", "t_ns,tick,ref_x,ref_y,ref_z,tip_x,tip_y,tip_z", 6000, [&](int i) {
    const double e = i < 3000 ? 0.010 : 0.001;
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0," + num(e) + ",0,0";
  });
  write_loop("station", "station");
  scenario_.analysis.settle_s = 3.0;
  auto s = analyse_run(scenario_, dir_, kStart);
  ASSERT_TRUE(s.tracking.at("master").stats);
  EXPECT_NEAR(s.tracking.at("master").stats->max_mm, 1.0, 1e-9);
  EXPECT_EQ(s.tracking.at("master").stats->samples, 3000u);
  // Without a settle window the early error dominates.
  scenario_.analysis.settle_s = 0.0;
  s = analyse_run(scenario_, dir_, kStart);
  EXPECT_NEAR(s.tracking.at("master").stats->max_mm, 10.0, 1e-9);
  EXPECT_EQ(s.tracking.at("master").stats->samples, 6000u);
  EXPECT_NEAR(s.tracking.at("master").stats->rms_mm, std::sqrt((100.0 + 1.0) / 2.0), 1e-9);
  // A run that ended before the settle time has no numbers, and says why.
  scenario_.analysis.settle_s = 100.0;
  s = analyse_run(scenario_, dir_, kStart);
  EXPECT_FALSE(s.tracking.at("master").stats);
  EXPECT_NE(s.tracking.at("master").error.find("settle_s (100 s"), std::string::npos) << s.tracking.at("master").error;
}

TEST_F(RunFolder, PlantAgainstInterpolatedControllerReference) {
  add_service("slave", config::ServiceKind::plant, "slave");
  add_service("ctrl", config::ServiceKind::controller, "slave");
  // The controller logs at 1 kHz, but its reference arrives at 250 Hz (each sample repeated 4 times,
  // same ref_seq) stamped at its source time. The reference is the circle; the plant's tip lags the
  // circle by exactly `lag` and is offset by 0.2 mm in y.
  const double lag = 0.004;
  const Vector3 offset(0, 0.0002, 0);
  write_csv("ctrl", "t_ns,tick,state_seq,state_t_ns,ref_seq,ref_t_ns,ref_x,ref_y,ref_z,ref_vx,ref_vy,ref_vz", 10000,
            [&](int i) {
              const int seq = i / 4;
              if (i < 10) return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0,0,0,0,0,0,0,0";
              const std::int64_t ref_t = kStart + std::int64_t(seq) * 4 * kPeriod;
              return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0," + std::to_string(seq) +
                     "," + std::to_string(ref_t) + "," + vec(circle((ref_t - kStart) * 1e-9)) + ",0,0,0";
            });
  // Plant ticks are shifted by 0.5 ms against the reference stamps, so interpolation is exercised.
  write_csv("slave", "t_ns,tick,mode,cmd_seq,tip_x,tip_y,tip_z,tip_vx,tip_vy,tip_vz", 10000, [&](int i) {
    const std::int64_t t = kStart + i * kPeriod + kPeriod / 2;
    return std::to_string(t) + "," + std::to_string(i) + ",0,0," + vec(circle((t - kStart) * 1e-9 - lag) + offset) +
           ",0,0,0";
  });
  write_loop("slave", "plant", R"(, "safe_stop_entries": 1)");
  write_loop("ctrl", "controller");

  const Summary s = analyse_run(scenario_, dir_, kStart);
  const auto& tr = s.tracking.at("slave");
  ASSERT_TRUE(tr.stats) << tr.error;
  EXPECT_EQ(tr.reference_source, "controller.ref");
  EXPECT_EQ(tr.reference_service, "ctrl");
  // Expected error: |circle(t) - circle(t - lag) - offset| with the chord of the lag perpendicular to
  // the y offset: sqrt((2 r sin(w lag / 2))^2 + 0.2^2) mm. Linear interpolation between 4 ms samples of a
  // 35 mm circle deviates by at most r (1 - cos(w 2ms)) = 1.5e-5 mm.
  const double w = 2 * kPi / 6.0;
  const double chord_mm = 2 * 35.0 * std::sin(w * lag / 2);
  const double expected = std::hypot(chord_mm, 0.2);
  EXPECT_NEAR(tr.stats->rms_mm, expected, 1e-4);
  EXPECT_NEAR(tr.stats->max_mm, expected, 1e-4);
  // Samples after 3 s and not after the reference's last stamp (9996 ms).
  EXPECT_EQ(tr.stats->samples, 6996u);

  ASSERT_TRUE(s.loops.count("slave"));
  EXPECT_EQ(s.loops.at("slave").at("safe_stop_entries"), 1);
  EXPECT_FALSE(s.loops.at("slave").contains("received"));
  EXPECT_EQ(s.samples.at("ctrl").at("rejected").at("a/measured_cp"), 4);
  EXPECT_EQ(s.samples.at("ctrl").at("csv_rows"), 10000);
}

TEST(ReferenceSeries, DeduplicatesBySeqSortsByStampAndInterpolates) {
  const CsvTable c({"t_ns", "ref_seq", "ref_t_ns", "ref_x", "ref_y", "ref_z"},
                   {{1, 0, 0, 9, 9, 9},  // nothing received yet
                    {2, 2, 2000, 2, 0, 0},
                    {3, 1, 1000, 1, 0, 0},  // arrived out of order
                    {4, 2, 2000, 7, 7, 7},  // same seq again: first occurrence wins
                    {5, 3, 4000, 4, 0, 0}});
  const ReferenceSeries r = reference_from_controller(c);
  ASSERT_EQ(r.t_ns.size(), 3u);
  EXPECT_EQ(r.t_ns[0], 1000);
  EXPECT_EQ(r.t_ns[2], 4000);
  EXPECT_FALSE(interpolate(r, 999));
  EXPECT_FALSE(interpolate(r, 4001));
  EXPECT_DOUBLE_EQ(interpolate(r, 1500)->x(), 1.5);
  EXPECT_DOUBLE_EQ(interpolate(r, 3000)->x(), 3.0);
  EXPECT_DOUBLE_EQ(interpolate(r, 4000)->x(), 4.0);
}

TEST_F(RunFolder, MissingFilesAreNamedAndDoNotThrow) {
  add_service("slave", config::ServiceKind::plant, "slave");
  add_service("ctrl", config::ServiceKind::controller, "slave");
  write_csv("slave", "t_ns,tick,tip_x,tip_y,tip_z", 10, [&](int i) {
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0";
  });
  // ctrl.csv and every loop json are missing.
  const Summary s = analyse_run(scenario_, dir_, kStart);
  const auto& tr = s.tracking.at("slave");
  EXPECT_FALSE(tr.stats);
  EXPECT_NE(tr.error.find("ctrl.csv"), std::string::npos) << tr.error;
  bool named = false;
  for (const auto& e : s.errors) named |= e.find("slave.loop.json") != std::string::npos;
  EXPECT_TRUE(named);
  const auto j = to_json(s);
  EXPECT_TRUE(j["tracking"]["slave"]["rms_mm"].is_null());
  EXPECT_NE(j["tracking"]["slave"]["error"].get<std::string>().find("ctrl.csv"), std::string::npos);
}

TEST_F(RunFolder, MissingColumnAndMissingRunFolderAreClearErrors) {
  add_service("station", config::ServiceKind::station, "master");
  write_csv("station", "t_ns,tick,tip_x,tip_y,tip_z", 5, [&](int i) {
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0";
  });
  const Summary s = analyse_run(scenario_, dir_, kStart);
  EXPECT_NE(s.tracking.at("master").error.find("ref_x"), std::string::npos) << s.tracking.at("master").error;
  EXPECT_THROW(analyse_run(scenario_, dir_ / "nope", kStart), AnalysisError);
  try {
    CsvTable::read(dir_ / "absent.csv");
    FAIL();
  } catch (const AnalysisError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.csv"), std::string::npos);
  }
}

TEST_F(RunFolder, RobotWithoutServiceIsExplained) {
  scenario_.robots["ghost"].name = "ghost";
  const Summary s = analyse_run(scenario_, dir_, kStart);
  EXPECT_FALSE(s.tracking.at("ghost").stats);
  EXPECT_NE(s.tracking.at("ghost").error.find("ghost"), std::string::npos);
}

TEST_F(RunFolder, TruncatedLastRowIsSkippedAndCounted) {
  std::ofstream(dir_ / "t.csv") << "t_ns,tick,x\n1,0,0.5\n2,1,0.25\n3,2";
  const CsvTable t = CsvTable::read(dir_ / "t.csv");
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.skipped_rows(), 1u);
  EXPECT_EQ(t.col_i64("t_ns")[1], 2);
  EXPECT_DOUBLE_EQ(t.col("x")[1], 0.25);
}

TEST_F(RunFolder, SummaryJsonHasScenarioRunAndLoops) {
  add_service("station", config::ServiceKind::station, "master");
  write_csv("station", "t_ns,tick,ref_x,ref_y,ref_z,tip_x,tip_y,tip_z", 4000, [&](int i) {
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0,0,0,0.002";
  });
  write_loop("station", "station");
  Summary s = analyse_run(scenario_, dir_, kStart);
  s.run.run_id = "synthetic-20260101T000000-1";
  s.run.domain = 7;
  s.run.partition = s.run.run_id;
  const auto j = to_json(s);
  EXPECT_EQ(j["run"]["start_time_ns"].get<std::int64_t>(), kStart);
  EXPECT_EQ(j["run"]["domain"], 7);
  EXPECT_EQ(j["scenario"]["scenario"], "synthetic");
  EXPECT_EQ(j["scenario"]["label"], "007");  // quoted: stays a string
  EXPECT_EQ(j["scenario"]["rates"][0], 1000);
  EXPECT_DOUBLE_EQ(j["scenario"]["rates"][1].get<double>(), 500.5);
  EXPECT_EQ(j["scenario_file"], scenario_.file.string());
  EXPECT_NEAR(j["tracking"]["master"]["rms_mm"].get<double>(), 2.0, 1e-9);
  EXPECT_EQ(j["tracking"]["master"]["settle_s"], 3.0);
  EXPECT_DOUBLE_EQ(j["loops"]["station"]["jitter_p99_us"].get<double>(), 21.0);
  EXPECT_EQ(j["loops"]["station"]["overruns"], 2);
  EXPECT_EQ(j["samples"]["station"]["received"]["a/measured_cp"], 9990);
  const std::string text = format_summary(s);
  EXPECT_NE(text.find("master"), std::string::npos);
  EXPECT_NE(text.find("rms 2.000 mm"), std::string::npos) << text;
  EXPECT_NE(text.find("a/measured_cp: 4"), std::string::npos) << text;
}

TEST(YamlToJson, ConvertsScalarsMapsAndSequences) {
  const auto j = yaml_to_json("a: 1\nb: [true, 2.5, x, ~]\nc: {d: \"3\"}\n");
  EXPECT_EQ(j["a"], 1);
  EXPECT_EQ(j["b"][0], true);
  EXPECT_EQ(j["b"][1], 2.5);
  EXPECT_EQ(j["b"][2], "x");
  EXPECT_TRUE(j["b"][3].is_null());
  EXPECT_EQ(j["c"]["d"], "3");
  EXPECT_THROW(yaml_to_json("a: [1, 2"), AnalysisError);
}
