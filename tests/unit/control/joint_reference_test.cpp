// Joint-space reference generators of a station with `reference.space: joint`: step, ramp and CSV
// replay (values, velocities, ends, and every CSV error naming the file and the line).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "control/joint_reference.hpp"
#include "robots/robot_model.hpp"
#include "temp_dir.hpp"  // tests/unit/common

// Heap allocations of this test binary (tests/unit/common/alloc_counter.cpp replaces operator new).
long operator_new_calls();

namespace teleop::control {
namespace {

using teleop::test::TempDir;

JointVector joints(double a, double b, double c) {
  JointVector v(3);
  v << a, b, c;
  return v;
}

const robots::JointLimits& omni_limits() {
  static const auto model = robots::make_robot_model("phantom_omni");
  return model->limits();
}

// ------------------------------------------------------------------------------- step

TEST(StepJointReference, StartBeforeTheStepTimeTargetFromItOn) {
  const JointVector a = joints(0.0, 0.05, -0.05), b = joints(0.1, 0.1, -0.1);
  StepJointReference ref(a, b, 1.0);
  EXPECT_EQ(ref.dof(), 3);
  EXPECT_EQ(ref.sample(0.0).q, a);
  EXPECT_EQ(ref.sample(0.999).q, a);
  EXPECT_EQ(ref.sample(1.0).q, b);
  EXPECT_EQ(ref.sample(50.0).q, b);
  for (double t : {0.0, 1.0, 2.0}) EXPECT_EQ(ref.sample(t).dq, JointVector::Zero(3)) << t;
}

TEST(StepJointReference, StepAtZeroIsTheTargetFromTheStart) {
  StepJointReference ref(joints(0, 0, 0), joints(0.1, 0, 0), 0.0);
  EXPECT_EQ(ref.sample(0.0).q, joints(0.1, 0, 0));
}

TEST(StepJointReference, RejectsMismatchedSizes) {
  EXPECT_THROW(StepJointReference(joints(0, 0, 0), JointVector::Zero(2), 1.0), std::invalid_argument);
}

// ------------------------------------------------------------------------------- ramp

TEST(RampJointReference, LinearFromStartToTargetWithTheSlopeAsVelocity) {
  const JointVector a = joints(0.0, 0.1, -0.1), b = joints(0.2, -0.1, 0.1);
  const JointVector slope = (b - a) / 2.0;
  RampJointReference ref(a, b, 1.0, 2.0);
  EXPECT_EQ(ref.dof(), 3);
  // Before the ramp: the start, at rest.
  EXPECT_EQ(ref.sample(0.5).q, a);
  EXPECT_EQ(ref.sample(0.5).dq, JointVector::Zero(3));
  // Its start: still the start position, already moving.
  EXPECT_TRUE(ref.sample(1.0).q.isApprox(a, 1e-15));
  EXPECT_TRUE(ref.sample(1.0).dq.isApprox(slope, 1e-15));
  // The middle: halfway.
  EXPECT_TRUE(ref.sample(2.0).q.isApprox((a + b) / 2, 1e-14));
  EXPECT_TRUE(ref.sample(2.0).dq.isApprox(slope, 1e-15));
  EXPECT_TRUE(ref.sample(2.5).q.isApprox(a + 1.5 * slope, 1e-14));
  // Its end and after: exactly the target, at rest.
  EXPECT_EQ(ref.sample(3.0).q, b);
  EXPECT_EQ(ref.sample(3.0).dq, JointVector::Zero(3));
  EXPECT_EQ(ref.sample(100.0).q, b);
  EXPECT_EQ(ref.sample(100.0).dq, JointVector::Zero(3));
  // Inside, the velocity is the derivative of the position.
  for (double t : {1.2, 2.0, 2.9}) {
    const JointVector fd = (ref.sample(t + 1e-6).q - ref.sample(t - 1e-6).q) / 2e-6;
    EXPECT_NEAR((ref.sample(t).dq - fd).norm(), 0.0, 1e-8) << t;
  }
}

TEST(RampJointReference, RejectsNonPositiveDurationAndMismatchedSizes) {
  EXPECT_THROW(RampJointReference(joints(0, 0, 0), joints(0.1, 0, 0), 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(RampJointReference(joints(0, 0, 0), joints(0.1, 0, 0), 0.0, -1.0), std::invalid_argument);
  EXPECT_THROW(RampJointReference(joints(0, 0, 0), JointVector::Zero(2), 0.0, 1.0), std::invalid_argument);
}

// ------------------------------------------------------------------------------- CSV

TEST(CsvJointReference, InterpolatesLinearlyWithTheSegmentSlopeAsVelocity) {
  TempDir dir;
  CsvJointReference ref(dir.write("q.csv", "t_s,q0,q1,q2\n0,0,0,0\n1,0.1,0.2,-0.1\n3,0.3,0.2,0.1\n"),
                        omni_limits());
  EXPECT_EQ(ref.dof(), 3);
  EXPECT_TRUE(ref.sample(0.5).q.isApprox(joints(0.05, 0.1, -0.05), 1e-14));
  EXPECT_TRUE(ref.sample(0.5).dq.isApprox(joints(0.1, 0.2, -0.1), 1e-12));
  EXPECT_NEAR((ref.sample(2.0).q - joints(0.2, 0.2, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((ref.sample(2.0).dq - joints(0.1, 0.0, 0.1)).norm(), 0.0, 1e-15);
  // A breakpoint is hit exactly and starts the next segment.
  EXPECT_NEAR((ref.sample(1.0).q - joints(0.1, 0.2, -0.1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((ref.sample(1.0).dq - joints(0.1, 0.0, 0.1)).norm(), 0.0, 1e-15);
}

TEST(CsvJointReference, HeldAtBothEnds) {
  TempDir dir;
  CsvJointReference ref(dir.write("q.csv", "t_s,q0,q1,q2\n0.5,0.1,0,0\n1.5,0.2,0,0\n"), omni_limits());
  EXPECT_EQ(ref.sample(0.0).q, joints(0.1, 0, 0));
  EXPECT_EQ(ref.sample(0.0).dq, JointVector::Zero(3));
  EXPECT_EQ(ref.sample(1.5).q, joints(0.2, 0, 0));
  EXPECT_EQ(ref.sample(10.0).q, joints(0.2, 0, 0));
  EXPECT_EQ(ref.sample(10.0).dq, JointVector::Zero(3));
}

TEST(CsvJointReference, HeaderCellsMayCarryBlanks) {
  TempDir dir;
  CsvJointReference ref(dir.write("q.csv", "t_s, q0, q1, q2\r\n0,0.1,0,0\r\n"), omni_limits());
  EXPECT_EQ(ref.sample(1.0).q, joints(0.1, 0, 0));
}

/// The runtime_error message of loading `text` as a joint reference CSV of the Omni.
std::string csv_error(const TempDir& dir, const std::string& text) {
  const auto file = dir.write("bad.csv", text);
  try {
    CsvJointReference ref(file, omni_limits());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

TEST(CsvJointReference, ErrorsNameFileLineAndProblem) {
  TempDir dir;
  const std::string file = (dir.path() / "bad.csv").string();
  struct Case {
    const char* text;
    const char* where;    // ":<line>:" after the file name
    const char* problem;  // part of the message
  };
  const Case cases[] = {
      {"0,0,0,0\n1,0.1,0,0\n", ":1:", "expected the header row t_s,q0,q1,q2"},          // missing header
      {"t_s,x,y,z\n0,0,0,0\n", ":1:", "expected the header row t_s,q0,q1,q2"},           // task-space header
      {"t_s,q0,q1\n0,0,0\n", ":1:", "expected the header row t_s,q0,q1,q2"},             // one joint short
      {"", ":1:", "expected the header row"},                                            // empty file
      {"t_s,q0,q1,q2\n0,0,0,0\n1,0,0\n", ":3:", "expected 4 finite numbers t_s,q0,q1,q2"},      // too few
      {"t_s,q0,q1,q2\n0,0,0,0\n1,0,0,0,0\n", ":3:", "expected 4 finite numbers"},               // too many
      {"t_s,q0,q1,q2\n0,0,0,0\n1,,0,0,0\n", ":3:", "expected 4 finite numbers"},                // empty cell
      {"t_s,q0,q1,q2\n0,0,0,0\n1,0,0,0,\n", ":3:", "expected 4 finite numbers"},                // trailing comma
      {"t_s,q0,q1,q2\n0,0,0,0\n1,abc,0,0\n", ":3:", "expected 4 finite numbers"},               // non-numeric
      {"t_s,q0,q1,q2\n0,0,0,0\n1,0.1x,0,0\n", ":3:", "expected 4 finite numbers"},              // trailing garbage
      {"t_s,q0,q1,q2\n0,0,0,0\n\n2,0,0,nan\n", ":4:", "expected 4 finite numbers"},             // blank line counts
      {"t_s,q0,q1,q2\n0,0,0,0\n1,0,0,0\n1,0,0,0\n", ":4:", "t_s must increase"},                // equal t
      {"t_s,q0,q1,q2\n0,0,0,0\n2,0,0,0\n1,0,0,0\n", ":4:", "t_s must increase"},                // decreasing t
      {"t_s,q0,q1,q2\n0,0,0,0\n1,0,0.6,0\n", ":3:", "q1 = 0.6 is outside the joint limits [-0.3, 0.5]"},  // limits
  };
  for (const auto& c : cases) {
    const std::string msg = csv_error(dir, c.text);
    EXPECT_NE(msg.find(file + c.where), std::string::npos) << c.text << "\n-> " << msg;
    EXPECT_NE(msg.find(c.problem), std::string::npos) << c.text << "\n-> " << msg;
  }
  const std::string msg = csv_error(dir, "t_s,q0,q1,q2\n");
  EXPECT_NE(msg.find(file + ": reference CSV has no rows"), std::string::npos) << msg;
}

TEST(CsvJointReference, MissingFileNamesIt) {
  TempDir dir;
  try {
    CsvJointReference ref(dir.path() / "absent.csv", omni_limits());
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir.path() / "absent.csv").string()), std::string::npos) << e.what();
  }
}

TEST(JointReferenceGenerators, SamplingDoesNotAllocate) {
  // sample() runs once per station tick.
  TempDir dir;
  const StepJointReference step(joints(0, 0, 0), joints(0.1, 0, 0), 1.0);
  const RampJointReference ramp(joints(0, 0, 0), joints(0.1, 0, 0), 1.0, 2.0);
  const CsvJointReference csv(dir.write("q.csv", "t_s,q0,q1,q2\n0,0,0,0\n1,0.1,0,0\n2,0,0,0\n"), omni_limits());
  const JointReferenceGenerator* generators[] = {&step, &ramp, &csv};
  double sum = 0;
  const long before = operator_new_calls();
  for (const auto* g : generators)
    for (double t = 0; t < 4; t += 0.01) sum += g->sample(t).q.sum() + g->sample(t).dq.sum();
  EXPECT_EQ(operator_new_calls() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace teleop::control
