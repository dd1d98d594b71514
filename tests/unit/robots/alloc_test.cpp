// The 1 kHz hot path must not touch the heap: count global operator new calls around it.
// Own executable, because it replaces the global allocation functions.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "robots/robot_model.hpp"
#include "robots/simulated_robot.hpp"
#include "robots/spm4b.hpp"
#include "robots/simulated_device.hpp"
#include "robots/spm4b_model.hpp"
#include "robots/virtual_chain_devices.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace teleop::robots {
namespace {

TEST(HotPath, CounterSeesHeapAllocations) {
  // The probe itself works: a heap allocation is counted.
  const long before = g_allocations.load();
  static double* volatile p = nullptr;  // volatile: the allocation cannot be elided
  p = new double(1.0);
  EXPECT_EQ(g_allocations.load() - before, 1);
  delete p;
}

TEST(HotPath, ModelCallsAndSimulationStepDoNotAllocate) {
  for (const auto& name : known_robot_models()) {
    const auto m = make_robot_model(name);
    SimulatedRobot sim(*m, nominal_friction(name));
    JointVector q(3), dq(3), tau(3);
    q << 0.1, 0.2, -0.1;
    dq << 0.3, -0.2, 0.1;
    tau << 0.01, 0.02, -0.01;
    sim.set_state(q, dq);
    const long before = g_allocations.load();
    double sink = 0.0;
    for (int k = 0; k < 100; ++k) {
      sim.step(tau, 1e-3, 2);
      sink += m->forward_kinematics(sim.q()).sum() + m->jacobian(sim.q()).sum();
      sink += m->mass_matrix(sim.q()).sum() + m->coriolis_matrix(sim.q(), sim.dq()).sum();
      sink += m->gravity(sim.q()).sum() + m->potential_energy(sim.q());
      sink += m->forward_dynamics(sim.q(), sim.dq(), tau).sum() + m->saturate(tau).sum();
      sink += m->within_limits(sim.q()) ? 1.0 : 0.0;
      const auto ik = m->inverse_kinematics(sim.tip_position());
      sink += ik ? ik->sum() : 0.0;
      sink += sim.tip_velocity().sum();
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << name;
    EXPECT_TRUE(std::isfinite(sink));
  }
}

/// A spring from the tip to a point: what a contact model evaluates at every RK4 stage.
class TipSpring final : public TipLoad {
 public:
  Vector3 force(const Vector3& x, const Vector3& v) const override { return -100.0 * x - 1.0 * v; }
};

TEST(HotPath, SimulationStepWithATipLoadDoesNotAllocate) {
  for (const auto& name : {"phantom_premium", "phantom_omni"}) {
    const auto m = make_robot_model(name);
    SimulatedRobot sim(*m, nominal_friction(name));
    const TipSpring load;
    JointVector q(3), tau(3);
    q << 0.1, 0.2, -0.1;
    tau << 0.01, 0.02, -0.01;
    sim.set_state(q, JointVector::Zero(3));
    sim.set_tip_load(&load);
    const long before = g_allocations.load();
    double sink = 0.0;
    for (int k = 0; k < 100; ++k) {
      sim.step(tau, 1e-3, 4);
      sink += sim.tip_load_force().sum();
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << name;
    EXPECT_TRUE(std::isfinite(sink));
  }
}

TEST(HotPath, Spm4bModelAndSimulatorStepDoNotAllocate) {
  namespace s4 = spm4b;
  const s4::Parameters p;
  s4::Spm4bSimulator sim(p, s4::Active(0.05, -0.03, 0.02));
  const s4::Active tau(0.001, -0.002, 0.001);
  const long before = g_allocations.load();
  double sink = 0.0;
  for (int k = 0; k < 100; ++k) {
    sink += sim.step(tau, 1e-3) == s4::StepStatus::kOk ? 1.0 : 0.0;
    const s4::Angles q = sim.q(), dq = sim.dq();
    sink += s4::solve_passive(p, sim.theta(), sim.passive()).residual;
    sink += s4::forward_dynamics(p, q, sim.dtheta(), tau).sum() + s4::reduced_mass_matrix(p, q).sum();
    sink += s4::constraint_bias(p, q, dq).sum() + s4::inverse_condition(p, q) + sim.kinetic_energy();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(HotPath, Spm4bDeviceStepAndModelAdapterDoNotAllocate) {
  const spm4b::Model model;
  spm4b::Spm4bDevice dev(model);
  JointVector tau(3);
  tau << 0.001, -0.002, 0.001;
  const long before = g_allocations.load();
  double sink = 0.0;
  for (int k = 0; k < 100; ++k) {
    sink += dev.step(tau, 1e-3, 2) == DeviceFault::none ? 1.0 : 0.0;
    sink += dev.tip_position().sum() + dev.tip_velocity().sum() + dev.singularity_measure();
    sink += model.mass_matrix(dev.q()).sum() + model.coriolis_matrix(dev.q(), dev.dq()).sum();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

/// Steps a virtual-chain device 200 times along v through the model's joint_rates, reading every
/// measure; returns the heap allocations counted.
template <class Device>
long virtual_chain_allocations(const RobotModel& model, Device& dev, const Vector3& v, double& sink) {
  const long before = g_allocations.load();
  for (int k = 0; k < 200; ++k) {
    const auto u = model.joint_rates(dev.q(), v);
    sink += dev.step(u ? *u : JointVector(JointVector::Zero(3)), 1e-3, 2) == DeviceFault::none ? 1.0 : 0.0;
    sink += dev.tip_position().sum() + dev.tip_velocity().sum() + dev.chain_tip_position()->sum();
    sink += dev.singularity_measure() + dev.constraint_residual() + dev.platform_error_m() + dev.mechanism_q().sum();
    sink += model.forward_kinematics(dev.q()).sum() + model.jacobian(dev.q()).sum();
  }
  return g_allocations.load() - before;
}

TEST(HotPath, VirtualChainDeviceStepsDoNotAllocateWithOrWithoutProjection) {
  const virtual_chain::ThreeRrrModel rrr;
  const virtual_chain::Delta4Model delta;
  double sink = 0.0;
  for (const bool projection : {false, true}) {
    virtual_chain::ThreeRrrDevice d3(rrr, {.constraint_projection = projection});
    virtual_chain::Delta4Device d4(delta, {.constraint_projection = projection});
    EXPECT_EQ(virtual_chain_allocations(rrr, d3, Vector3(0.01, -0.02, 0.0), sink), 0) << "three_rrr " << projection;
    EXPECT_EQ(virtual_chain_allocations(delta, d4, Vector3(0.01, 0.0, -0.02), sink), 0) << "delta4 " << projection;
    EXPECT_EQ(d3.fault(), DeviceFault::none);
    EXPECT_EQ(d4.fault(), DeviceFault::none);
  }
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace teleop::robots
