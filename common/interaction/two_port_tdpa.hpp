#pragma once
/// The two-port time-domain passivity approach (docs/bilateral.md, "Passivity"): a passivity observer
/// and controller at each port of the channel, after Ryu, Artigas & Preusche 2010 ("A passive
/// bilateral control scheme for a teleoperator with time-varying communication delay", Mechatronics
/// 20(7)) and Artigas, Ryu, Preusche & Hirzinger 2011 ("Network representation and passivity of
/// delayed teleoperation systems", IROS). Each port keeps the energy that entered the channel through
/// it apart from the energy that left (PortEnergyFlow) and sends the first to the other port
/// (ChannelPort); each port's controller keeps its outflow within the inflow the other port reported,
///     E_out_master(n) <= E_in_slave(n - D),    E_out_slave(n) <= E_in_master(n - D),
/// so that, the reported values being older and the inflows never decreasing, the channel's net
/// output E_out_m + E_out_s - E_in_m - E_in_s stays <= 0 under any delay, jitter or loss of the
/// ChannelPort samples. Both ports take a velocity and give a force or a torque, so each controller
/// is a damper on its port's velocity, extrapolated from the last two samples to the period the
/// command will act over:
///   - the master's is limited to TdpaPort's deadbeat damper m / dt; what it cannot hold back, a gain
///     on the law's force fades out over 20 ms, and back in only while budget is left. (Removing
///     the law's force along the velocity within one period kicks the Premium's light handle, held by
///     the hand, into a period-2 chatter: measured, docs/bilateral.md.)
///   - the slave's removes at most the effort's own component along the motion (alpha <= p / |v|^2);
///     the slave's inertia is 20 to 100 times the master's lightest tip.
/// What a prediction missed is booked and paid back by the following periods.
///
/// The powers are observed as the run's CSVs integrate them: the station's substeps summed per
/// period; at the slave, last tick's command against the state it led to (the plant's rows).
#include <cstdint>
#include <memory>

#include <nlohmann/json_fwd.hpp>

#include "interaction/interaction_registry.hpp"
#include "interaction/tdpa.hpp"

namespace teleop::interaction {

/// The energy one port of the channel let in and out so far, kept apart [J] (both never decrease).
struct PortEnergyFlow {
  double in_j = 0.0;   ///< into the channel through this port [J]
  double out_j = 0.0;  ///< out of the channel through this port [J]
  /// Books a power `out_w` [W] (> 0: out of the channel) held for `dt_s` [s].
  void add(double out_w, double dt_s) {
    if (out_w > 0.0) out_j += out_w * dt_s;
    else in_j -= out_w * dt_s;
  }
  double net_out_j() const { return out_j - in_j; }  ///< [J]
};

/// The passivity controller's damper for one period [unit of force per unit of velocity]: the
/// smallest alpha >= 0 with out_j + (p_w - alpha v2) dt <= budget_j (the caller limits it). 0 when
/// the prediction stays within the budget, when p_w <= 0 or when v2 <= v2_threshold.
double budget_damper(double out_j, double p_w, double v2, double budget_j, double dt_s, double v2_threshold);

/// The master port's half: a MasterPort around an architecture's own port. Its controller keeps the
/// rendered outflow within the slave port's reported inflow (RemoteSlave::channel_in_j, 0 before the
/// first ChannelPort arrives); its observer books the rendered power as the station integrates it
/// (observe(), once per period).
class TwoPortTdpaMaster final : public MasterPort {
 public:
  /// @param law                    the architecture's own port (not null)
  /// @param alpha_limit_n_s_per_m  the damper's limit [N s/m], > 0 (tdpa_alpha_limit: deadbeat on the lightest tip)
  TwoPortTdpaMaster(std::unique_ptr<MasterPort> law, double alpha_limit_n_s_per_m,
                    double velocity_threshold_m_s = kTdpaVelocityThresholdMS);
  Vector3 force(const Vector3& x_m, const Vector3& v_m, const RemoteSlave& remote, double dt_s) override;
  void observe(double out_w, double h_s) override { flow_.add(out_w, h_s); }
  /// Its own account of the master port's flows (the station keeps the same sums for its CSV).
  const PortEnergyFlow& flow() const { return flow_; }
  /// The law's report, and `passivity`: method, energy_in_j, energy_out_j, budget_j (the slave's
  /// last reported inflow), dissipated_energy_j, acting_periods, short_periods (the damper could not
  /// hold the outflow: the gain faded), max_alpha_n_s_per_m, alpha_limit_n_s_per_m, gain,
  /// velocity_threshold_m_s.
  void report(nlohmann::json& out) const override;
  double observed_energy_j() const override { return -flow_.net_out_j(); }  ///< E_in - E_out [J]
  double dissipated_energy_j() const override { return dissipated_j_; }    ///< sum alpha |v|^2 dt [J]

 private:
  std::unique_ptr<MasterPort> law_;
  double alpha_limit_, threshold_m_s_;
  Vector3 v_previous_ = Vector3::Zero();  ///< v_m of the last period [m/s]
  PortEnergyFlow flow_;
  double budget_j_ = 0.0, dissipated_j_ = 0.0, max_alpha_ = 0.0;
  double gain_ = 1.0;  ///< on the law's force [0, 1]
  int64_t acting_ = 0, faded_ = 0;
};

/// The slave port's half, run by the controller that follows the master: the port is the
/// controller's torque beyond gravity compensation, tau - G(q), against the slave's joint velocity.
/// observe() books each period as the plant ran it; limit() adds the damper -alpha dq to the torque
/// of the coming period so that the slave port's outflow stays within the master port's reported
/// inflow. Does not allocate.
class TwoPortTdpaSlave {
 public:
  /// @param velocity_threshold_rad_s  the controller acts only for |dq| above it [rad/s], >= 0
  explicit TwoPortTdpaSlave(double velocity_threshold_rad_s = 1e-3);

  /// Books a period of the slave: `effort_nm` = tau - G(q) [N m] applied over `dt_s` [s] from the
  /// state whose joint velocity is `dq` [rad/s].
  void observe(const JointVector& effort_nm, const JointVector& dq, double dt_s);
  /// The torque for the coming period: `tau` with the damper that keeps the predicted outflow
  /// (effort = tau - gravity, velocity dq held) within `budget_j` [J], the master port's last
  /// reported inflow.
  JointVector limit(const JointVector& tau, const JointVector& gravity, const JointVector& dq, double budget_j,
                    double dt_s);

  const PortEnergyFlow& flow() const { return flow_; }
  double budget_j() const { return budget_j_; }
  double alpha() const { return alpha_; }  ///< the last period's damper [N m s/rad]
  double dissipated_energy_j() const { return dissipated_j_; }
  /// method, energy_in_j, energy_out_j, budget_j, dissipated_energy_j, acting_periods, short_periods
  /// (the damper could not hold the outflow), max_alpha_n_m_s_per_rad, velocity_threshold_rad_s.
  void report(nlohmann::json& out) const;

 private:
  double threshold_rad_s_;
  JointVector dq_previous_;  ///< dq of the last call [rad/s] (empty before it)
  PortEnergyFlow flow_;
  double budget_j_ = 0.0, dissipated_j_ = 0.0, alpha_ = 0.0, max_alpha_ = 0.0;
  int64_t acting_ = 0, short_ = 0;
};

}  // namespace teleop::interaction
