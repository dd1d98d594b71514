#pragma once
/// Task-space reference generators for stations (circle of seed 002 eq. 4.1, step, CSV replay); the
/// station inputs that build them from a scenario are control/inputs/ (task_inputs.cpp).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace teleop::control {

/// A task-space target at one instant.
struct TaskTarget {
  Vector3 position = Vector3::Zero();  ///< [m]
  Vector3 velocity = Vector3::Zero();  ///< [m/s]
};

/// A reference trajectory p(t), v(t) = dp/dt for t >= 0 [s] since the run start.
class ReferenceGenerator {
 public:
  virtual ~ReferenceGenerator() = default;
  virtual TaskTarget sample(double t_s) const = 0;
};

/// p(t) = c + r (cos(w t) e1 + sin(w t) e2), w = 2 pi / period (seed 002 eq. 4.1 with the X-Z plane).
class CircleReference final : public ReferenceGenerator {
 public:
  /// @param plane "xz", "xy" or "yz"; throws std::invalid_argument otherwise
  CircleReference(const Vector3& center_m, double radius_m, double period_s, const std::string& plane);
  TaskTarget sample(double t_s) const override;

 private:
  Vector3 center_, e1_, e2_;
  double radius_, omega_;
};

/// start for t < time, target from then on (velocity 0).
class StepReference final : public ReferenceGenerator {
 public:
  StepReference(const Vector3& start_m, const Vector3& target_m, double time_s);
  TaskTarget sample(double t_s) const override;

 private:
  Vector3 start_, target_;
  double time_;
};

/// Replays rows t_s,x,y,z of a CSV file (header row required, t strictly increasing), linearly
/// interpolated; the velocity is the slope of the current segment; held at the ends.
class CsvReference final : public ReferenceGenerator {
 public:
  /// Throws std::runtime_error naming the file, the line and the problem.
  explicit CsvReference(const std::filesystem::path& file);
  TaskTarget sample(double t_s) const override;

 private:
  std::vector<double> t_;
  std::vector<Vector3> p_;
};

}  // namespace teleop::control
