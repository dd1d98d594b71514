// The lab's law: its velocity filter's pole and gain, the torque it computes, its section read by the
// stock loader with its refusals (each naming file, field and value), the Nyquist bound at load and build, a
// compute() that does not allocate, and the arm settling under it in closed loop.
#include "filtered_pd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "alloc_counter.hpp"
#include "control/laws/builtin_laws.hpp"  // control::laws::joint_vector
#include "lab_scenario.hpp"
#include "planar_arm.hpp"
#include "planar_arm_rk4.hpp"
#include "runfolder/schema.hpp"
#include "control/inputs/builtin_inputs.hpp"
#include "control/inputs/input_registry.hpp"

namespace lab {
namespace {

namespace control = teleop::control;

constexpr double kTs = 1e-3;  // [s]: the controller's 1 kHz period
constexpr const char* kWhere = "lab_arm.yaml: services.controller.control";

JointVector joints(double a, double b) {
  JointVector v(2);
  v << a, b;
  return v;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(FirstOrderLowPass, AStepDecaysWithThePoleExpOfMinusTwoPiFcTs) {
  FirstOrderLowPass filter(30.0, kTs, 1);
  const double pole = std::exp(-2.0 * std::numbers::pi * 30.0 * kTs);  // 0.8282
  EXPECT_NEAR(filter.pole(), pole, 1e-15);
  EXPECT_EQ(filter.update(JointVector::Zero(1))(0), 0.0);  // starts at its first input
  const JointVector one = JointVector::Ones(1);
  for (int k = 1; k <= 50; ++k) {
    // The unit step's response is 1 - p^k: its error shrinks by the pole each sample.
    EXPECT_NEAR(filter.update(one)(0), 1.0 - std::pow(pole, k), 1e-14) << "sample " << k;
  }
  EXPECT_NEAR(filter.output()(0), 1.0, 1e-4);
}

TEST(FirstOrderLowPass, PassesDcAndHalvesThePowerAtTheCutOff) {
  constexpr double fc = 30.0;
  FirstOrderLowPass filter(fc, kTs, 2);
  double peak = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double x = std::sin(2.0 * std::numbers::pi * fc * k * kTs);
    const JointVector& y = filter.update(joints(x, 2.0));
    if (k < 1000) continue;  // the transient
    peak = std::max(peak, y(0));
    EXPECT_NEAR(y(1), 2.0, 1e-12);
  }
  // |H| at fc is 1/sqrt(2) for the continuous filter; the sampled one is within 1 % at fc = Fs / 33.
  EXPECT_NEAR(peak, 1.0 / std::sqrt(2.0), 0.01 / std::sqrt(2.0));
}

TEST(FirstOrderLowPass, RefusesACutOffAtOrAboveNyquistOrNotPositive) {
  EXPECT_THROW(FirstOrderLowPass(500.0, kTs, 2), std::invalid_argument);
  EXPECT_THROW(FirstOrderLowPass(0.0, kTs, 2), std::invalid_argument);
  EXPECT_THROW(FirstOrderLowPass(30.0, 0.0, 2), std::invalid_argument);
  EXPECT_NO_THROW(FirstOrderLowPass(499.0, kTs, 2));
}

class FilteredPd : public ::testing::Test {
 protected:
  PlanarArmModel model;
  FilteredPdLaw law{model, joints(40.0, 10.0), joints(4.4, 0.9), 30.0, kTs};
};

TEST_F(FilteredPd, ComputesPdPlusGravityOnTheFilteredVelocity) {
  const JointVector q = joints(-0.8, 1.2), qd = joints(-0.55, 1.45), dqd = joints(0.1, 0.0);
  const JointVector dq1 = joints(0.2, -0.1), dq2 = joints(1.0, 0.5);
  bool clipped = true;
  JointVector tau = law.compute(q, dq1, qd, dqd, clipped);
  // The first sample: the filter starts at the measured velocity.
  JointVector expected = model.gravity(q) + joints(40.0, 10.0).cwiseProduct(qd - q) + joints(4.4, 0.9).cwiseProduct(dqd - dq1);
  EXPECT_LT((tau - expected).norm(), 1e-12);
  EXPECT_FALSE(clipped);
  // The second: dq_f = p dq1 + (1 - p) dq2, not dq2.
  const double p = law.filter().pole();
  const JointVector dq_f = p * dq1 + (1.0 - p) * dq2;
  tau = law.compute(q, dq2, qd, dqd, clipped);
  expected = model.gravity(q) + joints(40.0, 10.0).cwiseProduct(qd - q) + joints(4.4, 0.9).cwiseProduct(dqd - dq_f);
  EXPECT_LT((tau - expected).norm(), 1e-12);
  JointVector logged;
  law.csv_values(logged);
  EXPECT_LT((logged - dq_f).norm(), 1e-15);
  EXPECT_EQ(law.csv_columns(), (std::vector<std::string>{"dq_filtered0", "dq_filtered1"}));
}

TEST_F(FilteredPd, SaysClippedWhenATorqueExceedsItsLimit) {
  bool clipped = false;
  (void)law.compute(joints(-0.8, 1.2), JointVector::Zero(2), joints(0.0, 1.2), JointVector::Zero(2), clipped);
  EXPECT_TRUE(clipped);  // 40 N m/rad x 0.8 rad = 32 N m > 16 N m
}

TEST_F(FilteredPd, ComputeAndCsvValuesDoNotAllocate) {
  JointVector out(2);
  bool clipped = false;
  double sink = 0.0;
  const long before = test::heap_allocations();
  for (int k = 0; k < 1000; ++k) {
    sink += law.compute(joints(-0.8, 1.2), joints(0.01 * k, 0.0), joints(-0.55, 1.45), JointVector::Zero(2), clipped).sum();
    law.csv_values(out);
    sink += out.sum();
  }
  EXPECT_EQ(test::heap_allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(FilteredPdSection, TheLabScenarioIsReadBuiltAndLoggedLikeABuiltInLaw) {
  const auto scenario = test::load(test::lab_arm_text());
  const auto& section = scenario.service("controller").controller().control;
  ASSERT_EQ(section.name, "filtered_pd");
  const auto* settings = dynamic_cast<const FilteredPdSettings*>(section.settings.get());
  ASSERT_NE(settings, nullptr);
  EXPECT_EQ(settings->kp_nm_per_rad, (std::vector<double>{40, 10}));
  EXPECT_EQ(settings->kd_nms_per_rad, (std::vector<double>{4.4, 0.9}));
  EXPECT_EQ(settings->velocity_cutoff_hz, 30.0);
  const auto entry = control::law_registry().find("filtered_pd");
  ASSERT_NE(entry, nullptr);
  EXPECT_FALSE(entry->runs_in_station);
  EXPECT_FALSE(entry->supports_predictor);
  const PlanarArmModel model;
  const auto law = control::build_law(section, model, kTs, kWhere);
  EXPECT_EQ(law->name(), "filtered_pd");
  EXPECT_FALSE(law->supports_predictor());
  // Its columns: declared once in the entry, the same as the built law's.
  std::vector<std::string> declared;
  for (const auto& c : teleop::runfolder::expand(control::law_columns("filtered_pd"), 2)) declared.push_back(c.name);
  EXPECT_EQ(declared, law->csv_columns());
  nlohmann::json design;
  law->report(design);
  EXPECT_NEAR(design["filter_pole"].get<double>(), std::exp(-2.0 * std::numbers::pi * 30.0 * kTs), 1e-15);
  ASSERT_EQ(law->startup_log().size(), 2u);
  EXPECT_TRUE(contains(law->startup_log()[1], "fc = 30 Hz")) << law->startup_log()[1];
}

TEST(FilteredPdSection, RefusalsNameFileFieldAndValue) {
  const std::string kp = "      kp: [40, 10]", kd = "      kd: [4.4, 0.9]", fc = "      velocity_cutoff_hz: 30";
  std::string e = test::load_error(test::edited(kp, "      kp: [-1, 10]"));
  EXPECT_TRUE(contains(e, LAB_ARM_YAML)) << e;
  EXPECT_TRUE(contains(e, "services.controller.control.kp[0]")) << e;
  EXPECT_TRUE(contains(e, "'-1'")) << e;
  e = test::load_error(test::edited(kp, "      kp: [40, 10, 10]"));
  EXPECT_TRUE(contains(e, "services.controller.control.kp: must have one entry per joint (2) (got '[40, 10, 10]')")) << e;
  e = test::load_error(test::edited(kd, "      kd: [4.4]"));
  EXPECT_TRUE(contains(e, "services.controller.control.kd: must have one entry per joint (2)")) << e;
  EXPECT_TRUE(contains(e, "'[4.4]'")) << e;
  e = test::load_error(test::edited(kd, "      kd: [4.4, .nan]"));
  EXPECT_TRUE(contains(e, "services.controller.control.kd[1]: must be finite")) << e;
  e = test::load_error(test::edited(fc, "      velocity_cutoff_hz: 0"));
  EXPECT_TRUE(contains(e, "services.controller.control.velocity_cutoff_hz: must be > 0 Hz (got '0')")) << e;
  e = test::load_error(test::edited(fc, fc + "\n      settling_time_s: 0.3"));  // another law's key
  EXPECT_TRUE(contains(e, "services.controller.control.settling_time_s: unknown key")) << e;
  const std::string fc_line = fc + " # [Hz], below the 500 Hz Nyquist frequency of the 1 kHz loop\n";
  e = test::load_error(test::edited(fc_line, ""));
  EXPECT_TRUE(contains(e, "services.controller.control.velocity_cutoff_hz: is required")) << e;
}

TEST(FilteredPdSection, ACutOffAboveNyquistIsRefusedAtLoadAndWhenTheLawIsBuilt) {
  // At load, against the controller's rate (1 kHz): what `teleop_launch --check` reports.
  const std::string e = test::load_error(test::edited("      velocity_cutoff_hz: 30", "      velocity_cutoff_hz: 600"));
  EXPECT_TRUE(contains(e, "services.controller.control.velocity_cutoff_hz: must be below the Nyquist frequency 0.5 / "
                          "Ts = 500 Hz")) << e;
  EXPECT_TRUE(contains(e, "(got '600')")) << e;
  // At 2 kHz the same cut-off loads; building it for a 1 kHz period is refused, naming where.
  auto text = test::edited("      velocity_cutoff_hz: 30", "      velocity_cutoff_hz: 600");
  text = test::edited("  controller:\n    kind: controller\n    robot: arm\n    rate_hz: 1000",
                      "  controller:\n    kind: controller\n    robot: arm\n    rate_hz: 2000", text);
  const auto scenario = test::load(text);
  const PlanarArmModel model;
  try {
    (void)control::build_law(scenario.service("controller").controller().control, model, kTs, kWhere);
    ADD_FAILURE() << "a 600 Hz cut-off was accepted at 1 kHz";
  } catch (const teleop::config::ScenarioError& error) {
    const std::string built = error.what();
    EXPECT_TRUE(contains(built, std::string(kWhere) + ".velocity_cutoff_hz: must be below the Nyquist frequency")) << built;
    EXPECT_TRUE(contains(built, "(got '600')")) << built;
  }
  EXPECT_NO_THROW((void)control::build_law(scenario.service("controller").controller().control, model, 0.5e-3, kWhere));
}

TEST(FilteredPdClosedLoop, TheArmSettlesOnTheScenariosStep) {
  // The scenario's loop without DDS: the law on the device with the scenario's friction, the torque
  // saturated as the controller does and applied one period late (the plant-controller hop).
  const auto scenario = test::load(test::lab_arm_text());
  const auto& step = teleop::control::settings_of<teleop::control::inputs::JointStepSettings>(
      *scenario.service("station").station().joint_reference);
  const PlanarArmModel model;
  const auto law = control::build_law(scenario.service("controller").controller().control, model, kTs, kWhere);
  PlanarArmRk4Device arm(model, nominal_friction());
  const JointVector start = teleop::control::laws::joint_vector(step.start_rad);
  const JointVector target = teleop::control::laws::joint_vector(step.target_rad);
  arm.set_state(start, JointVector::Zero(2));
  JointVector applied = model.gravity(start);
  double settled_at = -1.0, overshoot = 0.0;
  int clipped_ticks = 0;
  for (int k = 0; k < 4000; ++k) {
    const double t = k * kTs;
    const JointVector& qd = t < step.time_s ? start : target;
    bool clipped = false;
    const JointVector tau = model.saturate(law->compute(arm.q(), arm.dq(), qd, JointVector::Zero(2), clipped));
    clipped_ticks += clipped ? 1 : 0;
    arm.step(applied, kTs);
    applied = tau;
    if (t < step.time_s) continue;
    const JointVector progress = (arm.q() - start).cwiseQuotient(target - start);
    overshoot = std::max(overshoot, progress.maxCoeff() - 1.0);
    const bool in_band = ((progress.array() - 1.0).abs() <= 0.05).all();
    if (!in_band) settled_at = -1.0;
    else if (settled_at < 0.0) settled_at = t - step.time_s;
  }
  ASSERT_GE(settled_at, 0.0) << "not settled by the end, q = " << arm.q().transpose();
  EXPECT_LT(settled_at, 0.5);  // [s]: the gains aim at ~0.25 s
  EXPECT_LT(overshoot, 0.10);
  EXPECT_EQ(clipped_ticks, 0);  // the gains keep the step's torque inside the limits (lab_arm.yaml)
  EXPECT_LT((arm.q() - target).cwiseAbs().maxCoeff(), 0.01);  // [rad]: Coulomb friction leaves a little
  RecordProperty("settling_time_s", std::to_string(settled_at));
  RecordProperty("overshoot", std::to_string(overshoot));
}

}  // namespace
}  // namespace lab
