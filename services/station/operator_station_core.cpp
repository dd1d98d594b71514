#include "station/operator_station_core.hpp"

#include <algorithm>
#include <stdexcept>

namespace teleop::station {

namespace {
/// While the operator has let go, the master holds the point where it was released, as a haptic
/// device's brake does (dVRK's MTM holds when the operator is not present): a spring-damper there.
/// Held once per period, so B h / m must stay well below 2 on the lightest tip (3.4 g on the
/// Premium, docs/bilateral.md): 2 N s/m gives 0.6 at 1 kHz.
constexpr double kReleasedHoldStiffnessNPerM = 200.0;
constexpr double kReleasedHoldDampingNSPerM = 2.0;
/// |position| beyond this is a corrupt slave tip state [m]; |velocity| beyond this [m/s].
constexpr double kImplausibleTipM = 10.0;
constexpr double kImplausibleTipVelocityMS = 100.0;
}  // namespace

OperatorStationCore::OperatorStationCore(const robots::RobotModel& model, const robots::JointFriction& friction,
                                         const JointVector& q0, std::unique_ptr<interaction::OperatorModel> hand,
                                         std::unique_ptr<control::ReferenceGenerator> intent,
                                         std::unique_ptr<interaction::MasterPort> port, RemoteSettings remote,
                                         int substeps, config::ConsoleConfig console)
    : model_(model),
      robot_(model, friction),
      hand_(std::move(hand)),
      intent_(std::move(intent)),
      port_(std::move(port)),
      settings_(std::move(remote)),
      substeps_(substeps),
      state_age_{settings_.state_max_age_s, settings_.clock_uncertainty_s},
      force_age_{settings_.force_max_age_s, settings_.clock_uncertainty_s},
      channel_age_{settings_.channel_max_age_s, settings_.clock_uncertainty_s},
      state_watch_(settings_.state_max_age_s),
      force_watch_(settings_.force_max_age_s),
      channel_watch_(settings_.channel_max_age_s),
      console_(std::move(console)) {
  if (!hand_ || !intent_) throw std::invalid_argument("OperatorStationCore: needs an operator model and an intended path");
  if (substeps_ < 1) throw std::invalid_argument("OperatorStationCore: substeps must be >= 1");
  if (!(settings_.scale > 0)) throw std::invalid_argument("OperatorStationCore: the workspace scale must be > 0");
  if (!(console_.fade_s > 0)) throw std::invalid_argument("OperatorStationCore: the console's fade_s must be > 0");
  robot_.set_state(q0, JointVector::Zero(model.dof()));
  robot_.set_end_stops(true);
  hand_->start(robot_.tip_position());
  robot_.set_tip_load(hand_.get());
  tau_ = JointVector::Zero(model.dof());
  control_at(0.0, 0.0);
}

runtime::Rejection OperatorStationCore::offer_slave_state(const teleop_msg_TaskState& state, double now_s,
                                                          const runtime::SampleTime& sent) {
  auto verdict = runtime::same_robot(state.robot_id, settings_.slave_id) ? runtime::Rejection::none
                                                                          : runtime::Rejection::wrong_robot;
  if (verdict == runtime::Rejection::none)
    verdict = runtime::check_task_state(state, kImplausibleTipM, kImplausibleTipVelocityMS);
  if (verdict == runtime::Rejection::none) verdict = state_age_.check(sent);
  state_counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  const Vector3 p(state.position[0], state.position[1], state.position[2]);
  const Vector3 v(state.velocity[0], state.velocity[1], state.velocity[2]);
  remote_.position = (p - settings_.offset_m) / settings_.scale;  // into the master's frame
  remote_.velocity = v / settings_.scale;
  state_watch_.accepted(now_s);
  return verdict;
}

runtime::Rejection OperatorStationCore::offer_slave_force(const teleop_msg_Wrench& wrench, double now_s,
                                                          const runtime::SampleTime& sent) {
  auto verdict = runtime::check_wrench(wrench, settings_.slave_id);
  if (verdict == runtime::Rejection::none) verdict = force_age_.check(sent);
  force_counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  remote_.force = runtime::force_of(wrench);
  force_watch_.accepted(now_s);
  return verdict;
}

runtime::Rejection OperatorStationCore::offer_slave_channel(const teleop_msg_ChannelPort& channel, double now_s,
                                                            const runtime::SampleTime& sent) {
  auto verdict = runtime::check_channel_port(channel, settings_.slave_id);
  if (verdict == runtime::Rejection::none && channel.energy_in_j < remote_.channel_in_j)
    verdict = runtime::Rejection::out_of_range;
  if (verdict == runtime::Rejection::none) verdict = channel_age_.check(sent);
  channel_counters_.count(verdict);
  if (verdict != runtime::Rejection::none) return verdict;
  remote_.channel_in_j = channel.energy_in_j;
  remote_.wave = Vector3(channel.wave[0], channel.wave[1], channel.wave[2]);
  channel_watch_.accepted(now_s);
  return verdict;
}

void OperatorStationCore::integrate_period(double t0_s, double dt_s) {
  const double h = dt_s / substeps_;
  double rendered_j = 0;  // over the period
  for (int i = 0; i < substeps_; ++i) {
    robot_.step(tau_, h, 1);
    const Vector3 v = robot_.tip_velocity();
    // Power into the master over the substep, at its end (the rectangle rule of the energies).
    hand_energy_j_ += robot_.tip_load_force().dot(v) * h;
    rendered_j += feedback_.dot(v) * h;
    const auto intent = intent_->sample(t0_s + (i + 1) * h);
    hand_->advance(h, intent.position, intent.velocity, robot_.tip_position(), v);
  }
  // The port's flows are booked per period, the sampling period of its observer: an exchange inside
  // one period that nets out is not an outflow.
  feedback_energy_j_ += rendered_j;
  port_flow_.add(rendered_j / dt_s, dt_s);
  if (port_) port_->observe(rendered_j / dt_s, dt_s);
}

bool OperatorStationCore::operator_present() const { return present_ && !state_watch_.stale() && !force_watch_.stale(); }

void OperatorStationCore::apply_console(double t_s, double dt_s) {
  for (; next_event_ < console_.events.size() && console_.events[next_event_].at_s <= t_s + 1e-9; ++next_event_) {
    const auto& e = console_.events[next_event_];
    if (e.operator_present && *e.operator_present != present_) {
      present_ = *e.operator_present;
      // Letting go takes the hand off the handle; taking hold puts it back where the handle is.
      if (present_) hand_->start(robot_.tip_position());
      else released_at_ = robot_.tip_position();
      robot_.set_tip_load(present_ ? hand_.get() : nullptr);
    }
    if (e.clutch && *e.clutch != clutch_) {
      clutch_ = *e.clutch;
      const Vector3 x = robot_.tip_position();
      // The slave's target is offset + scale x_m: re-index so that it continues from where it was held.
      if (clutch_) clutch_from_ = x;
      else settings_.offset_m += settings_.scale * (clutch_from_ - x);
    }
    if (e.force_feedback_scale) scale_ = *e.force_feedback_scale;
  }
  // The rendered force fades to its new gain instead of jumping (no kick when the operator lets go).
  const double wanted = present_ && !clutch_ ? scale_ : 0.0;
  const double step = dt_s / console_.fade_s;
  gain_ = gain_ < wanted ? std::min(wanted, gain_ + step) : std::max(wanted, gain_ - step);
}

void OperatorStationCore::control_at(double t_s, double dt_s) {
  apply_console(t_s, dt_s);
  intent_now_ = intent_->sample(t_s);
  remote_.have_state = state_watch_.update(t_s);
  remote_.have_force = force_watch_.update(t_s);
  // A stale budget stays valid (an old inflow is a smaller one); a stale wave is a zero wave.
  remote_.have_wave = channel_watch_.update(t_s);
  const Vector3 x = robot_.tip_position(), v = robot_.tip_velocity();
  feedback_ = port_ ? Vector3(gain_ * port_->force(x, v, remote_, dt_s)) : Vector3::Zero();
  const auto& q = robot_.q();
  const Vector3 hold = present_ ? Vector3::Zero()
                                : Vector3(kReleasedHoldStiffnessNPerM * (released_at_ - x) - kReleasedHoldDampingNSPerM * v);
  const JointVector wanted = model_.gravity(q) + model_.jacobian(q).transpose() * (feedback_ + hold);
  tau_ = model_.saturate(wanted);
  if (tau_ != wanted) ++saturated_;
}

void OperatorStationCore::step(double t_s, int64_t steps, double dt_s) {
  for (int64_t i = 0; i < steps; ++i) {
    const double t0 = t_s - static_cast<double>(steps - i) * dt_s;
    if (i > 0) control_at(t0, dt_s);
    integrate_period(t0, dt_s);
  }
  control_at(t_s, dt_s);
}

}  // namespace teleop::station
