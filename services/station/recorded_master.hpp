#pragma once
/// A replaying station's master (`replay:`, docs/recording.md#replay), without DDS: the recorded
/// samples of a station's three topics (measured_js, measured_cp, setpoint_cp), loaded from an MCAP
/// recording and played back against the station's ticks. The earliest recorded sample plays at the
/// first tick; from there each plays at the first tick at or after its recorded time (its DDS source
/// stamp plus that offset), so a lockstep recording replayed by a station of the same rate and phase
/// publishes every sample at the tick it was first published, with the same values. After the last
/// sample the master holds its last recorded state.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "config/scenario.hpp"
#include "control/reference.hpp"
#include "core/types.hpp"
#include "runtime/messages.hpp"

namespace teleop::station {

/// One recorded sample and when it was published [ns since the Unix epoch, its DDS source stamp].
template <class T>
struct Recorded {
  int64_t published_ns = 0;
  T sample{};
};

/// What a recording holds of one station's topics, each in publication order.
struct RecordedMasterTracks {
  std::filesystem::path file;
  std::vector<Recorded<teleop_msg_JointState>> measured_js;
  std::vector<Recorded<teleop_msg_TaskState>> measured_cp;
  std::vector<Recorded<teleop_msg_TaskState>> setpoint_cp;
};

/// What every recorded sample must be, checked as a received one is (runtime::check_joint_state,
/// check_task_state): of the station's robot, with its joint count, finite, inside `bounds`.
struct MasterChecks {
  std::string robot_id;
  int dof = 0;
  runtime::JointBounds bounds;
};

/// Reads station `st`'s topics (its measured_js_topic, measured_cp_topic, setpoint_cp_topic) from the
/// MCAP file `file`. Throws std::runtime_error naming the file and what is wrong: not an MCAP file; a
/// topic it does not hold (the topics it holds are listed), of another type, or written by more than
/// one writer; a sample that does not decode or fails `checks` (its topic and sequence). A file cut by
/// a crash is read up to its last whole chunk.
RecordedMasterTracks load_recorded_master(const std::filesystem::path& file, const config::StationConfig& st,
                                          const MasterChecks& checks);

class RecordedMaster {
 public:
  RecordedMaster(RecordedMasterTracks tracks, int dof);

  /// Plays every sample due at run time `now_ns` [ns since the Unix epoch]: the first call fixes the
  /// offset between the recording's time and the run's. Does not allocate.
  void advance(int64_t now_ns);

  /// The latest played samples, as the station core's accessors (what the station publishes and logs).
  const control::TaskTarget& reference() const { return reference_; }
  const JointVector& measured_q() const { return q_; }
  const JointVector& measured_dq() const { return dq_; }
  const JointVector& torque() const { return tau_; }
  const Vector3& measured_tip_position() const { return tip_; }
  const Vector3& measured_tip_velocity() const { return tip_velocity_; }
  /// Every recorded sample has played.
  [[nodiscard]] bool ended() const;
  /// "file", "recorded_s" (the recording's span), "offset_s" (run time minus recorded time), per
  /// topic the samples "played" of "recorded", and "ended_at_ns" (the run clock at the tick that
  /// played the last sample; null while samples remain).
  [[nodiscard]] nlohmann::json report(const config::StationConfig& st) const;

 private:
  RecordedMasterTracks tracks_;
  std::size_t next_js_ = 0, next_cp_ = 0, next_setpoint_ = 0;
  bool started_ = false;
  int64_t offset_ns_ = 0;     // run time - recorded time
  int64_t ended_at_ns_ = 0;   // run time of the tick that played the last sample
  control::TaskTarget reference_;
  JointVector q_, dq_, tau_;
  Vector3 tip_ = Vector3::Zero(), tip_velocity_ = Vector3::Zero();
};

}  // namespace teleop::station
