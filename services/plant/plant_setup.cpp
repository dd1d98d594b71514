#include "plant/plant_setup.hpp"

#include <cmath>

#include "robots/model_registry.hpp"
#include "robots/scaled_mass_model.hpp"
#include "runtime/robot_setup.hpp"

namespace teleop::plant {

namespace {

/// The default safe stop holds each joint like a critically damped spring of this natural frequency
/// on the joint's own inertia at the initial posture [Hz]: a tip moving at 40 mm/s stops within
/// 40 mm/s / (e * 2 pi * 5 Hz) ~ 0.5 mm of where the stop began.
constexpr double kSafeStopHoldHz = 5.0;

PlantSettings settings_from(const config::ServiceConfig& cfg, const robots::RobotModel& model, const JointVector& q0) {
  PlantSettings s;
  s.robot_id = cfg.robot;
  const auto& plant = cfg.plant();
  s.command_timeout_s = plant.command_timeout_s;
  const double w = 2 * M_PI * kSafeStopHoldHz;
  const int n = model.dof();
  const auto* device = robots::device_entry_of(model.name());
  if (device != nullptr && device->commanded_by_joint_rates) {
    // Driven by joint rates: the safe stop is u = K (q_stop - q), a first-order hold at kSafeStopHoldHz.
    s.safe_stop_damping = JointVector::Zero(n);
    s.safe_stop_stiffness = plant.safe_stop_stiffness_nm_per_rad.empty()
                                ? JointVector(JointVector::Constant(n, w))
                                : runtime::to_joint_vector(plant.safe_stop_stiffness_nm_per_rad);
    return s;
  }
  const JointVector inertia = model.mass_matrix(q0).diagonal().cwiseMax(1e-6);
  s.safe_stop_damping = plant.safe_stop_damping_nms_per_rad.empty()
                            ? JointVector(2 * w * inertia)
                            : runtime::to_joint_vector(plant.safe_stop_damping_nms_per_rad);
  s.safe_stop_stiffness = plant.safe_stop_stiffness_nm_per_rad.empty()
                              ? JointVector(w * w * inertia)
                              : runtime::to_joint_vector(plant.safe_stop_stiffness_nm_per_rad);
  return s;
}

}  // namespace

PlantSetup make_plant_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg, double clock_uncertainty_s) {
  const auto& robot = scenario.robot(cfg.robot);
  PlantSetup setup;
  setup.model = robots::with_mass_scale(robots::make_robot_model(robot.model), robot.mass_scale);
  const JointVector q0 = runtime::to_joint_vector(robot.initial_q);
  auto settings = settings_from(cfg, *setup.model, q0);
  settings.clock_uncertainty_s = clock_uncertainty_s;
  settings.device_options.constraint_projection = robot.constraint_projection;
  setup.core = std::make_unique<PlantCore>(*setup.model, runtime::simulated_friction(robot), q0, std::move(settings));
  if (const auto& env = cfg.plant().environment)
    setup.core->set_environment(interaction::build_environment(
        *env, {*setup.model, q0, 1.0 / cfg.rate_hz, scenario.file.string() + ": services." + cfg.name + ".environment"}));
  return setup;
}

}  // namespace teleop::plant
