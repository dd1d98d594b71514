// Scenario fields of the controller's model-based laws and joint-space reference (docs/scenario.md):
// `law: state_feedback_integral` (pole placement, LQR or given gains), `law: computed_torque`, and
// `reference.space: joint`. Every bad input names its field.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "base_scenario.hpp"
#include "config/scenario.hpp"
#include "control/laws/builtin_laws.hpp"

namespace teleop::config {
namespace {

using test_data::edited;
using test_data::kBase;

const std::string kControllerLaw =
    "      law: pd_gravity_tracking\n      kp: [1.5, 1.5, 1.5]\n      kd: [0.04, 0.04, 0.04]\n";

/// kBase with the controller's control block body (6-space indented lines) replaced by `body`.
std::string with_control(const std::string& body, const std::string& base = kBase) {
  return edited(kControllerLaw, body, base);
}

const std::string kReference =
    "    reference:\n      topic: master/measured_cp\n      qos: control\n      scale: 1.0\n"
    "      offset_m: home\n";

/// kBase with the controller's reference block body replaced by `body`.
std::string with_reference(const std::string& body, const std::string& base = kBase) {
  return edited(kReference, "    reference:\n" + body, base);
}

const std::string kGains3x9 =
    "      gains: [[1, 0, 0, 0.1, 0, 0, -2, 0, 0], [0, 1, 0, 0, 0.1, 0, 0, -2, 0], [0, 0, 1, 0, 0, 0.1, 0, 0, -2]]\n";

using ControlLawConfigTest = test_data::ScenarioFileTest;
using control::laws::ComputedTorqueSettings;
using control::laws::StateFeedbackIntegralSettings;

/// The law's settings as the type its registry entry parses (std::bad_cast, failing the test, if not).
template <class S>
const S& settings_as(const ControlLawConfig& law) {
  return dynamic_cast<const S&>(*law.settings);
}
/// The design keys of a loaded `law: state_feedback_integral`.
const control::laws::StateFeedbackDesignConfig& design_of(const Scenario& s) {
  return settings_as<StateFeedbackIntegralSettings>(s.service("controller").controller().control).design;
}

// ------------------------------------------------------------------------------- valid files

TEST_F(ControlLawConfigTest, StateFeedbackPolePlacementKeys) {
  const Scenario s = load_scenario(write(with_control(
      "      law: state_feedback_integral\n      design: pole_placement\n      poles: exact_underdamped\n"
      "      settling_time_s: 2.5\n      overshoot: 0.3\n      band: 0.02\n      operating_point: [0.1, 0.2, 0.3]\n")));
  const auto& law = s.service("controller").controller().control;
  EXPECT_EQ(law.name, "state_feedback_integral");
  const auto& sf = settings_as<StateFeedbackIntegralSettings>(law).design;
  EXPECT_EQ(sf.design, control::DesignMethod::pole_placement);
  EXPECT_EQ(sf.poles, control::PoleSetKind::exact_underdamped);
  EXPECT_DOUBLE_EQ(sf.settling_time_s, 2.5);
  EXPECT_DOUBLE_EQ(sf.overshoot, 0.3);
  EXPECT_DOUBLE_EQ(sf.band, 0.02);
  EXPECT_EQ(sf.operating_point, (std::vector<double>{0.1, 0.2, 0.3}));
}

TEST_F(ControlLawConfigTest, StateFeedbackDefaults) {
  // Only ts: pole placement of the critically damped rule, 5 % band, at the robot's initial posture.
  auto text = with_control("      law: state_feedback_integral\n      settling_time_s: 1.5\n");
  text = edited("    model: phantom_omni\n    initial_q: [0, 0, 0]",
                "    model: phantom_omni\n    initial_q: [0.1, -0.1, 0.2]", text);
  const Scenario sf_s = load_scenario(write(text));
  const auto& sf = design_of(sf_s);
  EXPECT_EQ(sf.design, control::DesignMethod::pole_placement);
  EXPECT_EQ(sf.poles, control::PoleSetKind::critically_damped);
  EXPECT_DOUBLE_EQ(sf.settling_time_s, 1.5);
  EXPECT_DOUBLE_EQ(sf.overshoot, 0.0);
  EXPECT_DOUBLE_EQ(sf.band, 0.05);
  EXPECT_EQ(sf.operating_point, (std::vector<double>{0.1, -0.1, 0.2}));
}

TEST_F(ControlLawConfigTest, StateFeedbackLqrKeys) {
  const Scenario sf_s =
      load_scenario(write(with_control("      law: state_feedback_integral\n      design: lqr\n      lqr:\n"
                                       "        q_position: [100, 100, 100]\n        q_velocity: [1, 1, 1]\n"
                                       "        q_integral: [1000, 1000, 2000]\n        r: [10, 10, 20]\n")));
  const auto& sf = design_of(sf_s);
  EXPECT_EQ(sf.design, control::DesignMethod::lqr);
  EXPECT_EQ(sf.lqr_q_position, (std::vector<double>{100, 100, 100}));
  EXPECT_EQ(sf.lqr_q_velocity, (std::vector<double>{1, 1, 1}));
  EXPECT_EQ(sf.lqr_q_integral, (std::vector<double>{1000, 1000, 2000}));
  EXPECT_EQ(sf.lqr_r, (std::vector<double>{10, 10, 20}));
}

TEST_F(ControlLawConfigTest, StateFeedbackGivenGains) {
  const Scenario sf_s = load_scenario(
      write(with_control("      law: state_feedback_integral\n" + kGains3x9 + "      operating_point: [0, 0.1, 0]\n")));
  const auto& sf = design_of(sf_s);
  EXPECT_EQ(sf.design, control::DesignMethod::given);
  ASSERT_EQ(sf.gains.size(), 3u);
  for (const auto& row : sf.gains) EXPECT_EQ(row.size(), 9u);
  EXPECT_DOUBLE_EQ(sf.gains[1][4], 0.1);
  EXPECT_DOUBLE_EQ(sf.gains[2][8], -2.0);
  EXPECT_EQ(sf.operating_point, (std::vector<double>{0, 0.1, 0}));
}

TEST_F(ControlLawConfigTest, ComputedTorqueKeys) {
  const Scenario by_ts_s =
      load_scenario(write(with_control("      law: computed_torque\n      settling_time_s: 0.4\n")));
  const auto& by_ts = by_ts_s.service("controller").controller().control;
  EXPECT_EQ(by_ts.name, "computed_torque");
  const auto& ct = settings_as<ComputedTorqueSettings>(by_ts);
  EXPECT_DOUBLE_EQ(ct.settling_time_s, 0.4);
  EXPECT_DOUBLE_EQ(ct.band, 0.05);
  EXPECT_TRUE(ct.kp_per_s2.empty());

  const Scenario banded_s =
      load_scenario(write(with_control("      law: computed_torque\n      settling_time_s: 0.4\n"
                                       "      band: 0.02\n")));
  const auto& banded = settings_as<ComputedTorqueSettings>(banded_s.service("controller").controller().control);
  EXPECT_DOUBLE_EQ(banded.band, 0.02);

  const Scenario explicit_gains_s =
      load_scenario(write(with_control("      law: computed_torque\n      kp: [100, 200, 300]\n"
                                       "      kd: [20, 0, 30]\n")));
  const auto& explicit_gains =
      settings_as<ComputedTorqueSettings>(explicit_gains_s.service("controller").controller().control);
  EXPECT_DOUBLE_EQ(explicit_gains.settling_time_s, 0.0);
  EXPECT_EQ(explicit_gains.kp_per_s2, (std::vector<double>{100, 200, 300}));
  EXPECT_EQ(explicit_gains.kd_per_s, (std::vector<double>{20, 0, 30}));
}

TEST_F(ControlLawConfigTest, ReferenceSpace) {
  EXPECT_EQ(load_scenario(write(kBase)).service("controller").controller().reference_space,
            ControllerConfig::ReferenceSpace::task);
  // Any JointState topic that is written can be a joint-space reference (a joint station's
  // setpoint_js: tests/unit/config/joint_station_config_test.cpp), with its QoS checked.
  const Scenario s = load_scenario(write(with_reference("      space: joint\n      topic: master/measured_js\n")));
  const auto& c = s.service("controller").controller();
  EXPECT_EQ(c.reference_space, ControllerConfig::ReferenceSpace::joint);
  EXPECT_EQ(c.reference_in.topic, "master/measured_js");
  EXPECT_DOUBLE_EQ(c.reference_scale, 1.0);
  EXPECT_FALSE(c.reference_offset_home);
  // A topic nobody writes is refused, as for task-space references.
  expect_error(with_reference("      space: joint\n      topic: master/setpoint_js\n"),
               "services.controller.reference.topic", "no service of the scenario writes this topic", "master/setpoint_js");
  // Every law takes a joint-space reference.
  EXPECT_NO_THROW(
      load_scenario(write(with_control("      law: computed_torque\n      settling_time_s: 0.4\n",
                                       with_reference("      space: joint\n      topic: master/measured_js\n")))));
}

// ------------------------------------------------------------------------------- bad inputs

TEST_F(ControlLawConfigTest, UnknownLawListsTheModelBasedLaws) {
  const auto text = with_control("      law: lqg\n      kp: [1.5, 1.5, 1.5]\n      kd: [0.04, 0.04, 0.04]\n");
  expect_error(text, "services.controller.control.law",
               "unknown control law (known: pd_gravity_literal, "
               "pd_gravity_tracking, state_feedback_integral, computed_torque, linearized_integral, sliding_mode, "
               "kinematic_coupling)",
               "lqg");
}

TEST_F(ControlLawConfigTest, StationRunsPdGravityOnly) {
  expect_error(edited("      law: pd_gravity_tracking\n      kp: [1.0", "      law: computed_torque\n      kp: [1.0"),
               "services.station.control.law",
               "unknown control law of a station (known: pd_gravity_literal, pd_gravity_tracking, sliding_mode)", "computed_torque");
}

TEST_F(ControlLawConfigTest, UnknownPoleSetAndDesign) {
  expect_error(with_control("      law: state_feedback_integral\n      poles: butterworth\n      settling_time_s: 2\n"),
               "services.controller.control.poles",
               "unknown pole set (known: critically_damped, underdamped, exact_settling, exact_underdamped)",
               "butterworth");
  expect_error(with_control("      law: state_feedback_integral\n      design: h_infinity\n      settling_time_s: 2\n"),
               "services.controller.control.design", "unknown design (known: pole_placement, lqr)", "h_infinity");
}

TEST_F(ControlLawConfigTest, OvershootOnlyForTheUnderdampedSets) {
  expect_error(with_control("      law: state_feedback_integral\n      settling_time_s: 2\n      overshoot: 0.4\n"),
               "services.controller.control.overshoot",
               "applies to the underdamped pole sets only (poles is critically_damped)", "0.4");
  expect_error(
      with_control("      law: state_feedback_integral\n      poles: exact_settling\n      settling_time_s: 2\n"
                   "      overshoot: 0.4\n"),
      "services.controller.control.overshoot", "(poles is exact_settling)", "0.4");
  expect_error(with_control("      law: state_feedback_integral\n      poles: underdamped\n      settling_time_s: 2\n"),
               "services.controller.control.overshoot", "is required", "");
  expect_error(with_control("      law: state_feedback_integral\n      poles: underdamped\n      settling_time_s: 2\n"
                            "      overshoot: 1.2\n"),
               "services.controller.control.overshoot", "must be in (0, 1)", "1.2");
}

TEST_F(ControlLawConfigTest, SettlingTimeAndBand) {
  expect_error(with_control("      law: state_feedback_integral\n"), "services.controller.control.settling_time_s",
               "is required", "");
  expect_error(with_control("      law: state_feedback_integral\n      settling_time_s: 0\n"),
               "services.controller.control.settling_time_s", "must be in (0, 100] s", "0");
  expect_error(
      with_control("      law: state_feedback_integral\n      poles: exact_settling\n      settling_time_s: 2\n"
                   "      band: 1\n"),
      "services.controller.control.band", "must be in (0, 1)", "1");
}

TEST_F(ControlLawConfigTest, GainsOfTheWrongShape) {
  expect_error(with_control("      law: state_feedback_integral\n      gains: [[1, 0, 0, 0.1, 0, 0, -2, 0, 0]]\n"),
               "services.controller.control.gains", "must be a list of 3 rows (a 3 x 9 matrix)",
               "[[1, 0, 0, 0.1, 0, 0, -2, 0, 0]]");
  expect_error(with_control("      law: state_feedback_integral\n      gains: [[1, 2, 3], [4, 5, 6], [7, 8, 9]]\n"),
               "services.controller.control.gains[0]", "must be a list of 9 numbers (a 3 x 9 matrix)", "[1, 2, 3]");
  expect_error(with_control("      law: state_feedback_integral\n      gains: 3\n"),
               "services.controller.control.gains", "must be a list of 3 rows", "3");
  expect_error(with_control("      law: state_feedback_integral\n" +
                            edited("[0, 0, 1, 0, 0, 0.1, 0, 0, -2]", "[0, 0, 1, 0, 0, x, 0, 0, -2]", kGains3x9)),
               "services.controller.control.gains[2][5]", "must be a number", "x");
}

TEST_F(ControlLawConfigTest, DesignKeysWithGivenGains) {
  for (const std::string key : {"design: lqr", "poles: underdamped", "settling_time_s: 2", "overshoot: 0.4",
                                "band: 0.05", "lqr: {r: [1, 1, 1]}"}) {
    const std::string field = key.substr(0, key.find(':'));
    expect_error(with_control("      law: state_feedback_integral\n" + kGains3x9 + "      " + key + "\n"),
                 "services.controller.control." + field,
                 "not allowed with gains (the gains are given, nothing is designed)", "");
  }
}

TEST_F(ControlLawConfigTest, LqrAndPolePlacementKeysDoNotMix) {
  const std::string lqr =
      "      lqr: {q_position: [1, 1, 1], q_velocity: [0, 0, 0], q_integral: [1, 1, 1], r: [1, 1, 1]}\n";
  expect_error(with_control("      law: state_feedback_integral\n      settling_time_s: 2\n" + lqr),
               "services.controller.control.lqr", "applies to design: lqr only (design is pole_placement)", "");
  expect_error(with_control("      law: state_feedback_integral\n      design: lqr\n      settling_time_s: 2\n" + lqr),
               "services.controller.control.settling_time_s", "applies to design: pole_placement only (design is lqr)",
               "2");
  expect_error(with_control("      law: state_feedback_integral\n      design: lqr\n      poles: underdamped\n" + lqr),
               "services.controller.control.poles", "applies to design: pole_placement only", "underdamped");
  expect_error(with_control("      law: state_feedback_integral\n      design: lqr\n"),
               "services.controller.control.lqr", "is required", "");
}

TEST_F(ControlLawConfigTest, LqrWeights) {
  const auto lqr = [](const std::string& r) {
    return with_control(
        "      law: state_feedback_integral\n      design: lqr\n      lqr:\n        q_position: [1, 1, 1]\n"
        "        q_velocity: [0, 0, 0]\n        q_integral: [1, 1, 1]\n" +
        r);
  };
  expect_error(lqr("        r: [1, 1]\n"), "services.controller.control.lqr.r", "must have one entry per joint (3)",
               "[1, 1]");
  expect_error(lqr("        r: [1, 0, 1]\n"), "services.controller.control.lqr.r[1]", "must be in [1e-12, 1e12]", "0");
  expect_error(lqr("        r: [1, 1, 1]\n        q_pos: [1, 1, 1]\n"), "services.controller.control.lqr.q_pos",
               "unknown key", "q_pos");
  expect_error(
      edited("        q_velocity: [0, 0, 0]\n", "        q_velocity: [0, -1, 0]\n", lqr("        r: [1, 1, 1]\n")),
      "services.controller.control.lqr.q_velocity[1]", "must be in [0, 1e12]", "-1");
}

TEST_F(ControlLawConfigTest, OperatingPointInsideTheJointLimits) {
  expect_error(
      with_control("      law: state_feedback_integral\n      settling_time_s: 2\n      operating_point: [3, 0, 0]\n"),
      "services.controller.control.operating_point[0]", "outside the phantom_omni joint limits", "3");
  expect_error(
      with_control("      law: state_feedback_integral\n      settling_time_s: 2\n      operating_point: [0, 0]\n"),
      "services.controller.control.operating_point", "must have one entry per joint (3)", "[0, 0]");
}

TEST_F(ControlLawConfigTest, PdGainsAreNotKeysOfTheModelBasedLaws) {
  expect_error(with_control("      law: state_feedback_integral\n      settling_time_s: 2\n      kp: [1, 1, 1]\n"),
               "services.controller.control.kp", "unknown key", "kp");
  expect_error(with_control("      law: pd_gravity_tracking\n      kp: [1.5, 1.5, 1.5]\n      kd: [0.04, 0.04, 0.04]\n"
                            "      settling_time_s: 2\n"),
               "services.controller.control.settling_time_s", "unknown key", "settling_time_s");
}

TEST_F(ControlLawConfigTest, ComputedTorqueGainsEitherFromTsOrGiven) {
  expect_error(with_control("      law: computed_torque\n      settling_time_s: 0.4\n      kp: [1, 1, 1]\n"),
               "services.controller.control.kp", "not allowed with settling_time_s (the gains follow from it)",
               "[1, 1, 1]");
  expect_error(with_control("      law: computed_torque\n"), "services.controller.control.settling_time_s",
               "is required (or give kp and kd)", "");
  expect_error(with_control("      law: computed_torque\n      kp: [1, 1, 1]\n"), "services.controller.control.kd",
               "is required", "");
  expect_error(with_control("      law: computed_torque\n      kp: [1, 0, 1]\n      kd: [1, 1, 1]\n"),
               "services.controller.control.kp[1]", "must be in (0, 1e6] 1/s^2", "0");
  expect_error(with_control("      law: computed_torque\n      kp: [1, 1, 1]\n      kd: [1, 1, 1]\n      band: 0.02\n"),
               "services.controller.control.band", "applies with settling_time_s only", "0.02");
  expect_error(with_control("      law: computed_torque\n      settling_time_s: -1\n"),
               "services.controller.control.settling_time_s", "must be in (0, 100] s", "-1");
}

TEST_F(ControlLawConfigTest, JointSpaceReferenceTakesNoScaleOrOffset) {
  expect_error(with_reference("      space: joint\n      topic: master/measured_js\n      scale: 2\n"),
               "services.controller.reference.scale", "not allowed with space: joint (the reference is qd itself)",
               "2");
  expect_error(with_reference("      space: joint\n      topic: master/measured_js\n      offset_m: home\n"),
               "services.controller.reference.offset_m", "not allowed with space: joint", "home");
  expect_error(with_reference("      space: cartesian\n      topic: master/measured_cp\n"),
               "services.controller.reference.space", "unknown reference space (known: task, joint)", "cartesian");
}

TEST_F(ControlLawConfigTest, ReferenceOfTheWrongMessageType) {
  expect_error(with_reference("      space: joint\n      topic: master/measured_cp\n"),
               "services.controller.reference.topic",
               "reads JointState samples, but service 'station' writes TaskState on this topic", "master/measured_cp");
  expect_error(with_reference("      topic: master/measured_js\n"), "services.controller.reference.topic",
               "reads TaskState samples, but service 'station' writes JointState on this topic", "master/measured_js");
  // A written joint topic still has its QoS checked.
  expect_error(with_reference("      space: joint\n      topic: master/measured_js\n      qos: telemetry\n"),
               "services.controller.reference.qos", "reliability: the reader requests reliable, the writer offers best_effort", "telemetry");
}

TEST_F(ControlLawConfigTest, PredictorRunsWithPdGravityOnly) {
  auto text = with_control("      law: computed_torque\n      settling_time_s: 0.4\n");
  text = edited("      topic: slave/measured_js\n      qos: control\n",
                "      topic: slave/measured_js\n      qos: control\n    predictor:\n      horizon_s: 0.5\n", text);
  // The laws it runs with are named from the registry (their entries' supports_predictor).
  expect_error(text, "services.controller.predictor",
               "runs only with the laws built for it (pd_gravity_literal, pd_gravity_tracking), not with control.law",
               "computed_torque");
}

}  // namespace
}  // namespace teleop::config
