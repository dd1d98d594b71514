// The wave-variable architecture (docs/bilateral.md, "Wave variables over DDS"): Niemeyer & Slotine's
// transforms (wave_variables.hpp) as a bilateral architecture with both halves, the master's at the
// station, the slave's run by the slave's controller; the waves travel in ChannelPort.wave. The
// channel (the transforms and the links between them) stores the energy of the waves in flight and
// generates none, whatever the delay, jitter or loss (a lost wave is a zero wave).
#include <Eigen/LU>
#include <cmath>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/fields.hpp"
#include "interaction/builtin_interaction.hpp"
#include "interaction/interaction_registry.hpp"
#include "interaction/wave_variables.hpp"

namespace teleop::interaction {
namespace {

constexpr const char* kWaveVariables = "wave_variables";

/// The master's end: F_m = b xdot_m - sqrt(2b) v_m on the channel, -F_m rendered on the handle.
class WaveMasterPort final : public MasterPort {
 public:
  explicit WaveMasterPort(const WaveVariablesSettings& s) : b_(s.impedance_n_s_per_m) {}
  Vector3 force(const Vector3&, const Vector3& v_m, const RemoteSlave& remote, double) override {
    const auto end = wave::master_transform(b_, v_m, remote.have_wave ? remote.wave : Vector3::Zero());
    u_ = end.u;
    return -end.force_n;
  }
  Vector3 outgoing_wave() const override { return u_; }
  void report(nlohmann::json& out) const override {
    out["law"] = kWaveVariables;
    out["impedance_n_s_per_m"] = b_;
  }

 private:
  double b_;
  Vector3 u_ = Vector3::Zero();
};

/// The slave's end: the commanded velocity from the master's wave and the controller's tip force,
/// integrated into the slave's target.
class WaveSlaveHalf final : public SlaveHalf {
 public:
  explicit WaveSlaveHalf(const WaveVariablesSettings& s) : b_(s.impedance_n_s_per_m) {}
  void start(const Vector3& x_m) override {
    x_ = x_m;
    started_ = true;
  }
  bool started() const override { return started_; }
  void step(const Vector3& wave, const Vector3& force_n, const Eigen::Matrix3d& force_per_velocity,
            double dt_s) override {
    // The algebraic loop: xdot = (sqrt(2b) u - F) / b with F = f0 + D xdot, solved for xdot.
    const Eigen::Matrix3d a = b_ * Eigen::Matrix3d::Identity() + force_per_velocity;
    const Vector3 xdot = a.partialPivLu().solve(std::sqrt(2.0 * b_) * wave - force_n);
    const Vector3 f = xdot.allFinite() ? Vector3(force_n + force_per_velocity * xdot) : force_n;
    const auto end = wave::slave_transform(b_, wave, f);
    xdot_ = end.velocity_m_s;
    v_ = end.v;
    x_ += xdot_ * dt_s;
    // The energy the slave's end gave out so far (F_s . xdot_sd), for the report.
    energy_out_j_ += f.dot(xdot_) * dt_s;
  }
  Vector3 target_position() const override { return x_; }
  Vector3 target_velocity() const override { return xdot_; }
  Vector3 outgoing_wave() const override { return v_; }
  void report(nlohmann::json& out) const override {
    out["law"] = kWaveVariables;
    out["impedance_n_s_per_m"] = b_;
    out["wave_port_energy_j"] = energy_out_j_;
  }

 private:
  double b_;
  bool started_ = false;
  Vector3 x_ = Vector3::Zero(), xdot_ = Vector3::Zero(), v_ = Vector3::Zero();
  double energy_out_j_ = 0.0;
};

BilateralEntry wave_variables_entry() {
  using config::schema::Node;
  using config::schema::Type;
  return {
      .name = kWaveVariables,
      .schema = [] {
        const WaveVariablesSettings d;
        return std::vector<Node>{
            {.key = "impedance_n_s_per_m", .type = Type::number, .fallback = d.impedance_n_s_per_m, .unit = "N s/m",
             .range = "(0, 100]",
             .meaning = "b, the waves' characteristic impedance: the damping the operator feels in free motion; "
                        "b dt / (the master's lightest tip mass) must stay well below 1 (docs/bilateral.md)"}};
      },
      .parse = [](config::Fields& f, const SectionContext&) -> std::shared_ptr<const config::ComponentSettings> {
        auto s = std::make_shared<WaveVariablesSettings>();
        s->impedance_n_s_per_m = f.number("impedance_n_s_per_m", s->impedance_n_s_per_m);
        config::require(s->impedance_n_s_per_m > 0 && s->impedance_n_s_per_m <= 100, f, "impedance_n_s_per_m",
                        "must be in (0, 100] N s/m", config::fmt_num(s->impedance_n_s_per_m));
        return s;
      },
      .build = [](const config::ComponentSettings& s, const BuildContext&) -> std::unique_ptr<MasterPort> {
        return std::make_unique<WaveMasterPort>(settings_of<WaveVariablesSettings>(s));
      },
      .build_slave = [](const config::ComponentSettings& s, const BuildContext&) -> std::unique_ptr<SlaveHalf> {
        return std::make_unique<WaveSlaveHalf>(settings_of<WaveVariablesSettings>(s));
      }};
}

}  // namespace

namespace builtin {
void register_wave_variables(BilateralRegistry& registry) { registry.add(wave_variables_entry()); }
}  // namespace builtin

}  // namespace teleop::interaction
