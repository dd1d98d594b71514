#pragma once
/// A lab's own control law, `law: filtered_pd`: joint-space PD plus gravity compensation whose
/// damping acts on a low-pass filtered measured velocity,
///   tau = G(q) + Kp (qd - q) + Kd (dqd - dq_f),   dq_f = LowPass_fc(dq),
/// for an arm whose encoder-differentiated velocity is too noisy to damp with directly. Written as the
/// framework's own laws are (common/control/laws/pd_gravity_law.cpp): a registry entry with the
/// section's schema, its parser, the builder and the CSV columns it adds (dq_filtered0..).
///
/// Its section:
///   control:
///     law: filtered_pd
///     kp: [40, 10]               # [N m/rad] per joint, [0, 10000]
///     kd: [4.4, 0.9]             # [N m s/rad] per joint, [0, 1000]
///     velocity_cutoff_hz: 30     # [Hz] in (0, rate_hz / 2): checked at start-up, where the rate is known
#include <memory>
#include <string>
#include <vector>

#include "config/scenario.hpp"
#include "control/control_law.hpp"
#include "control/laws/law_registry.hpp"
#include "core/types.hpp"

namespace lab {

/// First-order low-pass of a joint vector, exact for an input held over each sample (zero-order hold):
///   y_k = p y_(k-1) + (1 - p) x_k,   p = exp(-2 pi fc Ts),
/// the sampled form of dy/dt = 2 pi fc (x - y). Its one pole is p; unit gain at DC. Starts at its
/// first input (no transient from zero). update() does not allocate.
class FirstOrderLowPass {
 public:
  /// @param cutoff_hz fc > 0 [Hz]; @param sample_time_s Ts > 0 [s]; @param size the vector size (joints)
  /// @throws std::invalid_argument if fc or Ts is not a positive finite number, or fc >= 0.5 / Ts
  FirstOrderLowPass(double cutoff_hz, double sample_time_s, int size);
  /// Filters one sample x (of size()); returns the new output.
  const teleop::JointVector& update(const teleop::JointVector& x);
  /// The discrete pole p in (0, 1).
  double pole() const { return pole_; }
  /// The last output (zeros before the first update()).
  const teleop::JointVector& output() const { return y_; }
  int size() const { return static_cast<int>(y_.size()); }

 private:
  double pole_;
  teleop::JointVector y_;
  bool started_ = false;
};

/// The `control` section of `law: filtered_pd`.
struct FilteredPdSettings : teleop::config::LawSettings {
  std::vector<double> kp_nm_per_rad;   ///< per joint [N m/rad], >= 0
  std::vector<double> kd_nms_per_rad;  ///< per joint [N m s/rad], >= 0
  double velocity_cutoff_hz = 0.0;     ///< fc of the velocity filter [Hz], > 0 (below Nyquist: checked at build)
};

/// The law: tau = G(q) + Kp (qd - q) + Kd (dqd - dq_f) of `model` (kept by reference), unsaturated
/// (the controller clamps it to the model's torque limits; `clipped` says when it will).
class FilteredPdLaw final : public teleop::control::ControlLaw {
 public:
  /// @throws std::invalid_argument unless kp and kd have one entry per joint, and as FirstOrderLowPass
  FilteredPdLaw(const teleop::robots::RobotModel& model, const teleop::JointVector& kp, const teleop::JointVector& kd,
                double velocity_cutoff_hz, double sample_time_s);

  std::string name() const override;
  teleop::JointVector compute(const teleop::JointVector& q, const teleop::JointVector& dq,
                              const teleop::JointVector& qd, const teleop::JointVector& dqd, bool& clipped) override;
  /// dq_filtered0..: the filtered velocity after this tick [rad/s].
  std::vector<std::string> csv_columns() const override;
  void csv_values(teleop::JointVector& out) const override { out = filter_.output(); }
  /// kp, kd, velocity_cutoff_hz, filter_pole, sample_time_s.
  void report(nlohmann::json& design) const override;
  std::vector<std::string> startup_log() const override;
  const FirstOrderLowPass& filter() const { return filter_; }

 private:
  const teleop::robots::RobotModel& model_;
  teleop::JointVector kp_, kd_;
  double cutoff_hz_, sample_time_s_;
  FirstOrderLowPass filter_;
};

/// The law's registry entry: "filtered_pd", not run in a station, without the predictor.
teleop::control::LawEntry filtered_pd_entry();

}  // namespace lab
