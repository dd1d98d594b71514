#include "station/station_setup.hpp"

#include <stdexcept>

#include "control/inputs/input_registry.hpp"
#include "control/laws/law_registry.hpp"
#include "interaction/interaction_registry.hpp"
#include "robots/scaled_mass_model.hpp"
#include "runtime/robot_setup.hpp"

namespace teleop::station {

namespace {

/// What `build` makes of the station's input. A CSV's rows are checked only here (the loader checks
/// that the file exists), so what a builder throws is a configuration error of the reference file.
template <class Build>
auto build_input(const config::Scenario& scenario, const config::ServiceConfig& cfg, Build build) -> decltype(build()) {
  try {
    return build();
  } catch (const std::runtime_error& e) {
    throw config::ScenarioError(scenario.file.string() + ": services." + cfg.name + ".reference.file: " + e.what());
  }
}

/// Device substeps per period, a hand step after each: the grip (a stiff spring on a light handle)
/// is then integrated at 4 kHz with a 1 kHz station (docs/bilateral.md, "Operator model").
constexpr int kOperatorSubsteps = 4;

}  // namespace

StationSetup make_station_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg) {
  const auto& robot = scenario.robot(cfg.robot);
  StationSetup setup;
  setup.model = robots::with_mass_scale(robots::make_robot_model(robot.model), robot.mass_scale);
  // The local loop is a registered law (the loader let only runs_in_station laws through).
  auto law = control::build_law(*cfg.station().local_control, *setup.model, 1.0 / cfg.rate_hz,
                                scenario.file.string() + ": services." + cfg.name + ".control");
  setup.core = std::make_unique<StationCore>(*setup.model, runtime::simulated_friction(robot),
                                             runtime::to_joint_vector(robot.initial_q), std::move(law),
                                             build_input(scenario, cfg, [&] {
                                               return control::build_task_input(*cfg.station().reference);
                                             }));
  if (const auto& c = cfg.station().coupling_in)
    setup.core->couple_to(scenario.service(c->writer).robot, c->max_age_s, 0.0);
  return setup;
}

StationSetup make_replay_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg) {
  const auto& robot = scenario.robot(cfg.robot);
  StationSetup setup;
  setup.model = robots::make_robot_model(robot.model);
  const int dof = setup.model->dof();
  try {
    MasterChecks checks{cfg.robot, dof, {}};
    checks.bounds.q_min = setup.model->limits().q_min;
    checks.bounds.q_max = setup.model->limits().q_max;
    setup.replay = std::make_unique<RecordedMaster>(load_recorded_master(cfg.station().replay->file, cfg.station(), checks), dof);
  } catch (const std::runtime_error& e) {
    throw config::ScenarioError(scenario.file.string() + ": services." + cfg.name + ".replay.file: " + e.what());
  }
  return setup;
}

OperatorStationSetup make_operator_station_setup(const config::Scenario& scenario, const config::ServiceConfig& cfg,
                                                 double clock_uncertainty_s) {
  const auto& st = cfg.station();
  const auto& robot = scenario.robot(cfg.robot);
  const std::string where = scenario.file.string() + ": services." + cfg.name;
  OperatorStationSetup setup;
  setup.model = robots::with_mass_scale(robots::make_robot_model(robot.model), robot.mass_scale);
  const JointVector q0 = runtime::to_joint_vector(robot.initial_q);
  const double dt = 1.0 / cfg.rate_hz;
  auto hand = interaction::build_operator(*st.operator_model, {*setup.model, q0, dt, where + ".operator"});
  std::unique_ptr<interaction::MasterPort> port;
  RemoteSettings remote;
  remote.clock_uncertainty_s = clock_uncertainty_s;
  if (const auto& fb = st.feedback) {
    port = interaction::build_master_port(fb->law, {*setup.model, q0, dt, where + ".feedback"});
    remote.slave_id = fb->slave;
    remote.scale = fb->scale;
    remote.offset_m = fb->offset_m;
    remote.state_max_age_s = fb->state_in.max_age_s > 0 ? fb->state_in.max_age_s : remote.state_max_age_s;
    remote.force_max_age_s = fb->force_in.max_age_s > 0 ? fb->force_in.max_age_s : remote.force_max_age_s;
    if (fb->channel && fb->channel->in.max_age_s > 0) remote.channel_max_age_s = fb->channel->in.max_age_s;
  }
  auto intent = build_input(scenario, cfg, [&] { return control::build_task_input(*st.reference); });
  setup.core = std::make_unique<OperatorStationCore>(*setup.model, runtime::simulated_friction(robot), q0, std::move(hand),
                                                     std::move(intent), std::move(port), remote, kOperatorSubsteps,
                                                     st.console);
  return setup;
}

std::unique_ptr<control::JointReferenceGenerator> make_joint_reference_generator(const config::Scenario& scenario,
                                                                                 const config::ServiceConfig& cfg) {
  const auto model = robots::make_robot_model(scenario.robot(cfg.robot).model);
  return build_input(scenario, cfg, [&] { return control::build_joint_input(*cfg.station().joint_reference, *model); });
}

}  // namespace teleop::station
