#include "control/joint_reference.hpp"

#include <sstream>
#include <stdexcept>
#include <string>

#include "control/detail/reference_csv.hpp"

namespace teleop::control {
namespace {

void require_same_size(const JointVector& start, const JointVector& target, const char* who) {
  if (start.size() != target.size() || start.size() == 0)
    throw std::invalid_argument(std::string(who) + ": start and target must have the same, non-zero size (got " +
                                std::to_string(start.size()) + " and " + std::to_string(target.size()) + ")");
}

JointVector to_joint_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

StepJointReference::StepJointReference(const JointVector& start_rad, const JointVector& target_rad, double time_s)
    : start_(start_rad), target_(target_rad), time_(time_s) {
  require_same_size(start_, target_, "StepJointReference");
}

JointTarget StepJointReference::sample(double t_s) const {
  return {t_s < time_ ? start_ : target_, JointVector::Zero(start_.size())};
}

RampJointReference::RampJointReference(const JointVector& start_rad, const JointVector& target_rad, double time_s,
                                       double duration_s)
    : start_(start_rad), target_(target_rad), time_(time_s), duration_(duration_s) {
  require_same_size(start_, target_, "RampJointReference");
  if (!(duration_s > 0)) throw std::invalid_argument("RampJointReference: duration_s must be > 0");
  slope_ = (target_ - start_) / duration_;
}

JointTarget RampJointReference::sample(double t_s) const {
  const double into = t_s - time_;
  if (into < 0) return {start_, JointVector::Zero(start_.size())};
  if (into >= duration_) return {target_, JointVector::Zero(start_.size())};
  return {start_ + slope_ * into, slope_};
}

CsvJointReference::CsvJointReference(const std::filesystem::path& file, const robots::JointLimits& limits) {
  const auto n = static_cast<int>(limits.q_min.size());
  std::vector<std::string> columns = {"t_s"};
  for (int i = 0; i < n; ++i) columns.push_back("q" + std::to_string(i));
  const auto rows = detail::read_reference_csv(file, columns, true);
  t_ = rows.t_s;
  for (std::size_t k = 0; k < rows.values.size(); ++k) {
    const JointVector q = to_joint_vector(rows.values[k]);
    for (int i = 0; i < n; ++i)
      if (q(i) < limits.q_min(i) || q(i) > limits.q_max(i)) {
        std::ostringstream msg;
        msg << file.string() << ":" << rows.line[k] << ": q" << i << " = " << q(i) << " is outside the joint limits ["
            << limits.q_min(i) << ", " << limits.q_max(i) << "] rad";
        throw std::runtime_error(msg.str());
      }
    q_.push_back(q);
  }
}

JointTarget CsvJointReference::sample(double t_s) const {
  JointTarget out;
  detail::sample_linear(t_, q_, t_s, out.q, out.dq);
  return out;
}

}  // namespace teleop::control
