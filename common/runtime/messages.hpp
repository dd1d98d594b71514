#pragma once
/// Checks and conversions between the IDL message structs and the Eigen types of the cores.
///
/// Every received sample passes one of the check_* functions before anything uses it: a sample
/// for another robot, with the wrong joint count, a NaN/Inf, or a value outside its plausible range
/// is rejected (and counted by the caller), never applied.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "core/types.hpp"
#include "teleop.h"

namespace teleop::runtime {

/// Why a received sample was rejected. `too_old`: older than its input's limit by its writer's stamp
/// (check_age).
enum class Rejection { none, wrong_robot, joint_count, non_finite, out_of_range, too_old };

const char* to_string(Rejection r);

/// Per-reason rejection counters of one input.
struct RejectionCounters {
  int64_t accepted = 0;
  int64_t wrong_robot = 0;
  int64_t joint_count = 0;
  int64_t non_finite = 0;
  int64_t out_of_range = 0;
  int64_t too_old = 0;
  /// Counts one check result.
  void count(Rejection r);
  int64_t rejected() const { return wrong_robot + joint_count + non_finite + out_of_range + too_old; }
};

/// When a received sample was sent, as its reader sees it, on the run clock (core/run_clock.hpp;
/// in lockstep, simulated time). The default (both 0) is a sample of age 0.
struct SampleTime {
  int64_t now_ns = 0;   ///< the reader's tick time [ns]
  /// The writer's source time stamp plus the delay the framework injected on the link for this
  /// sample (dds::SampleMeta::injected_delay_ns) [ns]: when a perfect network would have delivered it.
  int64_t sent_ns = 0;
  /// now_ns - sent_ns [s]: the time the sample spent beyond what the scenario's `latency:` injects.
  [[nodiscard]] double age_s() const { return static_cast<double>(now_ns - sent_ns) * 1e-9; }
};

/// The age limit of one input (docs/topics.md, "Stale inputs").
struct AgeLimit {
  double max_age_s = 0;            ///< the input's limit [s], > 0
  /// How far the writer's and the reader's run clocks may disagree [s], >= 0: the limit is widened
  /// by it (0 on one host and in lockstep).
  double clock_uncertainty_s = 0;
  /// max_age_s + clock_uncertainty_s in whole ns (ages are compared in ns: exact in lockstep).
  [[nodiscard]] int64_t limit_ns() const { return std::llround((max_age_s + clock_uncertainty_s) * 1e9); }
  /// too_old if `t` is older than max_age_s + clock_uncertainty_s, else none.
  [[nodiscard]] Rejection check(const SampleTime& t) const {
    return t.now_ns - t.sent_ns > limit_ns() ? Rejection::too_old : Rejection::none;
  }
};

/// Plausibility bounds of joint samples (beyond them a sample is corrupt, not a state).
struct JointBounds {
  JointVector q_min, q_max;  ///< [rad]; positions outside are out of range
  double max_abs_velocity_rad_s = 100.0;
  double max_abs_effort_nm = 100.0;
};

inline bool same_robot(const char* id, std::string_view robot_id) {
  return std::strncmp(id, robot_id.data(), robot_id.size()) == 0 && id[robot_id.size()] == '\0';
}

/// Copies `text` into a fixed IDL string (string<N-1>: truncated to fit, always terminated).
template <std::size_t N>
inline void set_bounded_string(char (&dst)[N], std::string_view text) {
  const std::size_t n = std::min<std::size_t>(text.size(), N - 1);
  std::memcpy(dst, text.data(), n);
  dst[n] = '\0';
}

/// Copies `robot_id` into a fixed IDL string (truncated to fit, always terminated).
inline void set_robot_id(char (&dst)[32], std::string_view robot_id) { set_bounded_string(dst, robot_id); }

Rejection check_joint_state(const teleop_msg_JointState& m, std::string_view robot_id, int dof, const JointBounds& b);
Rejection check_effort_command(const teleop_msg_JointEffortCommand& m, std::string_view robot_id, int dof,
                               double max_abs_effort_nm);
/// @param max_abs_position_m  |p| beyond this is out of range [m]
Rejection check_task_state(const teleop_msg_TaskState& m, double max_abs_position_m = 10.0,
                           double max_abs_velocity_m_s = 100.0);

/// Beyond this a tip force is corrupt rather than large [N] (the PHANToMs peak at 3.3-8.5 N, a UR10
/// at a few hundred): rejected as out_of_range, never rendered or applied.
inline constexpr double kImplausibleForceN = 1000.0;
/// Beyond this a tip torque is corrupt [N m].
inline constexpr double kImplausibleTorqueNm = 100.0;

/// A Wrench (measured_cf, servo_cf) of robot `robot_id`: finite, |force| components within
/// `max_abs_force_n`, |torque| within kImplausibleTorqueNm.
Rejection check_wrench(const teleop_msg_Wrench& m, std::string_view robot_id, double max_abs_force_n = kImplausibleForceN);
/// A JointEffort (measured_jf) of robot `robot_id` with `dof` joints, each within `max_abs_effort_nm`.
Rejection check_joint_effort(const teleop_msg_JointEffort& m, std::string_view robot_id, int dof,
                             double max_abs_effort_nm);
/// An OperatorConsole of the station's master `robot_id`: force_feedback_scale finite and in [0, 1].
Rejection check_console(const teleop_msg_OperatorConsole& m, std::string_view robot_id);

/// Beyond this a port's energy is corrupt [J]: a 3 W haptic device would need 4 days to exchange it.
inline constexpr double kImplausibleEnergyJ = 1e6;
/// Beyond this a wave component is corrupt [sqrt(W)]: |u|^2 / 2 is a power of 5e7 W.
inline constexpr double kImplausibleWave = 1e4;
/// A ChannelPort of robot `robot_id`: finite, both energies in [0, kImplausibleEnergyJ], each wave
/// component within kImplausibleWave. (That an energy never decreases is the reader's check: it needs
/// the previous sample.)
Rejection check_channel_port(const teleop_msg_ChannelPort& m, std::string_view robot_id);

/// The force of a Wrench [N].
inline Vector3 force_of(const teleop_msg_Wrench& m) { return {m.force[0], m.force[1], m.force[2]}; }
/// Fills the data of a Wrench sample (robot_id is left as it is); torque 0 (a point contact).
inline void fill_wrench(teleop_msg_Wrench& m, uint64_t sequence, int64_t source_time_ns, const Vector3& force_n) {
  m.sequence_number = sequence;
  m.source_time_ns = source_time_ns;
  for (int i = 0; i < 3; ++i) {
    m.force[i] = force_n(i);
    m.torque[i] = 0.0;
  }
}

/// First `n` entries of an IDL joint array as a JointVector.
inline JointVector to_vector(const double (&a)[7], int n) { return Eigen::Map<const Eigen::VectorXd>(a, n); }
/// Writes v into an IDL joint array, zero-filling the unused tail.
inline void to_array(const JointVector& v, double (&a)[7]) {
  for (int i = 0; i < 7; ++i) a[i] = i < v.size() ? v(i) : 0.0;
}

/// Fills the data of a JointState sample (robot_id is left as it is): joint_count = q.size();
/// q [rad], dq [rad/s], tau [N m] of that size; `source_time_ns` on the writer's application clock.
inline void fill_joint_state(teleop_msg_JointState& m, uint64_t sequence, int64_t source_time_ns, const JointVector& q,
                             const JointVector& dq, const JointVector& tau) {
  m.sequence_number = sequence;
  m.source_time_ns = source_time_ns;
  m.joint_count = static_cast<uint8_t>(q.size());
  to_array(q, m.position);
  to_array(dq, m.velocity);
  to_array(tau, m.effort);
}

}  // namespace teleop::runtime
