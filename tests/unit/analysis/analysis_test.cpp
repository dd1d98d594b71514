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
#include "runfolder/schema.hpp"

namespace fs = std::filesystem;
using namespace teleop;
using namespace teleop::analysis;

namespace {
namespace csv = runfolder::csv;

/// A CSV header row of column names (the schema's, or a deliberately unknown one).
std::string header(const std::vector<std::string>& names) {
  std::string h;
  for (const auto& n : names) h += (h.empty() ? "" : ",") + n;
  return h;
}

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
    // What the loader keeps of the file (config::Scenario::document; its conversion: config tests).
    scenario_.document = std::make_shared<const nlohmann::json>(
        nlohmann::json{{"scenario", "synthetic"}, {"duration_s", 10}, {"label", "007"}, {"rates", {1000, 500.5}}});
    scenario_.duration_s = 10.0;
    scenario_.analysis.settle_s = 3.0;
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// A new service of `role`'s kind (config::StationConfig{}, ...) on `robot`; returns its kind's
  /// settings (valid until the next add_service).
  template <typename Role>
  Role& add_service(const std::string& name, Role role, const std::string& robot) {
    config::ServiceConfig s;
    s.name = name;
    s.role = std::move(role);
    s.robot = robot;
    scenario_.services.push_back(s);
    scenario_.robots[robot].name = robot;
    return std::get<Role>(scenario_.services.back().role);
  }

  static dds::LinkImpairment delay_of(double delay_s) {
    dds::LinkImpairment imp;
    imp.delay_s = delay_s;
    return imp;
  }

  /// A controller CSV whose reference is the circle, one new sample per 1 ms tick stamped at the tick.
  void write_circle_controller(const std::string& name, int ticks) {
    write_csv(name, header({csv::t_ns, csv::tick, csv::ref_seq, csv::ref_t_ns, csv::ref_x, csv::ref_y, csv::ref_z}), ticks, [&](int i) {
      const std::int64_t t = kStart + i * kPeriod;
      return std::to_string(t) + "," + std::to_string(i) + "," + std::to_string(i) + "," + std::to_string(t) + "," +
             vec(circle(i * 1e-3));
    });
  }

  /// A plant CSV whose tip is the circle `late_s` late.
  void write_late_plant(const std::string& name, int ticks, double late_s) {
    write_csv(name, header({csv::t_ns, csv::tick, csv::mode, csv::tip_x, csv::tip_y, csv::tip_z}), ticks, [&](int i) {
      return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0," + vec(circle(i * 1e-3 - late_s));
    });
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
  add_service("station", config::StationConfig{}, "master");
  const Vector3 offset(0.0003, -0.0004, 0.0);  // 0.5 mm
  // Extra unknown columns and a different column order must not matter.
  write_csv("station", header({csv::t_ns, csv::tick, "extra", csv::tip_x, csv::tip_y, csv::tip_z, csv::ref_x, csv::ref_y, csv::ref_z, csv::joint(csv::q, 0)}), 10000, [&](int i) {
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
  add_service("station", config::StationConfig{}, "master");
  // 10 mm error before 3 s, 1 mm after: only the 1 mm may count.
  write_csv("station", header({csv::t_ns, csv::tick, csv::ref_x, csv::ref_y, csv::ref_z, csv::tip_x, csv::tip_y, csv::tip_z}), 6000, [&](int i) {
    const double e = i < 3000 ? 0.010 : 0.001;
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0," + num(e) + ",0,0";
  });
  write_loop("station", "station");
  scenario_.analysis.settle_s = 3.0;
  scenario_.duration_s = 6.0;  // the log covers the whole run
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
  add_service("slave", config::PlantConfig{}, "slave");
  add_service("ctrl", config::ControllerConfig{}, "slave");
  // The controller logs at 1 kHz, but its reference arrives at 250 Hz (each sample repeated 4 times,
  // same ref_seq) stamped at its source time. The reference is the circle; the plant's tip lags the
  // circle by exactly `lag` and is offset by 0.2 mm in y.
  const double lag = 0.004;
  const Vector3 offset(0, 0.0002, 0);
  write_csv("ctrl", header({csv::t_ns, csv::tick, csv::state_seq, csv::state_t_ns, csv::ref_seq, csv::ref_t_ns, csv::ref_x, csv::ref_y, csv::ref_z, csv::ref_vx, csv::ref_vy, csv::ref_vz}), 10000,
            [&](int i) {
              const int seq = i / 4;
              if (i < 10) return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0,0,0,0,0,0,0,0";
              const std::int64_t ref_t = kStart + std::int64_t(seq) * 4 * kPeriod;
              return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0," + std::to_string(seq) +
                     "," + std::to_string(ref_t) + "," + vec(circle((ref_t - kStart) * 1e-9)) + ",0,0,0";
            });
  // Plant ticks are shifted by 0.5 ms against the reference stamps, so interpolation is exercised.
  write_csv("slave", header({csv::t_ns, csv::tick, csv::mode, csv::cmd_seq, csv::tip_x, csv::tip_y, csv::tip_z, csv::tip_vx, csv::tip_vy, csv::tip_vz}), 10000, [&](int i) {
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
  const CsvTable c({csv::t_ns, csv::ref_seq, csv::ref_t_ns, csv::ref_x, csv::ref_y, csv::ref_z},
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
  add_service("slave", config::PlantConfig{}, "slave");
  add_service("ctrl", config::ControllerConfig{}, "slave");
  write_csv("slave", header({csv::t_ns, csv::tick, csv::tip_x, csv::tip_y, csv::tip_z}), 10, [&](int i) {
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
  add_service("station", config::StationConfig{}, "master");
  write_csv("station", header({csv::t_ns, csv::tick, csv::tip_x, csv::tip_y, csv::tip_z}), 5, [&](int i) {
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0";
  });
  const Summary s = analyse_run(scenario_, dir_, kStart);
  EXPECT_NE(s.tracking.at("master").error.find(csv::ref_x), std::string::npos) << s.tracking.at("master").error;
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

TEST_F(RunFolder, JointSpaceStationIsNoTipServiceItsRobotIsTrackedOnThePlant) {
  // The joint station comes first in file order but only commands the slave: the plant's tip is
  // the one tracked, and the station's CSV without master columns is no error.
  add_service("station", config::StationConfig{}, "slave").joint_reference = config::InputConfig{};
  add_service("ctrl", config::ControllerConfig{}, "slave");
  add_service("plant", config::PlantConfig{}, "slave");
  write_csv("station", header({csv::t_ns, csv::tick, csv::joint(csv::qd, 0), csv::joint(csv::qd, 1), csv::joint(csv::qd, 2), csv::joint(csv::dqd, 0), csv::joint(csv::dqd, 1), csv::joint(csv::dqd, 2)}), 10000, [&](int i) {
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0.1,0.1,-0.1,0,0,0";
  });
  write_circle_controller("ctrl", 10000);
  write_late_plant("plant", 10000, 0.0);
  for (const char* name : {"station", "ctrl", "plant"}) write_loop(name, name);
  const Summary s = analyse_run(scenario_, dir_, kStart);
  const auto& tr = s.tracking.at("slave");
  ASSERT_TRUE(tr.stats) << tr.error;
  EXPECT_EQ(tr.tip_service, "plant");
  EXPECT_EQ(tr.reference_service, "ctrl");
  EXPECT_NEAR(tr.stats->rms_mm, 0.0, 1e-9);
  EXPECT_EQ(s.samples.at("station").at("csv_rows"), 10000);
  EXPECT_TRUE(s.errors.empty());
}

TEST_F(RunFolder, RobotCommandedOnlyByAJointSpaceStationHasNoTrackingAndNoFileError) {
  add_service("station", config::StationConfig{}, "arm").joint_reference = config::InputConfig{};
  write_csv("station", header({csv::t_ns, csv::tick, csv::joint(csv::qd, 0), csv::joint(csv::qd, 1), csv::joint(csv::qd, 2), csv::joint(csv::dqd, 0), csv::joint(csv::dqd, 1), csv::joint(csv::dqd, 2)}), 100, [&](int i) {
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0,0,0,0";
  });
  write_loop("station", "station");
  const Summary s = analyse_run(scenario_, dir_, kStart);
  const auto& tr = s.tracking.at("arm");
  EXPECT_FALSE(tr.stats);
  EXPECT_TRUE(tr.tip_service.empty());
  EXPECT_NE(tr.error.find("simulates robot 'arm'"), std::string::npos) << tr.error;
  EXPECT_TRUE(s.errors.empty());
  EXPECT_EQ(s.samples.at("station").at("csv_rows"), 100);
  EXPECT_TRUE(s.loops.count("station"));
  EXPECT_NE(format_summary(s).find("n/a"), std::string::npos);
}

TEST_F(RunFolder, RejectedSamplesArePrintedWithTheirReasons) {
  add_service("station", config::StationConfig{}, "arm").joint_reference = config::InputConfig{};
  write_csv("station", header({csv::t_ns, csv::tick, csv::joint(csv::qd, 0), csv::joint(csv::qd, 1), csv::joint(csv::qd, 2), csv::joint(csv::dqd, 0), csv::joint(csv::dqd, 1), csv::joint(csv::dqd, 2)}), 100, [&](int i) {
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0,0,0,0";
  });
  write_loop("station", "station");
  Summary s = analyse_run(scenario_, dir_, kStart);
  // As a plant reports them (the station's loop stands in for one here).
  s.samples["station"]["rejected"]["arm/servo_jf"] = 3;
  s.loops["station"]["rejected_by_reason"]["arm/servo_jf"] = {{"non_finite", 1}, {"too_old", 2}, {"wrong_robot", 0}};
  const std::string text = format_summary(s);
  EXPECT_NE(text.find("station arm/servo_jf: 3 (non_finite 1, too_old 2)\n"), std::string::npos) << text;
}

TEST_F(RunFolder, TruncatedLastRowIsSkippedAndCounted) {
  std::ofstream(dir_ / "t.csv") << header({csv::t_ns, csv::tick, "x"}) << "\n1,0,0.5\n2,1,0.25\n3,2";
  const CsvTable t = CsvTable::read(dir_ / "t.csv");
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.skipped_rows(), 1u);
  EXPECT_EQ(t.col_i64(csv::t_ns)[1], 2);
  EXPECT_DOUBLE_EQ(t.col("x")[1], 0.25);
  EXPECT_TRUE(t.cut_last_line());
}

TEST_F(RunFolder, CutLastLineWithAllItsFieldsIsSkippedNotMisparsed) {
  // "0.1234" cut to "0.12": the field count is right, the value is not. No newline: not a row.
  std::ofstream(dir_ / "t.csv") << header({csv::t_ns, csv::tick, "x"}) << "\n1,0,0.5\n2,1,0.25\n3,2,0.12";
  const CsvTable t = CsvTable::read(dir_ / "t.csv");
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.skipped_rows(), 1u);
  EXPECT_TRUE(t.cut_last_line());
  EXPECT_DOUBLE_EQ(t.col("x").back(), 0.25);
  // A complete file has no cut line; a header without its newline is an error naming the file.
  std::ofstream(dir_ / "whole.csv") << header({csv::t_ns, "x"}) << "\n1,0.5\n";
  EXPECT_FALSE(CsvTable::read(dir_ / "whole.csv").cut_last_line());
  EXPECT_EQ(CsvTable::read(dir_ / "whole.csv").rows(), 1u);
  std::ofstream(dir_ / "header.csv") << "t_ns,ti";
  try {
    CsvTable::read(dir_ / "header.csv");
    FAIL() << "a cut header was read";
  } catch (const AnalysisError& e) {
    EXPECT_NE(std::string(e.what()).find("header.csv: header row cut short"), std::string::npos) << e.what();
  }
}

TEST(LogExtent, EndGapsAndTruncationRelativeToTheRunStart) {
  // 1 kHz rows from 0 to 2.999 s, none in (1.0, 1.5) s: a restart's gap; the run lasts 10 s.
  // An in-memory table holds doubles: a start time they represent exactly.
  constexpr std::int64_t kStart = 1'000'000'000'000;
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < 3000; ++i)
    if (i <= 1000 || i >= 1500) rows.push_back({static_cast<double>(kStart + i * kPeriod)});
  const CsvTable t({csv::t_ns}, rows);
  const LogExtent e = log_extent(t, kStart, 10.0, 1e-3);
  EXPECT_EQ(e.rows, rows.size());
  ASSERT_TRUE(e.starts_at_s && e.ends_at_s);
  EXPECT_DOUBLE_EQ(*e.starts_at_s, 0.0);
  EXPECT_NEAR(*e.ends_at_s, 2.999, 1e-12);
  EXPECT_DOUBLE_EQ(e.gap_limit_s, 0.1);  // max(100 ms, 10 periods of 1 ms)
  EXPECT_TRUE(e.truncated);
  ASSERT_EQ(e.gaps.size(), 1u);
  EXPECT_NEAR(e.gaps[0].from_s, 1.0, 1e-12);
  EXPECT_NEAR(e.gaps[0].to_s, 1.5, 1e-12);
  // The same rows for a 3 s run are complete; a 20 ms period makes the limit 200 ms.
  EXPECT_FALSE(log_extent(t, kStart, 3.0, 1e-3).truncated);
  EXPECT_FALSE(log_extent(t, kStart, 3.05, 1e-3).truncated);  // 51 ms short: within the limit
  EXPECT_TRUE(log_extent(t, kStart, 3.2, 1e-3).truncated);    // 201 ms short
  EXPECT_DOUBLE_EQ(log_extent(t, kStart, 3.0, 0.02).gap_limit_s, 0.2);
  EXPECT_TRUE(log_extent(t, kStart, 3.0, 0.1).gaps.empty());  // 500 ms < 10 periods of 100 ms
}

TEST_F(RunFolder, KilledPlantMarksItsLogAndTheTrackingWindowTruncated) {
  // The plant's log ends at 3.003 s of a 10 s run, its last line cut (as after a SIGKILL): the
  // slave's figures would come from 3 samples, so there are none, and the summary says why.
  add_service("ctrl", config::ControllerConfig{}, "slave");
  add_service("plant", config::PlantConfig{}, "slave");
  add_service("station", config::StationConfig{}, "master");
  write_circle_controller("ctrl", 10000);
  write_late_plant("plant", 3004, 0.0);
  {
    std::ofstream f(dir_ / "plant.csv", std::ios::app);
    f << kStart + 3004 * kPeriod << ",3004,0,0.03";  // cut inside its tip_x
  }
  write_csv("station", header({csv::t_ns, csv::tick, csv::ref_x, csv::ref_y, csv::ref_z, csv::tip_x, csv::tip_y, csv::tip_z}), 10000, [&](int i) {
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0,0,0,0.001";
  });
  const Summary s = analyse_run(scenario_, dir_, kStart);
  const auto& log = s.logs.at("plant");
  EXPECT_TRUE(log.truncated);
  EXPECT_TRUE(log.cut_last_line);
  EXPECT_EQ(log.rows, 3004u);
  EXPECT_NEAR(*log.ends_at_s, 3.003, 1e-12);
  EXPECT_FALSE(s.logs.at("ctrl").truncated);
  EXPECT_FALSE(s.logs.at("station").truncated);

  const auto& slave = s.tracking.at("slave");
  EXPECT_FALSE(slave.stats);
  EXPECT_FALSE(slave.lag_stats);
  ASSERT_TRUE(slave.window);
  EXPECT_TRUE(slave.window->truncated);
  EXPECT_EQ(slave.window->truncated_by, "plant");
  EXPECT_NEAR(slave.window->to_s, 3.003, 1e-12);
  EXPECT_EQ(slave.error, "truncated: plant log ends at 3.003 s (run 10 s): no tracking figures from a cut window");
  const auto& master = s.tracking.at("master");  // its own log is complete
  ASSERT_TRUE(master.stats) << master.error;
  EXPECT_FALSE(master.window->truncated);
  EXPECT_NEAR(master.stats->rms_mm, 1.0, 1e-9);

  const auto j = to_json(s);
  const auto& jl = j["services"]["plant"]["log"];
  EXPECT_EQ(jl["rows"], 3004);
  EXPECT_NEAR(jl["ends_at_s"].get<double>(), 3.003, 1e-12);
  EXPECT_EQ(jl["truncated"], true);
  EXPECT_EQ(jl["cut_last_line"], true);
  EXPECT_TRUE(jl["gaps"].empty());
  EXPECT_EQ(j["services"]["ctrl"]["log"]["truncated"], false);
  const auto& js = j["tracking"]["slave"];
  EXPECT_TRUE(js["rms_mm"].is_null());
  EXPECT_EQ(js["samples"], 0);
  EXPECT_EQ(js["window"]["truncated"], true);
  EXPECT_EQ(js["window"]["truncated_by"], "plant");
  EXPECT_DOUBLE_EQ(js["window"]["from_s"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(js["window"]["expected_to_s"].get<double>(), 10.0);
  EXPECT_EQ(j["tracking"]["master"]["window"]["truncated"], false);
  EXPECT_EQ(j["samples"]["plant"]["csv_skipped_rows"], 1);

  const std::string text = format_summary(s);
  EXPECT_NE(text.find("slave        truncated: plant log ends at 3.003 s"), std::string::npos) << text;
  EXPECT_NE(text.find("log plant: truncated: ends at 3.00 s of the run's 10.00 s (3004 rows); last line cut short"),
            std::string::npos) << text;
  EXPECT_EQ(text.find("samples after"), text.rfind("samples after")) << "only the master's figures: " << text;
}

TEST_F(RunFolder, GapInsideTheWindowIsReportedWithTheFigures) {
  // The station restarted: no rows between 5 and 6 s. The figures stand, the window lists the gap.
  add_service("station", config::StationConfig{}, "master");
  write_csv("station", header({csv::t_ns, csv::tick, csv::ref_x, csv::ref_y, csv::ref_z, csv::tip_x, csv::tip_y, csv::tip_z}), 9000, [&](int i) {
    const int k = i < 5000 ? i : i + 1000;
    return std::to_string(kStart + k * kPeriod) + "," + std::to_string(k) + ",0,0,0,0,0,0.001";
  });
  const Summary s = analyse_run(scenario_, dir_, kStart);
  const auto& tr = s.tracking.at("master");
  ASSERT_TRUE(tr.stats) << tr.error;
  ASSERT_TRUE(tr.window);
  EXPECT_FALSE(tr.window->truncated);
  ASSERT_EQ(tr.window->gaps.size(), 1u);
  EXPECT_NEAR(tr.window->gaps[0].from_s, 4.999, 1e-12);
  EXPECT_NEAR(tr.window->gaps[0].to_s, 6.0, 1e-12);
  const auto j = to_json(s);
  EXPECT_NEAR(j["services"]["station"]["log"]["gaps"][0]["to_s"].get<double>(), 6.0, 1e-12);
  EXPECT_EQ(j["tracking"]["master"]["window"]["gaps"].size(), 1u);
  const std::string text = format_summary(s);
  EXPECT_NE(text.find("log station: gap 4.999 - 6.000 s"), std::string::npos) << text;
  EXPECT_NE(text.find("1 gap(s)"), std::string::npos) << text;
}

TEST_F(RunFolder, SummaryJsonHasScenarioRunAndLoops) {
  add_service("station", config::StationConfig{}, "master");
  write_csv("station", header({csv::t_ns, csv::tick, csv::ref_x, csv::ref_y, csv::ref_z, csv::tip_x, csv::tip_y, csv::tip_z}), 4000, [&](int i) {
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + ",0,0,0,0,0,0.002";
  });
  write_loop("station", "station");
  scenario_.duration_s = 4.0;
  Summary s = analyse_run(scenario_, dir_, kStart);
  s.run.run_id = "synthetic-20260101T000000-1";
  s.run.domain = 7;
  s.run.partition = s.run.run_id;
  const auto j = to_json(s);
  EXPECT_EQ(j["run"]["start_time_ns"].get<std::int64_t>(), kStart);
  EXPECT_EQ(j["run"]["domain"], 7);
  EXPECT_EQ(j["scenario"], *scenario_.document) << "the scenario's document, as the loader kept it";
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

TEST_F(RunFolder, LagErrorRemovesTheConfiguredCommandDelay) {
  // The slave follows the circle exactly 0.5 s late, the delay injected on the plant's command
  // reader: its raw error is the 0.5 s chord of the circle, its lag error zero.
  add_service("ctrl", config::ControllerConfig{}, "slave");
  add_service("plant", config::PlantConfig{}, "slave").command_in.latency = delay_of(0.5);
  add_service("station", config::StationConfig{}, "master");
  write_circle_controller("ctrl", 10000);
  write_late_plant("plant", 10000, 0.5);
  const Vector3 offset(0, 0.0005, 0);
  write_csv("station", header({csv::t_ns, csv::tick, csv::ref_x, csv::ref_y, csv::ref_z, csv::tip_x, csv::tip_y, csv::tip_z}), 10000, [&](int i) {
    return std::to_string(kStart + i * kPeriod) + "," + std::to_string(i) + "," + vec(circle(i * 1e-3)) + "," +
           vec(circle(i * 1e-3) + offset);
  });
  const Summary s = analyse_run(scenario_, dir_, kStart);

  const auto& slave = s.tracking.at("slave");
  ASSERT_TRUE(slave.stats) << slave.error;
  ASSERT_TRUE(slave.lag_stats);
  const double chord_mm = 2 * 35.0 * std::sin(2 * kPi / 6.0 * 0.5 / 2);  // 18.1 mm
  EXPECT_NEAR(slave.stats->rms_mm, chord_mm, 1e-6);
  EXPECT_DOUBLE_EQ(slave.lag_shift_s, 0.5);
  EXPECT_LT(slave.lag_stats->max_mm, 1e-9);
  EXPECT_EQ(slave.lag_stats->samples, 7000u);  // t in [3, 9.999] s, t - 0.5 s inside the reference

  const auto& master = s.tracking.at("master");
  ASSERT_TRUE(master.stats && master.lag_stats);
  EXPECT_EQ(master.lag_shift_s, 0.0);
  EXPECT_NEAR(master.lag_stats->rms_mm, 0.5, 1e-9);
  EXPECT_EQ(master.lag_stats->rms_mm, master.stats->rms_mm);
  EXPECT_EQ(master.lag_stats->samples, master.stats->samples);

  const auto j = to_json(s);
  const auto& js = j["tracking"]["slave"];
  EXPECT_NEAR(js["rms_mm"].get<double>(), chord_mm, 1e-6);
  EXPECT_DOUBLE_EQ(js["lag_shift_s"].get<double>(), 0.5);
  for (const char* key : {"lag_rms_mm", "lag_p99_mm", "lag_max_mm", "lag_mean_mm"})
    EXPECT_LT(js[key].get<double>(), 1e-9) << key;
  const auto& jm = j["tracking"]["master"];
  for (const char* key : {"rms", "p99", "max", "mean"})
    EXPECT_EQ(jm[std::string("lag_") + key + "_mm"], jm[std::string(key) + "_mm"]) << key;
  EXPECT_EQ(jm["lag_shift_s"], 0.0);

  const std::string text = format_summary(s);
  EXPECT_NE(text.find("lag (shift 500.0 ms) rms 0.000 mm"), std::string::npos) << text;
  EXPECT_EQ(text.find("lag (shift 0.0"), std::string::npos) << text;  // no lag line without delay
}

TEST_F(RunFolder, LagShiftAddsTheReferenceDelayAndSkipsShiftedSamplesBeforeTheReference) {
  // The controller's reference is indexed by its source time stamp, so a delay on its reference
  // reader lies between that reference and the tip as well.
  add_service("ctrl", config::ControllerConfig{}, "slave").reference_in.latency = delay_of(0.1);
  add_service("plant", config::PlantConfig{}, "slave").command_in.latency = delay_of(0.4);
  scenario_.analysis.settle_s = 0.2;
  scenario_.duration_s = 3.0;
  write_circle_controller("ctrl", 3000);
  write_late_plant("plant", 3000, 0.5);
  const Summary s = analyse_run(scenario_, dir_, kStart);
  const auto& slave = s.tracking.at("slave");
  ASSERT_TRUE(slave.stats && slave.lag_stats) << slave.error;
  EXPECT_DOUBLE_EQ(slave.lag_shift_s, 0.5);
  EXPECT_LT(slave.lag_stats->max_mm, 1e-9);
  EXPECT_EQ(slave.stats->samples, 2800u);      // t in [0.2, 2.999] s
  EXPECT_EQ(slave.lag_stats->samples, 2500u);  // t - 0.5 s must be >= 0: t in [0.5, 2.999] s
}

TEST_F(RunFolder, DelaySectionHasInjectedMeasuredAndEstimatedDelayPerImpairedLink) {
  auto& ctrl = add_service("ctrl", config::ControllerConfig{}, "slave");
  ctrl.reference_in.topic = "master/measured_cp";
  ctrl.reference_in.latency = delay_of(0.1);
  ctrl.state_in.topic = "slave/measured_js";  // no latency block: no entry
  auto& plant = add_service("plant", config::PlantConfig{}, "slave");
  plant.command_in.topic = "slave/servo_jf";
  plant.command_in.latency = delay_of(0.5);
  plant.command_in.latency->jitter = dds::LinkImpairment::Jitter::normal;
  plant.command_in.latency->jitter_s = 0.002;
  plant.command_in.latency->seed = 7;
  scenario_.duration_s = 4.0;
  write_circle_controller("ctrl", 4000);
  write_late_plant("plant", 4000, 0.6);
  write_loop("plant", "plant", R"(, "links": {"slave/servo_jf": {"offered": 9500, "measured_delay_ms":
      {"samples": 9500, "mean": 500.01, "p50": 500.0, "p99": 500.1, "max": 500.3}}})");
  write_loop("ctrl", "controller", R"(, "links": {"master/measured_cp": {"offered": 9500}})");
  std::ofstream(dir_ / "estimator.loop.json") << R"({"service": "delay_estimator", "kind": "delay_estimator",
      "estimates": {
        "slave_command": {"link": "slave_command", "responder": "plant", "topic": "slave/servo_jf", "samples": 50,
                          "rtt_ms": {"mean": 1000.2, "p50": 1000.2, "p99": 1000.4, "max": 1000.5},
                          "forward_ms": {"mean": 500.1, "p50": 500.1, "p99": 500.2, "max": 500.3, "jitter": 0.05},
                          "backward_ms": {"mean": 500.1, "p50": 500.1, "p99": 500.2, "max": 500.3},
                          "offset_ms": 0.01, "one_way_bound_ms": 500.2, "lost": 0, "rejected": 1,
                          "sent": 50, "received": 50},
        "other": {"link": "other", "responder": "ctrl", "topic": "slave/measured_js", "samples": 3}}})";

  Summary s = analyse_run(scenario_, dir_, kStart);
  EXPECT_TRUE(s.errors.empty()) << s.errors.front();
  EXPECT_DOUBLE_EQ(s.tracking.at("slave").lag_shift_s, 0.6);
  auto j = to_json(s);
  ASSERT_EQ(j["delay"].size(), 2u) << j["delay"].dump(2);
  const auto& cmd = j["delay"]["plant:slave/servo_jf"];
  EXPECT_EQ(cmd["service"], "plant");
  EXPECT_EQ(cmd["topic"], "slave/servo_jf");
  EXPECT_DOUBLE_EQ(cmd["injected"]["delay_ms"].get<double>(), 500.0);
  EXPECT_EQ(cmd["injected"]["jitter"], "normal");
  EXPECT_DOUBLE_EQ(cmd["injected"]["jitter_ms"].get<double>(), 2.0);
  EXPECT_EQ(cmd["injected"]["loss_probability"], 0.0);
  EXPECT_EQ(cmd["injected"]["seed"], 7);
  EXPECT_EQ(cmd["injected"]["preserve_order"], true);
  EXPECT_EQ(cmd["measured_ms"]["samples"], 9500);
  EXPECT_DOUBLE_EQ(cmd["measured_ms"]["p99"].get<double>(), 500.1);
  const auto& est = cmd["estimator"];
  EXPECT_EQ(est["service"], "delay_estimator");
  EXPECT_EQ(est["link"], "slave_command");
  EXPECT_EQ(est["samples"], 50);
  EXPECT_DOUBLE_EQ(est["forward_ms"]["p50"].get<double>(), 500.1);
  EXPECT_DOUBLE_EQ(est["forward_ms"]["jitter"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(est["rtt_ms"]["max"].get<double>(), 1000.5);
  EXPECT_DOUBLE_EQ(est["offset_ms"].get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(est["one_way_bound_ms"].get<double>(), 500.2);
  EXPECT_EQ(est["lost"], 0);
  EXPECT_EQ(est["rejected"], 1);
  EXPECT_FALSE(est.contains("responder"));
  const auto& ref = j["delay"]["ctrl:master/measured_cp"];
  EXPECT_DOUBLE_EQ(ref["injected"]["delay_ms"].get<double>(), 100.0);
  EXPECT_EQ(ref["injected"]["jitter"], "none");
  EXPECT_TRUE(ref["measured_ms"].is_null());  // the link has counters but no measured_delay_ms
  EXPECT_TRUE(ref["estimator"].is_null());     // "other" estimates a different topic
  std::string text = format_summary(s);
  EXPECT_NE(text.find("delay plant:slave/servo_jf  injected 500.0 ms (normal jitter 2.0 ms)  measured p50 500.0 p99 "
                      "500.1  estimator p50 500.1 bound 500.2 offset 0.01 ms"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("delay ctrl:master/measured_cp  injected 100.0 ms  measured n/a  estimator n/a"),
            std::string::npos)
      << text;

  // Without any loop.json the entries remain, with nulls.
  for (const char* f : {"plant.loop.json", "ctrl.loop.json", "estimator.loop.json"}) fs::remove(dir_ / f);
  s = analyse_run(scenario_, dir_, kStart);
  j = to_json(s);
  ASSERT_EQ(j["delay"].size(), 2u);
  EXPECT_TRUE(j["delay"]["plant:slave/servo_jf"]["measured_ms"].is_null());
  EXPECT_TRUE(j["delay"]["plant:slave/servo_jf"]["estimator"].is_null());
  EXPECT_DOUBLE_EQ(j["delay"]["plant:slave/servo_jf"]["injected"]["delay_ms"].get<double>(), 500.0);
  text = format_summary(s);
  EXPECT_NE(text.find("delay plant:slave/servo_jf  injected 500.0 ms (normal jitter 2.0 ms)  measured n/a  estimator n/a"),
            std::string::npos)
      << text;
}

TEST_F(RunFolder, NoLatencyBlockGivesAnEmptyDelaySectionAndLagEqualToRaw) {
  add_service("ctrl", config::ControllerConfig{}, "slave");
  add_service("plant", config::PlantConfig{}, "slave");
  scenario_.duration_s = 4.0;
  write_circle_controller("ctrl", 4000);
  write_late_plant("plant", 4000, 0.004);
  const auto j = to_json(analyse_run(scenario_, dir_, kStart));
  EXPECT_TRUE(j["delay"].is_object() && j["delay"].empty());
  EXPECT_EQ(j["tracking"]["slave"]["lag_shift_s"], 0.0);
  EXPECT_EQ(j["tracking"]["slave"]["lag_rms_mm"], j["tracking"]["slave"]["rms_mm"]);
  EXPECT_GT(j["tracking"]["slave"]["rms_mm"].get<double>(), 0.1);
}

namespace teleop::analysis {
namespace {

nlohmann::json realtime_loop(double ticks, double skipped, double wake_p99_us) {
  return {{"time_mode", "realtime"}, {"nominal_rate_hz", 1000.0}, {"ticks", ticks},
          {"skipped_deadlines", skipped}, {"wake_latency_p99_us", wake_p99_us}};
}

TEST(HostLoad, FlagsSkippedDeadlinesAndLateWakeUpsOfRealTimeLoops) {
  std::map<std::string, nlohmann::json> loops;
  loops["plant"] = realtime_loop(10000, 50, 40);      // 0.5 %, 40 us: fine
  loops["controller"] = realtime_loop(9800, 200, 40);  // 2 % skipped
  loops["station"] = realtime_loop(10000, 0, 150);     // p99 150 us > 100 us
  const auto h = host_load(loops);
  ASSERT_TRUE(h);
  EXPECT_TRUE(h->too_loaded);
  EXPECT_FALSE(h->loops.at("plant").too_loaded);
  EXPECT_TRUE(h->loops.at("controller").too_loaded);
  EXPECT_NEAR(h->loops.at("controller").skipped_deadlines_pct, 2.0, 1e-9);
  EXPECT_TRUE(h->loops.at("station").too_loaded);
  const auto j = to_json(h);  // the keys the run-folder schema declares
  EXPECT_TRUE(j["too_loaded"].get<bool>());
  EXPECT_DOUBLE_EQ(j["limits"]["wake_latency_p99_fraction_of_period"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j["loops"]["station"]["period_us"].get<double>(), 1000.0);
  loops.erase("controller");
  loops.erase("station");
  ASSERT_TRUE(host_load(loops));
  EXPECT_FALSE(host_load(loops)->too_loaded);
}

TEST(HostLoad, LockstepRunsAreNotJudged) {
  std::map<std::string, nlohmann::json> loops;
  loops["plant"] = {{"time_mode", "lockstep"}, {"nominal_rate_hz", 1000.0}, {"ticks", 10001}};
  EXPECT_FALSE(host_load(loops));
  EXPECT_TRUE(to_json(host_load(loops)).is_null());
}

}  // namespace
}  // namespace teleop::analysis
