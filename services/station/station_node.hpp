#pragma once
/// DDS wiring of the station: publishes the master's measured_js / measured_cp and the reference
/// (setpoint_cp), one CSV row per tick; with `coupling`, reads the slave's joint state. With
/// `replay`, the master and its reference are a recording's (RecordedMaster) instead of the core's.
#include <memory>
#include <optional>

#include "dds/impaired_reader.hpp"
#include "runtime/csv_recorder.hpp"
#include "runtime/robot_state_publisher.hpp"
#include "runtime/service_main.hpp"
#include "station/recorded_master.hpp"
#include "station/station_setup.hpp"

namespace teleop::station {

class StationNode final : public runtime::ServiceNode {
 public:
  explicit StationNode(runtime::ServiceContext& ctx);
  void require_matches(dds::MatchWaiter& waiter) override;
  runtime::TickStatus tick(const runtime::Tick& tick) override;
  nlohmann::json finish() override;

 private:
  /// Publishes and logs `master`'s state and reference (a StationCore or a RecordedMaster).
  template <class Master>
  runtime::TickStatus publish_and_log(const Master& master, const runtime::Tick& tick);
  /// The node on the DDS-free `setup`, built first.
  StationNode(runtime::ServiceContext& ctx, StationSetup setup);
  const config::ServiceConfig& cfg_;
  std::unique_ptr<robots::RobotModel> model_;
  std::unique_ptr<StationCore> core_;       ///< null when replaying
  std::unique_ptr<RecordedMaster> replay_;  ///< with `replay`
  double dt_s_;
  runtime::RobotStatePublisher publisher_;
  dds::Topic<teleop_msg_TaskState> setpoint_topic_;
  dds::Writer<teleop_msg_TaskState> setpoint_writer_;
  teleop_msg_TaskState setpoint_{};
  std::unique_ptr<runtime::CsvRecorder> log_;
  /// With `coupling`: the slave's joint state (seed 002 Appendix B's master).
  std::optional<dds::Topic<teleop_msg_JointState>> coupling_topic_;
  std::optional<dds::ImpairedReader<teleop_msg_JointState>> coupling_reader_;
};

}  // namespace teleop::station
