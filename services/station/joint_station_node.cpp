#include "station/joint_station_node.hpp"

#include <nlohmann/json.hpp>

#include "dds/qos_profiles.hpp"
#include "runfolder/schema.hpp"
#include "runtime/messages.hpp"

namespace teleop::station {

namespace {
/// The generator of the station's joint reference. A CSV's rows are checked only here (the
/// scenario loader checks that the file exists): a bad row is a configuration error of its field.
std::unique_ptr<control::JointReferenceGenerator> make_generator(const runtime::ServiceContext& ctx) {
  const auto& cfg = ctx.service;
  try {
    return control::make_joint_reference(*cfg.station().joint_reference,
                                         *robots::make_robot_model(ctx.scenario.robot(cfg.robot).model));
  } catch (const std::runtime_error& e) {
    throw config::ScenarioError(ctx.scenario.file.string() + ": services." + cfg.name + ".reference.file: " + e.what());
  }
}
}  // namespace

JointStationNode::JointStationNode(runtime::ServiceContext& ctx)
    : cfg_(ctx.service),
      core_(make_generator(ctx)),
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
