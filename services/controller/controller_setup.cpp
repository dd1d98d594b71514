#include "controller/controller_setup.hpp"

#include "control/laws/law_registry.hpp"
#include "interaction/interaction_registry.hpp"
#include "runtime/robot_setup.hpp"

namespace teleop::controller {

namespace {

ControllerSettings settings_from(const config::Scenario& scenario, const config::ServiceConfig& cfg,
                                 const robots::RobotModel& model, nlohmann::json& design) {
  ControllerSettings s;
  s.robot_id = cfg.robot;
  const auto& c = cfg.controller();
  const auto& law = c.control;
  s.law = control::build_law(law, model, 1.0 / cfg.rate_hz,
                              scenario.file.string() + ": services." + cfg.name + ".control");
  design = {{"law", law.name}};
  s.law->report(design);
  s.state_max_age_s = c.state_in.max_age_s;
  s.reference_max_age_s = c.reference_in.max_age_s;
  s.resume_ramp_s = c.resume_ramp_s;
  s.reference_scale = c.reference_scale;
  s.reference_offset_m = c.reference_offset_m;  // "home" resolved by the loader
  if (c.reference_space == config::ControllerConfig::ReferenceSpace::joint)
    s.joint_reference_robot_id = scenario.service(c.reference_in.writer).robot;
  if (c.console_in) {
    // The console's robot id is the one of the station that writes it (the loader named it).
    s.console_robot_id = scenario.service(c.console_in->writer).robot;
    s.console_max_age_s = c.console_in->max_age_s;
  }
  if (c.channel) {
    // The plant of the slave applies each command over its period: the slave port's observer books that.
    double period_s = 1.0 / cfg.rate_hz;
    for (const auto& other : scenario.services)
      if (other.kind() == config::ServiceKind::plant && other.robot == cfg.robot) period_s = 1.0 / other.rate_hz;
    s.slave_port = SlavePortSettings{
        .master_id = scenario.service(c.channel->in.writer).robot,
        .max_age_s = c.channel->in.max_age_s,
        .period_s = period_s,
        .limit = config::exchanges_channel_port(c.passivity)};
    if (c.slave_half) {
      const auto& robot = scenario.robot(cfg.robot);
      const JointVector q0 = runtime::to_joint_vector(robot.initial_q);
      s.slave_half = interaction::build_slave_half(
          *c.slave_half, {model, q0, period_s, scenario.file.string() + ": services." + cfg.name});
    }
  }
  if (c.predictor) {
    control::PredictorConfig p;
    p.sample_time_s = (1.0 / cfg.rate_hz);
    p.horizon_s = c.predictor->horizon_s + c.predictor->actuation_delay_s;
    p.max_horizon_s = c.predictor->max_horizon_s + c.predictor->actuation_delay_s;
    p.mode = *from_name<control::PredictorMode>(c.predictor->mode);  // the loader checked the name
    if (c.predictor->model_nominal_friction) p.friction = robots::nominal_friction(model.name());
    p.amortized_steps_per_tick = c.predictor->amortized_steps_per_tick;
    p.rebuild_on_horizon_change = c.predictor->rebuild_on_horizon_change;
    p.adaptation = *from_name<control::PredictorAdaptation>(c.predictor->adaptation);  // checked by the loader
    p.observer_time_constant_s = c.predictor->observer_time_constant_s;
    p.identification_forgetting_time_s = c.predictor->identification_forgetting_time_s;
    s.predictor = p;
    s.use_state_age = c.predictor->use_state_age;
    s.horizon_hysteresis_s = c.predictor->horizon_hysteresis_s;
    s.correction_time_constant_s = c.predictor->correction_time_constant_s;
  }
  return s;
}

}  // namespace

ControllerSetup make_controller_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg,
                                      double clock_uncertainty_s) {
  ControllerSetup setup;
  setup.model = robots::make_robot_model(scenario.robot(cfg.robot).model);
  auto settings = settings_from(scenario, cfg, *setup.model, setup.design);
  settings.clock_uncertainty_s = clock_uncertainty_s;
  setup.core = std::make_unique<ControllerCore>(*setup.model, std::move(settings));
  return setup;
}

}  // namespace teleop::controller
