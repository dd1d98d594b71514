// Seed 003's mechanisms as robot models on their virtual chains and as simulated devices
// (robots/virtual_chain_models.hpp, robots/virtual_chain_devices.hpp). Identities: FK/IK round trips,
// J against central differences, J joint_rates = v, the loop closure kept while the chain moves, the
// platform's drift off the chain O(h^4), the Delta's fault at its legs' full stretch computed from
// its dimensions.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>

#include "robots/model_registry.hpp"
#include "robots/phantom_omni.hpp"
#include "robots/simulated_device.hpp"
#include "robots/virtual_chain_devices.hpp"
#include "robots/virtual_chain_models.hpp"
#include "test_util.hpp"

namespace teleop::robots::virtual_chain {
namespace {

constexpr double kPi = std::numbers::pi;

JointVector joints(double a, double b, double c) {
  JointVector v(3);
  v << a, b, c;
  return v;
}

/// Central differences of the tip, column by column [m/rad].
TaskJacobian jacobian_fd(const RobotModel& m, const JointVector& q, double h = 1e-6) {
  TaskJacobian j(3, 3);
  for (int i = 0; i < 3; ++i) {
    JointVector qp = q, qm = q;
    qp(i) += h;
    qm(i) -= h;
    j.col(i) = (m.forward_kinematics(qp) - m.forward_kinematics(qm)) / (2.0 * h);
  }
  return j;
}

/// Seeded tips in the chain's plane around `centre`, within `radius` [m].
std::vector<Vector3> plane_points(const Vector3& centre, const Vector3& a, const Vector3& b, double radius, int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-radius, radius);
  std::vector<Vector3> out;
  for (int k = 0; k < n; ++k) out.push_back(centre + u(rng) * a + u(rng) * b);
  return out;
}

const Vector3 kX = Vector3::UnitX(), kY = Vector3::UnitY(), kZ = Vector3::UnitZ();
const Vector3 kDeltaHome{0.0, 0.0, -0.25};

// ---- the models ----------------------------------------------------------------------------------

TEST(VirtualChainModels, ForwardOfInverseIsTheTipAndTheHeldAngleIsKept) {
  const ThreeRrrModel rrr;
  for (const Vector3& x : plane_points(Vector3::Zero(), kX, kY, 0.04, 50)) {
    const auto q = rrr.inverse_kinematics(x);
    ASSERT_TRUE(q) << x.transpose();
    EXPECT_LT((rrr.forward_kinematics(*q) - x).norm(), 1e-13);
    // The platform angle the chain sets is the held 0; the branch is the model's.
    EXPECT_NEAR(parallel::three_rrr::chain_forward(rrr.chain(), Eigen::Vector3d((*q)(0), (*q)(1), (*q)(2)))(2), 0.0,
                1e-13);
    EXPECT_GT(std::sin((*q)(1)), 0.0);
    EXPECT_TRUE(rrr.within_limits(*q));
  }
  EXPECT_FALSE(rrr.inverse_kinematics(Vector3(0.0, 0.0, 1e-6)));  // off the plane
  EXPECT_FALSE(rrr.inverse_kinematics(Vector3(1.0, 0.0, 0.0)));   // out of reach

  const Delta4Model delta;
  for (const Vector3& x : plane_points(kDeltaHome, kX, kZ, 0.08, 50)) {
    const auto q = delta.inverse_kinematics(x);
    ASSERT_TRUE(q) << x.transpose();
    EXPECT_LT((delta.forward_kinematics(*q) - x).norm(), 1e-13);
    EXPECT_NEAR(std::remainder((*q)(0) + (*q)(1) + (*q)(2) - delta.setup().chain_theta_p_rad, 2.0 * kPi), 0.0,
                1e-13);  // theta_p held
    EXPECT_TRUE(delta.within_limits(*q));
  }
  EXPECT_FALSE(delta.inverse_kinematics(Vector3(0.0, 1e-6, -0.25)));  // off the X-Z plane
  EXPECT_FALSE(delta.inverse_kinematics(Vector3(0.0, 0.0, -0.7)));    // out of reach
}

TEST(VirtualChainModels, JacobianMatchesCentralDifferencesAndJointRatesSolveJdqEqualsV) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-kPi, kPi), speed(-0.05, 0.05);
  const ThreeRrrModel rrr;
  const Delta4Model delta;
  double worst_fd = 0.0, worst_rates = 0.0;
  for (int k = 0; k < 100; ++k) {
    const JointVector q = joints(angle(rng), angle(rng), angle(rng));
    if (std::abs(std::sin(q(1))) < 0.1) continue;
    for (const RobotModel* m : {static_cast<const RobotModel*>(&rrr), static_cast<const RobotModel*>(&delta)}) {
      worst_fd = std::max(worst_fd, (m->jacobian(q) - jacobian_fd(*m, q)).cwiseAbs().maxCoeff());
    }
    // In the chain's plane: x-y for the 3RRR, x-z for the Delta.
    const Vector3 v_rrr(speed(rng), speed(rng), 0.0), v_delta(speed(rng), 0.0, speed(rng));
    const auto dq_rrr = rrr.joint_rates(q, v_rrr);
    const auto dq_delta = delta.joint_rates(q, v_delta);
    ASSERT_TRUE(dq_rrr && dq_delta);
    worst_rates = std::max({worst_rates, (rrr.jacobian(q) * *dq_rrr - v_rrr).norm(),
                            (delta.jacobian(q) * *dq_delta - v_delta).norm()});
    // The chain's last-link angle is held: its rate, the sum of the joint rates, is zero.
    EXPECT_NEAR(dq_rrr->sum(), 0.0, 1e-12);
    EXPECT_NEAR(dq_delta->sum(), 0.0, 1e-12);
  }
  std::printf("virtual chains: max |J - J_fd| %.2e m/rad, max |J joint_rates - v| %.2e m/s\n", worst_fd, worst_rates);
  EXPECT_LT(worst_fd, 1e-9);
  EXPECT_LT(worst_rates, 1e-14);
  // Out of the plane, or at the chain's singularity: no rates.
  EXPECT_FALSE(rrr.joint_rates(joints(0.1, 1.0, 0.2), Vector3(0.0, 0.0, 1e-3)));
  EXPECT_FALSE(delta.joint_rates(joints(0.1, 1.0, 0.2), Vector3(0.0, 1e-3, 0.0)));
  EXPECT_FALSE(rrr.joint_rates(joints(0.1, 0.0, 0.2), Vector3(1e-3, 0.0, 0.0)));
  EXPECT_FALSE(delta.joint_rates(joints(0.1, kPi, 0.2), Vector3(1e-3, 0.0, 0.0)));
}

TEST(VirtualChainModels, AreKinematicIdealVelocitySourcesWithRateLimits) {
  for (const char* name : {"three_rrr", "delta4"}) {
    const auto m = make_robot_model(name);
    const JointVector q = joints(0.3, 1.2, -0.4), dq = joints(0.2, -0.1, 0.3), u = joints(1.0, -2.0, 0.5);
    EXPECT_EQ(m->dof(), 3);
    EXPECT_EQ(m->mass_matrix(q), JointMatrix::Identity(3, 3)) << name;
    EXPECT_TRUE(m->coriolis_matrix(q, dq).isZero(0.0)) << name;
    EXPECT_TRUE(m->gravity(q).isZero(0.0)) << name;
    EXPECT_EQ(m->potential_energy(q), 0.0) << name;
    EXPECT_LT((m->forward_dynamics(q, dq, u) - u).norm(), 1e-15) << name;  // the command itself
    EXPECT_EQ(m->limits().tau_max, JointVector::Constant(3, kRateLimitRadS)) << name;
    EXPECT_EQ(m->limits().q_max, JointVector::Constant(3, 2.0 * kPi)) << name;
    EXPECT_EQ(m->limits().q_min, JointVector::Constant(3, -2.0 * kPi)) << name;
  }
}

/// A 3-joint arm whose Jacobian the test sets: RobotModel's default joint_rates() alone.
class FixedJacobian final : public RobotModel {
 public:
  explicit FixedJacobian(const Eigen::Matrix3d& j) : j_(j) {}
  std::string_view name() const override { return "fixed_jacobian"; }
  int dof() const override { return 3; }
  Vector3 forward_kinematics(const JointVector& q) const override { return j_ * Eigen::Vector3d(q(0), q(1), q(2)); }
  TaskJacobian jacobian(const JointVector&) const override { return j_; }
  std::optional<JointVector> inverse_kinematics(const Vector3&) const override { return std::nullopt; }
  JointMatrix mass_matrix(const JointVector&) const override { return JointMatrix::Identity(3, 3); }
  JointMatrix coriolis_matrix(const JointVector&, const JointVector&) const override { return JointMatrix::Zero(3, 3); }
  JointVector gravity(const JointVector&) const override { return JointVector::Zero(3); }
  double potential_energy(const JointVector&) const override { return 0.0; }
  const JointLimits& limits() const override { return limits_; }

 private:
  Eigen::Matrix3d j_;
  JointLimits limits_{JointVector::Constant(3, -1.0), JointVector::Constant(3, 1.0), JointVector::Constant(3, 1.0)};
};

TEST(JointRates, TheDefaultSolvesJdqEqualsVOnThePhantomOmniAndRefusesASingularJ) {
  const phantom_omni::Model omni;
  std::mt19937 rng(5);
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    const JointVector q = test::random_q(omni.limits(), rng, 0.05);
    const Vector3 v = test::random_vector(3, 0.1, rng);
    const auto dq = omni.joint_rates(q, v);
    ASSERT_TRUE(dq) << q.transpose();
    worst = std::max(worst, (omni.jacobian(q) * *dq - v).norm());
  }
  std::printf("PHANToM Omni: max |J joint_rates - v| %.2e m/s over 200 postures\n", worst);
  EXPECT_LT(worst, 1e-14);
  EXPECT_THROW((void)omni.joint_rates(JointVector::Zero(2), Vector3::Zero()), std::invalid_argument);

  Eigen::Matrix3d rank2;
  rank2 << 1, 0, 0, 0, 1, 0, 1, 1, 0;  // third column zero
  EXPECT_FALSE(FixedJacobian(rank2).joint_rates(JointVector::Zero(3), Vector3(1.0, 0.0, 0.0)));
  Eigen::Matrix3d tiny = 1e-5 * Eigen::Matrix3d::Identity();  // det 1e-15 < tolerance
  EXPECT_FALSE(FixedJacobian(tiny).joint_rates(JointVector::Zero(3), Vector3(1.0, 0.0, 0.0)));
  const auto dq = FixedJacobian(2.0 * Eigen::Matrix3d::Identity()).joint_rates(JointVector::Zero(3), Vector3(1, 2, 3));
  ASSERT_TRUE(dq);
  EXPECT_LT((*dq - joints(0.5, 1.0, 1.5)).norm(), 1e-15);
}

TEST(VirtualChainModels, TheDeltaChainWithItsHeldAngleCoversTheDeltasWholeZRange) {
  const Delta4Model model;
  double min_chain = 1.0;
  int points = 0;
  for (double z = -0.14; z >= -0.344; z -= 0.001, ++points) {
    const auto q = model.inverse_kinematics(Vector3(0.0, 0.0, z));
    ASSERT_TRUE(q) << "z = " << z;
    const double m = parallel::delta4::chain_singularity_measure(Eigen::Vector3d((*q)(0), (*q)(1), (*q)(2)));
    EXPECT_GT(m, 0.3) << "z = " << z;
    min_chain = std::min(min_chain, m);
    // And the Delta itself assembles there.
    parallel::delta4::Coordinates qm;
    EXPECT_TRUE(parallel::delta4::assemble(model.setup().mechanism, parallel::delta4::PlatformPose{0.0, 0.0, z, 0.0},
                                           model.setup().legs, qm))
        << "z = " << z;
  }
  std::printf("delta4 chain (base z %.3f m, theta_p %.2f rad): min |sin t2| %.3f over %d points z = -0.14..-0.344 m\n",
              model.setup().chain.base_m.z(), model.setup().chain_theta_p_rad, min_chain, points);
}

// ---- the devices ---------------------------------------------------------------------------------

/// A circle of the platform in the chain's plane (axes a, b), radius r, starting at the start point
/// and returning to it every period; the chain's rates from joint_rates() with a little feedback on
/// the chain's tip (which holding the rates over a period would otherwise let drift at O(dt)).
struct CircleRun {
  double max_residual_m = 0.0;
  double max_platform_error_m = 0.0;
  double max_tracking_m = 0.0;
  DeviceFault fault = DeviceFault::none;
};

template <class Device>
CircleRun run_circle(const RobotModel& model, Device& device, const Vector3& a, const Vector3& b, double r_m,
                     double period_s, double seconds, double dt_s, int substeps) {
  constexpr double kGain = 20.0;
  const double w = 2.0 * kPi / period_s;
  const Vector3 start = (*device.chain_tip_position()), centre = start - r_m * a;
  CircleRun out;
  const int steps = static_cast<int>(std::lround(seconds / dt_s));
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt_s;
    const Vector3 x_ref = centre + r_m * (std::cos(w * t) * a + std::sin(w * t) * b);
    const Vector3 v_ref = r_m * w * (-std::sin(w * t) * a + std::cos(w * t) * b);
    const auto u = model.joint_rates(device.q(), v_ref + kGain * (x_ref - (*device.chain_tip_position())));
    if (!u) {
      ADD_FAILURE() << "no joint rates at step " << k;
      return out;
    }
    out.fault = device.step(*u, dt_s, substeps);
    if (out.fault != DeviceFault::none) return out;
    out.max_residual_m = std::max(out.max_residual_m, device.constraint_residual());
    out.max_platform_error_m = std::max(out.max_platform_error_m, device.platform_error_m());
    out.max_tracking_m = std::max(out.max_tracking_m, ((*device.chain_tip_position()) - x_ref).norm());
  }
  return out;
}

template <class Device, class Model>
void expect_circle_stays_assembled(const char* name, const Vector3& a, const Vector3& b) {
  const Model model;
  // The run asked for: a 1 cm circle every 2 s, 10 s at 1 kHz.
  constexpr double kR = 0.01, kPeriod = 2.0, kSeconds = 10.0, kDt = 1e-3;
  Device off(model), on(model, {.constraint_projection = true});
  const CircleRun r_off = run_circle(model, off, a, b, kR, kPeriod, kSeconds, kDt, 1);
  const CircleRun r_on = run_circle(model, on, a, b, kR, kPeriod, kSeconds, kDt, 1);
  std::printf("%s circle r = 10 mm / 2 s, 10 s at 1 kHz: residual without projection %.3e m, with %.3e m; platform "
              "error without %.3e m, with %.3e m; chain tracking %.2e m\n",
              name, r_off.max_residual_m, r_on.max_residual_m, r_off.max_platform_error_m, r_on.max_platform_error_m,
              r_off.max_tracking_m);
  for (const CircleRun* r : {&r_off, &r_on}) EXPECT_EQ(r->fault, DeviceFault::none) << name;
  EXPECT_LT(r_on.max_residual_m, 1e-12) << name;
  EXPECT_LT(r_on.max_platform_error_m, 1e-12) << name;
  // At 1 kHz RK4's error on these slow motions is at rounding (10 000 steps of ~1e-16 m).
  EXPECT_LT(r_off.max_residual_m, 1e-11) << name;
  EXPECT_LT(r_off.max_platform_error_m, 1e-11) << name;
  // Holding the rates over a period lags the chain's tip by ~ v dt / 2; the feedback keeps it there.
  EXPECT_LT(r_off.max_tracking_m, 5e-5) << name;
  // The chain's angles are integrated exactly, so both runs saw the same commands.
  EXPECT_LT((off.q() - on.q()).norm(), 1e-9) << name;

  // O(h^4): where the drift rises above rounding (a 2 cm circle every second, commands at 25 Hz,
  // RK4 steps of 40, 20 and 10 ms: the same commands, the chain's angles exact), halving the step
  // divides the platform's error and the residual by ~16.
  std::array<CircleRun, 3> coarse;
  for (int i = 0; i < 3; ++i) {
    Device d(model);
    coarse[static_cast<size_t>(i)] = run_circle(model, d, a, b, 0.02, 1.0, kSeconds, 0.04, 1 << i);
  }
  std::printf("%s circle r = 20 mm / 1 s, commands at 25 Hz, RK4 h = 40 / 20 / 10 ms: platform error %.3e / %.3e / "
              "%.3e m (ratios %.2f, %.2f), residual %.3e / %.3e / %.3e m (ratios %.2f, %.2f)\n",
              name, coarse[0].max_platform_error_m, coarse[1].max_platform_error_m, coarse[2].max_platform_error_m,
              coarse[0].max_platform_error_m / coarse[1].max_platform_error_m,
              coarse[1].max_platform_error_m / coarse[2].max_platform_error_m, coarse[0].max_residual_m,
              coarse[1].max_residual_m, coarse[2].max_residual_m, coarse[0].max_residual_m / coarse[1].max_residual_m,
              coarse[1].max_residual_m / coarse[2].max_residual_m);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(coarse[static_cast<size_t>(i)].fault, DeviceFault::none) << name;
    const double ratio = coarse[static_cast<size_t>(i)].max_platform_error_m / coarse[static_cast<size_t>(i) + 1].max_platform_error_m;
    EXPECT_NEAR(ratio, 16.0, 3.0) << name << ": the platform's drift is not O(h^4)";
    const double residual_ratio = coarse[static_cast<size_t>(i)].max_residual_m / coarse[static_cast<size_t>(i) + 1].max_residual_m;
    EXPECT_NEAR(residual_ratio, 16.0, 3.0) << name << ": the loop-closure drift is not O(h^4)";
  }
}

TEST(VirtualChainDevices, ThreeRrrFollowsACircleStayingAssembledWithAndWithoutProjection) {
  expect_circle_stays_assembled<ThreeRrrDevice, ThreeRrrModel>("three_rrr", kX, kY);
}

TEST(VirtualChainDevices, Delta4FollowsACircleStayingAssembledWithAndWithoutProjection) {
  expect_circle_stays_assembled<Delta4Device, Delta4Model>("delta4", kX, kZ);
}

TEST(VirtualChainDevices, MechanismStateStaysConsistentWithTheOutputs) {
  const ThreeRrrModel rrr;
  ThreeRrrDevice d3(rrr);
  const JointVector u = *rrr.joint_rates(d3.q(), Vector3(0.01, -0.02, 0.0));
  ASSERT_EQ(d3.step(u, 1e-3), DeviceFault::none);
  EXPECT_EQ(d3.dq(), u);
  EXPECT_EQ(d3.q(), JointVector(d3.mechanism_q().segment<3>(12)));
  EXPECT_EQ(d3.tip_position(), Vector3(d3.mechanism_q()(0), d3.mechanism_q()(1), 0.0));
  // The platform's velocity the rates impose at the new state (the rates came from the old one).
  EXPECT_LT((d3.tip_velocity() - rrr.jacobian(d3.q()) * u).norm(), 1e-16);
  EXPECT_LT((d3.tip_velocity() - Vector3(0.01, -0.02, 0.0)).norm(), 1e-5);
  EXPECT_NEAR(d3.platform_error_m(), (d3.tip_position() - (*d3.chain_tip_position())).norm(), 1e-18);
  EXPECT_NEAR(d3.singularity_measure(), parallel::three_rrr::singularity_margin(rrr.setup().mechanism, d3.mechanism_q()),
              0.0);
  EXPECT_NEAR(d3.time_s(), 1e-3, 1e-18);

  const Delta4Model delta;
  Delta4Device d4(delta);
  EXPECT_LT((d4.tip_position() - kDeltaHome).norm(), 1e-15);
  const JointVector ud = *delta.joint_rates(d4.q(), Vector3(0.01, 0.0, -0.02));
  ASSERT_EQ(d4.step(ud, 1e-3, 4), DeviceFault::none);
  EXPECT_LT((d4.tip_velocity() - delta.jacobian(d4.q()) * ud).norm(), 1e-16);
  EXPECT_LT((d4.tip_velocity() - Vector3(0.01, 0.0, -0.02)).norm(), 1e-5);
  EXPECT_NEAR(d4.platform_error_m(), (d4.tip_position() - (*d4.chain_tip_position())).norm(), 1e-18);
  EXPECT_LT(d4.constraint_residual(), 1e-12);
  EXPECT_EQ(d4.tip_position(), Vector3(d4.mechanism_q().head<3>()));
}

/// The Delta on its Z axis, 2 mm/s down from z = -0.2 m, until the device faults (or 80 s).
struct ZLine {
  DeviceFault fault = DeviceFault::none;
  double fault_time_s = 0.0, z_m = 0.0, residual_m = 0.0, measure = 0.0;
};

ZLine run_z_line(Delta4Device& device, const Delta4Model& model) {
  constexpr double kStartZ = -0.2, kSpeed = 0.002, kDt = 1e-3, kGain = 20.0;
  device.set_state(*model.inverse_kinematics(Vector3(0.0, 0.0, kStartZ)), JointVector::Zero(3));
  ZLine out;
  for (int k = 0; k < 80000; ++k) {
    const Vector3 x_ref(0.0, 0.0, kStartZ - kSpeed * k * kDt), v_ref(0.0, 0.0, -kSpeed);
    const auto u = model.joint_rates(device.q(), v_ref + kGain * (x_ref - (*device.chain_tip_position())));
    if (!u) break;
    out.fault = device.step(*u, kDt);
    if (out.fault != DeviceFault::none) break;
  }
  out.fault_time_s = device.fault_time_s().value_or(-1.0);
  out.z_m = device.tip_position().z();
  out.residual_m = device.constraint_residual();
  out.measure = device.singularity_measure();
  return out;
}

TEST(VirtualChainDevices, Delta4OnTheZLineFaultsAtItsLegsFullStretchWithAndWithoutProjection) {
  const Delta4Model model;
  const auto& p = model.setup().mechanism;
  // On the Z axis every leg's target is (G - e1, 0, z) in its leg frame: fully stretched at
  // |target| = e2 + e3.
  const double z_star = -std::sqrt(std::pow(p.arm_m + p.forearm_m, 2) - std::pow(p.base_radius_m - p.platform_radius_m, 2));
  Delta4Device off(model), on(model, {.constraint_projection = true});
  const ZLine a = run_z_line(off, model), b = run_z_line(on, model);
  std::printf("delta4 Z line from -0.2 m at 2 mm/s (z* = %.6f m): without projection %s at t = %.4f s, z = %.6f m, "
              "residual %.3e m, measure %.4f; with projection %s at t = %.4f s, z = %.6f m, residual %.3e m, "
              "measure %.4f\n",
              z_star, to_string(a.fault), a.fault_time_s, a.z_m, a.residual_m, a.measure, to_string(b.fault),
              b.fault_time_s, b.z_m, b.residual_m, b.measure);
  for (const ZLine* r : {&a, &b}) {
    EXPECT_EQ(r->fault, DeviceFault::workspace_boundary);
    EXPECT_NEAR(r->z_m, z_star, 1e-3);
    EXPECT_GT(r->z_m, z_star);  // before the stretch, not past it
    EXPECT_LT(r->measure, Delta4Device::kSingularityThreshold);
  }
  EXPECT_NEAR(a.fault_time_s, b.fault_time_s, 1e-3);
  EXPECT_LT(b.residual_m, 1e-12);
  EXPECT_LT(a.residual_m, kResidualTolerance_m);

  // Latched: the device does not move any more, and reports no velocity.
  for (Delta4Device* d : {&off, &on}) {
    const JointVector q = d->q();
    const Vector3 x = d->tip_position();
    const auto qm = d->mechanism_q();
    EXPECT_EQ(d->step(joints(1.0, -1.0, 0.5), 1e-3, 3), DeviceFault::workspace_boundary);
    EXPECT_EQ(d->q(), q);
    EXPECT_EQ(d->tip_position(), x);
    EXPECT_EQ(d->mechanism_q(), qm);
    EXPECT_TRUE(d->dq().isZero(0.0));
    EXPECT_TRUE(d->tip_velocity().isZero(0.0));
    EXPECT_EQ(d->fault(), DeviceFault::workspace_boundary);
    EXPECT_STREQ(to_string(d->fault()), "workspace_boundary");
  }
  // set_state clears the fault.
  on.set_state(*model.inverse_kinematics(kDeltaHome), JointVector::Zero(3));
  EXPECT_EQ(on.fault(), DeviceFault::none);
  EXPECT_FALSE(on.fault_time_s());
}

TEST(VirtualChainDevices, ThreeRrrLatchesAWorkspaceBoundaryWhereALegStretches) {
  // Push the platform along -u(pi/6), the direction that stretches leg 0 (docs/models.md s.7's table).
  const ThreeRrrModel model;
  const Vector3 dir(-std::cos(kPi / 6), -std::sin(kPi / 6), 0.0);
  for (const bool projection : {false, true}) {
    ThreeRrrDevice d(model, {.constraint_projection = projection});
    DeviceFault f = DeviceFault::none;
    int k = 0;
    for (; k < 20000 && f == DeviceFault::none; ++k) {
      const auto u = model.joint_rates(d.q(), 0.01 * dir);
      ASSERT_TRUE(u);
      f = d.step(*u, 1e-3);
    }
    std::printf("three_rrr pushed along -u(pi/6) at 1 cm/s, projection %s: %s at t = %.3f s, s = %.5f m, margin %.4f, "
                "worst chain %d\n",
                projection ? "on" : "off", to_string(f), d.fault_time_s().value_or(-1.0), d.tip_position().norm(),
                d.singularity_measure(), parallel::three_rrr::worst_chain(model.setup().mechanism, d.mechanism_q()));
    EXPECT_EQ(f, DeviceFault::workspace_boundary);
    EXPECT_EQ(parallel::three_rrr::worst_chain(model.setup().mechanism, d.mechanism_q()), 0);
    EXPECT_LT(d.singularity_measure(), ThreeRrrDevice::kSingularityThreshold);
    const JointVector q = d.q();
    EXPECT_EQ(d.step(joints(0.1, 0.1, 0.1), 1e-3), DeviceFault::workspace_boundary);
    EXPECT_EQ(d.q(), q);
    EXPECT_TRUE(d.dq().isZero(0.0));
  }
}

TEST(VirtualChainDevices, SetStateRefusesPosesTheLegsCannotReachAndBadArguments) {
  const ThreeRrrModel rrr;
  ThreeRrrDevice d3(rrr);
  // The chain stretched along its mounting direction puts P 0.25 + 0.336 m from O: no leg reaches.
  EXPECT_THROW(d3.set_state(joints(0.0, 0.0, 0.0), JointVector::Zero(3)), std::invalid_argument);
  EXPECT_THROW(d3.set_state(joints(0.0, 0.3, 0.0), JointVector::Zero(3)), std::invalid_argument);
  EXPECT_THROW(d3.set_state(JointVector::Zero(2), JointVector::Zero(2)), std::invalid_argument);
  EXPECT_THROW(d3.set_state(joints(std::nan(""), 1.0, 0.0), JointVector::Zero(3)), std::invalid_argument);
  const Delta4Model delta;
  Delta4Device d4(delta);
  const auto below = delta.inverse_kinematics(Vector3(0.0, 0.0, -0.36));  // the chain reaches, the legs do not
  ASSERT_TRUE(below);
  EXPECT_THROW(d4.set_state(*below, JointVector::Zero(3)), std::invalid_argument);
  const auto above = delta.inverse_kinematics(Vector3(0.0, 0.0, -0.13));  // legs folded
  ASSERT_TRUE(above);
  EXPECT_THROW(d4.set_state(*above, JointVector::Zero(3)), std::invalid_argument);
  // At the chain's own singularity (t2 = 0) it refuses too.
  EXPECT_THROW(d4.set_state(joints(-1.2, 0.0, 1.2), JointVector::Zero(3)), std::invalid_argument);
  // Refused states leave the device where it was.
  EXPECT_LT((d4.tip_position() - kDeltaHome).norm(), 1e-15);
  EXPECT_LT(d3.tip_position().norm(), 1e-15);

  struct Push final : TipLoad {
    Vector3 force(const Vector3&, const Vector3&) const override { return Vector3(1.0, 0.0, 0.0); }
  } push;
  for (SimulatedDevice* d : {static_cast<SimulatedDevice*>(&d3), static_cast<SimulatedDevice*>(&d4)}) {
    const JointVector u = JointVector::Zero(3);
    EXPECT_THROW(d->step(JointVector::Zero(2), 1e-3), std::invalid_argument);
    EXPECT_THROW(d->step(joints(std::nan(""), 0.0, 0.0), 1e-3), std::invalid_argument);
    EXPECT_THROW(d->step(u, 0.0), std::invalid_argument);
    EXPECT_THROW(d->step(u, 1e-3, 0), std::invalid_argument);
    EXPECT_EQ(d->time_s(), 0.0);  // nothing moved
    EXPECT_THROW(d->set_tip_load(&push), std::invalid_argument);  // no force path
    EXPECT_NO_THROW(d->set_tip_load(nullptr));
  }
}

TEST(VirtualChainDevices, RegistryListsBothModelsAndDevicesAndBuildsThem) {
  const auto models = known_robot_models();
  for (const char* name : {"three_rrr", "delta4"})
    EXPECT_NE(std::find(models.begin(), models.end(), name), models.end()) << name;
  EXPECT_EQ(robot_model_registry().find("three_rrr")->device, "three_rrr_kinematic");
  EXPECT_EQ(robot_model_registry().find("delta4")->device, "delta4_kinematic");
  for (const char* name : {"three_rrr_kinematic", "delta4_kinematic"}) {
    const auto* entry = simulated_device_registry().find(name);
    ASSERT_NE(entry, nullptr) << name;
    EXPECT_TRUE(entry->offers_constraint_projection) << name;
    EXPECT_TRUE(entry->commanded_by_joint_rates) << name;
    EXPECT_FALSE(entry->refuses_mass_scale.empty()) << name;
    EXPECT_FALSE(entry->refuses_tip_load.empty()) << name;
    EXPECT_EQ(simulated_device_registry().origin(name), "built-in");
  }
  for (const char* name : {"serial_rigid_body", "spm4b_closed_chain"}) {
    EXPECT_FALSE(simulated_device_registry().find(name)->offers_constraint_projection) << name;
    EXPECT_FALSE(simulated_device_registry().find(name)->commanded_by_joint_rates) << name;
  }

  const auto rrr = make_robot_model("three_rrr");
  const auto delta = make_robot_model("delta4");
  const auto d3 = make_simulated_device(*rrr, {});
  const auto d4 = make_simulated_device(*delta, nominal_friction("delta4"), {.constraint_projection = true});
  ASSERT_NE(dynamic_cast<ThreeRrrDevice*>(d3.get()), nullptr);
  ASSERT_NE(dynamic_cast<Delta4Device*>(d4.get()), nullptr);
  EXPECT_FALSE(dynamic_cast<ThreeRrrDevice*>(d3.get())->constraint_projection());
  EXPECT_TRUE(dynamic_cast<Delta4Device*>(d4.get())->constraint_projection());
  EXPECT_EQ(&d3->model(), rrr.get());
  EXPECT_EQ(d4->step(JointVector::Zero(3), 1e-3), DeviceFault::none);

  // A device that offers no projection refuses the option; a kinematic device refuses friction and
  // another model.
  const auto omni = make_robot_model("phantom_omni");
  EXPECT_THROW((void)make_simulated_device(*omni, {}, {.constraint_projection = true}), std::invalid_argument);
  JointFriction friction;
  friction.viscous = JointVector::Constant(3, 0.1);
  EXPECT_THROW((void)make_simulated_device(*rrr, friction), std::invalid_argument);
  EXPECT_THROW((void)simulated_device_registry().find("delta4_kinematic")->make(*rrr, {}, {}), std::invalid_argument);
  EXPECT_THROW((void)simulated_device_registry().find("three_rrr_kinematic")->make(*omni, {}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace teleop::robots::virtual_chain
