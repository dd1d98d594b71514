// The two-port time-domain passivity approach (two_port_tdpa.hpp; docs/bilateral.md, "Passivity"):
// the master's and the slave's observer and controller, each limited to the inflow the other port
// reported.
#include "interaction/two_port_tdpa.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

namespace teleop::interaction {

double budget_damper(double out_j, double p_w, double v2, double budget_j, double dt_s, double v2_threshold) {
  if (!(p_w > 0.0) || !(v2 > v2_threshold) || !(dt_s > 0.0)) return 0.0;
  const double excess_j = out_j + p_w * dt_s - budget_j;
  if (!(excess_j > 0.0)) return 0.0;
  return excess_j / (dt_s * v2);
}

namespace {
/// Where in the coming period the master's damper takes its velocity: v(n) + lead (v(n) - v(n-1)),
/// the mean over the period for a steady acceleration.
constexpr double kMasterLead = 0.5;
/// How fast the master's gain on the law's force fades when the damper cannot keep the outflow within
/// the budget, and fades back [s for the whole way]: a cut within one period would kick a light
/// handle into a period-2 chatter (measured: +-45 mm/s on the Premium pressing a wall).
constexpr double kBudgetFadeS = 0.02;
/// The part of `passivity` both halves report.
void report_common(nlohmann::json& out, const PortEnergyFlow& flow, double budget_j, double dissipated_j,
                   int64_t acting, int64_t short_periods) {
  out = {{"method", "two_port_tdpa"},   {"energy_in_j", flow.in_j},         {"energy_out_j", flow.out_j},
         {"budget_j", budget_j},        {"dissipated_energy_j", dissipated_j}, {"acting_periods", acting},
         {"short_periods", short_periods}};
}
}  // namespace

TwoPortTdpaMaster::TwoPortTdpaMaster(std::unique_ptr<MasterPort> law, double alpha_limit_n_s_per_m,
                                     double velocity_threshold_m_s)
    : law_(std::move(law)), alpha_limit_(alpha_limit_n_s_per_m), threshold_m_s_(velocity_threshold_m_s) {
  if (!law_) throw std::invalid_argument("TwoPortTdpaMaster: needs the architecture's port");
  if (!(alpha_limit_ > 0.0)) throw std::invalid_argument("TwoPortTdpaMaster: the damping limit must be > 0");
  if (!(threshold_m_s_ >= 0.0)) throw std::invalid_argument("TwoPortTdpaMaster: the velocity threshold must be >= 0");
}

Vector3 TwoPortTdpaMaster::force(const Vector3& x_m, const Vector3& v_m, const RemoteSlave& remote, double dt_s) {
  const Vector3 f_law = law_->force(x_m, v_m, remote, dt_s);
  budget_j_ = std::max(budget_j_, remote.channel_in_j);  // an inflow never decreases
  if (!(dt_s > 0.0)) return gain_ * f_law;
  // A light handle's velocity changes much within a period: the damper acts on the period's mean
  // velocity, extrapolated from the last two periods.
  const Vector3 v = v_m + kMasterLead * (v_m - v_previous_);
  v_previous_ = v_m;
  const double v2 = v.squaredNorm();
  const Vector3 f = gain_ * f_law;
  const double p_w = f.dot(v);
  const double wanted = budget_damper(flow_.out_j, p_w, v2, budget_j_, dt_s, threshold_m_s_ * threshold_m_s_);
  const double alpha = std::min(wanted, alpha_limit_);
  // What the damper cannot hold back, the gain fades out (and back in once the budget allows).
  const double step = dt_s / kBudgetFadeS;
  if (alpha < wanted) {
    gain_ = std::max(0.0, gain_ - step);
    ++faded_;
  } else if (flow_.out_j < budget_j_) {
    gain_ = std::min(1.0, gain_ + step);  // only while some budget is left: no fade in, fade out cycle
  }
  if (!(alpha > 0.0)) return f;
  dissipated_j_ += alpha * v2 * dt_s;
  max_alpha_ = std::max(max_alpha_, alpha);
  ++acting_;
  return f - alpha * v;
}

void TwoPortTdpaMaster::report(nlohmann::json& out) const {
  law_->report(out);
  auto& p = out["passivity"];
  report_common(p, flow_, budget_j_, dissipated_j_, acting_, faded_);
  p["max_alpha_n_s_per_m"] = max_alpha_;
  p["alpha_limit_n_s_per_m"] = alpha_limit_;
  p["gain"] = gain_;
  p["velocity_threshold_m_s"] = threshold_m_s_;
}

TwoPortTdpaSlave::TwoPortTdpaSlave(double velocity_threshold_rad_s) : threshold_rad_s_(velocity_threshold_rad_s) {
  if (!(threshold_rad_s_ >= 0.0)) throw std::invalid_argument("TwoPortTdpaSlave: the velocity threshold must be >= 0");
}

void TwoPortTdpaSlave::observe(const JointVector& effort_nm, const JointVector& dq, double dt_s) {
  if (dt_s > 0.0) flow_.add(effort_nm.dot(dq), dt_s);
}

JointVector TwoPortTdpaSlave::limit(const JointVector& tau, const JointVector& gravity, const JointVector& dq,
                                    double budget_j, double dt_s) {
  budget_j_ = std::max(budget_j_, budget_j);
  alpha_ = 0.0;
  // The plant applies this torque from the next state on: its velocity, extrapolated.
  const JointVector v = dq_previous_.size() == dq.size() ? JointVector(2.0 * dq - dq_previous_) : dq;
  dq_previous_ = dq;
  const double v2 = v.squaredNorm();
  const double p_w = (tau - gravity).dot(v);
  const double wanted = budget_damper(flow_.out_j, p_w, v2, budget_j_, dt_s, threshold_rad_s_ * threshold_rad_s_);
  // At most the damper removes the effort's own component along the motion, which cannot kick the
  // slave (its inertia is 20 to 100 times the master's lightest tip: no chatter, measured).
  alpha_ = wanted > 0.0 ? std::min(wanted, p_w / v2) : 0.0;
  if (!(alpha_ > 0.0)) return tau;
  if (alpha_ < wanted) ++short_;
  dissipated_j_ += alpha_ * v2 * dt_s;
  max_alpha_ = std::max(max_alpha_, alpha_);
  ++acting_;
  return tau - alpha_ * v;
}

void TwoPortTdpaSlave::report(nlohmann::json& out) const {
  report_common(out, flow_, budget_j_, dissipated_j_, acting_, short_);
  out["max_alpha_n_m_s_per_rad"] = max_alpha_;
  out["velocity_threshold_rad_s"] = threshold_rad_s_;
}

}  // namespace teleop::interaction
