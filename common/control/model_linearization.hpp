#pragma once
/// Linearisation of any model the framework knows, by name, at an operating point: what the
/// `teleop_linearize` command prints.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "control/state_space.hpp"

namespace teleop::control {

/// Model names accepted by linearize_named(): robots::known_robot_models(), including "spm4b" (the
/// 4B-SPM of seed 000, reduced to its active joints).
std::vector<std::string> linearizable_models();

/// x = [q; dq], u = tau, dx/dt = [dq; ddq(q, dq, tau)] of model `name`, linearised at (q0, dq0,
/// tau0) by central differences (control::linearize). `tau0` empty: the torque that holds the
/// model at rest at q0 (G(q0) for the serial robots, 0 for the 4B-SPM, which has no gravity).
/// For "spm4b" the passive angles are continued by Newton from the symmetric reference posture
/// (robots/spm4b_model.hpp), and the point must assemble.
/// @throws std::invalid_argument naming the unknown model, a wrong vector size, or an operating
///         point where the 4B-SPM does not assemble.
LinearModel linearize_named(const std::string& name, const std::vector<double>& q0, const std::vector<double>& dq0,
                            std::vector<double>& tau0);

/// {"model", "q0", "dq0", "tau0", "n_states", "n_inputs", "A", "B"} (A, B as arrays of rows).
nlohmann::json linearization_report(const std::string& name, const std::vector<double>& q0,
                                    const std::vector<double>& dq0, std::vector<double> tau0);

}  // namespace teleop::control
