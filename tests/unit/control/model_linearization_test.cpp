// linearize_named / teleop_linearize: the 4B-SPM at theta = 0 against seed 000's printed B, the
// serial robots against H^-1, and errors that name what is wrong. The command itself is run once.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <memory>
#include <string>

#include <Eigen/LU>

#include "control/model_linearization.hpp"
#include "robots/robot_model.hpp"

namespace teleop::control {
namespace {

TEST(ModelLinearization, Spm4bAtThetaZeroReproducesTheSeedsInputMatrix) {
  std::vector<double> tau;
  const auto lin = linearize_named("spm4b", {0, 0, 0}, {0, 0, 0}, tau);
  ASSERT_EQ(lin.A.rows(), 6);
  ASSERT_EQ(lin.B.cols(), 3);
  const double seed[3][3] = {{11.7701, 2.7854, 2.7854}, {2.7854, 11.7701, 2.7854}, {2.7854, 2.7854, 11.7701}};
  double worst = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) worst = std::max(worst, std::abs(lin.B(3 + i, j) - seed[i][j]));
  std::printf("[spm4b, theta = 0] max |B_lower - seed| = %.2e\n", worst);
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(lin.B.topRows(3).cwiseAbs().maxCoeff(), 1e-12);  // dq has no direct input
  // At rest without gravity the velocity block is zero: the seed's -0.025 diagonal is friction
  // its stated model does not have (issue 4).
  EXPECT_LT(lin.A.bottomRightCorner(3, 3).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((lin.A.topRightCorner(3, 3) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(tau, (std::vector<double>{0, 0, 0}));
}

TEST(ModelLinearization, SerialRobotInputMatrixIsTheInverseInertiaAndTauDefaultsToGravity) {
  std::vector<double> tau;
  const auto lin = linearize_named("phantom_omni", {0, 0.1, 0}, {0, 0, 0}, tau);
  const auto model = robots::make_robot_model("phantom_omni");
  JointVector q(3);
  q << 0, 0.1, 0;
  const Eigen::Matrix3d h_inv = Eigen::Matrix3d(model->mass_matrix(q)).inverse();
  EXPECT_LT((lin.B.bottomRows(3) - h_inv).cwiseAbs().maxCoeff(), 1e-6 * h_inv.cwiseAbs().maxCoeff());
  ASSERT_EQ(tau.size(), 3u);
  EXPECT_NEAR(tau[1], model->gravity(q)(1), 1e-15);
}

TEST(ModelLinearization, BadInputNamesTheProblem) {
  std::vector<double> tau;
  try {
    linearize_named("spm5", {0, 0, 0}, {0, 0, 0}, tau);
    ADD_FAILURE() << "unknown model accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown model 'spm5'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("spm4b"), std::string::npos) << e.what();
  }
  EXPECT_THROW(linearize_named("spm4b", {0, 0}, {0, 0, 0}, tau), std::invalid_argument);
  EXPECT_THROW(linearize_named("spm4b", {1.2, 1.2, 1.2}, {0, 0, 0}, tau), std::invalid_argument);  // no assembly
}

TEST(ModelLinearization, CommandPrintsJson) {
  const std::string cmd = (teleop::test_paths::bin_dir() / "teleop_linearize").string() + " --model spm4b --q 0,0,0 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  ASSERT_TRUE(pipe);
  std::string out;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe.get()) != nullptr) out += buf.data();
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["model"], "spm4b");
  EXPECT_EQ(j["n_states"], 6);
  EXPECT_NEAR(j["B"][3][0].get<double>(), 11.7701, 1e-3);
  EXPECT_NEAR(j["B"][4][0].get<double>(), 2.7854, 1e-3);
}

}  // namespace
}  // namespace teleop::control
