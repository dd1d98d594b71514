// Kinematic coupling (seed 003): the virtual chain's joint rates are the mechanism's input. A
// velocity-driven device (a parallel mechanism driven through its massless virtual chain,
// robots/virtual_chain_devices.hpp) takes commanded joint rates, not torques:
//   u = dqd + k (qd - q)   [rad/s]
// k = 0 is the seed's direct coupling (the chain moves at the reference's rates; an offset or a
// delay's lag stays); k > 0 closes a first-order position loop around it, e = qd - q decaying at k
// [1/s] in continuous time.
#include <nlohmann/json.hpp>

#include "config/fields.hpp"
#include "control/laws/law_registry.hpp"

namespace teleop::control::laws {
namespace {

/// `law: kinematic_coupling`.
struct KinematicCouplingSettings : config::LawSettings {
  double gain_per_s = 0.0;  ///< k [1/s] >= 0; 0: the reference's rates only
};

class KinematicCoupling final : public ControlLaw {
 public:
  explicit KinematicCoupling(double gain_per_s) : gain_per_s_(gain_per_s) {}
  std::string name() const override { return "kinematic_coupling"; }
  JointVector compute(const JointVector& q, const JointVector&, const JointVector& qd, const JointVector& dqd,
                      bool&) override {
    return dqd + gain_per_s_ * (qd - q);
  }
  void report(nlohmann::json& design) const override {
    design["gain_per_s"] = gain_per_s_;
    design["command"] = "joint rates [rad/s]";
  }

 private:
  double gain_per_s_;
};

/// A discrete first-order loop u = k e at period Ts is e+ = (1 - k Ts) e: it decays without
/// alternating for k Ts <= 1; beyond half of that the plant's one-period hold already rings.
constexpr double kMaxGainTimesPeriod = 0.5;

std::shared_ptr<const config::LawSettings> parse_kinematic_coupling(config::Fields& f, const LawSectionContext& ctx) {
  auto s = std::make_shared<KinematicCouplingSettings>();
  s->gain_per_s = f.number("gain_per_s", s->gain_per_s);
  const double max_gain = kMaxGainTimesPeriod / ctx.sample_time_s;
  config::require(s->gain_per_s >= 0 && s->gain_per_s <= max_gain, f, "gain_per_s",
                  "must be in [0, " + config::fmt_num(max_gain) + "] 1/s (0.5 times the controller's rate_hz)",
                  config::fmt_num(s->gain_per_s));
  return s;
}

std::unique_ptr<ControlLaw> build_kinematic_coupling(const LawBuildContext& ctx) {
  return std::make_unique<KinematicCoupling>(settings_of<KinematicCouplingSettings>(ctx).gain_per_s);
}

std::vector<config::schema::Node> schema_kinematic_coupling() {
  using config::schema::Type;
  return {{.key = "gain_per_s", .type = Type::number, .fallback = KinematicCouplingSettings{}.gain_per_s,
           .unit = "1/s", .range = "[0, 0.5 rate_hz]",
           .meaning = "k of u = dqd + k (qd - q); 0: the seed's direct coupling (the reference's rates only)"}};
}

}  // namespace

void register_kinematic_coupling_law(core::Registry<LawEntry>& registry) {
  registry.add({.name = "kinematic_coupling",
                .commands_joint_rates = true,
                .schema = schema_kinematic_coupling,
                .parse = parse_kinematic_coupling,
                .build = build_kinematic_coupling});
}

}  // namespace teleop::control::laws
