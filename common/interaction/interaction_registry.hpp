#pragma once
/// The physical interaction of a bilateral teleoperation run, as three registries of the framework's
/// extension mechanism (core/registry.hpp; docs/extending.md, docs/bilateral.md):
///   - environments (`services.<plant>.environment`): what the slave's tip touches, a contact model
///     whose force acts on the slave (every integration stage) and is published as its measured_cf;
///   - operator models (`services.<station>.operator`): the person holding the master's handle and
///     pulling it along the station's `reference` (the intended path);
///   - bilateral architectures (`services.<station>.feedback`): the master's half of a bilateral law,
///     the force the master renders from what the slave side sent (its tip state, its contact force).
/// Each entry brings its section's keys (the scenario schema), their parser and the component's
/// builder; the built-ins (wall.cpp: wall; hand.cpp: hand; bilateral_ports.cpp: position_position,
/// position_force; their settings in builtin_interaction.hpp) register exactly as a lab's plugin does.
/// The bilateral registry adds the keys every architecture has (`passivity`) to each entry it is
/// given, and build_master_port() decorates the entry's port with them (tdpa.hpp, two_port_tdpa.hpp);
/// wave_ports.cpp is an architecture with a slave half of its own (wave variables).
///
/// Floor: beside the laws and the station inputs (teleop_interaction above teleop_robots and
/// teleop_config_base, below the loader teleop_config, which reads those sections through these
/// registries). DDS-free.
#include <array>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "config/scenario.hpp"
#include "config/schema_node.hpp"
#include "core/enum_names.hpp"
#include "core/registry.hpp"
#include "core/types.hpp"
#include "robots/robot_model.hpp"
#include "robots/simulated_device.hpp"

namespace teleop::config {
class Fields;
}

namespace teleop::interaction {

/// What a component's section is read against.
struct SectionContext {
  const config::RobotConfig& robot;  ///< the robot it acts on (a plant's slave, a station's master)
  int dof;                           ///< its joint count
  double sample_time_s;              ///< the service's period [s]
};

/// What a component is built from at a service's start-up.
struct BuildContext {
  const robots::RobotModel& model;  ///< the model of the robot it acts on
  const JointVector& initial_q;     ///< that robot's initial posture [rad]: FK of it is the tip's "home"
  double sample_time_s;             ///< the service's period [s]
  std::string where;                ///< "<file>: services.<name>.<section>" for errors raised while building
};

/// How the channel is kept passive (config::PassivityMethod, declared with the scenario's types).
using config::PassivityMethod;

/// What a bilateral architecture's section reads to, through bilateral_registry(): the keys every
/// architecture has (the registry's) around the settings the entry's own parse() made (`law`).
/// settings_of<S> sees through it, so an entry's build() reads its own settings as before.
struct BilateralSettings : config::ComponentSettings {
  PassivityMethod passivity = PassivityMethod::none;     ///< `passivity`
  std::shared_ptr<const config::ComponentSettings> law;  ///< the entry's own settings, never null
};

/// `settings` as type `S`, what an entry's build() receives; another type is a std::logic_error.
/// Settings wrapped in BilateralSettings are looked at inside as well (S = BilateralSettings: the
/// wrapper itself).
template <class S>
const S& settings_of(const config::ComponentSettings& settings) {
  if (const auto* s = dynamic_cast<const S*>(&settings)) return *s;
  if (const auto* b = dynamic_cast<const BilateralSettings*>(&settings); b != nullptr && b->law)
    return settings_of<S>(*b->law);
  throw std::logic_error(std::string("component settings are not of type ") + typeid(S).name());
}

/// The settings of `component` as the component's own type `S` (what its parse() made); another
/// component's settings are a programming error (std::logic_error).
template <class S>
const S& settings_of(const config::ComponentConfig& component) {
  if (!component.settings) throw std::logic_error("component '" + component.type + "': its settings were not read");
  try {
    return settings_of<S>(*component.settings);
  } catch (const std::logic_error&) {
    throw std::logic_error("component '" + component.type + "': its settings are not of type " + typeid(S).name());
  }
}

// ---- environments

/// What the slave's tip touches: a force that depends on the tip's position and velocity only
/// (stateless), evaluated by the simulated device at every integration stage (robots::TipLoad).
class Environment : public robots::TipLoad {
 public:
  /// The nominal stiffness a contact with it has [N/m] (the wall's): what the operator's felt
  /// stiffness is compared with (docs/bilateral.md, "Metrics"); 0 if it has none.
  virtual double stiffness_n_per_m() const = 0;
  /// Penetration of tip position `x_m` [m] into it (0 outside): the contact's depth for the metrics.
  virtual double penetration_m(const Vector3& x_m) const = 0;
  /// Adds its parameters (resolved: the wall's point in the base frame) to `out` (loop.json "environment").
  virtual void report(nlohmann::json& out) const = 0;
};

struct EnvironmentEntry {
  std::string_view name;  ///< the scenario's `environment.type` (static storage: a literal)
  /// The keys of its section besides `type` (the schema adds the condition `type: <name>`).
  std::vector<config::schema::Node> (*schema)() = nullptr;
  /// Reads the section (`type` already read; the caller rejects unknown keys after it).
  std::function<std::shared_ptr<const config::ComponentSettings>(config::Fields&, const SectionContext&)> parse = {};
  /// The environment of those settings; its force() must not allocate. Throws config::ScenarioError
  /// naming ctx.where when the settings cannot be used with the robot.
  std::function<std::unique_ptr<Environment>(const config::ComponentSettings&, const BuildContext&)> build = {};
};

core::Registry<EnvironmentEntry>& environment_registry();
/// The environment a loaded `environment` section names, for ctx's robot.
std::unique_ptr<Environment> build_environment(const config::ComponentConfig& environment, const BuildContext& ctx);

// ---- operator models

/// The person at the station: a body of its own that holds the master's handle (the grip force acts
/// on the handle at every integration stage, robots::TipLoad) and moves along the intended path.
/// The station steps it in between the device's substeps (advance()).
class OperatorModel : public robots::TipLoad {
 public:
  /// Puts the hand at rest on the handle at `handle_x_m` [m] (the run's start).
  virtual void start(const Vector3& handle_x_m) = 0;
  /// Advances the hand's own state by `h_s` [s], pulled towards the intended point (`intent_x_m`,
  /// `intent_v_m_s`) and held by the handle at (`handle_x_m`, `handle_v_m_s`). Must not allocate.
  virtual void advance(double h_s, const Vector3& intent_x_m, const Vector3& intent_v_m_s, const Vector3& handle_x_m,
                       const Vector3& handle_v_m_s) = 0;
  /// The hand's position [m] (base frame of the master).
  virtual Vector3 hand_position() const = 0;
  /// Adds its parameters to `out` (loop.json "operator").
  virtual void report(nlohmann::json& out) const = 0;
};

struct OperatorEntry {
  std::string_view name;  ///< the scenario's `operator.model`
  std::vector<config::schema::Node> (*schema)() = nullptr;  ///< its keys besides `model`
  std::function<std::shared_ptr<const config::ComponentSettings>(config::Fields&, const SectionContext&)> parse = {};
  std::function<std::unique_ptr<OperatorModel>(const config::ComponentSettings&, const BuildContext&)> build = {};
};

core::Registry<OperatorEntry>& operator_registry();
std::unique_ptr<OperatorModel> build_operator(const config::ComponentConfig& operator_model, const BuildContext& ctx);

// ---- bilateral architectures: the master's half

/// What the slave side last sent, mapped into the master's base frame by the station (position:
/// (x_s - offset) / scale, velocity: v_s / scale; force: as measured, the frames' axes are aligned).
struct RemoteSlave {
  bool have_state = false;           ///< a fresh slave tip state is held
  Vector3 position = Vector3::Zero();  ///< [m]
  Vector3 velocity = Vector3::Zero();  ///< [m/s]
  bool have_force = false;           ///< a fresh slave contact force is held
  Vector3 force = Vector3::Zero();   ///< the environment's force on the slave's tip [N]
  /// With a two-port passivity method: the energy that entered the channel at the slave's port, as
  /// its last ChannelPort reported it (0 before the first; never decreasing) [J].
  double channel_in_j = 0.0;
  /// With wave variables: the slave's returning wave v_s [sqrt(W)] from its last fresh ChannelPort
  /// (have_wave false while the link is stale or before the first: a lost wave is a zero wave).
  bool have_wave = false;
  Vector3 wave = Vector3::Zero();
};


/// The master's half of a bilateral architecture: the force the master renders to the operator.
class MasterPort {
 public:
  virtual ~MasterPort() = default;
  /// The force to render on the master's handle [N] for the coming period, from the master's tip
  /// position `x_m` [m] and velocity `v_m` [m/s] and what the slave side sent. Advances the port's
  /// own state (filters, observers) by `dt_s`. Without fresh remote data a port renders nothing it
  /// cannot justify (0 for the built-ins). Must not allocate.
  virtual Vector3 force(const Vector3& x_m, const Vector3& v_m, const RemoteSlave& remote, double dt_s) = 0;
  /// Adds its design (gains, scales) to `out` (loop.json "feedback").
  virtual void report(nlohmann::json& out) const = 0;
  /// The energy its passivity observer has seen the operator's side put into the port so far [J]
  /// (TdpaPort: E = -sum F . v_m dt, >= 0 while the port is passive); 0 for a port without one.
  virtual double observed_energy_j() const { return 0.0; }
  /// The energy its passivity controller has dissipated so far [J]; 0 for a port without one.
  virtual double dissipated_energy_j() const { return 0.0; }
  /// Books the power the rendered force gave the master's handle, `out_w` [W] (> 0: out of the
  /// channel), over `h_s` [s]; the station calls it for every device substep. A port whose observer
  /// needs what was rendered (TwoPortTdpaMaster) overrides it.
  virtual void observe(double /*out_w*/, double /*h_s*/) {}
  /// The wave this port sends the slave's end after its last force() [sqrt(W)] (wave variables; 0
  /// for the others).
  virtual Vector3 outgoing_wave() const { return Vector3::Zero(); }
};

/// The slave's half of an architecture whose slave side is not the stock controller following the
/// master's tip (wave variables): run by the slave's controller, it turns what the master's end
/// sent (ChannelPort.wave) and the force the controller applies at the slave's tip into the slave's
/// task-space target, and gives what to send back.
class SlaveHalf {
 public:
  virtual ~SlaveHalf() = default;
  /// Puts the target at `x_m` [m] (the slave's base frame) at rest: the controller calls it once,
  /// with the first mapped reference.
  virtual void start(const Vector3& x_m) = 0;
  virtual bool started() const = 0;
  /// Advances the target by `dt_s` [s] from the master's wave `wave` [sqrt(W)] (zero when none is
  /// fresh) and the force the slave's controller will apply at the tip beyond gravity for a
  /// commanded velocity xdot: force_n + force_per_velocity xdot [N] (affine: the controller's law
  /// evaluated around the current target). Must not allocate.
  virtual void step(const Vector3& wave, const Vector3& force_n, const Eigen::Matrix3d& force_per_velocity,
                    double dt_s) = 0;
  virtual Vector3 target_position() const = 0;  ///< [m]
  virtual Vector3 target_velocity() const = 0;  ///< [m/s]
  virtual Vector3 outgoing_wave() const = 0;    ///< what to send the master's end [sqrt(W)]
  /// Adds its design and figures to `out` (the controller's loop.json "slave_half").
  virtual void report(nlohmann::json& out) const = 0;
};

struct BilateralEntry {
  std::string_view name;  ///< the scenario's `feedback.law`
  /// Its keys besides `law` and the links; the registry appends the keys every architecture has
  /// (`passivity`).
  std::function<std::vector<config::schema::Node>()> schema = {};
  /// Reads its keys into its own settings; the registry's wraps them in BilateralSettings.
  std::function<std::shared_ptr<const config::ComponentSettings>(config::Fields&, const SectionContext&)> parse = {};
  /// The law's port from its own settings; build_master_port() decorates it as `passivity` says.
  std::function<std::unique_ptr<MasterPort>(const config::ComponentSettings&, const BuildContext&)> build = {};
  bool needs_slave_state = false;  ///< reads the slave's tip state (feedback.state link)
  bool needs_slave_force = false;  ///< reads the slave's contact force (feedback.force link)
  /// The architecture's own slave half, run by the controller that follows the station (both ends
  /// then exchange ChannelPort samples); empty: the stock controller follows the master's tip.
  std::function<std::unique_ptr<SlaveHalf>(const config::ComponentSettings&, const BuildContext&)> build_slave = {};
  /// Set by BilateralRegistry::add(): schema and parse hold the registry's keys. An entry copied
  /// from the registry keeps it, so adding the copy does not add them twice.
  bool common_keys_added = false;
};

/// The bilateral architectures' registry: a core::Registry whose add() gives every entry, a
/// built-in's or a lab's, the keys every architecture's section has (`passivity`, read after the
/// entry's own keys into BilateralSettings). An entry whose own schema declares one of them is
/// refused (core::RegistryError).
class BilateralRegistry : public core::Registry<BilateralEntry> {
 public:
  using core::Registry<BilateralEntry>::Registry;
  const BilateralEntry& add(BilateralEntry entry, std::string origin = std::string(core::kBuiltIn));
};

BilateralRegistry& bilateral_registry();
/// The schema nodes of the keys bilateral_registry() gives every architecture (`passivity`).
std::vector<config::schema::Node> bilateral_common_schema();
/// The master port a loaded `feedback` section names: the entry's port, inside a TdpaPort with
/// `passivity: tdpa`, inside a TwoPortTdpaMaster with `two_port_tdpa`. Settings not made by the registry's parse (no BilateralSettings) mean none.
std::unique_ptr<MasterPort> build_master_port(const config::ComponentConfig& feedback, const BuildContext& ctx);
/// The slave half a loaded `feedback` section's architecture has (BilateralEntry::build_slave), for
/// ctx's robot (the slave); nullptr when it has none.
std::unique_ptr<SlaveHalf> build_slave_half(const config::ComponentConfig& feedback, const BuildContext& ctx);

}  // namespace teleop::interaction
