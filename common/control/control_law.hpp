#pragma once
/// One interface for every joint-space control law a controller (or a station's local loop) runs. A
/// law is built once at start-up (design time, may allocate) and then computes one torque per tick
/// without allocating. The registry (control/laws/law_registry.hpp) maps each law's scenario name to
/// its config section and its builder; the built-in laws and their factories are in control/laws/.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "control/computed_torque.hpp"
#include "control/pd_gravity.hpp"
#include "core/types.hpp"
#include "robots/robot_model.hpp"

namespace teleop::control {

struct DiscreteStateFeedbackConfig;
class DiscreteStateFeedback;

/// A joint-space law: tau from the state the controller acts on and the joint target.
class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  /// The law's name in scenario files (`control.law`), also in loop.json and summary.json.
  virtual std::string name() const = 0;
  /// The torque for one tick [N m], unsaturated unless the law clamps itself (then `clipped` is set
  /// when an output sits on its limit). Advances the law's own state (integrators). Must not allocate.
  /// @param q, dq  state the law acts on [rad], [rad/s]; qd, dqd  joint target [rad], [rad/s]
  virtual JointVector compute(const JointVector& q, const JointVector& dq, const JointVector& qd,
                              const JointVector& dqd, bool& clipped) = 0;
  /// Extra CSV columns of the controller log after the common ones (e.g. "xi0".."xi{n-1}"), at most
  /// kMaxJoints; empty: none.
  virtual std::vector<std::string> csv_columns() const { return {}; }
  /// The values of csv_columns() after the last compute(), one per column. Must not allocate.
  virtual void csv_values(JointVector& out) const { out.resize(0); }
  /// Adds the law's start-up design (gains, poles, predictions) to `design` (loop.json "design").
  virtual void report(nlohmann::json& design) const = 0;
  /// Lines for the controller's start-up log (e.g. "K = ..."); empty: nothing to say.
  virtual std::vector<std::string> startup_log() const { return {}; }
  /// Whether the Krstic predictor may run with this law (it is built around PD+G).
  virtual bool supports_predictor() const { return false; }
  /// The discrete state feedback if this law runs one (state_feedback_integral), else nullptr.
  virtual const DiscreteStateFeedback* state_feedback() const { return nullptr; }
};

}  // namespace teleop::control
