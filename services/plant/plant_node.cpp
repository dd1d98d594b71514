#include "plant/plant_node.hpp"

#include <iostream>

#include "runtime/robot_setup.hpp"

namespace teleop::plant {

namespace {

/// Default safe-stop damping when the scenario gives none [N m s/rad].
constexpr double kDefaultSafeStopDamping = 0.01;

PlantSettings settings_from(const config::ServiceConfig& cfg, int dof) {
  PlantSettings s;
  s.robot_id = cfg.robot;
  s.command_timeout_s = cfg.command_timeout_s;
  s.safe_stop_damping = cfg.safe_stop_damping_nms_per_rad.empty()
                            ? JointVector(JointVector::Constant(dof, kDefaultSafeStopDamping))
                            : runtime::to_joint_vector(cfg.safe_stop_damping_nms_per_rad);
  s.safe_stop_stiffness = cfg.safe_stop_stiffness_nm_per_rad.empty()
                              ? JointVector(JointVector::Zero(dof))
                              : runtime::to_joint_vector(cfg.safe_stop_stiffness_nm_per_rad);
  return s;
}

std::vector<runtime::CsvRecorder::Column> columns(int n) {
  using Col = runtime::CsvRecorder::Column;
  using T = runtime::CsvRecorder::Type;
  std::vector<Col> c = {{"t_ns", T::integer}, {"tick", T::integer}, {"mode", T::integer}, {"cmd_seq", T::integer},
                        {"cmd_state_seq", T::integer}};
  for (const char* p : {"q", "dq", "tau"})
    for (int i = 0; i < n; ++i) c.push_back({p + std::to_string(i), T::real});
  for (const char* p : {"tip_x", "tip_y", "tip_z", "tip_vx", "tip_vy", "tip_vz"}) c.push_back({p, T::real});
  return c;
}

}  // namespace

PlantNode::PlantNode(runtime::ServiceContext& ctx)
    : cfg_(ctx.service),
      model_(robots::make_robot_model(ctx.scenario.robot(cfg_.robot).model)),
      dt_s_(runtime::period_s(cfg_.rate_hz)),
      command_topic_(ctx.participant, cfg_.command_in.topic),
      command_reader_(ctx.participant, command_topic_, dds::qos_profile(cfg_.command_in.qos), cfg_.command_in.latency),
      publisher_(ctx.participant, cfg_.robot, cfg_.measured_js_topic, cfg_.measured_cp_topic, cfg_.publish_qos) {
  const auto& robot = ctx.scenario.robot(cfg_.robot);
  core_ = std::make_unique<PlantCore>(*model_, runtime::simulated_friction(robot), runtime::to_joint_vector(robot.initial_q),
                                      settings_from(cfg_, model_->dof()));
  log_ = std::make_unique<runtime::CsvRecorder>(ctx.log_dir / (cfg_.name + ".csv"), columns(model_->dof()));
}

void PlantNode::require_matches(dds::MatchWaiter& waiter) { waiter.add(command_reader_.reader()); }

void PlantNode::tick(const runtime::Tick& tick) {
  command_reader_.take_each([&](const teleop_msg_JointEffortCommand& c, const dds::SampleMeta&) {
    core_->offer_command(c, tick.time_s);
  });
  // Bring the simulation to this tick's time, choose the torque for the coming period, publish.
  core_->step(tick.time_s, tick.steps, dt_s_);
  publisher_.publish(tick.wall_time_ns, core_->q(), core_->dq(), core_->applied_torque(), core_->tip_position(),
                     core_->tip_velocity());
  log_->begin_row();
  log_->push_int(tick.wall_time_ns);
  log_->push_int(tick.index);
  if (auto change = core_->take_mode_change()) {
    std::cerr << "teleop_plant[" << cfg_.name << "]: t=" << tick.time_s << " s: "
              << (*change == Mode::safe_stop ? "entering safe stop: no valid command for " +
                                                   std::to_string(cfg_.command_timeout_s * 1e3) + " ms"
                                             : std::string("valid commands: following them"))
              << std::endl;
  }
  log_->push_int(static_cast<int64_t>(core_->mode()));
  log_->push_int(static_cast<int64_t>(core_->command_sequence()));
  log_->push_int(static_cast<int64_t>(core_->command_state_sequence()));
  log_->push_all(core_->q());
  log_->push_all(core_->dq());
  log_->push_all(core_->applied_torque());
  log_->push_all(core_->tip_position());
  log_->push_all(core_->tip_velocity());
  log_->commit_row();
}

nlohmann::json PlantNode::finish() {
  log_->close();
  const auto& c = core_->command_counters();
  nlohmann::json j;
  j["received"][cfg_.command_in.topic] = c.accepted + c.rejected();
  j["rejected"][cfg_.command_in.topic] = c.rejected();
  j["rejected_by_reason"][cfg_.command_in.topic] = {
      {"wrong_robot", c.wrong_robot}, {"joint_count", c.joint_count}, {"non_finite", c.non_finite},
      {"out_of_range", c.out_of_range}};
  j["safe_stop_entries"] = core_->safe_stop_entries();
  j["saturated_steps"] = core_->saturated_steps();
  j["end_stop_hits"] = core_->end_stop_hits();
  j["final_mode"] = core_->mode() == Mode::safe_stop ? "safe_stop" : "following";
  j["links"][cfg_.command_in.topic] = runtime::link_counters_json(command_reader_);
  return j;
}

}  // namespace teleop::plant
