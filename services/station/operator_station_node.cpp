#include "station/operator_station_node.hpp"

#include <nlohmann/json.hpp>

#include <iostream>

#include "runtime/input_report.hpp"
#include "runtime/link_report.hpp"

namespace teleop::station {

OperatorStationNode::OperatorStationNode(runtime::ServiceContext& ctx)
    : OperatorStationNode(ctx, make_operator_station_setup(ctx.scenario, ctx.service, ctx.clock_uncertainty_s)) {}

OperatorStationNode::OperatorStationNode(runtime::ServiceContext& ctx, OperatorStationSetup setup)
    : cfg_(ctx.service),
      station_(cfg_.station()),
      model_(std::move(setup.model)),
      core_(std::move(setup.core)),
      dt_s_(runtime::period_s(cfg_.rate_hz)),
      publisher_(ctx.participant, cfg_.robot, station_.measured_js_topic, station_.measured_cp_topic,
                 cfg_.publish_qos_profile, ctx.scenario.ros2),
      setpoint_topic_(ctx.participant, station_.setpoint_cp_topic),
      setpoint_writer_(ctx.participant, setpoint_topic_, cfg_.publish_qos_profile),
      hand_force_(ctx.participant, cfg_.robot, station_.measured_cf_topic, cfg_.publish_qos_profile, ctx.scenario.ros2),
      console_topic_(ctx.participant, station_.console.topic),
      console_writer_(ctx.participant, console_topic_, cfg_.publish_qos_profile) {
  runtime::set_robot_id(setpoint_.robot_id, cfg_.robot);
  runtime::set_robot_id(console_.robot_id, cfg_.robot);
  if (const auto& fb = station_.feedback) {
    rendered_force_.emplace(ctx.participant, cfg_.robot, station_.servo_cf_topic, cfg_.publish_qos_profile, ctx.scenario.ros2);
    if (fb->reads_state) {
      const auto& l = fb->state_in;
      slave_state_topic_.emplace(ctx.participant, l.topic);
      slave_state_reader_.emplace(ctx.participant, *slave_state_topic_, l.qos_profile, l.latency, l.writer);
      ctx.lockstep_inputs.add(*slave_state_reader_);
    }
    if (fb->reads_force) {
      const auto& l = fb->force_in;
      slave_force_topic_.emplace(ctx.participant, l.topic);
      slave_force_reader_.emplace(ctx.participant, *slave_force_topic_, l.qos_profile, l.latency, l.writer);
      ctx.lockstep_inputs.add(*slave_force_reader_);
    }
    if (const auto& ch = fb->channel) {
      slave_channel_topic_.emplace(ctx.participant, ch->in.topic);
      slave_channel_reader_.emplace(ctx.participant, *slave_channel_topic_, ch->in.qos_profile, ch->in.latency,
                                    ch->in.writer);
      ctx.lockstep_inputs.add(*slave_channel_reader_);
      channel_.emplace(ctx.participant, cfg_.robot, ch->topic, cfg_.publish_qos_profile);
    }
  }
  log_ = ctx.open_log();
}

void OperatorStationNode::require_matches(dds::MatchWaiter& waiter) {
  if (slave_state_reader_) waiter.add(slave_state_reader_->reader());
  if (slave_force_reader_) waiter.add(slave_force_reader_->reader());
  if (slave_channel_reader_) waiter.add(slave_channel_reader_->reader());
}

runtime::TickStatus OperatorStationNode::tick(const runtime::Tick& tick) {
  const int64_t now = tick.release_time_ns();
  if (slave_state_reader_)
    slave_state_reader_->take_each(now, [&](const teleop_msg_TaskState& s, const dds::SampleMeta& m) {
      core_->offer_slave_state(s, tick.time_s, runtime::sample_time(m, tick.wall_time_ns));
    });
  if (slave_force_reader_)
    slave_force_reader_->take_each(now, [&](const teleop_msg_Wrench& w, const dds::SampleMeta& m) {
      core_->offer_slave_force(w, tick.time_s, runtime::sample_time(m, tick.wall_time_ns));
    });
  if (slave_channel_reader_)
    slave_channel_reader_->take_each(now, [&](const teleop_msg_ChannelPort& c, const dds::SampleMeta& m) {
      core_->offer_slave_channel(c, tick.time_s, runtime::sample_time(m, tick.wall_time_ns));
    });
  core_->step(tick.time_s, tick.steps, dt_s_);
  report_staleness(tick.time_s);
  publisher_.publish(tick.stamp_ns, tick.wall_time_ns, core_->measured_q(), core_->measured_dq(), core_->torque(),
                     core_->measured_tip_position(), core_->measured_tip_velocity());
  const uint64_t seq = publisher_.sequence();
  const auto& intent = core_->reference();
  setpoint_.sequence_number = seq;
  setpoint_.source_time_ns = tick.stamp_ns;
  for (int i = 0; i < 3; ++i) {
    setpoint_.position[i] = intent.position(i);
    setpoint_.velocity[i] = intent.velocity(i);
  }
  setpoint_writer_.write(setpoint_, tick.wall_time_ns);
  hand_force_.publish(seq, tick.stamp_ns, tick.wall_time_ns, core_->hand_force());
  if (rendered_force_) rendered_force_->publish(seq, tick.stamp_ns, tick.wall_time_ns, core_->feedback_force());
  console_.sequence_number = seq;
  console_.source_time_ns = tick.stamp_ns;
  console_.operator_present = core_->operator_present();
  console_.clutch = core_->clutched();
  console_.force_feedback_scale = core_->force_feedback_scale();
  console_writer_.write(console_, tick.wall_time_ns);
  const auto& flow = core_->port_flow();
  if (channel_) channel_->publish(seq, tick.stamp_ns, tick.wall_time_ns, flow.in_j, flow.out_j, core_->port()->outgoing_wave());

  log_->begin_row();
  log_->push_int(tick.wall_time_ns);
  log_->push_int(tick.index);
  log_->push_all(intent.position);
  log_->push_all(intent.velocity);
  log_->push_all(core_->measured_q());
  log_->push_all(core_->measured_dq());
  log_->push_all(core_->torque());
  log_->push_all(core_->measured_tip_position());
  log_->push_all(core_->measured_tip_velocity());
  log_->push_all(core_->hand_position());
  log_->push_all(core_->hand_force());
  log_->push_all(core_->feedback_force());
  log_->push(core_->hand_energy_j());
  log_->push(core_->feedback_energy_j());
  log_->push_int(core_->operator_present() ? 1 : 0);
  log_->push_int(core_->clutched() ? 1 : 0);
  log_->push(core_->feedback_gain());
  const auto* port = core_->port();
  log_->push(port ? port->observed_energy_j() : 0.0);
  log_->push(port ? port->dissipated_energy_j() : 0.0);
  log_->push(flow.in_j);
  log_->push(flow.out_j);
  log_->push(core_->slave_channel_in_j());
  log_->commit_row();
  return runtime::status_after_logging(*log_);
}

void OperatorStationNode::report_staleness(double time_s) {
  auto report = [&](std::optional<bool> change, const runtime::StaleWatch& watch, const config::LinkConfig& link) {
    if (!change) return;
    std::cerr << "teleop_station[" << cfg_.name << "]: t=" << time_s << " s: " << link.topic;
    if (*change)
      std::cerr << " fresh again: rendering it";
    else
      std::cerr << " stale: no valid sample for " << watch.max_age_s() * 1e3 << " ms: rendering no force from it";
    std::cerr << std::endl;
  };
  if (slave_state_reader_) report(core_->take_state_change(), core_->state_watch(), station_.feedback->state_in);
  if (slave_force_reader_) report(core_->take_force_change(), core_->force_watch(), station_.feedback->force_in);
}

nlohmann::json OperatorStationNode::finish() {
  log_->close();
  nlohmann::json j;
  j["received"] = nlohmann::json::object();
  j["rejected"] = nlohmann::json::object();
  if (slave_state_reader_)
    runtime::add_input_report(j, station_.feedback->state_in.topic, core_->state_counters(), core_->state_watch(),
                              *slave_state_reader_);
  if (slave_force_reader_)
    runtime::add_input_report(j, station_.feedback->force_in.topic, core_->force_counters(), core_->force_watch(),
                              *slave_force_reader_);
  if (slave_channel_reader_)
    runtime::add_input_report(j, station_.feedback->channel->in.topic, core_->channel_counters(), core_->channel_watch(),
                              *slave_channel_reader_);
  core_->hand().report(j["operator"]);
  if (const auto* port = core_->port()) port->report(j["feedback"]);
  j["hand_energy_j"] = core_->hand_energy_j();
  j["feedback_energy_j"] = core_->feedback_energy_j();
  j["saturated_periods"] = core_->saturated_periods();
  return j;
}

}  // namespace teleop::station
