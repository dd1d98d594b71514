#pragma once
/// Scenario files: the one description of a run (robots, services, links, QoS, duration).
///
/// A scenario is loaded and validated completely before any process starts (`load_scenario`); every
/// error names the file, the field path and the offending value. The launcher validates the whole
/// file; each service loads the same file and picks its own section by name, so services share no
/// state but the file they were started with. Schema: docs/scenario.md.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/enum_names.hpp"
#include "core/types.hpp"
#include "dds/link_impairment.hpp"
#include "dds/qos_profiles.hpp"

namespace teleop::config {

/// A scenario that cannot be used. what() is "<file>: <field.path>: <problem> (got '<value>')".
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a service is; each kind has its own settings (StationConfig, ..., ServiceConfig::role).
enum class ServiceKind { station, plant, controller, delay_estimator };
constexpr auto enum_names(ServiceKind) {
  using K = ServiceKind;
  return std::array{EnumName{K::station, "station"}, EnumName{K::plant, "plant"}, EnumName{K::controller, "controller"},
                    EnumName{K::delay_estimator, "delay_estimator"}};
}

/// Simulated joint friction of a robot instance (plant or station side; never known to controllers).
struct FrictionConfig {
  std::vector<double> viscous_nms_per_rad;  ///< per joint [N m s/rad], >= 0
  std::vector<double> coulomb_nm;           ///< per joint [N m], >= 0
  double smoothing_velocity_rad_s = 0.01;   ///< tanh smoothing of the Coulomb term [rad/s], > 0
};

/// One robot instance: which model and its simulated physical extras.
struct RobotConfig {
  std::string name;                 ///< instance name, e.g. "master", "slave"
  std::string model;                ///< model name known to robots::make_robot_model
  std::vector<double> initial_q;    ///< initial joint position [rad], size = dof
  FrictionConfig friction;          ///< defaults: the model's documented friction
  bool friction_given = false;      ///< false: the plant uses the model's documented defaults
  /// Model error of the simulated device [-], > 0: its masses, hence H, C and G, are this factor
  /// times the nominal model's, while controllers keep the nominal model (1 = no error).
  double mass_scale = 1.0;
  /// A device integrated on joint rates with loop-closure equations (the seed 003 mechanisms):
  /// projects its state back onto them after every step (robots::SimulatedDeviceOptions).
  bool constraint_projection = false;
};

/// The reader side of a link: which topic, with which QoS profile (names from dds::qos_profile).
struct LinkConfig {
  std::string topic;
  std::string qos = "control";  ///< the base profile's name (`qos:` or its `profile:`)
  /// The profile the reader is created with: `qos` with the link's overrides applied.
  dds::QosProfile qos_profile = dds::qos_profile("control");
  /// Injected latency/loss of this reader (optional `latency:` block; docs/topics.md, "Latency
  /// injection"). Absent: the reader is a pass-through.
  std::optional<dds::LinkImpairment> latency;
  /// The service whose writer feeds this reader: the one service that writes `topic`, whose QoS the
  /// reader was checked against at load (check_topology). The reader takes samples from no other
  /// writer (dds::WriterFilter, docs/security.md).
  std::string writer;
  /// Longest time [s] the reading service goes on without a new valid sample before it treats the
  /// input as stale (its own tick time; docs/topics.md, "Stale inputs"). `max_age_s:` in the link
  /// block, in (0, 60]; otherwise derived at load time from the writer's period, the link's jitter,
  /// loss and delay steps (derive_max_age_s). The plant's command link uses command_timeout_s.
  double max_age_s = 0;
  bool max_age_from_file = false;  ///< true if the scenario set max_age_s
};

/// Base of a station input's own settings: what the input's registry entry parsed from the
/// `reference` section (control/inputs/input_registry.hpp), read back by the same input's builder.
struct InputSettings {
  virtual ~InputSettings() = default;
};

/// A station's input (`services.<s>.reference`): a reference generator of the task-space or the
/// joint-space input registry (by `reference.space`), named by `reference.type`.
struct InputConfig {
  std::string type;                               ///< the input's scenario name ("circle", "step", ...)
  std::shared_ptr<const InputSettings> settings;  ///< what its entry's parse() read (never null when loaded)
  /// Files it reads, resolved relative to the scenario's folder: sent to other hosts with the scenario.
  std::vector<std::filesystem::path> files;
};

/// Base of a control law's own settings: what the law's registry entry parsed from its `control`
/// section (control/laws/law_registry.hpp, LawEntry::parse), read back by the same law's builder.
/// Each law defines its own subtype; the loader never looks inside.
struct LawSettings {
  virtual ~LawSettings() = default;
};

/// A joint-space control law (`control:` of a controller, or of a task-space station's local loop).
struct ControlLawConfig {
  /// The law's scenario name (`law:`), the key of control::law_registry().
  std::string name = "pd_gravity_tracking";
  /// The law's own section as its registry entry parsed it (never null in a loaded scenario).
  std::shared_ptr<const LawSettings> settings;
};

/// The Krstic predictor of a controller (seed 002 eqs. 3.1-3.17; docs/predictor.md).
struct PredictorSettings {
  /// "incremental_rectangle" (eq. 3.17 as printed), "incremental_trapezoid",
  /// "forward_integration" or "forward_amortized" (control::PredictorMode).
  std::string mode = "forward_amortized";
  double horizon_s = 0.0;         ///< fixed horizon, and the one used until an estimate arrives [s]
  double max_horizon_s = 1.0;     ///< bound on horizon + state age; sizes the buffers [s]
  /// Take the horizon from a delay_estimator's estimate of this link (empty: fixed horizon_s).
  std::string horizon_estimator;  ///< service name of the delay_estimator
  std::string horizon_link;       ///< link name in that estimator's `links`
  enum class Statistic { bound, p50 };
  Statistic horizon_statistic = Statistic::bound;  ///< which figure of the estimate is the horizon
  double horizon_hysteresis_s = 0.001;  ///< re-set the horizon only when it moves more than this [s]
  /// Add the age of the state sample (its source stamp, corrected by the estimator's clock offset)
  /// to the horizon.
  bool use_state_age = true;
  /// Friction the predictor's plant model includes: false = none (the printed model), true = the
  /// model's documented nominal friction (docs/models.md §3), the plant's default.
  bool model_nominal_friction = false;
  /// Added to every horizon [s]: the time from a command's arrival at the plant to its first
  /// application, i.e. the plant's polling period (it takes commands once per tick). Default: the
  /// period of the plant that simulates the controller's robot (0 if none in the scenario).
  double actuation_delay_s = 0.0;
  /// Low-pass time constant of the prediction-error correction [s]; 0 = no correction.
  double correction_time_constant_s = 0.0;
  /// forward_amortized only: RK4 steps its background integration runs per tick, [2, 100]
  /// (docs/predictor.md, "Choosing the budget"). The default is control::PredictorConfig's.
  int amortized_steps_per_tick = 5;
  /// What the predictor learns about the plant: "none", "disturbance_observer" or "identification"
  /// (control::PredictorAdaptation; docs/predictor.md, "Robustness to model error").
  std::string adaptation = "none";
  /// forward_amortized: a horizon change rebuilds the prediction at once (true) or leaves the new
  /// window to the next background integration (false).
  bool rebuild_on_horizon_change = false;
  double observer_time_constant_s = 0.05;          ///< disturbance_observer: time constant [s]
  double identification_forgetting_time_s = 5.0;   ///< identification: RLS memory [s]
};

constexpr auto enum_names(PredictorSettings::Statistic) {
  using S = PredictorSettings::Statistic;
  return std::array{EnumName{S::bound, "bound"}, EnumName{S::p50, "p50"}};
}

/// One link a delay_estimator probes: the reader `topic` of service `responder`. Forward probes
/// take that reader's injected latency; replies take the latency of the optional return reader.
struct ProbedLinkConfig {
  std::string name;               ///< key in `links:`; the DelayEstimate's link name
  std::string responder;          ///< service that owns the reader and answers the probes
  std::string topic;              ///< the responder's reader
  std::optional<dds::LinkImpairment> forward_latency;  ///< copied from the responder's reader
  std::string return_service;     ///< optional: the reader of the reverse path ...
  std::string return_topic;       ///< ... whose latency the replies take (empty: none)
  std::optional<dds::LinkImpairment> return_latency;   ///< copied from that reader
};

/// The delay_estimator service's settings (its rate_hz is the probe rate of each link).
struct DelayEstimatorConfig {
  static constexpr ServiceKind kind = ServiceKind::delay_estimator;
  std::vector<ProbedLinkConfig> links;  ///< the probed links, in file order (at least one)
  double window_s = 0.5;          ///< sliding window of the statistics [s], > 0
  int clock_probe_every = 10;     ///< one clock probe per link every this many ticks, >= 1
  double probe_timeout_s = 2.0;   ///< a probe unanswered this long is lost [s], > 0
};

/// Base of an interaction component's own settings (an environment's, an operator model's, a
/// bilateral architecture's: interaction/interaction_registry.hpp), read back by its builder.
struct ComponentSettings {
  virtual ~ComponentSettings() = default;
};

/// An interaction component chosen by name from its registry, with its own section as the entry
/// parsed it: a plant's `environment`, a station's `operator` and `feedback`.
struct ComponentConfig {
  std::string type;                                   ///< its registry name ("wall", "hand", "position_force")
  std::shared_ptr<const ComponentSettings> settings;  ///< never null when loaded
};

/// How a bilateral channel is kept passive (`feedback.passivity`, a key of every architecture's
/// section: interaction::bilateral_registry() adds it; docs/bilateral.md, "Passivity").
enum class PassivityMethod {
  none,           ///< the law's force as it is
  tdpa,           ///< a passivity observer and controller on the master port alone (interaction::TdpaPort)
  two_port_tdpa,  ///< one at each port, each limited to the energy the other port took in (two_port_tdpa.hpp)
};
constexpr auto enum_names(PassivityMethod) {
  return std::array{EnumName{PassivityMethod::none, "none"}, EnumName{PassivityMethod::tdpa, "tdpa"},
                    EnumName{PassivityMethod::two_port_tdpa, "two_port_tdpa"}};
}
/// Whether both ends of the channel exchange ChannelPort samples under `m` (the slave's controller
/// then runs the slave port's half).
constexpr bool exchanges_channel_port(PassivityMethod m) { return m == PassivityMethod::two_port_tdpa; }

/// The ChannelPort link of one end of a bilateral channel (docs/bilateral.md, "Passivity"): what it
/// reads from the other end and the topic it writes. Derived by the loader, no keys of its own: the
/// link is the one of the same direction (its QoS, latency, max age) with the other end's topic.
struct ChannelLinks {
  LinkConfig in;      ///< the other end's ChannelPort ("<robot of the other end>/channel")
  std::string topic;  ///< written ("<own robot>/channel")
};

/// The master's half of a bilateral architecture (`services.<station>.feedback`, docs/bilateral.md):
/// the law that turns what the slave side sent into the force the master renders, and the links
/// that bring it. The mapping between the two workspaces is the controller's (reference scale and
/// offset of the controller that follows this station's measured_cp), read back, not restated.
struct FeedbackConfig {
  ComponentConfig law;        ///< `law:` and its keys (interaction::bilateral_registry())
  LinkConfig state_in;        ///< the slave's tip state, TaskState (default "<slave>/measured_cp"); if the law reads it
  LinkConfig force_in;        ///< the slave's contact force, Wrench (default "<slave>/measured_cf"); if the law reads it
  bool reads_state = false;   ///< the law reads state_in (its registry entry's needs_slave_state)
  bool reads_force = false;   ///< the law reads force_in (needs_slave_force)
  std::string slave;          ///< the robot of the slave side (`slave:`, default: the controller's robot)
  double scale = 1.0;         ///< slave target = offset + scale * master tip (the controller's) [-]
  Vector3 offset_m = Vector3::Zero();  ///< that offset [m], "home" resolved
  PassivityMethod passivity = PassivityMethod::none;  ///< `passivity` (the registry's key)
  /// The law has a slave half of its own (wave variables: BilateralEntry::build_slave), which the
  /// controller that follows this station runs; both ends then exchange ChannelPort samples.
  bool slave_half = false;
  /// The `channel:` block, if given: the slave -> master ChannelPort link (topic default
  /// "<slave>/channel"; its QoS, latency, max age). Absent: the link of the feedback the law reads.
  std::optional<LinkConfig> channel_from_file;
  /// With a two-port method or a slave half: the slave's ChannelPort link ("<slave>/channel") and
  /// the master's own topic ("<robot>/channel").
  std::optional<ChannelLinks> channel;
};

/// One change of the operator console at a time of the run (`console.events[]`): what the
/// operator's dead-man switch, clutch pedal and force-feedback knob say from `at_s` on.
struct ConsoleEvent {
  double at_s = 0;                      ///< from this run time [s]
  std::optional<bool> operator_present; ///< dead-man: false = the operator let go (unchanged if absent)
  std::optional<bool> clutch;           ///< true = pressed: the master moves without moving the slave
  std::optional<double> force_feedback_scale;  ///< [0, 1] on the rendered force
};

/// A station's console (`console:`, docs/bilateral.md, "Console"): the schedule of the operator's
/// controls, how fast force feedback fades, the topic it is published on.
struct ConsoleConfig {
  std::vector<ConsoleEvent> events;     ///< in time order; before the first: present, no clutch, scale 1
  /// The rendered force moves to its new gain (0 when released or clutched) over this long [s], so
  /// that letting go never kicks the operator's hand; (0, 10].
  double fade_s = 0.2;
  std::string topic;                    ///< written (default "<robot>/console")
};

/// A station: either task space (`reference` and `local_control`: a simulated master device) or
/// joint space (`joint_reference` only: no device, the setpoint of its robot's joints on
/// setpoint_js_topic). The fields of the other space stay empty.
/// A station's `replay:` section: the master of a recorded run instead of a simulated one
/// (docs/recording.md#replay).
struct ReplayConfig {
  /// The recording (an MCAP file written by teleop_record), resolved relative to the scenario's folder.
  std::filesystem::path file;
};

struct StationConfig {
  static constexpr ServiceKind kind = ServiceKind::station;
  /// Replay (`replay:`): the station publishes the recorded samples of its topics (measured_js,
  /// measured_cp, setpoint_cp) at their recorded times, restamped to its ticks; no reference, no
  /// device, no local law. Absent: it simulates its master.
  std::optional<ReplayConfig> replay;
  std::optional<InputConfig> reference;            ///< task space: the master device's reference
  std::optional<ControlLawConfig> local_control;   ///< task space: the master device's local loop
  /// Task space with a local law: the slave's joint state (`coupling:`, a JointState reader), which
  /// makes the local law's target (q_d + q_s)/2, q_d the reference's joints: seed 002 Appendix B's
  /// master (Delta e = q_d - 2 q_m + q_s; docs/bilateral.md, "Seed 002 Appendix B"). The slave must be
  /// a robot of the master's model (the same joint space).
  std::optional<LinkConfig> coupling_in;
  std::optional<InputConfig> joint_reference;  ///< joint space (`reference.space: joint`)
  std::string measured_js_topic;        ///< task space: written (default "<robot>/measured_js")
  std::string measured_cp_topic;        ///< task space: written (default "<robot>/measured_cp")
  std::string setpoint_cp_topic;        ///< task space: written (default "<robot>/setpoint_cp")
  std::string setpoint_js_topic;        ///< joint space: written (default "<robot>/setpoint_js")
  /// Task space: the person holding the master (`operator:`, interaction::operator_registry()); the
  /// reference is then the path they intend, and the master has no local law: its torque is G(q)
  /// plus the rendered force (docs/bilateral.md). Absent: the local law tracks the reference.
  std::optional<ComponentConfig> operator_model;
  /// With an operator: the master's half of a bilateral architecture (`feedback:`); absent: the
  /// master renders nothing (unilateral teleoperation with a person in the loop).
  std::optional<FeedbackConfig> feedback;
  /// With an operator: its console (dead-man, clutch, force-feedback scale), published every tick.
  ConsoleConfig console;
  std::string measured_cf_topic;        ///< with an operator: the hand's force on the handle (default "<robot>/measured_cf")
  std::string servo_cf_topic;           ///< with feedback: the force rendered (default "<robot>/servo_cf")
  /// The files it reads besides the scenario (its reference's, its recording): sent to other hosts.
  [[nodiscard]] std::vector<std::filesystem::path> files() const {
    if (replay) return {replay->file};
    return reference ? reference->files : joint_reference ? joint_reference->files : std::vector<std::filesystem::path>{};
  }
};

/// A plant: the simulated device of its robot, driven by the commands it reads.
struct PlantConfig {
  static constexpr ServiceKind kind = ServiceKind::plant;
  LinkConfig command_in;                ///< servo_jf reader (default "<robot>/servo_jf")
  /// `command_format: ros2`: the commands come from outside the run, a ROS 2 controller's
  /// sensor_msgs/JointState efforts on rt/<command.topic> in the default partition
  /// (docs/topics.md#ros-2-mode); real time only, no latency on the link. false: our
  /// JointEffortCommand from a controller of the scenario.
  bool commands_from_ros2 = false;
  /// The watchdog: no valid command for this long -> safe stop [s], in (0, 1]; checked every tick,
  /// so the stop begins within command_timeout_s + one period of the last valid command. 30 ms by
  /// default (dVRK's figure); links with jitter or loss may need more (docs/scenario.md).
  double command_timeout_s = 0.03;
  /// Safe-stop joint damping per joint [N m s/rad], >= 0 (empty: the plant node's default,
  /// kDefaultSafeStopDamping in services/plant/plant_node.cpp).
  std::vector<double> safe_stop_damping_nms_per_rad;
  /// Safe-stop hold stiffness per joint [N m/rad], >= 0 (empty: zero, no hold).
  std::vector<double> safe_stop_stiffness_nm_per_rad;
  std::string measured_js_topic;        ///< written (default "<robot>/measured_js")
  std::string measured_cp_topic;        ///< written (default "<robot>/measured_cp")
  /// What the slave's tip touches (`environment:`, interaction::environment_registry()); absent:
  /// free space. Its force acts on the slave and is published on the two topics below.
  std::optional<ComponentConfig> environment;
  std::string measured_cf_topic;        ///< with an environment: its force on the tip (default "<robot>/measured_cf")
  std::string measured_jf_topic;        ///< with an environment: J^T of that force (default "<robot>/measured_jf")
};

/// A controller: its law commands its robot from a reference and the robot's measured state.
struct ControllerConfig {
  static constexpr ServiceKind kind = ServiceKind::controller;
  enum class ReferenceSpace {
    task,   ///< TaskState, mapped by offset + scale and the robot's IK
    joint,  ///< JointState of the controlled robot: position, velocity are qd, dqd
  };
  ControlLawConfig control;             ///< the law and its gains (`control:`)
  /// Reference reader (TaskState or JointState, by reference_space); its topic has no default.
  LinkConfig reference_in;
  ReferenceSpace reference_space = ReferenceSpace::task;  ///< `reference.space`
  LinkConfig state_in;                  ///< JointState of its robot (default "<robot>/measured_js")
  std::string command_topic;            ///< written (default "<robot>/servo_jf")
  double reference_scale = 1.0;         ///< task space: target = offset + scale * reference [-], > 0
  /// Task space: that offset [m]; with "home" the loader resolves it to FK(robot's initial_q).
  Vector3 reference_offset_m = Vector3::Zero();
  bool reference_offset_home = false;   ///< the file said "home" (reference_offset_m holds its value)
  std::optional<PredictorSettings> predictor;  ///< delay compensation (absent: none)
  /// The operator console of the station it follows (`console:`, OperatorConsole), if read: while the
  /// operator is not present, the clutch is pressed or the console is stale, the slave is held; a
  /// clutch release re-indexes the master-slave offset (docs/bilateral.md, "Console").
  std::optional<LinkConfig> console_in;
  /// The slave port's half of a two-port passivity method of the station it follows (resolved from
  /// that station's feedback.passivity): the master's ChannelPort (the reference link's QoS, latency
  /// and max age on "<master>/channel") and its own ("<robot>/channel").
  std::optional<ChannelLinks> channel;
  PassivityMethod passivity = PassivityMethod::none;  ///< that method (none without a channel)
  /// The station's feedback law when it has a slave half (wave variables): the controller builds
  /// and runs it (interaction::build_slave_half) and follows its target instead of the master's tip.
  std::optional<ComponentConfig> slave_half;
  /// After a stale reference (safe hold) the target moves from the hold position to the live
  /// reference over this long [s], >= 0 (0: at once), so the slave does not jump to where the
  /// master went meanwhile.
  double resume_ramp_s = 0.5;
};

constexpr auto enum_names(ControllerConfig::ReferenceSpace) {
  using R = ControllerConfig::ReferenceSpace;
  return std::array{EnumName{R::task, "task"}, EnumName{R::joint, "joint"}};
}

/// What the launcher does when a service fails during the run (`restart:`; docs/scenario.md).
struct RestartPolicy {
  enum class When {
    never,       ///< a failure ends the run (the default)
    on_failure,  ///< a failed service is started again and rejoins the running run
  };
  When when = When::never;
  int limit = 3;  ///< on_failure: at most this many restarts per run, in [1, 100]
};
constexpr auto enum_names(RestartPolicy::When) {
  using W = RestartPolicy::When;
  return std::array{EnumName{W::never, "never"}, EnumName{W::on_failure, "on-failure"}};
}

/// One service: the options common to every kind, and its kind's own settings (`role`).
struct ServiceConfig {
  std::string name;                     ///< unique in the scenario; also the log file's name
  std::string robot;                    ///< robot instance this service simulates or commands
  double rate_hz = 1000.0;              ///< loop rate [Hz], [1, 20000]
  std::string publish_qos = "control";  ///< QoS profile of every writer of this service (its name)
  /// The profile every writer of this service is created with: publish_qos with its overrides.
  dds::QosProfile publish_qos_profile = dds::qos_profile("control");
  /// SCHED_FIFO priority (1..99) of the whole service process, set before any thread starts so the
  /// DDS threads share it; 0 = normal scheduling (the default, needs no privileges). If the process
  /// may not use real-time scheduling it says so and runs normally. See docs/scenario.md.
  int realtime_priority = 0;
  /// Lock the process's memory (mlockall) before the loop starts, so the loop path takes no page
  /// faults. Default: on when realtime_priority > 0, off otherwise (`lock_memory:` sets it).
  bool lock_memory = false;
  /// Stack of each of the process's threads, its own and Cyclone's [KiB], [64, 65536]
  /// (runtime/process_memory.hpp): what lock_memory keeps locked per thread.
  int thread_stack_kib = 256;
  /// CPUs (indices, as in /proc/cpuinfo) the whole service process may run on, set before any thread
  /// starts so the DDS threads and the CSV writer share it; empty = any CPU (the default).
  std::vector<int> cpu_affinity;
  /// CPUs the service's CSV writer thread may run on (it formats and writes the log off the loop
  /// thread); empty = those of the process.
  std::vector<int> log_writer_cpu_affinity;
  /// Offset of this loop's deadlines within its period [s], in [0, 1/rate_hz): staggering the
  /// services (plant, then controller, then station) keeps them from waking on the same instant
  /// and sets the order in which state and commands flow within one period.
  double phase_s = 0.0;
  /// Artificial offset of this service's application clock [s] (|offset| <= 10 s): added to every
  /// time stamp it writes into a message (source_time_ns, probe t2/t3), never to the DDS source
  /// time stamps, which the latency injection uses as the network's time. For tests of
  /// distributed clocks on one host.
  double clock_offset_s = 0.0;
  /// The host (a key of the scenario's `hosts:`) this service runs on; "" = the launcher's host.
  std::string host;
  /// Restart after a failure (real time only: a lockstep run cannot go on without a service).
  RestartPolicy restart;
  /// The settings of this service's kind (`kind:`); the alternative held is the kind.
  std::variant<StationConfig, PlantConfig, ControllerConfig, DelayEstimatorConfig> role;

  /// The kind of the settings `role` holds.
  ServiceKind kind() const {
    return std::visit([](const auto& r) { return std::decay_t<decltype(r)>::kind; }, role);
  }
  /// The kind's settings; each throws std::logic_error naming the service and its kind if it is
  /// another kind.
  const StationConfig& station() const;
  StationConfig& station();
  const PlantConfig& plant() const;
  PlantConfig& plant();
  const ControllerConfig& controller() const;
  ControllerConfig& controller();
  const DelayEstimatorConfig& delay_estimator() const;
  DelayEstimatorConfig& delay_estimator();

  /// The reader link of this service that reads `topic`, or nullptr.
  const LinkConfig* reader_link(const std::string& topic) const;
  /// True if this service simulates its robot (a plant, or a task-space station with its master
  /// device); a joint-space station only commands it.
  bool simulates_robot() const {
    const auto* st = std::get_if<StationConfig>(&role);
    return std::holds_alternative<PlantConfig>(role) || (st && !st->joint_reference);
  }
};

/// One reader link of a service: the field of its block ("command", "state", "reference",
/// "feedback.state", ...), the link and the IDL message type it reads.
template <class Link>
struct ReaderLinkOf {
  std::string field;
  Link* link;
  const char* type;
};
using ReaderLink = ReaderLinkOf<LinkConfig>;
using ConstReaderLink = ReaderLinkOf<const LinkConfig>;
/// Every reader link of `svc`, in the order the checks report them: the one list of a service's
/// inputs (topology, QoS, lockstep, ages, delays all walk it).
std::vector<ReaderLink> reader_links(ServiceConfig& svc);
std::vector<ConstReaderLink> reader_links(const ServiceConfig& svc);

/// How a run's time relates to the host clock (docs/time.md).
enum class TimeMode {
  realtime,  ///< loops tick on the host clock: figures depend on the host's load
  lockstep,  ///< simulated time: a tick runs once its inputs are in, results do not depend on the host
};
constexpr auto enum_names(TimeMode) {
  return std::array{EnumName{TimeMode::realtime, "realtime"}, EnumName{TimeMode::lockstep, "lockstep"}};
}

/// The scenario's `time:` block.
struct TimeConfig {
  TimeMode mode = TimeMode::realtime;
  /// lockstep: no tick runs before its wall-clock time (the run takes its simulated duration, as
  /// a real-time run would, and stays deterministic); false: as fast as the slowest service allows.
  bool paced = false;
  /// lockstep: the furthest [s] a service's simulated time runs ahead of any other service's, > 0.
  /// Bounds the samples in flight (a station without inputs would otherwise run to the end at once).
  double max_lead_s = 0.02;
  /// lockstep: the longest [s] a service waits for one tick's inputs before it fails, naming the
  /// service and topic it waits for (a lost or stopped peer), > 0.
  double stall_timeout_s = 10.0;
};

/// Longest host name [characters] (the agent protocol's AgentMessage.host holds 31).
inline constexpr std::size_t kMaxHostNameLength = 31;

/// One entry of the scenario's `hosts:` (docs/hosts.md): a machine that runs some of the services.
struct HostConfig {
  std::string name;     ///< the key: 1..31 characters of [A-Za-z0-9_.-]; services name it in `host:`
  std::string address;  ///< IPv4 address or DNS name its peers reach it at (Cyclone's unicast peer)
  /// Artificial error of this host's clock [s] (|offset| <= 10 s), for tests on namespace hosts,
  /// which share the kernel clock: every service on the host (and its agent) runs on CLOCK_REALTIME
  /// + this, DDS source time stamps included, as a real host with a wrong clock would.
  double clock_offset_s = 0.0;
};

struct AnalysisConfig {
  double settle_s = 3.0;                ///< tracking errors are measured after this time [s]
};

/// A validated scenario.
/// A plugin a scenario names (`plugins:`, plugin/plugin.hpp), loaded before its sections are read.
struct PluginRef {
  std::string written;         ///< the entry as the file wrote it
  std::filesystem::path file;  ///< the shared library: absolute as written, else from the scenario's folder
  std::string name;            ///< the plugin's own name (its entry's)
};

/// Whether the loader loads the plugins a scenario names: `refuse` makes a scenario with a
/// non-empty `plugins:` invalid (the fuzz harness: no text it makes may load a library).
enum class PluginPolicy { load, refuse };

struct Scenario {
  std::filesystem::path file;           ///< absolute path of the file it came from
  /// The plugins it names, in file order, loaded into this process before its sections were read.
  std::vector<PluginRef> plugins;
  std::string name;
  std::string description;
  double duration_s = 10.0;             ///< run length [s] > 0
  std::optional<int> domain_id;         ///< fixed DDS domain; default: the launcher picks one per run
  /// The launcher records the run's DDS traffic into <run folder>/traffic.mcap (docs/recording.md).
  bool record = false;
  /// ROS 2 mode (docs/topics.md#ros-2-mode): the stations and plants also publish their measured
  /// state, the controllers their commands, in ROS 2's names and standard messages (rt/<topic>, sensor_msgs/JointState,
  /// geometry_msgs/PoseStamped and TwistStamped), for ROS 2 tools and other DDS vendors.
  bool ros2 = false;
  std::map<std::string, RobotConfig> robots;
  std::vector<ServiceConfig> services;  ///< in file order (the launcher starts them in this order)
  /// The machines of a run over several hosts, in file order; empty: every service is local.
  std::vector<HostConfig> hosts;
  AnalysisConfig analysis;
  TimeConfig time;
  /// The file's document as the loader parsed it, as JSON (document_json.hpp: maps -> objects,
  /// plain scalars -> null/bool/number when they read as such, quoted ones -> strings): what the
  /// file wrote, without the defaults the typed fields add; copied to summary.json's `scenario` for
  /// the results page. Null for a scenario not loaded from a file. Shared: copies of a Scenario are cheap.
  std::shared_ptr<const nlohmann::json> document;

  /// The named QoS profile (dds/qos_profiles.hpp) as this run's time mode uses it: in lockstep every
  /// endpoint is reliable and keeps all samples, so nothing a tick waits for is ever lost.
  dds::QosProfile qos_profile(const std::string& name) const;

  /// The service named `name`; throws ScenarioError if there is none.
  const ServiceConfig& service(const std::string& name) const;
  const RobotConfig& robot(const std::string& name) const;
  /// The host named `name`; throws ScenarioError if there is none.
  const HostConfig& host(const std::string& name) const;
  /// The services placed on host `name` ("" = those without a `host:`), in file order.
  std::vector<const ServiceConfig*> services_on(const std::string& name) const;
  /// The highest realtime_priority of any service [0..99]; 0 if every service runs normally.
  int highest_realtime_priority() const;
};

/// Largest scenario file the loader reads [bytes]; a larger one is refused before it is parsed.
inline constexpr std::size_t kMaxScenarioBytes = 256 * 1024;
/// Largest reference CSV a scenario may name [bytes] (checked at load; the station reads it whole).
inline constexpr std::uintmax_t kMaxReferenceCsvBytes = 64ull * 1024 * 1024;

/// Loads, validates and fills defaults. Throws ScenarioError naming file, field and value (and
/// nothing else for any content of the file: tests/fuzz/scenario_loader_fuzzer.cpp).
/// `time_mode`, if given, replaces the scenario's time.mode (teleop_launch --time) before the
/// checks that depend on it.
Scenario load_scenario(const std::filesystem::path& file, std::optional<TimeMode> time_mode = std::nullopt);

/// As load_scenario, from the file's `text`; `file` names it in messages and is the folder that
/// relative paths (reference CSV files, plugins) start from. Used by load_scenario and by the fuzzer
/// (with PluginPolicy::refuse).
Scenario load_scenario_text(const std::string& text, const std::filesystem::path& file,
                            std::optional<TimeMode> time_mode = std::nullopt,
                            PluginPolicy plugins = PluginPolicy::load);

/// The smallest derived max_age_s of a reader link [s].
inline constexpr double kMinDerivedMaxAgeS = 0.02;
/// The max_age_s of `link` when the scenario gives none [s]: max(kMinDerivedMaxAgeS, n writer
/// periods), n = 5, or the consecutive losses that have a chance of at most 1e-9 at the link's
/// loss_probability; plus the arrival spread of its jitter (uniform: 2 jitter_s, normal: 8 sigma)
/// and its largest delay step up; at most 60 s.
double derive_max_age_s(const LinkConfig& link, double writer_rate_hz);

/// `profile` as lockstep uses it: reliable, keep all (DDS must not drop what a tick waits for).
dds::QosProfile lockstep_qos(dds::QosProfile profile);

/// The impairment of a lockstep reader that has none: no delay, and each sample released at its own
/// time stamp (not after an earlier-offered one: on a topic several services write, the order in
/// which their samples arrive must not move a release).
dds::LinkImpairment lockstep_hold();

/// The scenario file's text as it was loaded (for the run folder's summary.json); a file larger than
/// kMaxScenarioBytes is refused (ScenarioError) without being read whole.
std::string read_scenario_text(const std::filesystem::path& file);

const char* to_string(ServiceKind kind);

}  // namespace teleop::config
