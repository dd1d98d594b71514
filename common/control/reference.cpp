#include "control/reference.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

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
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open reference CSV");
  std::string line;
  std::getline(in, line);  // header
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    // Exactly four complete numeric fields: an empty or trailing-garbage cell must not shift columns.
    std::vector<double> values;
    std::istringstream row(line);
    bool ok = true;
    for (std::string cell; std::getline(row, cell, ',');) {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(cell, &used);
      } catch (const std::exception&) {
        ok = false;
        break;
      }
      while (used < cell.size() && std::isspace(static_cast<unsigned char>(cell[used]))) ++used;
      if (used != cell.size() || !std::isfinite(v)) {
        ok = false;
        break;
      }
      values.push_back(v);
    }
    if (!line.empty() && line.back() == ',') ok = false;
    if (!ok || values.size() != 4)
      throw std::runtime_error(file.string() + ":" + std::to_string(line_no) + ": expected 4 finite numbers t_s,x,y,z");
    const double t = values[0], x = values[1], y = values[2], z = values[3];
    if (!t_.empty() && t <= t_.back())
      throw std::runtime_error(file.string() + ":" + std::to_string(line_no) + ": t_s must increase (got " +
                               std::to_string(t) + ")");
    t_.push_back(t);
    p_.emplace_back(x, y, z);
  }
  if (t_.empty()) throw std::runtime_error(file.string() + ": reference CSV has no rows");
}

TaskTarget CsvReference::sample(double t_s) const {
  if (t_s <= t_.front()) return {p_.front(), Vector3::Zero()};
  if (t_s >= t_.back()) return {p_.back(), Vector3::Zero()};
  const auto hi = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t_s) - t_.begin());
  const std::size_t lo = hi - 1;
  const double span = t_[hi] - t_[lo];
  const double a = (t_s - t_[lo]) / span;
  return {(1 - a) * p_[lo] + a * p_[hi], (p_[hi] - p_[lo]) / span};
}

std::unique_ptr<ReferenceGenerator> make_reference(const config::ReferenceConfig& cfg) {
  using Type = config::ReferenceConfig::Type;
  switch (cfg.type) {
    case Type::circle: return std::make_unique<CircleReference>(cfg.center_m, cfg.radius_m, cfg.period_s, cfg.plane);
    case Type::step: return std::make_unique<StepReference>(cfg.step_start_m, cfg.step_target_m, cfg.step_time_s);
    case Type::csv: return std::make_unique<CsvReference>(cfg.csv_path);
  }
  throw std::invalid_argument("make_reference: unknown reference type");
}

}  // namespace teleop::control
