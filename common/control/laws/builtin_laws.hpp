#pragma once
/// Shared by the law files: the state-feedback design spec of a config section (seed 000 chapter 3
/// design: pole placement, LQR or given gains), reused by every law designed on a linearisation.
#include <string>
#include <vector>

#include "config/scenario.hpp"
#include "control/state_feedback_design.hpp"

namespace teleop::control::laws {

/// A joint vector of a config list.
JointVector joint_vector(const std::vector<double>& v);

/// The design spec of a `state_feedback`-style section (q0 = its operating point).
StateFeedbackDesignSpec design_spec(const config::StateFeedbackLawConfig& c);

/// `design_state_feedback(plant, spec, Ts)` whose failure is a config::ScenarioError
/// "<where>: the <law> design failed: <why>".
StateFeedbackDesign checked_design(const LinearModel& plant, const StateFeedbackDesignSpec& spec, double Ts,
                                   const std::string& where, const std::string& law);

}  // namespace teleop::control::laws
