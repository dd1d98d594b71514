#pragma once
/// DDS wiring of the controller: the robot's measured_js and a reference (TaskState, or JointState
/// with `reference.space: joint`) in, servo_jf out, one CSV row per tick. Its law is designed at
/// start-up, before any DDS entity (controller_setup.hpp); a design that fails is a configuration
/// error naming the controller and the reason.
#include <memory>
#include <optional>

#include "controller/controller_setup.hpp"
#include "dds/impaired_reader.hpp"
#include "dds/reader.hpp"
#include "dds/writer.hpp"
#include "runtime/ros2_mirror.hpp"
#include "runtime/force_publisher.hpp"
#include "runtime/csv_recorder.hpp"
#include "runtime/link_report.hpp"
#include "runtime/service_main.hpp"

namespace teleop::controller {

class ControllerNode final : public runtime::ServiceNode {
 public:
  explicit ControllerNode(runtime::ServiceContext& ctx);
  void require_matches(dds::MatchWaiter& waiter) override;
  runtime::TickStatus tick(const runtime::Tick& tick) override;
  nlohmann::json finish() override;

 private:
  /// The node on the DDS-free `setup`, built first (a failing design creates no DDS entity).
  ControllerNode(runtime::ServiceContext& ctx, ControllerSetup setup);
  void take_estimates(int64_t now_ns);  // the predictor's horizon from the delay estimator
  void report_staleness(double time_s);  // a line on stderr when an input turns stale or fresh
  const config::ServiceConfig& cfg_;
  const config::ControllerConfig& ctrl_;  ///< cfg_.controller()
  std::unique_ptr<robots::RobotModel> model_;
  std::unique_ptr<ControllerCore> core_;
  nlohmann::json design_;  ///< what the law was designed as (finish() reports it)
  dds::Topic<teleop_msg_JointState> state_topic_;
  dds::Topic<teleop_msg_JointEffortCommand> command_topic_;
  dds::ImpairedReader<teleop_msg_JointState> state_reader_;      ///< latency: ctrl_.state_in.latency
  // The reference reader of ctrl_.reference_space, latency ctrl_.reference_in.latency.
  std::optional<dds::Topic<teleop_msg_TaskState>> task_reference_topic_;
  std::optional<dds::ImpairedReader<teleop_msg_TaskState>> task_reference_reader_;
  std::optional<dds::Topic<teleop_msg_JointState>> joint_reference_topic_;
  std::optional<dds::ImpairedReader<teleop_msg_JointState>> joint_reference_reader_;
  dds::Writer<teleop_msg_JointEffortCommand> command_writer_;
  teleop_msg_JointEffortCommand command_{};
  /// The ROS 2 mode's mirror of the commands (rt/<command topic>, efforts only).
  std::optional<runtime::Ros2JointStateWriter> ros2_command_;
  int64_t commands_sent_ = 0;
  std::unique_ptr<runtime::CsvRecorder> log_;
  std::optional<dds::Topic<teleop_msg_DelayEstimate>> estimate_topic_;  ///< with predictor.horizon_from
  std::optional<dds::ImpairedReader<teleop_msg_DelayEstimate>> estimate_reader_;
  int64_t estimates_used_ = 0;
  std::optional<dds::Topic<teleop_msg_OperatorConsole>> console_topic_;  ///< with a console link
  std::optional<dds::ImpairedReader<teleop_msg_OperatorConsole>> console_reader_;
  std::optional<dds::Topic<teleop_msg_ChannelPort>> channel_topic_;  ///< with a two-port passivity method
  std::optional<dds::ImpairedReader<teleop_msg_ChannelPort>> channel_reader_;
  std::optional<runtime::ChannelPortPublisher> channel_;
  uint64_t channel_sent_ = 0;
};

}  // namespace teleop::controller
