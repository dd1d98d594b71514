// Control building blocks: reference generators (circle, step, CSV replay), the PD+G law and the
// task-to-joint mapping, each checked against an identity rather than golden numbers alone.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "control/pd_gravity.hpp"
#include "control/reference.hpp"
#include "control/task_to_joint.hpp"
#include "robots/robot_model.hpp"
#include "temp_dir.hpp"  // tests/unit/common

namespace teleop::control {
namespace {

using teleop::test::TempDir;

/// Central difference of the position of a reference at t [m/s].
Vector3 fd_velocity(const ReferenceGenerator& r, double t, double h = 1e-6) {
  return (r.sample(t + h).position - r.sample(t - h).position) / (2 * h);
}

// ------------------------------------------------------------------------------- circle

TEST(CircleReference, PositionOnTheCircleOfEq41) {
  const Vector3 c(0.01, -0.02, 0.03);
  const double r = 0.035, period = 6.0;
  CircleReference ref(c, r, period, "xz");
  EXPECT_TRUE(ref.sample(0.0).position.isApprox(c + Vector3(r, 0, 0), 1e-15));
  EXPECT_NEAR((ref.sample(period / 4).position - (c + Vector3(0, 0, r))).norm(), 0.0, 1e-15);
  EXPECT_NEAR((ref.sample(period / 2).position - (c + Vector3(-r, 0, 0))).norm(), 0.0, 1e-15);
  EXPECT_NEAR((ref.sample(period).position - ref.sample(0).position).norm(), 0.0, 1e-15);  // periodic
  for (double t = 0; t < 12; t += 0.37) {
    const auto p = ref.sample(t).position;
    EXPECT_NEAR((p - c).norm(), r, 1e-15) << t;
    EXPECT_NEAR(p.y(), c.y(), 1e-15) << t;  // stays in the x-z plane through c
  }
}

TEST(CircleReference, VelocityIsTheDerivativeOfPosition) {
  for (const char* plane : {"xz", "xy", "yz"}) {
    CircleReference ref(Vector3(0.0, 0.01, -0.01), 0.035, 6.0, plane);
    for (double t = 0; t < 7; t += 0.29) {
      const auto v = ref.sample(t).velocity;
      EXPECT_NEAR((v - fd_velocity(ref, t)).norm(), 0.0, 1e-8) << plane << " t " << t;
      EXPECT_NEAR(v.norm(), 0.035 * 2 * M_PI / 6.0, 1e-15);  // constant speed r w
    }
  }
}

TEST(CircleReference, PlanesUseTheirAxes) {
  CircleReference xy(Vector3::Zero(), 1.0, 4.0, "xy");
  EXPECT_TRUE(xy.sample(1.0).position.isApprox(Vector3(0, 1, 0), 1e-12));
  CircleReference yz(Vector3::Zero(), 1.0, 4.0, "yz");
  EXPECT_TRUE(yz.sample(0.0).position.isApprox(Vector3(0, 1, 0), 1e-12));
  EXPECT_TRUE(yz.sample(1.0).position.isApprox(Vector3(0, 0, 1), 1e-12));
}

TEST(CircleReference, RejectsBadArguments) {
  EXPECT_THROW(CircleReference(Vector3::Zero(), 0.035, 6.0, "zx"), std::invalid_argument);
  EXPECT_THROW(CircleReference(Vector3::Zero(), 0.0, 6.0, "xz"), std::invalid_argument);
  EXPECT_THROW(CircleReference(Vector3::Zero(), 0.035, -1.0, "xz"), std::invalid_argument);
}

// ------------------------------------------------------------------------------- step

TEST(StepReference, SwitchesAtItsTime) {
  const Vector3 a(0.01, 0.02, 0.03), b(-0.01, 0.0, 0.05);
  StepReference ref(a, b, 1.5);
  EXPECT_EQ(ref.sample(0.0).position, a);
  EXPECT_EQ(ref.sample(1.4999).position, a);
  EXPECT_EQ(ref.sample(1.5).position, b);
  EXPECT_EQ(ref.sample(100.0).position, b);
  for (double t : {0.0, 1.5, 3.0}) EXPECT_EQ(ref.sample(t).velocity, Vector3::Zero());
}

// ------------------------------------------------------------------------------- CSV

TEST(CsvReference, InterpolatesLinearlyWithSlopeAsVelocity) {
  TempDir dir;
  const auto file = dir.write("ref.csv", "t_s,x,y,z\n0,0,0,0\n1,0.01,0.02,-0.01\n3,0.03,0.02,0.01\n");
  CsvReference ref(file);
  EXPECT_TRUE(ref.sample(0.5).position.isApprox(Vector3(0.005, 0.01, -0.005), 1e-14));
  EXPECT_TRUE(ref.sample(0.5).velocity.isApprox(Vector3(0.01, 0.02, -0.01), 1e-12));
  EXPECT_NEAR((ref.sample(2.0).position - Vector3(0.02, 0.02, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((ref.sample(2.0).velocity - Vector3(0.01, 0.0, 0.01)).norm(), 0.0, 1e-15);
  // Breakpoints are hit exactly.
  EXPECT_NEAR((ref.sample(1.0).position - Vector3(0.01, 0.02, -0.01)).norm(), 0.0, 1e-15);
  // Inside a segment the velocity equals the finite difference of the position.
  for (double t : {0.25, 0.75, 1.3, 2.9}) EXPECT_NEAR((ref.sample(t).velocity - fd_velocity(ref, t)).norm(), 0.0, 1e-8);
}

TEST(CsvReference, HeldAtBothEnds) {
  TempDir dir;
  const auto file = dir.write("ref.csv", "t_s,x,y,z\n0.5,0.01,0.02,0.03\n1.5,0.02,0.02,0.03\n");
  CsvReference ref(file);
  EXPECT_EQ(ref.sample(0.0).position, Vector3(0.01, 0.02, 0.03));
  EXPECT_EQ(ref.sample(0.0).velocity, Vector3::Zero());
  EXPECT_EQ(ref.sample(10.0).position, Vector3(0.02, 0.02, 0.03));
  EXPECT_EQ(ref.sample(10.0).velocity, Vector3::Zero());
}

TEST(CsvReference, SingleRowIsConstant) {
  TempDir dir;
  CsvReference ref(dir.write("ref.csv", "t_s,x,y,z\n0,0.1,0.2,0.3\n"));
  EXPECT_EQ(ref.sample(-1).position, Vector3(0.1, 0.2, 0.3));
  EXPECT_EQ(ref.sample(5).position, Vector3(0.1, 0.2, 0.3));
}

/// The runtime_error message of loading `text` as a reference CSV.
std::string csv_error(const TempDir& dir, const std::string& text) {
  const auto file = dir.write("bad.csv", text);
  try {
    CsvReference ref(file);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

TEST(CsvReference, BadRowsNameFileAndLine) {
  TempDir dir;
  const std::string file = (dir.path() / "bad.csv").string();
  auto msg = csv_error(dir, "t_s,x,y,z\n0,0,0,0\n1,abc,0,0\n");
  EXPECT_NE(msg.find(file + ":3:"), std::string::npos) << msg;
  msg = csv_error(dir, "t_s,x,y,z\n0,0,0,0\n1,0,0\n");  // missing column
  EXPECT_NE(msg.find(file + ":3:"), std::string::npos) << msg;
  msg = csv_error(dir, "t_s,x,y,z\n0,0,0,0\n1,0,0,0\n1,0,0,0\n");  // t not increasing
  EXPECT_NE(msg.find(file + ":4:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("increase"), std::string::npos) << msg;
  msg = csv_error(dir, "t_s,x,y,z\n0,0,0,0\n\n2,0,0,inf\n");  // blank lines still count
  EXPECT_NE(msg.find(file + ":4:"), std::string::npos) << msg;
  msg = csv_error(dir, "t_s,x,y,z\n");
  EXPECT_NE(msg.find(file), std::string::npos) << msg;
  EXPECT_NE(msg.find("no rows"), std::string::npos) << msg;
}

TEST(CsvReference, RowsWithOtherThanFourFieldsAreRejected) {
  // "t_s,x,y,z": an empty cell must not shift the next values into its column, and neither extra
  // fields nor trailing characters may be dropped silently.
  TempDir dir;
  const std::string file = (dir.path() / "bad.csv").string();
  auto msg = csv_error(dir, "t_s,x,y,z\n0,0,0,0\n1,,0.02,0.03,0.04\n");  // would read as (0.02, 0.03, 0.04)
  EXPECT_NE(msg.find(file + ":3:"), std::string::npos) << msg;
  msg = csv_error(dir, "t_s,x,y,z\n0,0,0,0\n1,0.01,0.02,0.03,0.04\n");
  EXPECT_NE(msg.find(file + ":3:"), std::string::npos) << msg;
  msg = csv_error(dir, "t_s,x,y,z\n0,0,0,0\n1,0.01,0.02,0.03abc\n");
  EXPECT_NE(msg.find(file + ":3:"), std::string::npos) << msg;
}

TEST(CsvReference, MissingFileNamesIt) {
  TempDir dir;
  try {
    CsvReference ref(dir.path() / "absent.csv");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir.path() / "absent.csv").string()), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------------------- PD+G

TEST(PdGravity, LiteralAndTrackingForms) {
  PdGains g{JointVector::Constant(3, 2.0), JointVector::Constant(3, 0.1)};
  JointVector q(3), dq(3), qd(3), dqd(3), grav(3);
  q << 0.1, -0.2, 0.3;
  dq << 1.0, 0.0, -1.0;
  qd << 0.2, -0.2, 0.0;
  dqd << 0.5, 0.5, 0.5;
  grav << 0.01, 0.02, 0.03;
  JointVector literal(3), tracking(3);
  for (int i = 0; i < 3; ++i) {
    literal(i) = 2.0 * (qd(i) - q(i)) - 0.1 * dq(i) + grav(i);
    tracking(i) = 2.0 * (qd(i) - q(i)) + 0.1 * (dqd(i) - dq(i)) + grav(i);
  }
  EXPECT_TRUE(pd_gravity(PdForm::literal, g, q, dq, qd, dqd, grav).isApprox(literal, 1e-15));
  EXPECT_TRUE(pd_gravity(PdForm::tracking, g, q, dq, qd, dqd, grav).isApprox(tracking, 1e-15));
  // At the target and at rest, only gravity remains.
  EXPECT_EQ(pd_gravity(PdForm::tracking, g, q, JointVector::Zero(3), q, JointVector::Zero(3), grav), grav);
}

// ------------------------------------------------------------------------------- task_to_joint

class TaskToJoint : public ::testing::TestWithParam<const char*> {};

TEST_P(TaskToJoint, InvertsForwardKinematicsAndJacobian) {
  const auto model = robots::make_robot_model(GetParam());
  const auto& lim = model->limits();
  std::mt19937 rng(2024);
  int checked = 0;
  for (int k = 0; k < 200; ++k) {
    JointVector q(model->dof()), dq(model->dof());
    for (int i = 0; i < model->dof(); ++i) {
      std::uniform_real_distribution<double> u(lim.q_min(i) + 0.02, lim.q_max(i) - 0.02);
      q(i) = u(rng);
      dq(i) = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    }
    if (!model->inverse_kinematics(model->forward_kinematics(q))) continue;  // outside the IK branch
    ++checked;
    const TaskTarget target{model->forward_kinematics(q), model->jacobian(q) * dq};
    const auto joint = task_to_joint(*model, target);
    ASSERT_TRUE(joint.has_value()) << q.transpose();
    EXPECT_NEAR((model->forward_kinematics(joint->q) - target.position).norm(), 0.0, 1e-12) << q.transpose();
    EXPECT_NEAR((joint->q - q).norm(), 0.0, 1e-8) << q.transpose();
    // dq = J^-1 v, computed here by LU of the square Jacobian.
    const Eigen::Matrix3d j = model->jacobian(joint->q);
    const Eigen::Vector3d expected = j.fullPivLu().solve(target.velocity);
    EXPECT_NEAR((joint->dq - expected).norm(), 0.0, 1e-8 * (1 + expected.norm())) << q.transpose();
    EXPECT_NEAR((joint->dq - dq).norm(), 0.0, 1e-6) << q.transpose();
  }
  EXPECT_GE(checked, 150) << "most of the joint box must lie on the IK branch";
}

TEST_P(TaskToJoint, UnreachableTargetGivesNothing) {
  const auto model = robots::make_robot_model(GetParam());
  EXPECT_FALSE(task_to_joint(*model, TaskTarget{Vector3(1.0, 1.0, 1.0), Vector3::Zero()}).has_value());
}

INSTANTIATE_TEST_SUITE_P(Models, TaskToJoint, ::testing::Values("phantom_premium", "phantom_omni"));

}  // namespace
}  // namespace teleop::control
