#pragma once
/// Shared RobotModel adapter of the PHANToM devices: each device namespace provides free functions
/// over its Parameters; FreeFunctionModel binds them to one parameter set behind RobotModel.
#include <array>
#include <concepts>
#include <cstddef>
#include <optional>
#include <string_view>

#include "core/types.hpp"
#include "robots/robot_model.hpp"

namespace teleop::robots::detail {

/// Joint and torque limits from the per-joint arrays of a device's Parameters.
template <std::size_t N>
JointLimits limits_from_arrays(const std::array<double, N>& q_min,
                               const std::array<double, N>& q_max,
                               const std::array<double, N>& tau_max) {
  constexpr int n = static_cast<int>(N);
  JointLimits l{JointVector(n), JointVector(n), JointVector(n)};
  for (int i = 0; i < n; ++i) {
    l.q_min(i) = q_min[i];
    l.q_max(i) = q_max[i];
    l.tau_max(i) = tau_max[i];
  }
  return l;
}

/// Calls of a device's free functions, found by argument-dependent lookup in the namespace of its
/// Parameters type (outside FreeFunctionModel, whose members of the same names would hide them).
namespace device_calls {
template <class P>
Vector3 forward_kinematics_of(const P& p, const JointVector& q) { return forward_kinematics(p, q); }
template <class P>
TaskJacobian jacobian_of(const P& p, const JointVector& q) { return jacobian(p, q); }
template <class P>
std::optional<JointVector> inverse_kinematics_of(const P& p, const Vector3& x) {
  return inverse_kinematics(p, x);
}
template <class P>
JointMatrix mass_matrix_of(const P& p, const JointVector& q) { return mass_matrix(p, q); }
template <class P>
JointMatrix coriolis_matrix_of(const P& p, const JointVector& q, const JointVector& dq) {
  return coriolis_matrix(p, q, dq);
}
template <class P>
JointVector gravity_of(const P& p, const JointVector& q) { return gravity(p, q); }
template <class P>
JointVector forward_dynamics_of(const P& p, const JointVector& q, const JointVector& dq, const JointVector& tau) {
  return forward_dynamics(p, q, dq, tau);
}
template <class P>
JointVector inverse_dynamics_of(const P& p, const JointVector& q, const JointVector& dq, const JointVector& ddq) {
  return inverse_dynamics(p, q, dq, ddq);
}
template <class P>
double potential_energy_of(const P& p, const JointVector& q) { return potential_energy(p, q); }
template <class P>
JointLimits limits_of(const P& p) { return limits(p); }
}  // namespace device_calls

/// A device as FreeFunctionModel needs it: a traits struct naming the Parameters type, the registry
/// name kName and the joint count kDof, with free functions forward_kinematics, jacobian,
/// inverse_kinematics, mass_matrix, coriolis_matrix, gravity, forward_dynamics, inverse_dynamics,
/// potential_energy and limits taking `const Parameters&` first, declared in the namespace of
/// Parameters.
template <class D>
concept FreeFunctionDevice =
    requires(const typename D::Parameters& p, const JointVector& q, const Vector3& x) {
      { D::kName } -> std::convertible_to<std::string_view>;
      { D::kDof } -> std::convertible_to<int>;
      { forward_kinematics(p, q) } -> std::same_as<Vector3>;
      { jacobian(p, q) } -> std::same_as<TaskJacobian>;
      { inverse_kinematics(p, x) } -> std::same_as<std::optional<JointVector>>;
      { mass_matrix(p, q) } -> std::same_as<JointMatrix>;
      { coriolis_matrix(p, q, q) } -> std::same_as<JointMatrix>;
      { gravity(p, q) } -> std::same_as<JointVector>;
      { forward_dynamics(p, q, q, q) } -> std::same_as<JointVector>;
      { inverse_dynamics(p, q, q, q) } -> std::same_as<JointVector>;
      { potential_energy(p, q) } -> std::same_as<double>;
      { limits(p) } -> std::same_as<JointLimits>;
    };

/// RobotModel adapter over a fixed parameter set of Device: every method checks the sizes of its
/// joint-space arguments, then forwards to the device's free function.
template <FreeFunctionDevice Device>
class FreeFunctionModel final : public RobotModel {
 public:
  using Parameters = typename Device::Parameters;

  explicit FreeFunctionModel(const Parameters& p = {})
      : p_(p), limits_(device_calls::limits_of(p)) {}

  std::string_view name() const override { return Device::kName; }
  int dof() const override { return Device::kDof; }
  Vector3 forward_kinematics(const JointVector& q) const override {
    check_size(q, "q");
    return device_calls::forward_kinematics_of(p_, q);
  }
  TaskJacobian jacobian(const JointVector& q) const override {
    check_size(q, "q");
    return device_calls::jacobian_of(p_, q);
  }
  std::optional<JointVector> inverse_kinematics(const Vector3& x) const override {
    return device_calls::inverse_kinematics_of(p_, x);
  }
  JointMatrix mass_matrix(const JointVector& q) const override {
    check_size(q, "q");
    return device_calls::mass_matrix_of(p_, q);
  }
  JointMatrix coriolis_matrix(const JointVector& q, const JointVector& dq) const override {
    check_size(q, "q");
    check_size(dq, "dq");
    return device_calls::coriolis_matrix_of(p_, q, dq);
  }
  JointVector gravity(const JointVector& q) const override {
    check_size(q, "q");
    return device_calls::gravity_of(p_, q);
  }
  JointVector forward_dynamics(const JointVector& q, const JointVector& dq, const JointVector& tau) const override {
    check_size(q, "q");
    check_size(dq, "dq");
    check_size(tau, "tau");
    return device_calls::forward_dynamics_of(p_, q, dq, tau);
  }
  JointVector inverse_dynamics(const JointVector& q, const JointVector& dq, const JointVector& ddq) const override {
    check_size(q, "q");
    check_size(dq, "dq");
    check_size(ddq, "ddq");
    return device_calls::inverse_dynamics_of(p_, q, dq, ddq);
  }
  double potential_energy(const JointVector& q) const override {
    check_size(q, "q");
    return device_calls::potential_energy_of(p_, q);
  }
  const JointLimits& limits() const override { return limits_; }
  /// The parameters this model was built with.
  const Parameters& parameters() const { return p_; }

 private:
  Parameters p_;
  JointLimits limits_;
};

}  // namespace teleop::robots::detail
