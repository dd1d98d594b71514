#include "plant/plant_core.hpp"

#include <stdexcept>

namespace teleop::plant {

namespace {
/// Beyond this a command is corrupt rather than large: it is rejected, not saturated [N m].
constexpr double kImplausibleEffortNm = 100.0;
}  // namespace

PlantCore::PlantCore(const robots::RobotModel& model, const robots::JointFriction& friction, const JointVector& q0,
                     PlantSettings settings)
    : model_(model),
      device_(robots::make_simulated_device(model, friction, settings.device_options)),
      settings_(std::move(settings)),
      command_age_limit_{settings_.command_timeout_s, settings_.clock_uncertainty_s} {
  const int n = model.dof();
  if (settings_.safe_stop_damping.size() != n || settings_.safe_stop_stiffness.size() != n)
    throw std::invalid_argument("PlantCore: safe-stop damping and stiffness need one entry per joint");
  if (!(settings_.command_timeout_s > 0)) throw std::invalid_argument("PlantCore: command_timeout_s must be > 0");
  if (!(settings_.clock_uncertainty_s >= 0)) throw std::invalid_argument("PlantCore: clock_uncertainty_s must be >= 0");
  device_->set_state(q0, JointVector::Zero(n));
  command_ = JointVector::Zero(n);
  hold_q_ = q0;
  tau_ = model_.saturate(safe_stop_torque());  // hold from the first period on
}

runtime::Rejection PlantCore::offer_command(const teleop_msg_JointEffortCommand& command, double now_s,
                                            const runtime::SampleTime& sent) {
  auto verdict = runtime::check_effort_command(command, settings_.robot_id, model_.dof(), kImplausibleEffortNm);
  if (verdict == runtime::Rejection::none) verdict = command_age_limit_.check(sent);
  counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  if (mode_ == Mode::fault) {
    ++ignored_in_fault_;
    return verdict;
  }
  command_ = runtime::to_vector(command.effort, model_.dof());
  command_seq_ = command.sequence_number;
  command_state_seq_ = command.state_sequence_number;
  command_time_ns_ = command.source_time_ns;
  command_reference_time_ns_ = command.reference_source_time_ns;
  last_command_time_s_ = now_s;
  command_sent_ns_ = sent.sent_ns;
  fresh_since_stop_ = true;
  return verdict;
}

void PlantCore::enter_safe_stop() {
  hold_q_ = device_->q();
  ++safe_stop_entries_;
}

void PlantCore::set_environment(std::unique_ptr<interaction::Environment> environment) {
  device_->set_tip_load(environment.get());
  environment_ = std::move(environment);
}

JointVector PlantCore::environment_joint_torque() const {
  return model_.jacobian(device_->q()).transpose() * environment_force();
}

double PlantCore::environment_penetration_m() const {
  return environment_ ? environment_->penetration_m(device_->tip_position()) : 0.0;
}

std::optional<Mode> PlantCore::take_mode_change() {
  auto change = mode_change_;
  mode_change_.reset();
  return change;
}

JointVector PlantCore::safe_stop_torque() const {
  const auto& q = device_->q();
  return model_.gravity(q) - settings_.safe_stop_damping.cwiseProduct(device_->dq()) +
         settings_.safe_stop_stiffness.cwiseProduct(hold_q_ - q);
}

void PlantCore::step(double now_s, int64_t steps, double dt_s, std::optional<int64_t> now_run_ns) {
  for (int64_t i = 0; i < steps && mode_ != Mode::fault; ++i) {
    if (i > 0 && mode_ == Mode::safe_stop) tau_ = model_.saturate(safe_stop_torque());
    if (device_->step(tau_, dt_s, settings_.substeps) != robots::DeviceFault::none) {
      mode_ = Mode::fault;
      mode_change_ = Mode::fault;
      tau_.setZero();
    }
  }
  if (mode_ == Mode::fault) return;

  // Fresh for command_timeout_s after its arrival, and no longer than its limit after its stamp: a
  // command that arrived just within its limit is not held past it.
  const bool command_fresh =
      last_command_time_s_ && now_s - *last_command_time_s_ <= settings_.command_timeout_s &&
      (!now_run_ns || command_age_limit_.check({*now_run_ns, command_sent_ns_}) == runtime::Rejection::none);
  const Mode wanted = command_fresh && fresh_since_stop_ ? Mode::following : Mode::safe_stop;
  if (wanted != mode_) {
    mode_ = wanted;
    mode_change_ = wanted;
    if (wanted == Mode::safe_stop) {
      enter_safe_stop();
      fresh_since_stop_ = false;  // leave only on a command that arrives after the stop began
    }
  }
  const JointVector tau = mode_ == Mode::following ? command_ : safe_stop_torque();
  tau_ = model_.saturate(tau);
  if (tau_ != tau) ++saturated_steps_;
  if (environment_) slave_port_flow_.add((tau_ - model_.gravity(device_->q())).dot(device_->dq()), dt_s);
}

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::following: return "following";
    case Mode::safe_stop: return "safe_stop";
    case Mode::fault: return "fault";
  }
  return "unknown";
}

}  // namespace teleop::plant
