#include "controller/controller_core.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace teleop::controller {

namespace {
/// Measured positions this far outside the joint box are corrupt samples, not states [rad].
constexpr double kStateMarginRad = 0.5;
}  // namespace

ControllerCore::ControllerCore(const robots::RobotModel& model, ControllerSettings settings)
    : model_(model),
      settings_(std::move(settings)),
      state_watch_(settings_.state_max_age_s),
      reference_watch_(settings_.reference_max_age_s),
      state_age_limit_{settings_.state_max_age_s, settings_.clock_uncertainty_s},
      reference_age_limit_{settings_.reference_max_age_s, settings_.clock_uncertainty_s},
      console_watch_(settings_.console_max_age_s),
      console_age_limit_{settings_.console_max_age_s, settings_.clock_uncertainty_s},
      channel_watch_(settings_.slave_port ? settings_.slave_port->max_age_s : 1.0),
      channel_age_limit_{settings_.slave_port ? settings_.slave_port->max_age_s : 1.0, settings_.clock_uncertainty_s} {
  if (const auto& p = settings_.slave_port) {
    if (!(p->max_age_s > 0) || !(p->period_s > 0))
      throw std::invalid_argument("ControllerCore: the slave port's max age and period must be > 0");
    if (settings_.predictor)
      throw std::invalid_argument("ControllerCore: a slave port of a two-port passivity method runs without a predictor");
    slave_port_.emplace();
  }
  if (settings_.slave_half && (!settings_.slave_port || model.dof() != 3 || !settings_.law ||
                                  !settings_.law->supports_predictor()))
    throw std::invalid_argument("ControllerCore: a slave half needs a channel, a 3-joint robot and the PD+G law "
                                "(pd_gravity_tracking: stateless and affine in the target)");
  if (!settings_.console_robot_id.empty() && !(settings_.console_max_age_s > 0))
    throw std::invalid_argument("ControllerCore: the console's max age must be > 0");
  if (!(settings_.state_max_age_s > 0) || !(settings_.reference_max_age_s > 0))
    throw std::invalid_argument("ControllerCore: the state and reference max ages must be > 0");
  if (!(settings_.clock_uncertainty_s >= 0))
    throw std::invalid_argument("ControllerCore: clock_uncertainty_s must be >= 0");
  if (!(settings_.resume_ramp_s >= 0)) throw std::invalid_argument("ControllerCore: resume_ramp_s must be >= 0");
  const int n = model.dof();
  if (!settings_.law) throw std::invalid_argument("ControllerCore: no control law");
  law_ = settings_.law;
  // A state feedback's gains are sized by its design, not by the model it was handed.
  if (law_->state_feedback() != nullptr && law_->state_feedback()->dof() != n)
    throw std::invalid_argument("ControllerCore: state feedback gains need dof rows");
  if (settings_.predictor && !law_->supports_predictor())
    throw std::invalid_argument("ControllerCore: the predictor runs with the pd_gravity law only");
  bounds_.q_min = model.limits().q_min.array() - kStateMarginRad;
  bounds_.q_max = model.limits().q_max.array() + kStateMarginRad;
  q_ = dq_ = JointVector::Zero(n);
  hold_q_ = ramp_from_q_ = q_;
  if (settings_.predictor) {
    predictor_ = std::make_unique<control::KrsticPredictor>(model, *settings_.predictor);
    past_rho_.assign(static_cast<size_t>(predictor_->max_samples() + 2), control::JointState{q_, dq_});
    correction_ = {JointVector::Zero(n), JointVector::Zero(n)};
  }
}

control::JointState ControllerCore::corrected_rho(const control::JointState& rho, const control::JointState& x,
                                                  int window) {
  const auto cap = static_cast<int64_t>(past_rho_.size());
  const int64_t k = predicted_ticks_;
  if (settings_.correction_time_constant_s > 0 && window > 0 && k >= window) {
    // x is what rho_{k - window} predicted; their difference is the model's error over the horizon.
    const control::JointState& predicted = past_rho_[static_cast<size_t>((k - window) % cap)];
    const double a = std::min(1.0, predictor_->sample_time_s() / settings_.correction_time_constant_s);
    correction_.q += a * ((x.q - predicted.q) - correction_.q);
    correction_.dq += a * ((x.dq - predicted.dq) - correction_.dq);
  }
  past_rho_[static_cast<size_t>(k % cap)] = rho;
  ++predicted_ticks_;
  if (settings_.correction_time_constant_s <= 0) return rho;
  return {rho.q + correction_.q, rho.dq + correction_.dq};
}

void ControllerCore::skipped_ticks(int ticks) {
  if (!predictor_ || !predictor_started_) return;
  predictor_->hold_input(ticks);
  // No prediction was made for those ticks: the last one stands in for them.
  const auto cap = static_cast<int64_t>(past_rho_.size());
  const control::JointState last = past_rho_[static_cast<size_t>((predicted_ticks_ + cap - 1) % cap)];
  for (int i = 0; i < ticks; ++i) past_rho_[static_cast<size_t>(predicted_ticks_++ % cap)] = last;
}

void ControllerCore::set_delay_estimate(double horizon_s, double state_clock_offset_s) {
  if (!predictor_ || !std::isfinite(horizon_s) || !std::isfinite(state_clock_offset_s) || horizon_s < 0) return;
  state_clock_offset_ns_ = static_cast<int64_t>(state_clock_offset_s * 1e9);
  const double h = std::min(horizon_s, settings_.predictor->max_horizon_s);
  if (std::abs(h - predictor_->horizon_s()) > settings_.horizon_hysteresis_s) {
    predictor_->set_horizon(h);
    ++horizon_changes_;
  }
}

runtime::Rejection ControllerCore::offer_state(const teleop_msg_JointState& state, double now_s,
                                               const runtime::SampleTime& sent) {
  auto verdict = runtime::check_joint_state(state, settings_.robot_id, model_.dof(), bounds_);
  if (verdict == runtime::Rejection::none) verdict = state_age_limit_.check(sent);
  state_counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  q_ = runtime::to_vector(state.position, model_.dof());
  dq_ = runtime::to_vector(state.velocity, model_.dof());
  state_seq_ = state.sequence_number;
  state_stamp_ = state.source_time_ns;
  state_watch_.accepted(now_s);
  have_state_ = true;
  return verdict;
}

runtime::Rejection ControllerCore::offer_reference(const teleop_msg_TaskState& reference, double now_s,
                                                   const runtime::SampleTime& sent) {
  auto verdict = runtime::check_task_state(reference);
  if (verdict == runtime::Rejection::none) verdict = reference_age_limit_.check(sent);
  reference_counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  raw_reference_ = Vector3(reference.position);
  reference_.velocity = settings_.reference_scale * Vector3(reference.velocity);
  reference_seq_ = reference.sequence_number;
  reference_stamp_ = reference.source_time_ns;
  reference_watch_.accepted(now_s);
  have_reference_ = true;
  map_reference();
  return verdict;
}

void ControllerCore::map_reference() {
  reference_.position = settings_.reference_offset_m + clutch_offset_ + settings_.reference_scale * raw_reference_;
  if (auto target = control::task_to_joint(model_, reference_)) {
    joint_target_ = *target;
  } else {
    ++unreachable_;
    if (joint_target_) joint_target_->dq.setZero();
  }
}

runtime::Rejection ControllerCore::offer_console(const teleop_msg_OperatorConsole& console, double now_s,
                                                 const runtime::SampleTime& sent) {
  auto verdict = settings_.console_robot_id.empty() ? runtime::Rejection::wrong_robot
                                                    : runtime::check_console(console, settings_.console_robot_id);
  if (verdict == runtime::Rejection::none) verdict = console_age_limit_.check(sent);
  console_counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  console_watch_.accepted(now_s);
  console_present_ = console.operator_present;
  if (console.clutch != console_clutch_) {
    console_clutch_ = console.clutch;
    if (console_clutch_) {
      clutch_from_ = raw_reference_;
    } else if (have_reference_) {
      // The master moved by (now - then) while clutched: the slave's target keeps where it was held.
      clutch_offset_ += settings_.reference_scale * (clutch_from_ - raw_reference_);
      ++reindexes_;
      map_reference();
    }
  }
  return verdict;
}

bool ControllerCore::console_wants_hold(double now_s) {
  if (settings_.console_robot_id.empty()) return false;
  const bool fresh = console_watch_.update(now_s);
  return !fresh || !console_present_ || console_clutch_;
}

runtime::Rejection ControllerCore::offer_joint_reference(const teleop_msg_JointState& reference, double now_s,
                                                         const runtime::SampleTime& sent) {
  const auto& id = settings_.joint_reference_robot_id.empty() ? settings_.robot_id : settings_.joint_reference_robot_id;
  auto verdict = runtime::check_joint_state(reference, id, model_.dof(), bounds_);
  if (verdict == runtime::Rejection::none) verdict = reference_age_limit_.check(sent);
  reference_counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  control::JointTarget target{runtime::to_vector(reference.position, model_.dof()),
                              runtime::to_vector(reference.velocity, model_.dof())};
  reference_.position = model_.forward_kinematics(target.q);
  reference_.velocity = model_.jacobian(target.q) * target.dq;
  reference_seq_ = reference.sequence_number;
  reference_stamp_ = reference.source_time_ns;
  reference_watch_.accepted(now_s);
  have_reference_ = true;
  joint_target_ = target;
  return verdict;
}

runtime::Rejection ControllerCore::offer_channel(const teleop_msg_ChannelPort& channel, double now_s,
                                                 const runtime::SampleTime& sent) {
  if (!settings_.slave_port) return runtime::Rejection::none;
  auto verdict = runtime::check_channel_port(channel, settings_.slave_port->master_id);
  if (verdict == runtime::Rejection::none && channel.energy_in_j < master_in_j_) verdict = runtime::Rejection::out_of_range;
  if (verdict == runtime::Rejection::none) verdict = channel_age_limit_.check(sent);
  channel_counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  master_in_j_ = channel.energy_in_j;
  wave_in_ = Vector3(channel.wave[0], channel.wave[1], channel.wave[2]);
  channel_watch_.accepted(now_s);
  return verdict;
}

JointVector ControllerCore::passive_command(const JointVector& tau) {
  const double dt = settings_.slave_port->period_s;
  const JointVector gravity = model_.gravity(q_);
  // The plant ran last tick's command over the period that ends at this state: book it, once per state.
  if (last_command_ && state_seq_ != observed_state_seq_) slave_port_->observe(*last_command_ - gravity, dq_, dt);
  observed_state_seq_ = state_seq_;
  if (!settings_.slave_port->limit) return tau;
  return model_.saturate(slave_port_->limit(tau, gravity, dq_, master_in_j_, dt));
}

void ControllerCore::follow_slave_half() {
  auto& half = *settings_.slave_half;
  if (!half.started()) half.start(reference_.position);  // where the mapped master's tip puts the slave
  const double dt = settings_.slave_port->period_s;
  // The law's tip force is affine in the commanded velocity xdot (PD+G, stateless): with the target
  // moved to x + xdot dt, F(xdot) = J(q)^-T (tau - G(q)) = f0 + D xdot. Its four evaluations give f0
  // and D's columns, and the slave half solves its algebraic loop with them.
  const auto at_rest = control::task_to_joint(model_, {half.target_position(), Vector3::Zero()});
  if (!at_rest) {
    ++unreachable_;
    return;
  }
  const auto jt = Eigen::Matrix3d(model_.jacobian(q_).transpose()).partialPivLu();
  const auto jd = Eigen::Matrix3d(model_.jacobian(at_rest->q)).partialPivLu();
  const JointVector gravity = model_.gravity(q_);
  bool clipped = false;
  auto tip_force = [&](const JointVector& qd, const JointVector& dqd) {
    const JointVector e = law_->compute(q_, dq_, qd, dqd, clipped) - gravity;
    return Vector3(jt.solve(Eigen::Vector3d(e(0), e(1), e(2))));
  };
  const Vector3 f0 = tip_force(at_rest->q, JointVector::Zero(3));
  Eigen::Matrix3d d;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d u = jd.solve(Eigen::Vector3d::Unit(i));
    const JointVector dqd = (JointVector(3) << u(0), u(1), u(2)).finished();
    d.col(i) = tip_force(at_rest->q + dqd * dt, dqd) - f0;
  }
  if (!f0.allFinite() || !d.allFinite()) {
    ++undefined_model_;  // at a singularity: the target stays where it is
    return;
  }
  half.step(channel_fresh_ ? wave_in_ : Vector3::Zero(), f0, d, dt);
  const control::TaskTarget target{half.target_position(), half.target_velocity()};
  reference_ = target;
  if (auto joint = control::task_to_joint(model_, target)) joint_target_ = *joint;
  else ++unreachable_;
}

void ControllerCore::start_ramp(double now_s) {
  if (settings_.resume_ramp_s <= 0) return;
  ramp_start_s_ = now_s;
  ramp_from_q_ = q_;
}

control::JointTarget ControllerCore::ramped(const control::JointTarget& live, double now_s) {
  if (!ramp_start_s_) return live;
  const double x = (now_s - *ramp_start_s_) / settings_.resume_ramp_s;
  if (x >= 1) {
    ramp_start_s_.reset();
    return live;
  }
  // Smoothstep s(x) = 3x^2 - 2x^3: starts and ends with zero velocity relative to the live target.
  const double a = std::max(0.0, x);
  const double s = a * a * (3 - 2 * a);
  const double ds = 6 * a * (1 - a) / settings_.resume_ramp_s;
  const JointVector gap = live.q - ramp_from_q_;
  return {ramp_from_q_ + s * gap, s * live.dq + ds * gap};
}

std::optional<Command> ControllerCore::step(double now_s, int64_t now_stamp_ns) {
  auto c = command_at(now_s, now_stamp_ns);
  if (slave_port_) {
    if (c) c->tau = passive_command(c->tau);
    last_command_ = c ? std::optional<JointVector>(c->tau) : std::nullopt;
  }
  return c;
}

std::optional<Command> ControllerCore::command_at(double now_s, int64_t now_stamp_ns) {
  const bool state_fresh = state_watch_.update(now_s);
  reference_watch_.update(now_s);
  if (slave_port_) channel_fresh_ = channel_watch_.update(now_s);  // a stale wave is a zero wave
  if (!have_state_ || !have_reference_ || !joint_target_) return std::nullopt;
  if (settings_.slave_half && state_fresh) follow_slave_half();
  if (!state_fresh) {
    // The slave cannot be controlled without its state: send nothing, so the plant's watchdog brings
    // it to its safe stop; afterwards ramp from where the slave is found.
    ++stale_state_ticks_;
    stopped_for_state_ = true;
    return std::nullopt;
  }
  if (stopped_for_state_) {
    stopped_for_state_ = false;
    if (!holding_) start_ramp(now_s);
  }
  const bool console_hold = console_wants_hold(now_s);
  if (console_hold && !console_holding_) ++console_hold_entries_;
  console_holding_ = console_hold;
  if (reference_watch_.stale() || console_hold) {
    if (!holding_) {
      holding_ = true;
      hold_q_ = q_;
      ramp_start_s_.reset();
      ++hold_entries_;
    }
    ++hold_ticks_;
  } else if (holding_) {
    holding_ = false;
    start_ramp(now_s);
  }
  Command c;
  if (holding_) {
    c.qd = hold_q_;
    c.dqd = JointVector::Zero(model_.dof());
    c.target = {model_.forward_kinematics(hold_q_), Vector3::Zero()};
  } else {
    const auto target = ramped(*joint_target_, now_s);
    c.qd = target.q;
    c.dqd = target.dq;
    c.target = ramp_start_s_ ? control::TaskTarget{model_.forward_kinematics(target.q), model_.jacobian(target.q) * target.dq}
                             : reference_;
  }
  c.q_used = q_;
  c.dq_used = dq_;
  if (predictor_) {
    if (!predictor_started_) {
      // Until the first command arrives the plant holds its gravity-compensated safe stop.
      predictor_->reset(model_.gravity(q_));
      predictor_started_ = true;
    }
    double age_s = 0;
    if (settings_.use_state_age && now_stamp_ns > 0) {
      // The state's stamp is on its writer's clock: bring it onto ours with the estimated offset.
      age_s = std::max(0.0, static_cast<double>(now_stamp_ns - (state_stamp_ - state_clock_offset_ns_)) * 1e-9);
    }
    const control::JointState x{q_, dq_};
    const auto rho = corrected_rho(predictor_->predict(x, age_s), x, predictor_->window_samples());
    c.q_used = rho.q;
    c.dq_used = rho.dq;
    c.horizon_s = predictor_->window_samples() * predictor_->sample_time_s();
  }
  bool clipped = false;
  const JointVector tau = law_->compute(c.q_used, c.dq_used, c.qd, c.dqd, clipped);
  law_->csv_values(c.xi);
  if (!tau.allFinite()) {
    // The model is undefined at this state (a parallel mechanism outside its assembled set gives
    // NaN): send nothing, so the plant's command timeout brings it to its safe stop.
    ++undefined_model_;
    return std::nullopt;
  }
  c.tau = model_.saturate(tau);
  if (clipped || c.tau != tau) ++saturated_;
  if (predictor_) predictor_->commit_input(c.tau);
  c.state_sequence = state_seq_;
  c.state_source_time_ns = state_stamp_;
  c.reference_sequence = reference_seq_;
  c.reference_source_time_ns = reference_stamp_;
  return c;
}

}  // namespace teleop::controller
