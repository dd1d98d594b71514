// Start-up designs of the controller service: design_state_feedback (pole placement, LQR, given gains,
// refusals) on the robot models, and the computed-torque gains with the exact settling factor.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

#include "control/computed_torque.hpp"
#include "control/state_feedback_design.hpp"
#include "error_of.hpp"  // tests/unit/common
#include "robots/robot_model.hpp"

namespace teleop::control {
namespace {

/// Message of the std::invalid_argument `fn` throws (a failure if it throws none).
template <class F>
std::string refusal(F&& fn) {
  const std::string msg = test::error_of(fn);
  EXPECT_FALSE(msg.empty()) << "expected std::invalid_argument";
  return msg;
}

// ------------------------------------------------------------------------------- computed torque gains

TEST(ComputedTorqueGains, SettlingFactorSolvesTheCriticallyDampedEnvelope) {
  const double x = critically_damped_settling_factor(0.05);
  std::printf("w ts for the 5 %% band: %.12f\n", x);
  EXPECT_NEAR(x, 4.7439, 5e-5);
  for (double band : {1e-4, 0.01, 0.02, 0.05, 0.1, 0.5, 0.7, 0.9, 0.999}) {
    const double xb = critically_damped_settling_factor(band);
    EXPECT_GT(xb, 0.0) << band;
    EXPECT_NEAR((1.0 + xb) * std::exp(-xb), band, 1e-15) << band;
  }
  EXPECT_THROW(critically_damped_settling_factor(0.0), std::invalid_argument);
  EXPECT_THROW(critically_damped_settling_factor(1.0), std::invalid_argument);
  EXPECT_THROW(critically_damped_settling_factor(std::nan("")), std::invalid_argument);
}

TEST(ComputedTorqueGains, CriticallyDampedGainsForTs) {
  const double ts = 0.5, w = critically_damped_settling_factor(0.02) / ts;
  const ComputedTorqueGains g = critically_damped_gains(3, ts, 0.02);
  ASSERT_EQ(g.kp.size(), 3);
  ASSERT_EQ(g.kd.size(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(g.kp(i), w * w);
    EXPECT_DOUBLE_EQ(g.kd(i), 2.0 * w);
  }
  EXPECT_THROW(critically_damped_gains(0, ts), std::invalid_argument);
  EXPECT_THROW(critically_damped_gains(3, 0.0), std::invalid_argument);
}

TEST(ComputedTorqueGains, LawIsTheInverseDynamicsOfTheCommandedAcceleration) {
  const auto model = robots::make_robot_model("phantom_premium");
  JointVector q(3), dq(3), qd(3), dqd(3), ddqd(3);
  q << 0.1, 0.2, -0.1;
  dq << 0.3, -0.2, 0.1;
  qd << 0.2, 0.1, 0.0;
  dqd << 0.0, 0.1, -0.2;
  ddqd << 1.0, -0.5, 0.2;
  const ComputedTorqueGains g = critically_damped_gains(3, 0.4);
  const JointVector v = ddqd + g.kp.cwiseProduct(qd - q) + g.kd.cwiseProduct(dqd - dq);
  const JointVector expected = model->mass_matrix(q) * v + model->coriolis_matrix(q, dq) * dq + model->gravity(q);
  EXPECT_LT((computed_torque(*model, g, q, dq, qd, dqd, ddqd) - expected).norm(), 1e-12);
}

// ------------------------------------------------------------------------------- state feedback design

class StateFeedbackDesignTest : public ::testing::Test {
 protected:
  StateFeedbackDesignTest() : model_(robots::make_robot_model("phantom_omni")) { q0_ << 0.1, 0.2, 0.1; }

  StateFeedbackDesignSpec pole_placement(PoleSetKind kind, double ts) const {
    StateFeedbackDesignSpec spec;
    spec.poles = {kind, ts, 0.3, 0.05};
    spec.q0 = q0_;
    return spec;
  }

  /// [A 0; -C 0] - [B; 0] K of the design.
  static MatrixXd closed_loop(const StateFeedbackDesign& d) {
    const LinearModel aug = augment_integral(d.plant.A, d.plant.B, position_selector(static_cast<int>(d.K.rows())));
    return aug.A - aug.B * d.K;
  }

  std::unique_ptr<robots::RobotModel> model_;
  Eigen::VectorXd q0_ = Eigen::VectorXd(3);
};

TEST_F(StateFeedbackDesignTest, PolePlacementAtTheOperatingPoint) {
  for (auto kind : {PoleSetKind::critically_damped, PoleSetKind::underdamped, PoleSetKind::exact_settling,
                    PoleSetKind::exact_underdamped}) {
    const auto spec = pole_placement(kind, 2.5);
    const StateFeedbackDesign d = design_state_feedback(*model_, spec, 1e-3);
    SCOPED_TRACE(describe(spec.poles));
    // The plant is the model's linearisation at rest at q0, held by G(q0).
    const JointVector q0 = q0_;
    EXPECT_EQ(d.q0, q0_);
    EXPECT_LT((d.tau0 - Eigen::VectorXd(model_->gravity(q0))).norm(), 1e-15);
    const LinearModel lin = linearize(*model_, q0, JointVector::Zero(3), model_->gravity(q0));
    EXPECT_LT((d.plant.A - lin.A).norm(), 1e-12);
    EXPECT_LT((d.plant.B - lin.B).norm(), 1e-12);
    ASSERT_EQ(d.K.rows(), 3);
    ASSERT_EQ(d.K.cols(), 9);
    // Nine closed-loop poles: the block three times (compared by characteristic polynomial, as
    // repeated eigenvalues are sensitive).
    EXPECT_EQ(d.block_poles, block_poles(spec.poles));
    VectorXcd want(9);
    want << d.block_poles, d.block_poles, d.block_poles;
    const VectorXd got_poly = poly(Eigen::EigenSolver<MatrixXd>(closed_loop(d), false).eigenvalues());
    const VectorXd want_poly = poly(want);
    EXPECT_LT(((got_poly - want_poly).array() / want_poly.array().abs().max(1.0)).abs().maxCoeff(), 1e-6);
    EXPECT_LT((poly(d.closed_loop_eigenvalues) - got_poly).norm() / got_poly.norm(), 1e-12);
    for (Eigen::Index i = 1; i < 9; ++i)  // sorted by real part
      EXPECT_LE(d.closed_loop_eigenvalues(i - 1).real(), d.closed_loop_eigenvalues(i).real());
    ASSERT_TRUE(d.predicted_settling_time_s && d.predicted_overshoot);
    EXPECT_DOUBLE_EQ(*d.predicted_settling_time_s, settling_time(d.block_poles, 0.05));
    EXPECT_DOUBLE_EQ(*d.predicted_overshoot, overshoot(d.block_poles));
    EXPECT_GT(d.discrete_spectral_radius, 0.9);  // slow poles: close to 1 at 1 kHz ...
    EXPECT_LT(d.discrete_spectral_radius, 1.0);  // ... but inside
    std::printf("%s: predicted settling %.4f s, overshoot %.4f, discrete spectral radius %.6f\n",
                describe(spec.poles).c_str(), *d.predicted_settling_time_s, *d.predicted_overshoot,
                d.discrete_spectral_radius);
  }
}

TEST_F(StateFeedbackDesignTest, EveryRobotModelAtItsMidPosture) {
  // B = H^-1 spans decades between models (the Omni's ~1e3): the design must not depend on the scale.
  for (const auto& name : robots::known_robot_models()) {
    SCOPED_TRACE(name);
    const auto model = robots::make_robot_model(name);
    auto spec = pole_placement(PoleSetKind::exact_settling, 1.0);
    spec.q0 = 0.5 * (model->limits().q_min + model->limits().q_max);
    const StateFeedbackDesign d = design_state_feedback(*model, spec, 1e-3);
    const auto dof = model->dof();
    VectorXcd want(3 * dof);
    for (int j = 0; j < dof; ++j) want.segment(3 * j, 3) = d.block_poles;
    const VectorXd got = poly(d.closed_loop_eigenvalues), expected = poly(want);
    EXPECT_LT(((got - expected).array() / expected.array().abs().max(1.0)).abs().maxCoeff(), 1e-6);
  }
}

TEST_F(StateFeedbackDesignTest, FeedbackConfigRunsTheDesign) {
  const StateFeedbackDesign d =
      design_state_feedback(*model_, pole_placement(PoleSetKind::critically_damped, 2.5), 1e-3);
  const Eigen::VectorXd tau_max = model_->limits().tau_max;
  const DiscreteStateFeedbackConfig c = feedback_config(d, 1e-3, tau_max);
  EXPECT_EQ(c.K, d.K);
  EXPECT_EQ(c.sample_time_s, 1e-3);
  EXPECT_EQ(c.q0, d.q0);
  EXPECT_EQ(c.tau0, d.tau0);
  ASSERT_TRUE(c.tau_max.has_value());
  EXPECT_EQ(*c.tau_max, tau_max);
  EXPECT_NO_THROW(DiscreteStateFeedback{c});
}

TEST_F(StateFeedbackDesignTest, LqrOnTheAugmentedPlant) {
  StateFeedbackDesignSpec spec;
  spec.method = DesignMethod::lqr;
  spec.lqr = {Eigen::VectorXd::Constant(3, 100.0), Eigen::VectorXd::Constant(3, 1.0),
              Eigen::VectorXd::Constant(3, 500.0), Eigen::VectorXd::Constant(3, 1e3)};
  spec.q0 = q0_;
  const StateFeedbackDesign d = design_state_feedback(*model_, spec, 1e-3);
  const LinearModel aug = augment_integral(d.plant.A, d.plant.B, position_selector(3));
  VectorXd q(9);
  q << spec.lqr.q_position, spec.lqr.q_velocity, spec.lqr.q_integral;
  const LqrResult ref = lqr(aug.A, aug.B, q.asDiagonal().toDenseMatrix(), spec.lqr.r.asDiagonal().toDenseMatrix());
  EXPECT_LT((d.K - ref.K).norm(), 1e-12 * ref.K.norm());
  EXPECT_LT(d.closed_loop_eigenvalues.real().maxCoeff(), 0.0);
  EXPECT_LT(d.discrete_spectral_radius, 1.0);
  EXPECT_EQ(d.block_poles.size(), 0);
  EXPECT_FALSE(d.predicted_settling_time_s.has_value());  // no block: no decoupled prediction
  const nlohmann::json j = to_json(d);
  EXPECT_TRUE(j["predicted_settling_time_s"].is_null());
  EXPECT_EQ(j["K"].size(), 3u);
  EXPECT_EQ(j["K"][0].size(), 9u);
  EXPECT_EQ(j["poles"].size(), 9u);
  EXPECT_EQ(j["poles"][0].size(), 2u);  // [re, im]

  spec.lqr.r = Eigen::VectorXd::Constant(2, 1.0);
  EXPECT_NE(refusal([&] { design_state_feedback(*model_, spec, 1e-3); }).find("lqr.r needs one entry per joint (3)"),
            std::string::npos);
  spec.lqr.r = Eigen::VectorXd::Zero(3);
  EXPECT_NE(refusal([&] { design_state_feedback(*model_, spec, 1e-3); }).find("lqr.r entries must be > 0"),
            std::string::npos);
}

TEST_F(StateFeedbackDesignTest, GivenGainsAreCheckedNotDesigned) {
  const StateFeedbackDesign placed =
      design_state_feedback(*model_, pole_placement(PoleSetKind::critically_damped, 2.5), 1e-3);
  StateFeedbackDesignSpec spec;
  spec.method = DesignMethod::given;
  spec.gains = placed.K;
  spec.q0 = q0_;
  const StateFeedbackDesign given = design_state_feedback(*model_, spec, 1e-3);
  EXPECT_EQ(given.K, placed.K);
  EXPECT_LT((poly(given.closed_loop_eigenvalues) - poly(placed.closed_loop_eigenvalues)).norm(), 1e-9);
  EXPECT_FALSE(given.predicted_settling_time_s.has_value());

  spec.gains = -placed.K;  // positive feedback
  EXPECT_NE(
      refusal([&] { design_state_feedback(*model_, spec, 1e-3); }).find("closed loop of the linearisation is unstable"),
      std::string::npos);
  spec.gains = placed.K.leftCols(6);
  EXPECT_NE(refusal([&] { design_state_feedback(*model_, spec, 1e-3); }).find("dof x 3 dof = 3 x 9, got 3 x 6"),
            std::string::npos);
}

TEST_F(StateFeedbackDesignTest, PolesTooFastForTheLoopRateAreRefused) {
  // ts = 10 ms: the third pole at 12 * 4.73 / 0.01 = 5676 1/s is far beyond a 1 kHz loop, though the
  // continuous design is fine; at 20 kHz the same design runs.
  const auto spec = pole_placement(PoleSetKind::critically_damped, 0.01);
  const std::string msg = refusal([&] { design_state_feedback(*model_, spec, 1e-3); });
  std::printf("%s\n", msg.c_str());
  EXPECT_NE(msg.find("unstable at Ts = 0.001"), std::string::npos) << msg;
  EXPECT_NE(msg.find("too fast for the loop rate"), std::string::npos) << msg;
  EXPECT_LT(design_state_feedback(*model_, spec, 5e-5).discrete_spectral_radius, 1.0);
}

TEST_F(StateFeedbackDesignTest, UncontrollablePlantIsRefusedNamingTheModes) {
  // Joint 3 has no actuator: its double integrator cannot be moved.
  LinearModel plant{MatrixXd::Zero(6, 6), MatrixXd::Zero(6, 3)};
  plant.A.topRightCorner(3, 3).setIdentity();
  plant.B(3, 0) = plant.B(4, 1) = 1.0;
  const std::string msg =
      refusal([&] { design_state_feedback(plant, pole_placement(PoleSetKind::critically_damped, 2.5), 1e-3); });
  std::printf("%s\n", msg.c_str());
  EXPECT_NE(msg.find("not controllable"), std::string::npos) << msg;
  EXPECT_NE(msg.find("uncontrollable mode"), std::string::npos) << msg;
}

TEST_F(StateFeedbackDesignTest, BadSizesAndSampleTime) {
  auto spec = pole_placement(PoleSetKind::critically_damped, 2.5);
  EXPECT_NE(refusal([&] { design_state_feedback(*model_, spec, 0.0); }).find("Ts must be > 0"), std::string::npos);
  spec.q0 = Eigen::VectorXd::Zero(2);
  EXPECT_NE(
      refusal([&] { design_state_feedback(*model_, spec, 1e-3); }).find("operating point needs one entry per joint"),
      std::string::npos);
  EXPECT_NE(refusal([&] {
              design_state_feedback(LinearModel{MatrixXd::Zero(4, 4), MatrixXd::Zero(4, 1)}, spec, 1e-3);
            }).find("x = [q; dq]"),
            std::string::npos);
}

}  // namespace
}  // namespace teleop::control
