// Tick latency (station sample -> command applied at the plant) from a plant log, and the budget
// the loops' phases and the links' delays allow.
#include <gtest/gtest.h>

#include <vector>

#include "analysis/csv_table.hpp"
#include "analysis/tick_latency.hpp"
#include "runfolder/schema.hpp"

using namespace teleop;
using namespace teleop::analysis;

namespace {
namespace csv = runfolder::csv;

constexpr double kStartNs = 1e12;  // exact in a double (CsvTable's in-memory rows are doubles)
constexpr double kPeriodNs = 1e6;  // 1 kHz

dds::LinkImpairment delay_of(double delay_s) {
  dds::LinkImpairment imp;
  imp.delay_s = delay_s;
  return imp;
}

/// station (phase 0.6 ms) -> controller (0.3 ms) -> plant (0), the seed 002 set-up's loops.
config::Scenario three_loops(double reference_delay_s = 0.0, double command_delay_s = 0.0) {
  config::Scenario s;
  s.duration_s = 10.0;
  config::ServiceConfig station, controller, plant;
  station.name = "station";
  station.phase_s = 0.0006;
  config::StationConfig st;
  st.measured_cp_topic = "master/measured_cp";
  st.measured_js_topic = "master/measured_js";
  station.role = st;
  controller.name = "controller";
  controller.phase_s = 0.0003;
  config::ControllerConfig c;
  c.reference_in.topic = "master/measured_cp";
  c.command_topic = "slave/servo_jf";
  if (reference_delay_s > 0) c.reference_in.latency = delay_of(reference_delay_s);
  controller.role = c;
  plant.name = "plant";
  config::PlantConfig p;
  p.command_in.topic = "slave/servo_jf";
  if (command_delay_s > 0) p.command_in.latency = delay_of(command_delay_s);
  plant.role = p;
  s.services = {station, controller, plant};
  return s;
}

/// A plant log: tick i applies command i, computed `command_hop_ms` earlier from a reference sampled
/// `reference_hop_ms` before that; late(i) adds to the plant's side.
CsvTable plant_log(int ticks, double reference_hop_ms, double command_hop_ms, double (*late_ms)(int) = nullptr) {
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < ticks; ++i) {
    const double t = kStartNs + i * kPeriodNs;
    const double cmd_t = t - command_hop_ms * 1e6 - (late_ms ? late_ms(i) * 1e6 : 0.0);
    rows.push_back({t, double(i), double(i + 1), cmd_t, cmd_t - reference_hop_ms * 1e6});
  }
  return CsvTable({csv::t_ns, csv::tick, csv::cmd_seq, csv::cmd_t_ns, csv::cmd_ref_t_ns}, rows);
}

}  // namespace

TEST(HopBudget, IsTheWaitFromTheWriterTickToTheNextReaderTickAfterTheDelay) {
  EXPECT_NEAR(hop_budget_s({1000, 0.0006, 1000, 0.0003, 0.0}), 0.0007, 1e-12);
  EXPECT_NEAR(hop_budget_s({1000, 0.0003, 1000, 0.0, 0.0}), 0.0007, 1e-12);
  // Same phase: transport takes some time, so the sample waits a whole period.
  EXPECT_NEAR(hop_budget_s({1000, 0.0, 1000, 0.0, 0.0}), 0.001, 1e-12);
  EXPECT_NEAR(hop_budget_s({1000, 0.0006, 1000, 0.0003, 0.5}), 0.5007, 1e-12);
  // A delay that lands exactly on the reader's tick also waits one more period.
  EXPECT_NEAR(hop_budget_s({1000, 0.0, 1000, 0.0003, 0.0003}), 0.0013, 1e-12);
  // A 100 Hz reader of a 1 kHz writer: the ten writer ticks of a reader period wait 10, 9, ..., 1 ms
  // for its next tick; the (upper) median is 6 ms.
  EXPECT_NEAR(hop_budget_s({1000, 0.0, 100, 0.0, 0.0}), 0.006, 1e-12);
}

TEST(TickLatency, LogOnScheduleGivesTheBudgetAndNothingOverIt) {
  const auto s = three_loops();
  const auto l = analyse_tick_latency(s, s.services[2], plant_log(5000, 0.7, 0.7), static_cast<std::int64_t>(kStartNs), 1.0);
  ASSERT_TRUE(l.error.empty()) << l.error;
  EXPECT_EQ(l.station, "station");
  EXPECT_EQ(l.controller, "controller");
  ASSERT_TRUE(l.budget_e2e_s);
  EXPECT_NEAR(*l.budget_e2e_s, 0.0014, 1e-12);
  EXPECT_EQ(l.e2e.samples, 4000u);  // the first second is before settle_s
  EXPECT_NEAR(l.e2e.p50_ms, 1.4, 1e-9);
  EXPECT_NEAR(l.reference_hop.p99_ms, 0.7, 1e-9);
  EXPECT_NEAR(l.command_hop.max_ms, 0.7, 1e-9);
  EXPECT_EQ(l.over_budget_pct, 0.0);
}

TEST(TickLatency, SamplesThatMissedTheirTickAreCountedOverBudget) {
  const auto s = three_loops(0.1, 0.05);
  // Every tenth command came one period late (transport slower than the phases' slack).
  const auto l = analyse_tick_latency(s, s.services[2], plant_log(2000, 100.7, 50.7, [](int i) { return i % 10 == 0 ? 1.0 : 0.0; }),
                                      static_cast<std::int64_t>(kStartNs), 0.0);
  ASSERT_TRUE(l.budget_e2e_s);
  EXPECT_NEAR(*l.budget_e2e_s, 0.1514, 1e-12);
  EXPECT_NEAR(l.e2e.p50_ms, 151.4, 1e-9);
  EXPECT_NEAR(l.e2e.max_ms, 152.4, 1e-9);
  EXPECT_NEAR(l.over_budget_pct, 10.0, 0.1);
}

TEST(TickLatency, ALogWithoutTheCommandStampsSaysWhichColumnIsMissing) {
  const auto s = three_loops();
  const CsvTable old({csv::t_ns, csv::tick, csv::cmd_seq}, {{kStartNs, 0, 1}});
  const auto l = analyse_tick_latency(s, s.services[2], old, static_cast<std::int64_t>(kStartNs), 0.0);
  EXPECT_EQ(l.e2e.samples, 0u);
  EXPECT_NE(l.error.find(csv::cmd_t_ns), std::string::npos) << l.error;
  EXPECT_TRUE(to_json(l)["e2e_ms"].is_null());
}
