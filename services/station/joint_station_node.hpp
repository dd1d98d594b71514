#pragma once
/// DDS wiring of a joint-space station (`reference.space: joint`): publishes the setpoint of the
/// commanded robot's joints (setpoint_js, a JointState) and one CSV row per tick; no device, so no
/// measured_js / measured_cp.
#include <memory>

#include "dds/topic.hpp"
#include "dds/writer.hpp"
#include "runtime/csv_recorder.hpp"
#include "runtime/service_main.hpp"
#include "station/joint_setpoint_core.hpp"
#include "station/station_setup.hpp"
#include "teleop.h"

namespace teleop::station {

class JointStationNode final : public runtime::ServiceNode {
 public:
  /// Throws config::ScenarioError naming the reference file if its CSV cannot be used.
  explicit JointStationNode(runtime::ServiceContext& ctx);
  void require_matches(dds::MatchWaiter&) override {}  // reads nothing but RunControl
  runtime::TickStatus tick(const runtime::Tick& tick) override;
  nlohmann::json finish() override;

 private:
  const config::ServiceConfig& cfg_;
  JointSetpointCore core_;
  dds::Topic<teleop_msg_JointState> topic_;
  dds::Writer<teleop_msg_JointState> writer_;
  teleop_msg_JointState setpoint_{};
  JointVector zero_effort_;
  uint64_t sequence_ = 0;
  std::unique_ptr<runtime::CsvRecorder> log_;
};

}  // namespace teleop::station
