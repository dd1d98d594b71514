#include "station/joint_station_node.hpp"

#include <nlohmann/json.hpp>

#include "dds/qos_profiles.hpp"
#include "runfolder/schema.hpp"
#include "runtime/messages.hpp"

namespace teleop::station {

JointStationNode::JointStationNode(runtime::ServiceContext& ctx)
    : cfg_(ctx.service),
      core_(make_joint_reference_generator(ctx.scenario, ctx.service)),
      topic_(ctx.participant, cfg_.station().setpoint_js_topic),
      writer_(ctx.participant, topic_, cfg_.publish_qos_profile),
      zero_effort_(JointVector::Zero(core_.dof())) {
  runtime::set_robot_id(setpoint_.robot_id, cfg_.robot);
  log_ = ctx.open_log();
}

runtime::TickStatus JointStationNode::tick(const runtime::Tick& tick) {
  core_.step(tick.time_s);
  runtime::fill_joint_state(setpoint_, ++sequence_, tick.stamp_ns, core_.qd(), core_.dqd(), zero_effort_);
  writer_.write(setpoint_, tick.wall_time_ns);

  log_->begin_row();
  log_->push_int(tick.wall_time_ns);
  log_->push_int(tick.index);
  log_->push_all(core_.qd());
  log_->push_all(core_.dqd());
  log_->commit_row();
  return runtime::status_after_logging(*log_);
}

nlohmann::json JointStationNode::finish() {
  log_->close();
  nlohmann::json j;
  j["received"] = nlohmann::json::object();
  j["rejected"] = nlohmann::json::object();
  j["setpoints_published"] = sequence_;
  return j;
}

}  // namespace teleop::station
