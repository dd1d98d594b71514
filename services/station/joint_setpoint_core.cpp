#include "station/joint_setpoint_core.hpp"

#include <stdexcept>

namespace teleop::station {

JointSetpointCore::JointSetpointCore(std::unique_ptr<control::JointReferenceGenerator> reference)
    : reference_(std::move(reference)) {
  if (!reference_) throw std::invalid_argument("JointSetpointCore: no reference generator");
  step(0.0);
}

}  // namespace teleop::station
