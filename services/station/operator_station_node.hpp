#pragma once
/// DDS wiring of a station with an operator (docs/bilateral.md): reads the slave side's tip state
/// and contact force (the links its feedback law needs), publishes the master's measured_js /
/// measured_cp, the intended point (setpoint_cp), the hand's force (measured_cf) and the rendered
/// force (servo_cf) and the operator console (dead-man, clutch, scale), one CSV row per tick.
#include <memory>
#include <optional>

#include "dds/impaired_reader.hpp"
#include "runtime/csv_recorder.hpp"
#include "runtime/force_publisher.hpp"
#include "runtime/robot_state_publisher.hpp"
#include "runtime/service_main.hpp"
#include "station/station_setup.hpp"

namespace teleop::station {

class OperatorStationNode final : public runtime::ServiceNode {
 public:
  explicit OperatorStationNode(runtime::ServiceContext& ctx);
  void require_matches(dds::MatchWaiter& waiter) override;
  runtime::TickStatus tick(const runtime::Tick& tick) override;
  nlohmann::json finish() override;

 private:
  OperatorStationNode(runtime::ServiceContext& ctx, OperatorStationSetup setup);
  void report_staleness(double time_s);
  const config::ServiceConfig& cfg_;
  const config::StationConfig& station_;  ///< cfg_.station()
  std::unique_ptr<robots::RobotModel> model_;
  std::unique_ptr<OperatorStationCore> core_;
  double dt_s_;
  runtime::RobotStatePublisher publisher_;
  dds::Topic<teleop_msg_TaskState> setpoint_topic_;
  dds::Writer<teleop_msg_TaskState> setpoint_writer_;
  teleop_msg_TaskState setpoint_{};
  runtime::WrenchPublisher hand_force_;
  dds::Topic<teleop_msg_OperatorConsole> console_topic_;
  dds::Writer<teleop_msg_OperatorConsole> console_writer_;
  teleop_msg_OperatorConsole console_{};
  std::optional<runtime::WrenchPublisher> rendered_force_;  ///< with feedback
  std::optional<dds::Topic<teleop_msg_TaskState>> slave_state_topic_;
  std::optional<dds::ImpairedReader<teleop_msg_TaskState>> slave_state_reader_;
  std::optional<dds::Topic<teleop_msg_Wrench>> slave_force_topic_;
  std::optional<dds::ImpairedReader<teleop_msg_Wrench>> slave_force_reader_;
  std::optional<dds::Topic<teleop_msg_ChannelPort>> slave_channel_topic_;  ///< with a two-port method
  std::optional<dds::ImpairedReader<teleop_msg_ChannelPort>> slave_channel_reader_;
  std::optional<runtime::ChannelPortPublisher> channel_;
  std::unique_ptr<runtime::CsvRecorder> log_;
};

}  // namespace teleop::station
