#include "plant/plant_node.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>

#include "runfolder/schema.hpp"
#include "runfolder/service_columns.hpp"
#include "runtime/input_report.hpp"
#include "runtime/ros2_mirror.hpp"

namespace teleop::plant {

PlantNode::PlantNode(runtime::ServiceContext& ctx) : PlantNode(ctx, make_plant_setup(ctx.scenario, ctx.service, ctx.clock_uncertainty_s)) {}

PlantNode::PlantNode(runtime::ServiceContext& ctx, PlantSetup setup)
    : cfg_(ctx.service),
      plant_(cfg_.plant()),
      model_(std::move(setup.model)),
      core_(std::move(setup.core)),
      dt_s_(runtime::period_s(cfg_.rate_hz)),
      command_topic_(ctx.participant, plant_.command_in.topic),
      command_reader_(ctx.participant, command_topic_, plant_.command_in.qos_profile, plant_.command_in.latency,
                      plant_.command_in.writer),
      publisher_(ctx.participant, cfg_.robot, plant_.measured_js_topic, plant_.measured_cp_topic,
                 cfg_.publish_qos_profile, ctx.scenario.ros2) {
  if (plant_.environment) {
    contact_force_.emplace(ctx.participant, cfg_.robot, plant_.measured_cf_topic, cfg_.publish_qos_profile, ctx.scenario.ros2);
    contact_effort_.emplace(ctx.participant, cfg_.robot, plant_.measured_jf_topic, cfg_.publish_qos_profile);
  }
  if (plant_.commands_from_ros2) {
    // ROS 2 writers offer no deadline, which a reader requesting one (the `control` profile's 10 ms)
    // refuses; the watchdog (command_timeout_s) catches a silent controller anyway.
    dds::QosProfile qos = plant_.command_in.qos_profile;
    qos.deadline_s = std::nullopt;
    ros2_commands_.emplace(ctx.participant, runtime::ros2_topic_name(plant_.command_in.topic), qos);
    command_source_ = ros2_commands_->topic_name();
  }
  log_ = ctx.open_log();
  chain_columns_ = std::string_view(runfolder::layout_kind(ctx.scenario, cfg_)) == "chain_plant";
  ctx.lockstep_inputs.add(command_reader_);
}

void PlantNode::replay_missed_periods(const runtime::Tick& tick) {
  // The host stalled and deadlines were skipped. The simulated device did not stall: integrate
  // the missed periods one by one, each with the commands that had arrived by then (their release
  // time behind the injected latency), as if every tick had run on time.
  pending_count_ = 0;
  command_reader_.take_each([&](const teleop_msg_JointEffortCommand& c, const dds::SampleMeta& m) {
    if (pending_count_ < pending_.size()) pending_[pending_count_++] = {c, m};
    else core_->offer_command(c, tick.time_s, runtime::sample_time(m, tick.wall_time_ns));  // more than the buffer holds: take it at once
  });
  const auto dt_ns = static_cast<int64_t>(dt_s_ * 1e9);
  std::size_t next = 0;
  for (int64_t i = 1; i <= tick.steps; ++i) {
    const int64_t behind = tick.steps - i;  // periods before this tick
    const int64_t period_wall_ns = tick.wall_time_ns - behind * dt_ns;
    const double period_time_s = tick.time_s - static_cast<double>(behind) * dt_s_;
    while (next < pending_count_ && (behind == 0 || pending_[next].meta.available_time_ns <= period_wall_ns)) {
      const auto& p = pending_[next++];
      core_->offer_command(p.command, period_time_s, runtime::sample_time(p.meta, period_wall_ns));
    }
    core_->step(period_time_s, 1, dt_s_, period_wall_ns);
  }
  replayed_periods_ += tick.steps - 1;
}

void PlantNode::report_mode_change(Mode mode, double time_s) const {
  std::cerr << "teleop_plant[" << cfg_.name << "]: t=" << time_s << " s: ";
  switch (mode) {
    case Mode::safe_stop:
      std::cerr << "entering safe stop: no valid command for " << plant_.command_timeout_s * 1e3 << " ms";
      break;
    case Mode::following: std::cerr << "valid commands: following them"; break;
    case Mode::fault: {
      const auto& d = core_->device();
      std::cerr << "DEVICE FAULT: " << robots::to_string(d.fault()) << " at simulated t = " << d.fault_time_s().value_or(-1)
                << " s, q = [" << core_->q().transpose() << "] rad, singularity measure " << d.singularity_measure()
                << ": the simulation stops here, motors off; commands are ignored for the rest of the run";
      break;
    }
  }
  std::cerr << std::endl;
}

// A ROS 2 controller is outside the run: the plant does not wait for it (it holds its safe stop).
void PlantNode::require_matches(dds::MatchWaiter& waiter) {
  if (!ros2_commands_) waiter.add(command_reader_.reader());
}

runtime::TickStatus PlantNode::tick(const runtime::Tick& tick) {
  if (ros2_commands_)
    ros2_commands_->take_each([&](const sensor_msgs_msg_dds__JointState_& js, const dds::SampleMeta& m) {
      core_->offer_command(runtime::command_from_ros2(js, cfg_.robot, ++ros2_commands_taken_), tick.time_s,
                           runtime::sample_time(m, tick.wall_time_ns));
    });
  if (tick.steps <= 1) {
    command_reader_.take_each(tick.release_time_ns(), [&](const teleop_msg_JointEffortCommand& c, const dds::SampleMeta& m) {
      core_->offer_command(c, tick.time_s, runtime::sample_time(m, tick.wall_time_ns));
    });
    // Bring the simulation to this tick's time, choose the torque for the coming period, publish.
    core_->step(tick.time_s, tick.steps, dt_s_, tick.wall_time_ns);
  } else {
    replay_missed_periods(tick);
  }
  publisher_.publish(tick.stamp_ns, tick.wall_time_ns, core_->q(), core_->dq(), core_->applied_torque(), core_->tip_position(),
                     core_->tip_velocity());
  if (contact_force_) {
    contact_force_->publish(publisher_.sequence(), tick.stamp_ns, tick.wall_time_ns, core_->environment_force());
    contact_effort_->publish(publisher_.sequence(), tick.stamp_ns, tick.wall_time_ns, core_->environment_joint_torque());
  }
  log_->begin_row();
  log_->push_int(tick.wall_time_ns);
  log_->push_int(tick.index);
  if (auto change = core_->take_mode_change()) report_mode_change(*change, tick.time_s);
  log_->push_int(static_cast<int64_t>(core_->mode()));
  log_->push_int(static_cast<int64_t>(core_->command_sequence()));
  log_->push_int(static_cast<int64_t>(core_->command_state_sequence()));
  log_->push_int(core_->command_time_ns());
  log_->push_int(core_->command_reference_time_ns());
  log_->push_all(core_->q());
  log_->push_all(core_->dq());
  log_->push_all(core_->applied_torque());
  log_->push_all(core_->tip_position());
  log_->push_all(core_->tip_velocity());
  log_->push(core_->device().singularity_measure());
  if (chain_columns_) {
    const Vector3 chain = core_->device().chain_tip_position().value_or(Vector3::Constant(NAN));
    log_->push_all(chain);
    log_->push((core_->tip_position() - chain).norm());
    log_->push(core_->device().constraint_residual());
  }
  if (contact_force_) {
    log_->push_all(core_->environment_force());
    log_->push(core_->environment_penetration_m());
    log_->push(core_->slave_port_flow().in_j);
    log_->push(core_->slave_port_flow().out_j);
  }
  log_->commit_row();
  return runtime::status_after_logging(*log_);
}

nlohmann::json PlantNode::finish() {
  log_->close();
  const auto& c = core_->command_counters();
  nlohmann::json j;
  j["received"][command_source_] = c.accepted + c.rejected();
  j["rejected"][command_source_] = c.rejected();
  j["rejected_by_reason"][command_source_] = runtime::rejected_by_reason_json(c);
  j["safe_stop_entries"] = core_->safe_stop_entries();
  j["replayed_periods"] = replayed_periods_;
  j["saturated_steps"] = core_->saturated_steps();
  j["end_stop_hits"] = core_->end_stop_hits();
  j["final_mode"] = to_string(core_->mode());
  const auto& device = core_->device();
  if (device.fault() != robots::DeviceFault::none) {
    j["fault"] = {{"kind", robots::to_string(device.fault())},
                  {"time_s", device.fault_time_s().value_or(-1.0)},
                  {"q_rad", std::vector<double>(core_->q().data(), core_->q().data() + core_->q().size())},
                  {"singularity_measure", device.singularity_measure()},
                  {"commands_ignored", core_->commands_ignored_in_fault()}};
  }
  j["links"][plant_.command_in.topic] = runtime::link_counters_json(command_reader_);
  if (const auto* env = core_->environment()) env->report(j["environment"]);
  return j;
}

}  // namespace teleop::plant
