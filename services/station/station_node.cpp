#include "station/station_node.hpp"

#include <nlohmann/json.hpp>

#include "runfolder/schema.hpp"
#include "runtime/input_report.hpp"
#include "runtime/link_report.hpp"

namespace teleop::station {

StationNode::StationNode(runtime::ServiceContext& ctx)
    : StationNode(ctx, ctx.service.station().replay ? make_replay_setup(ctx.scenario, ctx.service)
                                                    : make_station_setup(ctx.scenario, ctx.service)) {}

StationNode::StationNode(runtime::ServiceContext& ctx, StationSetup setup)
    : cfg_(ctx.service),
      model_(std::move(setup.model)),
      core_(std::move(setup.core)),
      replay_(std::move(setup.replay)),
      dt_s_(runtime::period_s(cfg_.rate_hz)),
      publisher_(ctx.participant, cfg_.robot, cfg_.station().measured_js_topic, cfg_.station().measured_cp_topic,
                 cfg_.publish_qos_profile, ctx.scenario.ros2),
      setpoint_topic_(ctx.participant, cfg_.station().setpoint_cp_topic),
      setpoint_writer_(ctx.participant, setpoint_topic_, cfg_.publish_qos_profile) {
  runtime::set_robot_id(setpoint_.robot_id, cfg_.robot);
  if (const auto& l = cfg_.station().coupling_in) {
    coupling_topic_.emplace(ctx.participant, l->topic);
    coupling_reader_.emplace(ctx.participant, *coupling_topic_, l->qos_profile, l->latency, l->writer);
    ctx.lockstep_inputs.add(*coupling_reader_);
  }
  log_ = ctx.open_log();
}

void StationNode::require_matches(dds::MatchWaiter& waiter) {
  if (coupling_reader_) waiter.add(coupling_reader_->reader());
}

runtime::TickStatus StationNode::tick(const runtime::Tick& tick) {
  if (replay_) {
    replay_->advance(tick.wall_time_ns);
    return publish_and_log(*replay_, tick);
  }
  if (coupling_reader_)
    coupling_reader_->take_each(tick.release_time_ns(), [&](const teleop_msg_JointState& s, const dds::SampleMeta& m) {
      core_->offer_slave_state(s, tick.time_s, runtime::sample_time(m, tick.wall_time_ns));
    });
  core_->step(tick.time_s, tick.steps, dt_s_);
  return publish_and_log(*core_, tick);
}

template <class Master>
runtime::TickStatus StationNode::publish_and_log(const Master& master, const runtime::Tick& tick) {
  publisher_.publish(tick.stamp_ns, tick.wall_time_ns, master.measured_q(), master.measured_dq(), master.torque(),
                     master.measured_tip_position(), master.measured_tip_velocity());
  const auto& ref = master.reference();
  setpoint_.sequence_number = publisher_.sequence();
  setpoint_.source_time_ns = tick.stamp_ns;
  for (int i = 0; i < 3; ++i) {
    setpoint_.position[i] = ref.position(i);
    setpoint_.velocity[i] = ref.velocity(i);
  }
  setpoint_writer_.write(setpoint_, tick.wall_time_ns);

  log_->begin_row();
  log_->push_int(tick.wall_time_ns);
  log_->push_int(tick.index);
  log_->push_all(ref.position);
  log_->push_all(ref.velocity);
  log_->push_all(master.measured_q());
  log_->push_all(master.measured_dq());
  log_->push_all(master.torque());
  log_->push_all(master.measured_tip_position());
  log_->push_all(master.measured_tip_velocity());
  log_->commit_row();
  return runtime::status_after_logging(*log_);
}

nlohmann::json StationNode::finish() {
  log_->close();
  nlohmann::json j;
  j["received"] = nlohmann::json::object();
  j["rejected"] = nlohmann::json::object();
  if (replay_) j["replay"] = replay_->report(cfg_.station());
  else j["unreachable_references"] = core_->unreachable_references();
  if (const auto& l = cfg_.station().coupling_in)
    runtime::add_input_report(j, l->topic, core_->coupling_counters(), *core_->coupling_watch(), *coupling_reader_);
  return j;
}

}  // namespace teleop::station
