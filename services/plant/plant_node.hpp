#pragma once
/// DDS wiring of the plant: servo_jf in, measured_js / measured_cp out (and, with an environment,
/// measured_cf / measured_jf), one CSV row per tick.
#include <array>
#include <memory>
#include <optional>

#include "plant/plant_setup.hpp"
#include "runtime/csv_recorder.hpp"
#include "runtime/force_publisher.hpp"
#include "runtime/link_report.hpp"
#include "runtime/robot_state_publisher.hpp"
#include "runtime/service_main.hpp"
#include "dds/foreign_reader.hpp"
#include "dds/ros2_topic_traits.hpp"
#include "dds/impaired_reader.hpp"
#include "dds/reader.hpp"

namespace teleop::plant {

class PlantNode final : public runtime::ServiceNode {
 public:
  explicit PlantNode(runtime::ServiceContext& ctx);
  void require_matches(dds::MatchWaiter& waiter) override;
  runtime::TickStatus tick(const runtime::Tick& tick) override;
  /// A tick after skipped deadlines: the missed periods are simulated one by one.
  void replay_missed_periods(const runtime::Tick& tick);
  nlohmann::json finish() override;

 private:
  /// The node on the DDS-free `setup`, built first.
  PlantNode(runtime::ServiceContext& ctx, PlantSetup setup);
  /// One stderr line per mode change (the fault line names the fault, time, posture).
  void report_mode_change(Mode mode, double time_s) const;

  const config::ServiceConfig& cfg_;
  const config::PlantConfig& plant_;  ///< cfg_.plant()
  std::unique_ptr<robots::RobotModel> model_;
  std::unique_ptr<PlantCore> core_;
  double dt_s_;
  dds::Topic<teleop_msg_JointEffortCommand> command_topic_;
  dds::ImpairedReader<teleop_msg_JointEffortCommand> command_reader_;  ///< latency: plant_.command_in.latency
  /// `command_format: ros2`: a ROS 2 controller's sensor_msgs/JointState efforts, from outside the run.
  std::optional<dds::ForeignReader<sensor_msgs_msg_dds__JointState_>> ros2_commands_;
  uint64_t ros2_commands_taken_ = 0;
  std::string command_source_ = plant_.command_in.topic;  ///< the topic the commands come from
  runtime::RobotStatePublisher publisher_;
  /// With an environment: its force on the tip (measured_cf) and on the joints (measured_jf).
  std::optional<runtime::WrenchPublisher> contact_force_;
  std::optional<runtime::JointEffortPublisher> contact_effort_;
  std::unique_ptr<runtime::CsvRecorder> log_;
  /// The device is driven through a virtual chain: its CSV has the chain_plant columns.
  bool chain_columns_ = false;
  /// Commands taken in a tick that follows skipped deadlines, replayed period by period.
  struct PendingCommand {
    teleop_msg_JointEffortCommand command;
    dds::SampleMeta meta;
  };
  std::array<PendingCommand, 256> pending_{};
  std::size_t pending_count_ = 0;
  int64_t replayed_periods_ = 0;
};

}  // namespace teleop::plant
