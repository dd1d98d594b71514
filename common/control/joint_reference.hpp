#pragma once
/// Joint-space reference generators of a station with `reference.space: joint` (step, ramp, CSV
/// replay): the setpoint qd(t), dqd(t) of a robot's joints, published on setpoint_js.
#include <filesystem>
#include <memory>
#include <vector>

#include "core/types.hpp"
#include "robots/robot_model.hpp"

namespace teleop::control {

/// A joint-space target.
struct JointTarget {
  JointVector q;   ///< [rad]
  JointVector dq;  ///< [rad/s]
};

/// A joint trajectory qd(t), dqd(t) for t >= 0 [s] since the run start. sample() never allocates.
class JointReferenceGenerator {
 public:
  virtual ~JointReferenceGenerator() = default;
  /// The setpoint at `t_s` [s]: q [rad] and dq [rad/s], both of size dof().
  virtual JointTarget sample(double t_s) const = 0;
  /// Joint count of the samples.
  virtual int dof() const = 0;
};

/// start for t < time_s, target from then on; velocity 0.
class StepJointReference final : public JointReferenceGenerator {
 public:
  /// @param start_rad, target_rad  [rad], same size (else std::invalid_argument)
  /// @param time_s                 step time [s]
  StepJointReference(const JointVector& start_rad, const JointVector& target_rad, double time_s);
  JointTarget sample(double t_s) const override;
  int dof() const override { return static_cast<int>(start_.size()); }

 private:
  JointVector start_, target_;
  double time_;
};

/// start for t < time_s, then linear to target over [time_s, time_s + duration_s) with the
/// constant velocity (target - start) / duration_s, then target with velocity 0.
class RampJointReference final : public JointReferenceGenerator {
 public:
  /// @param start_rad, target_rad  [rad], same size
  /// @param time_s                 ramp start [s]
  /// @param duration_s             ramp length [s] > 0
  /// Throws std::invalid_argument on a size mismatch or duration_s <= 0.
  RampJointReference(const JointVector& start_rad, const JointVector& target_rad, double time_s, double duration_s);
  JointTarget sample(double t_s) const override;
  int dof() const override { return static_cast<int>(start_.size()); }

 private:
  JointVector start_, target_, slope_;
  double time_, duration_;
};

/// Replays rows t_s,q0,...,q{n-1} of a CSV file (that header row required, t strictly increasing),
/// linearly interpolated; the velocity is the slope of the current segment; held at the ends.
class CsvJointReference final : public JointReferenceGenerator {
 public:
  /// @param limits  the robot's joint limits: n = their size, and every q must lie inside them
  /// Throws std::runtime_error naming the file, the line and the problem.
  CsvJointReference(const std::filesystem::path& file, const robots::JointLimits& limits);
  JointTarget sample(double t_s) const override;
  int dof() const override { return static_cast<int>(q_.front().size()); }

 private:
  std::vector<double> t_;
  std::vector<JointVector> q_;
};

}  // namespace teleop::control
