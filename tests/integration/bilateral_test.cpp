// Bilateral teleoperation over real DDS between real processes (docs/bilateral.md): an operator
// model holds the master at the station, the slave meets a wall at the plant, and the wall's force
// travels back on slave/measured_cf to be rendered by the master. Lockstep: every figure is exact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>

#include "process.hpp"

namespace teleop::itest {
namespace {

/// The wall of deploy/scenarios/bilateral/pf_wall.yaml: k, b, its normal is -z.
constexpr double kWallStiffness = 1000.0, kWallDamping = 2.0;

TEST(Bilateral, PositionForceRendersTheWallsForceTheSlaveMeetsToTheOperator) {
  const auto run = launch(source_path("deploy/scenarios/bilateral/pf_wall.yaml"), "bilateral_pf_wall");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  ASSERT_EQ(run.summary["run"]["status"], "completed") << run.summary["run"].dump(2);
  const auto plant = read_csv(run.dir / "plant.csv");
  const auto station = read_csv(run.dir / "station.csv");
  ASSERT_EQ(plant.rows.size(), station.rows.size());

  // The plant: the wall pushes the slave down (its normal) exactly by its law at the logged state.
  std::size_t contact = 0, pushing = 0;  // rows in the wall; rows whose force is not clamped to 0
  double deepest = 0, strongest = 0;
  for (std::size_t i = 0; i < plant.rows.size(); ++i) {
    const double d = plant.number(i, "env_penetration_m"), fz = plant.number(i, "env_fz");
    EXPECT_EQ(plant.number(i, "env_fx"), 0.0) << "row " << i;
    const double expected = -std::max(0.0, kWallStiffness * d + kWallDamping * plant.number(i, "tip_vz"));
    if (d > 0) {
      ++contact;
      if (fz < 0) ++pushing;
      EXPECT_NEAR(fz, expected, 1e-8 * std::max(1.0, std::abs(expected))) << "row " << i;
    } else {
      EXPECT_EQ(fz, 0.0) << "row " << i << ": a force without contact";
    }
    deepest = std::max(deepest, d);
    strongest = std::min(strongest, fz);
  }
  EXPECT_GT(contact, 500u) << "the top of the circle lies 15 mm inside the wall: the slave must touch it";
  EXPECT_GT(deepest, 2e-4) << "deepest " << deepest << " m";
  EXPECT_LT(strongest, -0.5) << "the wall never pushed harder than " << strongest << " N";

  // The station renders what the plant measured one hop earlier: its tick at k ms + 0.6 ms holds the
  // plant's sample of k ms (lockstep delivers it exactly; force_scale 1).
  std::size_t rendered = 0;
  for (std::size_t k = 1; k < station.rows.size(); ++k) {
    EXPECT_EQ(station.number(k, "fb_fz"), plant.number(k, "env_fz")) << "tick " << k;
    EXPECT_EQ(station.number(k, "fb_fx"), 0.0) << "tick " << k;
    if (station.number(k, "fb_fz") < 0) ++rendered;
  }
  EXPECT_EQ(rendered, pushing - (plant.number(0, "env_fz") < 0 ? 1 : 0));  // row 0 is not compared

  // The operator pushes up into the wall while the master pushes back: in contact, the hand's force
  // on the handle points into the wall (+z) on average.
  double hand_fz_in_contact = 0;
  for (std::size_t k = 0; k < station.rows.size(); ++k)
    if (station.number(k, "fb_fz") < -0.5) hand_fz_in_contact += station.number(k, "hand_fz");
  EXPECT_GT(hand_fz_in_contact, 0.0);

  // The force link was read and checked like any input.
  const auto& loop = run.summary["loops"]["station"];
  const auto& samples = run.summary["samples"]["station"];
  EXPECT_GE(samples["received"]["slave/measured_cf"].get<int64_t>(), 11990) << samples.dump(2);
  EXPECT_EQ(samples["rejected"]["slave/measured_cf"].get<int64_t>(), 0) << samples.dump(2);
  EXPECT_EQ(loop["feedback"]["law"], "position_force") << loop.dump(2);
  EXPECT_EQ(loop["operator"]["model"], "hand") << loop.dump(2);
  EXPECT_EQ(run.summary["loops"]["plant"]["environment"]["type"], "wall");
  // The energies the station logs are the ones its loop.json ends with.
  const std::size_t last = station.rows.size() - 1;
  EXPECT_NEAR(loop["feedback_energy_j"].get<double>(), station.number(last, "fb_energy_j"),
              1e-9 * std::max(1.0, std::abs(station.number(last, "fb_energy_j"))));
}

/// The row of `csv` whose `tick` column is `tick` (rows are in tick order, a controller starts late).
std::size_t row_of_tick(const CsvFile& csv, int64_t tick) {
  for (std::size_t i = 0; i < csv.rows.size(); ++i)
    if (static_cast<int64_t>(csv.number(i, "tick")) == tick) return i;
  throw std::out_of_range("no row of tick " + std::to_string(tick));
}

/// True if the controller's joint target qd0..qd2 is the same in every tick of [from, to].
bool target_held(const CsvFile& controller, int64_t from, int64_t to) {
  const std::size_t a = row_of_tick(controller, from);
  for (int64_t k = from; k <= to; ++k)
    for (const char* qd : {"qd0", "qd1", "qd2"})
      if (controller.number(row_of_tick(controller, k), qd) != controller.number(a, qd)) return false;
  return true;
}

// deploy/scenarios/bilateral/console.yaml: the station's console events at 1.5 s (let go), 2.5 s
// (back), 4.0 s (clutch), 5.0 s (release), 6.5 s (scale 0.5) and a 1 s delay step on the force link
// at 9.0 s. The station applies an event in its first tick at or after it (k ms + 0.6 ms, tick k);
// its console sample reaches the controller's next tick (k + 1).
TEST(Bilateral, TheConsolesDeadManClutchScaleAndAStaleForceLinkActOverDds) {
  const auto run = launch(source_path("deploy/scenarios/bilateral/console.yaml"), "bilateral_console");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  const auto station = read_csv(run.dir / "station.csv");
  const auto plant = read_csv(run.dir / "plant.csv");
  const auto controller = read_csv(run.dir / "controller.csv");
  const auto& ctrl_loop = run.summary["loops"]["controller"];

  // Dead-man: released from tick 1500 to 2499; the force fades out at 1 / fade_s, never jumps.
  for (int64_t k = 1400; k < 2600; ++k) {
    const bool away = k >= 1500 && k < 2500;
    ASSERT_EQ(station.number(k, "operator_present"), away ? 0.0 : 1.0) << "tick " << k;
    EXPECT_LE(std::abs(station.number(k, "fb_gain") - station.number(k - 1, "fb_gain")), 1e-3 / 0.2 + 1e-12) << k;
  }
  EXPECT_EQ(station.number(1700, "fb_gain"), 0.0);
  EXPECT_EQ(station.number(2000, "fb_fz"), 0.0) << "a released master renders nothing";
  EXPECT_LT(std::abs(station.number(1499, "fb_fz")), 2.0);
  EXPECT_GT(std::abs(station.number(1499, "fb_fz")), 0.5) << "the release is in contact: there is a force to fade";
  // The released master holds where it was let go (within its brake's give), the slave holds too.
  for (int64_t k = 1500; k < 2500; ++k)
    EXPECT_LT(std::abs(station.number(k, "tip_z") - station.number(1499, "tip_z")), 3e-3) << "tick " << k;
  EXPECT_TRUE(target_held(controller, 1501, 2500));
  EXPECT_FALSE(target_held(controller, 2501, 2700)) << "the slave resumes once the operator is back";

  // Clutch: the slave holds from tick 4001 to 5000 while the master moves; the release re-indexes by
  // the master's motion, so the slave's target continues from where it was held.
  EXPECT_TRUE(target_held(controller, 4001, 5000));
  const auto& console = ctrl_loop["console"];
  EXPECT_EQ(console["clutch_reindexes"], 1) << console.dump();
  const char* tip[3] = {"tip_x", "tip_y", "tip_z"};
  double moved = 0;
  for (int i = 0; i < 3; ++i) {
    const double d = station.number(4000, tip[i]) - station.number(5000, tip[i]);
    EXPECT_NEAR(console["clutch_offset_m"][i].get<double>(), d, 1e-9) << "axis " << i;
    moved += d * d;
  }
  EXPECT_GT(std::sqrt(moved), 0.01) << "the master moved while clutched";
  const char* ref[3] = {"ref_x", "ref_y", "ref_z"};
  double jump = 0;
  for (int i = 0; i < 3; ++i) {
    const double d = controller.number(row_of_tick(controller, 5001), ref[i]) - controller.number(row_of_tick(controller, 4000), ref[i]);
    jump += d * d;
  }
  EXPECT_LT(std::sqrt(jump), 1e-3) << "the slave's target jumped at the clutch release";

  // Scale 0.5 from 6.5 s (after its fade): the master renders half the wall's force of one hop earlier.
  std::size_t halved = 0;
  for (int64_t k = 6800; k < 8500; ++k) {
    const double fe = plant.number(k, "env_fz");
    EXPECT_NEAR(station.number(k, "fb_fz"), 0.5 * fe, 1e-9 * std::max(1.0, std::abs(fe))) << "tick " << k;
    if (fe < -0.1) ++halved;
  }
  EXPECT_GT(halved, 300u) << "the second contact must happen with the scale at 0.5";

  // The force link goes stale at 9.0 s + its max age: the station tells the slave side the operator
  // is not in control, the controller holds, and both resume when samples return (at 10.0 s).
  const auto& link = run.summary["loops"]["station"]["inputs"]["slave/measured_cf"];
  ASSERT_EQ(link["stale_episodes"], 1) << link.dump();
  EXPECT_NEAR(link["episodes"][0]["from_s"].get<double>(), 9.05, 2e-3) << link.dump();
  EXPECT_NEAR(link["episodes"][0]["to_s"].get<double>(), 10.0006, 2e-3) << link.dump();
  EXPECT_EQ(station.number(9500, "operator_present"), 0.0);
  EXPECT_EQ(station.number(10100, "operator_present"), 1.0);
  EXPECT_TRUE(target_held(controller, 9060, 9990));
  EXPECT_EQ(console["hold_entries"], 3) << "let go, clutch, stale force link";
  EXPECT_EQ(run.summary["samples"]["controller"]["rejected"]["master/console"], 0);
}

// deploy/scenarios/bilateral/pf_press_2p.yaml: position-force with the two-port TDPA, 200 ms each way.
TEST(Bilateral, TwoPortTdpaKeepsEachPortWithinWhatTheOtherReportedAndTheChannelPassive) {
  const auto run = launch(source_path("deploy/scenarios/bilateral/pf_press_2p.yaml"), "bilateral_pf_press_2p");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  ASSERT_EQ(run.summary["run"]["status"], "completed") << run.summary["run"].dump(2);
  const auto station = read_csv(run.dir / "station.csv");
  const auto controller = read_csv(run.dir / "controller.csv");
  const auto& b = run.summary["bilateral"]["station"];

  // The channel generated no energy, and the press held: no bounce off the wall.
  EXPECT_LE(b["channel_energy_j"].get<double>(), 0.0) << b.dump(2);
  EXPECT_EQ(b["contact_losses"], 0) << b.dump(2);
  EXPECT_GT(b["contact_s"].get<double>(), 5.0) << b.dump(2);

  // Each end's budget is the other's inflow as it was 200 ms earlier: the station's tick k + 200
  // (k ms + 0.6 ms) holds what the controller wrote at its tick k (k ms + 0.3 ms); the controller's
  // tick k + 201 what the station wrote at tick k. Exact in lockstep.
  std::size_t compared = 0;
  for (std::size_t i = 0; i < controller.rows.size(); ++i) {
    const auto k = static_cast<int64_t>(controller.number(i, "tick"));
    if (k + 201 >= static_cast<int64_t>(station.rows.size())) break;
    EXPECT_EQ(station.number(static_cast<std::size_t>(k + 200), "remote_in_j"), controller.number(i, "port_in_j")) << k;
    EXPECT_EQ(controller.number(row_of_tick(controller, k + 201), "remote_in_j"),
              station.number(static_cast<std::size_t>(k), "port_in_j")) << k;
    ++compared;
  }
  EXPECT_GT(compared, 7000u);

  // Each port's outflow stays within its budget, to what the predictions miss: the master's within
  // a tenth of a millijoule (its outflow reaches 10 mJ); the slave's, whose damper takes out only the
  // torque along the motion, exceeds it by at most 0.54 mJ in a transient (measured) and ends within it.
  double worst_master = -1, worst_slave = -1;
  for (std::size_t k = 0; k < station.rows.size(); ++k)
    worst_master = std::max(worst_master, station.number(k, "port_out_j") - station.number(k, "remote_in_j"));
  for (std::size_t i = 0; i < controller.rows.size(); ++i)
    worst_slave = std::max(worst_slave, controller.number(i, "port_out_j") - controller.number(i, "remote_in_j"));
  std::cout << "TWO_PORT: worst_master_excess_j=" << worst_master << " worst_slave_excess_j=" << worst_slave
            << " channel_energy_j=" << b["channel_energy_j"] << std::endl;
  EXPECT_LE(worst_master, 1e-4);
  EXPECT_LE(worst_slave, 1e-3);
  const std::size_t last = station.rows.size() - 1;
  const std::size_t last_c = controller.rows.size() - 1;
  EXPECT_LE(controller.number(last_c, "port_out_j"), controller.number(last_c, "remote_in_j"));
  EXPECT_GT(station.number(last, "port_out_j"), 1e-3) << "the master rendered the wall: it gave energy out";
  // The station's port flows add up to the master port's energy the analysis reports.
  EXPECT_NEAR(station.number(last, "port_out_j") - station.number(last, "port_in_j"),
              b["energy_master_port_j"].get<double>(), 1e-9);

  // Both controllers of the ports acted and said so; both links were read and checked.
  const auto& sp = run.summary["loops"]["station"]["feedback"]["passivity"];
  const auto& cp = run.summary["loops"]["controller"]["passivity"];
  EXPECT_EQ(sp["method"], "two_port_tdpa");
  EXPECT_EQ(cp["method"], "two_port_tdpa");
  EXPECT_GT(sp["acting_periods"].get<int64_t>(), 0) << sp.dump(2);
  EXPECT_GT(cp["acting_periods"].get<int64_t>(), 0) << cp.dump(2);
  const auto& samples = run.summary["samples"];
  EXPECT_GE(samples["station"]["received"]["slave/channel"].get<int64_t>(), 7700) << samples.dump(2);
  EXPECT_EQ(samples["station"]["rejected"]["slave/channel"], 0);
  EXPECT_GE(samples["controller"]["received"]["master/channel"].get<int64_t>(), 7700) << samples.dump(2);
  EXPECT_EQ(samples["controller"]["rejected"]["master/channel"], 0);
}

// deploy/scenarios/bilateral/wave_press.yaml: wave variables, 200 ms each way.
TEST(Bilateral, WaveVariablesCarryThePressThroughTheDelayWithoutGeneratingEnergy) {
  const auto run = launch(source_path("deploy/scenarios/bilateral/wave_press.yaml"), "bilateral_wave_press");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  ASSERT_EQ(run.summary["run"]["status"], "completed") << run.summary["run"].dump(2);
  const auto& b = run.summary["bilateral"]["station"];
  std::cout << "WAVE: " << b.dump() << std::endl;
  EXPECT_EQ(b["law"], "wave_variables");
  EXPECT_LE(b["channel_energy_j"].get<double>(), 0.0) << b.dump(2);
  EXPECT_LE(b["contact_losses"].get<int>(), 10) << b.dump(2);
  EXPECT_GT(b["contact_s"].get<double>(), 5.0) << b.dump(2);
  // In contact, the hand's force balances the environment's within 0.2 N rms (measured 0.12 N;
  // position-force through the same delay: 0.97 N, and it bounces).
  EXPECT_LT(b["force_error_rms_n"].get<double>(), 0.2) << b.dump(2);
  // The slave's end of the waves gave the slave out no more than the master's end took in (the
  // waves store the rest in flight): the slave half's own account, next to the channel's.
  const auto& half = run.summary["loops"]["controller"]["slave_half"];
  EXPECT_EQ(half["law"], "wave_variables") << half.dump(2);
  EXPECT_EQ(half["impedance_n_s_per_m"], 1.0);
  const auto& samples = run.summary["samples"];
  EXPECT_GE(samples["station"]["received"]["slave/channel"].get<int64_t>(), 7700) << samples.dump(2);
  EXPECT_EQ(samples["station"]["rejected"]["slave/channel"], 0);
  EXPECT_GE(samples["controller"]["received"]["master/channel"].get<int64_t>(), 7700) << samples.dump(2);
  EXPECT_EQ(samples["controller"]["rejected"]["master/channel"], 0);
  // The slave reached the wall and stays on it; what the operator pushes with is what the wall
  // pushes back with. Wave variables carry velocity and force, not position: the master went on
  // 10 mm into the wall while the slave met it (the waves' position drift, docs/bilateral.md), and
  // the press holds with about 0.05 N on both sides, where the positions alone would ask for 1 N.
  EXPECT_NEAR(b["environment_force_mean_n"].get<double>(), b["hand_force_mean_n"].get<double>(), 0.02) << b.dump(2);
  const auto plant = read_csv(run.dir / "plant.csv");
  EXPECT_GT(plant.number(plant.rows.size() - 1, "env_penetration_m"), 0.0);
}

}  // namespace
}  // namespace teleop::itest
