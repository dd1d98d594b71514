#include "control/reference.hpp"

#include <cmath>
#include <stdexcept>

#include "control/detail/reference_csv.hpp"

namespace teleop::control {

CircleReference::CircleReference(const Vector3& center_m, double radius_m, double period_s, const std::string& plane)
    : center_(center_m), radius_(radius_m), omega_(2.0 * M_PI / period_s) {
  if (plane == "xz") {
    e1_ = Vector3::UnitX();
    e2_ = Vector3::UnitZ();
  } else if (plane == "xy") {
    e1_ = Vector3::UnitX();
    e2_ = Vector3::UnitY();
  } else if (plane == "yz") {
    e1_ = Vector3::UnitY();
    e2_ = Vector3::UnitZ();
  } else {
    throw std::invalid_argument("CircleReference: plane must be xz, xy or yz, got '" + plane + "'");
  }
  if (!(radius_m > 0) || !(period_s > 0)) throw std::invalid_argument("CircleReference: radius and period must be > 0");
}

TaskTarget CircleReference::sample(double t_s) const {
  const double c = std::cos(omega_ * t_s), s = std::sin(omega_ * t_s);
  return {center_ + radius_ * (c * e1_ + s * e2_), radius_ * omega_ * (-s * e1_ + c * e2_)};
}

StepReference::StepReference(const Vector3& start_m, const Vector3& target_m, double time_s)
    : start_(start_m), target_(target_m), time_(time_s) {}

TaskTarget StepReference::sample(double t_s) const { return {t_s < time_ ? start_ : target_, Vector3::Zero()}; }

CsvReference::CsvReference(const std::filesystem::path& file) {
  // Any first row is taken as the header: task-space files were never required to name their columns.
  const auto rows = detail::read_reference_csv(file, {"t_s", "x", "y", "z"}, false);
  t_ = rows.t_s;
  for (const auto& v : rows.values) p_.emplace_back(v[0], v[1], v[2]);
}

TaskTarget CsvReference::sample(double t_s) const {
  TaskTarget out;
  detail::sample_linear(t_, p_, t_s, out.position, out.velocity);
  return out;
}

}  // namespace teleop::control
