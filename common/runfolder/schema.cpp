#include "runfolder/schema.hpp"

#include "runfolder/summary_keys.hpp"

#include <initializer_list>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace teleop::runfolder {

namespace {
using R = Repeat;
using T = ColumnType;

// Groups of columns that several kinds write, then each kind's layout as a concatenation of groups
// in the order the node push()es them.
constexpr ColumnSpec kTick[] = {
    {csv::t_ns, R::once, T::integer, "ns", "time of the tick since the Unix epoch, on the run clock (CLOCK_REALTIME on one host, docs/hosts.md#clocks)"},
    {csv::tick, R::once, T::integer, "count", "tick index: 0, 1, ..."},
};
constexpr ColumnSpec kTaskReference[] = {
    {csv::ref_x, R::once, T::real, "m", "reference tip position x (station: what its robot follows; "
                                        "controller: its target, in its robot's frame)"},
    {csv::ref_y, R::once, T::real, "m", "reference tip position y"},
    {csv::ref_z, R::once, T::real, "m", "reference tip position z"},
    {csv::ref_vx, R::once, T::real, "m/s", "reference tip velocity x"},
    {csv::ref_vy, R::once, T::real, "m/s", "reference tip velocity y"},
    {csv::ref_vz, R::once, T::real, "m/s", "reference tip velocity z"},
};
constexpr ColumnSpec kJointState[] = {
    {csv::q, R::per_joint, T::real, "rad", "joint position"},
    {csv::dq, R::per_joint, T::real, "rad/s", "joint velocity"},
    {csv::tau, R::per_joint, T::real, "N m", "joint torque applied to the robot"},
};
constexpr ColumnSpec kTip[] = {
    {csv::tip_x, R::once, T::real, "m", "its robot's tip position x (FK of q)"},
    {csv::tip_y, R::once, T::real, "m", "tip position y"},
    {csv::tip_z, R::once, T::real, "m", "tip position z"},
    {csv::tip_vx, R::once, T::real, "m/s", "tip velocity x (J dq)"},
    {csv::tip_vy, R::once, T::real, "m/s", "tip velocity y"},
    {csv::tip_vz, R::once, T::real, "m/s", "tip velocity z"},
};
constexpr ColumnSpec kJointSetpoint[] = {
    {csv::qd, R::per_joint, T::real, "rad", "joint setpoint published on <robot>/setpoint_js"},
    {csv::dqd, R::per_joint, T::real, "rad/s", "joint setpoint velocity"},
};
constexpr ColumnSpec kPlantCommand[] = {
    {csv::mode, R::once, T::integer, "enum", "0 following commands, 1 safe stop, 2 fault"},
    {csv::cmd_seq, R::once, T::integer, "count", "sequence number of the command in use"},
    {csv::cmd_state_seq, R::once, T::integer, "count", "sequence number of the state that command was computed on"},
    {csv::cmd_t_ns, R::once, T::integer, "ns", "source time stamp of that command (the controller's tick); 0 before the first"},
    {csv::cmd_ref_t_ns, R::once, T::integer, "ns",
     "source time stamp of the reference sample that command followed (the station's); 0: none"},
};
constexpr ColumnSpec kPlantSingularity[] = {
    {csv::singularity_measure, R::once, T::real, "1",
     "distance of a parallel mechanism to a Type-II singularity: sigma_min/sigma_max of its passive Jacobian A where "
     "1/(|A|_F |A^-1|_F), a lower bound on it (at least 1/6 of it on the 4B-SPM), is below the fault threshold, that "
     "bound elsewhere; below the threshold exactly at a fault; 1 for serial robots; for a mechanism driven through a "
     "virtual chain, its legs' and chain's distance to a stretched or folded posture (docs/models.md sections 7-8)"},
};
constexpr ColumnSpec kChain[] = {
    {csv::chain_x, R::once, T::real, "m",
     "where the virtual chain puts the platform, x (its forward kinematics; tip_x is the mechanism's own platform)"},
    {csv::chain_y, R::once, T::real, "m", "where the chain puts the platform, y"},
    {csv::chain_z, R::once, T::real, "m", "where the chain puts the platform, z"},
    {csv::platform_error_m, R::once, T::real, "m",
     "|platform - chain|: the integration's drift between the mechanism and the chain that drives it (0 with projection)"},
    {csv::loop_residual_m, R::once, T::real, "m", "|Phi(q)| of the mechanism's loop-closure equations (position rows)"},
};
constexpr ColumnSpec kContact[] = {
    {csv::env_fx, R::once, T::real, "N", "force of the environment on the tip x (published on measured_cf)"},
    {csv::env_fy, R::once, T::real, "N", "environment force y"},
    {csv::env_fz, R::once, T::real, "N", "environment force z"},
    {csv::env_penetration_m, R::once, T::real, "m", "depth of the tip in the environment (0: no contact)"},
    {csv::port_in_j, R::once, T::real, "J",
     "the bilateral channel's slave port: energy into the channel since the start, (tau - G(q)) . dq < 0 per period"},
    {csv::port_out_j, R::once, T::real, "J",
     "energy out of the channel at the slave port ((tau - G(q)) . dq > 0): what the slave's controller gave beyond gravity"},
};
constexpr ColumnSpec kOperator[] = {
    {csv::hand_x, R::once, T::real, "m", "the operator's hand x (the operator model's own body)"},
    {csv::hand_y, R::once, T::real, "m", "hand y"},
    {csv::hand_z, R::once, T::real, "m", "hand z"},
    {csv::hand_fx, R::once, T::real, "N", "force of the hand on the master's handle x (published on measured_cf)"},
    {csv::hand_fy, R::once, T::real, "N", "hand force y"},
    {csv::hand_fz, R::once, T::real, "N", "hand force z"},
    {csv::fb_fx, R::once, T::real, "N", "force the master renders x (the feedback law's, published on servo_cf)"},
    {csv::fb_fy, R::once, T::real, "N", "rendered force y"},
    {csv::fb_fz, R::once, T::real, "N", "rendered force z"},
    {csv::hand_energy_j, R::once, T::real, "J", "energy the hand put into the master since the start, integral of F_hand . v"},
    {csv::fb_energy_j, R::once, T::real, "J",
     "energy the rendered force put into the master since the start, integral of F_fb . v (the master port's)"},
    {csv::operator_present, R::once, T::integer, "enum",
     "what the console publishes: 1 the operator holds the master and the feedback is fresh, 0 not (the slave holds)"},
    {csv::clutch, R::once, T::integer, "enum", "1 while the clutch is pressed (the slave holds; release re-indexes)"},
    {csv::fb_gain, R::once, T::real, "1", "gain on the feedback law's force after the console's fade, [0, 1]"},
    {csv::po_energy_j, R::once, T::real, "J",
     "with passivity: tdpa, the passivity observer's energy at the master port (>= 0: passive); 0 otherwise"},
    {csv::pc_dissipated_j, R::once, T::real, "J", "with passivity: tdpa, the energy its controller dissipated so far"},
    {csv::port_in_j, R::once, T::real, "J",
     "energy that entered the channel at the master port since the start: F_fb . v over each period (its substeps summed) < 0"},
    {csv::port_out_j, R::once, T::real, "J", "energy that left the channel at the master port (F_fb . v > 0); fb_energy_j = out - in"},
    {csv::remote_in_j, R::once, T::real, "J",
     "with passivity: two_port_tdpa, the slave port's inflow as its last ChannelPort reported it (the master's budget); 0 otherwise"},
};
/// The slave port of a two-port passivity method, after the controller's columns (before its law's).
constexpr ColumnSpec kSlavePort[] = {
    {csv::port_in_j, R::once, T::real, "J",
     "energy that entered the channel at the slave port since the start: (tau - G(q)) . dq < 0, per plant period"},
    {csv::port_out_j, R::once, T::real, "J", "energy that left the channel at the slave port ((tau - G(q)) . dq > 0)"},
    {csv::remote_in_j, R::once, T::real, "J", "the master port's inflow as its last ChannelPort reported it (the slave's budget)"},
    {csv::pc_dissipated_j, R::once, T::real, "J", "energy the slave port's passivity controller dissipated so far (as predicted)"},
    {csv::pc_alpha, R::once, T::real, "N m s/rad", "the damper the controller added to this tick's torque (0: none)"},
};
constexpr ColumnSpec kControllerInputs[] = {
    {csv::state_seq, R::once, T::integer, "count", "sequence number of the joint state in use"},
    {csv::state_t_ns, R::once, T::integer, "ns", "source time stamp of that joint state"},
    {csv::ref_seq, R::once, T::integer, "count", "sequence number of the reference sample in use"},
    {csv::ref_t_ns, R::once, T::integer, "ns", "its source time stamp; 0 before a reference arrived"},
};
constexpr ColumnSpec kControllerOutputs[] = {
    {csv::qd, R::per_joint, T::real, "rad", "joint target (IK of the target, or the joint reference)"},
    {csv::dqd, R::per_joint, T::real, "rad/s", "joint target velocity"},
    {csv::tau, R::per_joint, T::real, "N m", "commanded torque (after saturation)"},
    {csv::q_used, R::per_joint, T::real, "rad", "joint position the law acted on (measured, or predicted)"},
    {csv::dq_used, R::per_joint, T::real, "rad/s", "joint velocity the law acted on"},
    {csv::horizon_ms, R::once, T::real, "ms", "predictor horizon plus state age (0 without predictor)"},
};
constexpr ColumnSpec kEstimatorLink[] = {
    {".rtt_p50_ms", R::per_link, T::real, "ms", "round trip, median over the window"},
    {".fwd_p50_ms", R::per_link, T::real, "ms", "one-way delay estimator -> responder, median"},
    {".fwd_p99_ms", R::per_link, T::real, "ms", "one-way delay, 99th percentile"},
    {".fwd_max_ms", R::per_link, T::real, "ms", "one-way delay, maximum"},
    {".bound_ms", R::per_link, T::real, "ms", "upper bound of the one-way delay"},
    {".offset_ms", R::per_link, T::real, "ms", "estimated clock offset responder - estimator"},
    {".samples", R::per_link, T::integer, "count", "exchanges in the window"},
};

std::vector<ColumnSpec> concat(std::initializer_list<std::span<const ColumnSpec>> groups) {
  std::vector<ColumnSpec> out;
  for (const auto& g : groups) out.insert(out.end(), g.begin(), g.end());
  return out;
}

const std::vector<CsvLayout>& layouts() {
  static const std::vector<ColumnSpec> station = concat({kTick, kTaskReference, kJointState, kTip});
  static const std::vector<ColumnSpec> joint_station = concat({kTick, kJointSetpoint});
  static const std::vector<ColumnSpec> operator_station = concat({kTick, kTaskReference, kJointState, kTip, kOperator});
  static const std::vector<ColumnSpec> plant = concat({kTick, kPlantCommand, kJointState, kTip, kPlantSingularity});
  static const std::vector<ColumnSpec> chain_plant =
      concat({kTick, kPlantCommand, kJointState, kTip, kPlantSingularity, kChain});
  static const std::vector<ColumnSpec> contact_plant =
      concat({kTick, kPlantCommand, kJointState, kTip, kPlantSingularity, kContact});
  static const std::vector<ColumnSpec> controller =
      concat({kTick, kControllerInputs, kTaskReference, kControllerOutputs});
  static const std::vector<ColumnSpec> bilateral_controller =
      concat({kTick, kControllerInputs, kTaskReference, kControllerOutputs, kSlavePort});
  static const std::vector<ColumnSpec> estimator = concat({kTick, kEstimatorLink});
  static const std::vector<CsvLayout> all = {
      {"station", "a station with a task-space reference (master device and its reference)", station},
      {"operator_station", "a station with an `operator` (docs/bilateral.md): the reference is the path the operator intends",
       operator_station},
      {"joint_station", "a station with `reference.space: joint` (publishes the joint setpoint only)", joint_station},
      {"plant", "a plant (the simulated robot)", plant},
      {"contact_plant", "a plant with an `environment` (docs/bilateral.md)", contact_plant},
      {"chain_plant",
       "a plant whose device is driven by joint rates through a virtual chain (seed 003, docs/models.md sections 7-8); its "
       "joints are the chain's, its tip the mechanism's platform",
       chain_plant},
      {"controller", "a controller; its law may add columns after these (below)", controller},
      {"bilateral_controller",
       "a controller that runs the slave port of a two-port passivity method (docs/bilateral.md); its law's columns follow",
       bilateral_controller},
      {"delay_estimator", "a delay estimator: the link columns repeat for each `<link>` of its `links`", estimator},
  };
  return all;
}

constexpr FieldSpec kLoopFields[] = {
    {loop::service, "all", "text", "the service's name"},
    {loop::kind, "all", "text", "its kind: station, plant, controller, delay_estimator"},
    {loop::robot, "all", "text", "its robot (empty for a delay_estimator)"},
    {loop::nominal_rate_hz, "all", "Hz", "the scenario's rate_hz"},
    {loop::time_mode, "all", "text", "realtime or lockstep (the scenario's time.mode, docs/time.md)"},
    {"scheduling", "all (real time)", "object",
     "what the real-time options achieved: policy (fifo, other), priority, memory_locked, cpus (the process's "
     "affinity), log_writer_cpus (empty: the process's)"},
    {loop::rate_hz, "all", "Hz", "mean tick rate between the first and the last tick (lockstep: the nominal rate)"},
    {loop::ticks, "all", "count", "ticks run"},
    {loop::jitter_p50_us, "all", "us",
     "median of \\|actual period - nominal period\\| (realtime only; this and the wake-up percentiles are exact to "
     "1 us below 1.024 ms, at most 1.6 % low above)"},
    {loop::jitter_p99_us, "all", "us", "99th percentile of the same (realtime only)"},
    {loop::jitter_max_us, "all", "us", "maximum of the same (realtime only)"},
    {loop::wake_latency_p50_us, "all", "us", "median of wake-up time - deadline, as cyclictest measures it (realtime only)"},
    {loop::wake_latency_p99_us, "all", "us", "99th percentile of the same (realtime only)"},
    {loop::wake_latency_max_us, "all", "us", "maximum of the same (realtime only)"},
    {loop::overruns, "all", "count", "ticks that ended after the next deadline (realtime only)"},
    {loop::skipped_deadlines, "all", "count",
     "deadlines not run because whole periods passed in a late tick (realtime only)"},
    {"first_tick", "all", "index",
     "realtime only: the first tick run; > 0 for a service restarted during the run, which joins at the next deadline"},
    {loop::paced, "all", "bool", "lockstep only: whether ticks were paced at real time (time.paced)"},
    {loop::wall_time_s, "all", "s", "lockstep only: wall-clock time from the first tick to the last"},
    {loop::speed, "all", "-", "lockstep only: simulated time / wall_time_s (> 1: faster than real time)"},
    {loop::lockstep_wait_s, "all", "s", "lockstep only: wall-clock time spent waiting for inputs and peers"},
    {loop::lockstep_waits, "all", "count", "lockstep only: ticks that had to wait"},
    {loop::start_time_ns, "all", "ns", "the run's common start time (RunControl)"},
    {loop::duration_s, "all", "s", "the run's duration"},
    {loop::clock_offset_s, "all", "s", "the service's simulated clock offset; only when not 0"},
    {loop::refused_matches, "all", "list",
     "only when DDS refused a match with one of its endpoints (a foreign vendor's, another build's or another QoS's): "
     "the first 32, each naming the topic and the policy (also logged as it happened)"},
    {loop::refused_match_count, "all", "count", "with refused_matches: how many refusals there were"},
    {loop::memory, "all", "object",
     "the process's memory (docs/time.md#memory): locked (mlockall succeeded), thread_stack_kib, at the end "
     "resident_kib, peak_resident_kib, locked_kib (VmRSS, VmHWM, VmLck), malloc's heap_kib_at_loop_start and "
     "heap_kib_at_end, the loop thread's page faults from its first tick to its last, "
     "loop_page_faults_minor and loop_page_faults_major, and the CSV log's chunks allocated during the run "
     "(csv_chunks_grown, real time) or waits for its writer (csv_waits_for_writer, lockstep)"},
    {loop::host, "all", "-", "the host it ran on (docs/hosts.md); only in a scenario with hosts"},
    {loop::run_clock_shift_ms, "all", "ms",
     "its run clock minus CLOCK_REALTIME: the host's artificial clock error minus its measured offset to "
     "the launcher's host (docs/hosts.md#clocks); only in a scenario with hosts"},
    {loop::clock_uncertainty_ms, "all", "ms",
     "how far two hosts' run clocks may disagree after the launcher's correction (--clock-uncertainty): "
     "widens the age limits of received samples (docs/topics.md#stale-inputs); 0 in lockstep; only in a "
     "scenario with hosts"},
    {"ticks_by_status.ok", "all", "count", "ticks whose node returned OK (common/runtime/lifecycle.hpp)"},
    {"ticks_by_status.error", "all", "count", "ticks whose node returned ERROR (counted, the run goes on)"},
    {"ticks_by_status.deactivate", "all", "count", "1 if the node ended the run with a DEACTIVATE tick, else 0"},
    {loop::first_error_tick, "all", "index", "the first ERROR tick; only if there was one"},
    {loop::ended_by_node, "all", "bool", "true if the node itself ended the run (DEACTIVATE)"},
    {"received.<topic>", "all", "count", "samples received per reader topic ({} for a station)"},
    {"rejected.<topic>", "all", "count", "of those, samples dropped by the message checks"},
    {"links.<topic>.offered", "station, plant, controller", "count", "samples offered to the link's impairment"},
    {"links.<topic>.dropped", "station, plant, controller", "count", "samples lost by the impairment"},
    {"links.<topic>.released", "station, plant, controller", "count", "samples released to the service"},
    {"links.<topic>.overflow", "station, plant, controller", "count", "samples dropped because the delay line was full"},
    {"links.<topic>.in_flight", "station, plant, controller", "count", "samples still delayed at the end"},
    {"links.<topic>.impaired", "station, plant, controller", "bool", "the link has a `latency:` block"},
    {"links.<topic>.delay_s", "station, plant, controller", "s", "impaired links: the constant delay"},
    {"links.<topic>.jitter", "station, plant, controller", "text", "impaired links: none, uniform or normal"},
    {"links.<topic>.jitter_s", "station, plant, controller", "s", "impaired links: the jitter's size"},
    {"links.<topic>.loss_probability", "station, plant, controller", "1", "impaired links: probability of a loss"},
    {"links.<topic>.seed", "station, plant, controller", "count", "impaired links: the random seed"},
    {"links.<topic>.preserve_order", "station, plant, controller", "bool", "impaired links: samples released in order"},
    {"links.<topic>.measured_delay_ms", "station, plant, controller", "ms",
     "release time minus DDS source time stamp: samples (count), mean, p50, p99, max, min"},
    {"links.<topic>.expected_writer", "station, plant, controller", "text",
     "the service whose writer feeds the link (the scenario's writer of the topic); null: every writer counts"},
    {"links.<topic>.foreign", "station, plant, controller", "count",
     "samples of other writers (no identity, another run, another service) rejected before the link"},
    {"links.<topic>.sequence_regressions", "station, plant, controller", "count",
     "samples of the expected writer rejected because their sequence number went back or repeated"},
    {"links.<topic>.foreign_writers", "station, plant, controller", "object",
     "each foreign writer: host, process, pid, service and run it announced (null: none), user_data, reason, samples"},
    {"rejected_by_reason.<topic>", "station, plant, controller", "count",
     "rejected samples by reason: wrong_robot, joint_count, non_finite, out_of_range, too_old (older by "
     "the writer's stamp than the input's limit: docs/topics.md#stale-inputs)"},
    {loop::safe_stop_entries, "plant", "count", "times the plant entered its safe stop"},
    {"replayed_periods", "plant", "count", "periods integrated after a late tick"},
    {"saturated_steps", "plant", "count", "steps whose command was saturated to the model's limits"},
    {"end_stop_hits", "plant", "count", "steps that hit a joint end stop"},
    {loop::final_mode, "plant", "enum", "mode at the end: following, safe_stop, fault"},
    {"fault.kind", "plant", "enum", "after a device fault: type_ii_singularity, loss_of_assembly, workspace_boundary"},
    {"fault.time_s", "plant", "s", "time of the fault since the run start"},
    {"fault.q_rad", "plant", "rad", "joint positions held from the fault on"},
    {"fault.singularity_measure", "plant", "1", "singularity measure at the fault"},
    {"fault.commands_ignored", "plant", "count", "commands received after the fault"},
    {"commands_sent", "controller", "count", "commands published"},
    {"inputs.<topic>.max_age_ms", "station, controller", "ms", "no valid sample for longer: the input is stale (links' max_age_s)"},
    {"inputs.<topic>.stale_episodes", "station, controller", "count", "times the input turned stale"},
    {"inputs.<topic>.stale_s", "station, controller", "s", "total length of the ended stale episodes"},
    {"inputs.<topic>.longest_stale_s", "station, controller", "s", "the longest ended stale episode"},
    {"inputs.<topic>.episodes", "station, controller", "list",
     "the first 16 episodes: from_s (last sample + max age), to_s (first sample back; null: stale at the end) [s]"},
    {"safe_hold.entries", "controller", "count", "times a stale reference made it hold the slave where it was"},
    {"safe_hold.ticks", "controller", "count", "ticks spent in the safe hold"},
    {"stale_state_ticks", "controller", "count", "ticks without a command because the state was stale"},
    {"saturated_commands", "controller", "count", "commands saturated to the model's limits"},
    {"undefined_model_ticks", "controller", "count", "ticks where the model was undefined (no command)"},
    {"unreachable_references", "station, controller", "count", "targets outside the robot's workspace"},
    {"replay.file", "station", "text", "with replay: the recording its master came from (docs/recording.md#replay)"},
    {"replay.recorded_s", "station", "s", "with replay: the span of the recorded samples"},
    {"replay.offset_s", "station", "s", "with replay: run time minus recorded time (the first sample plays at the first tick)"},
    {"replay.topics.<topic>.played", "station", "count", "with replay: samples of the topic played"},
    {"replay.topics.<topic>.recorded", "station", "count", "with replay: samples of the topic in the recording"},
    {"replay.ended_at_ns", "station", "ns", "with replay: the run clock at the tick that played the last sample (null: samples remain)"},
    {loop::design, "controller", "object",
     "the law's start-up design (docs/state_space.md): poles, gains, predicted_settling_time_s [s], "
     "predicted_overshoot [1]; null if the law has none"},
    {"predictor.mode", "controller", "enum", "with a predictor: its integration mode"},
    {"predictor.horizon_s", "controller", "s", "with a predictor: the horizon at the end"},
    {"predictor.window_samples", "controller", "count", "with a predictor: samples in its input window"},
    {"predictor.horizon_changes", "controller", "count", "with a predictor: horizon changes applied"},
    {"predictor.estimates_used", "controller", "count", "with a predictor: delay estimates used"},
    {"predictor.clamped_ticks", "controller", "count", "with a predictor: ticks with a clamped horizon"},
    {"predictor.rebuilds", "controller", "count", "with a predictor: window rebuilds"},
    {"predictor.resyncs", "controller", "count", "with a predictor: resynchronisations"},
    {"predictor.held_ticks", "controller", "count", "with a predictor: ticks with a held prediction"},
    {"predictor.reanchors", "controller", "count", "with a predictor: re-anchorings"},
    {"predictor.recoveries", "controller", "count",
     "with a predictor: non-finite or exploding predictions rebuilt from the newest state"},
    {"predictor.adaptation", "controller", "enum", "with a predictor: what its model learns (docs/predictor.md)"},
    {"predictor.model_estimate", "controller", "object",
     "with an adaptation: mass_scale [1], disturbance_n_m, viscous_n_m_s_rad, coulomb_n_m (per joint) at the end"},
    {"setpoints_published", "joint_station", "count", "joint setpoints published"},
    {"probe_responder", "plant, controller", "count",
     "when the service answers delay probes: answered, answered_clock, ignored, unknown_topic, dropped, "
     "overflow"},
    {"estimates.<link>.link", "delay_estimator", "text", "the link's name"},
    {"estimates.<link>.responder", "delay_estimator", "text", "the service that answers its probes"},
    {"estimates.<link>.topic", "delay_estimator", "text", "the data topic the link measures"},
    {"estimates.<link>.valid", "delay_estimator", "bool", "enough samples for an estimate"},
    {"estimates.<link>.samples", "delay_estimator", "count", "exchanges in the window"},
    {"estimates.<link>.rtt_ms", "delay_estimator", "ms", "round trip: mean, p50, p99, max, min, jitter; samples"},
    {"estimates.<link>.forward_ms", "delay_estimator", "ms", "one-way estimator -> responder, as rtt_ms"},
    {"estimates.<link>.backward_ms", "delay_estimator", "ms", "one-way responder -> estimator, as rtt_ms"},
    {"estimates.<link>.offset_ms", "delay_estimator", "ms", "clock offset responder - estimator"},
    {"estimates.<link>.offset_measured", "delay_estimator", "bool", "the offset was measured (not assumed 0)"},
    {"estimates.<link>.one_way_bound_ms", "delay_estimator", "ms", "upper bound of the one-way delay"},
    {"estimates.<link>.sent", "delay_estimator", "count", "probes sent"},
    {"estimates.<link>.received", "delay_estimator", "count", "replies received"},
    {"estimates.<link>.lost", "delay_estimator", "count", "probes without a reply within probe_timeout_s"},
    {"estimates.<link>.rejected", "delay_estimator", "count", "replies rejected (malformed, late)"},
    {"foreign_replies", "delay_estimator", "count", "replies to another estimator's probes"},
    {"unknown_link_replies", "delay_estimator", "count", "replies naming no link of this estimator"},
    {"environment", "plant", "object",
     "with an environment: its parameters as resolved (type; the wall's point in the base frame [m], normal, stiffness [N/m], damping [N s/m])"},
    {"operator", "station", "object", "with an operator: the operator model's parameters (docs/bilateral.md)"},
    {"feedback", "station", "object", "with feedback: the bilateral law's design (law, gains, scales)"},
    {"hand_energy_j", "station", "J", "with an operator: energy the hand put into the master over the run"},
    {"feedback_energy_j", "station", "J", "with an operator: energy the rendered force put into the master over the run"},
    {"saturated_periods", "station", "count", "with an operator: periods whose rendered force hit the master's torque limits"},
    {"passivity", "controller", "object",
     "with a two-port passivity method: the slave port's method, energy_in_j, energy_out_j, budget_j, dissipated_energy_j [J], "
     "acting_periods, short_periods (the damper could not hold the outflow), max_alpha_n_m_s_per_rad, velocity_threshold_rad_s"},
    {"console.hold_entries", "controller", "count", "with a console: times it held the slave (operator away, clutch, stale)"},
    {"console.clutch_reindexes", "controller", "count", "with a console: clutch releases that re-indexed the offset"},
    {"console.clutch_offset_m", "controller", "m", "with a console: the offset the re-indexings added [x, y, z]"},
};

const char* to_name(Repeat r) {
  switch (r) {
    case Repeat::per_joint: return "per_joint";
    case Repeat::per_link: return "per_link";
    default: return "once";
  }
}

/// The name a declaration shows in the docs: q0..q{n-1}, <link>.fwd_p50_ms.
std::string shown_name(const ColumnSpec& c) {
  const std::string n(c.name);
  switch (c.repeat) {
    case Repeat::per_joint: return n + "0.." + n + "{n-1}";
    case Repeat::per_link: return "<link>" + n;
    default: return n;
  }
}

nlohmann::json columns_json(std::span<const ColumnSpec> cols) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& c : cols)
    a.push_back({{"name", c.name},
                 {"repeat", to_name(c.repeat)},
                 {"type", c.type == ColumnType::integer ? "integer" : "real"},
                 {"unit", c.unit},
                 {"meaning", c.meaning}});
  return a;
}

constexpr std::string_view kBegin = "<!-- runfolder-schema:begin (generated by teleop_runfolder_schema --update-doc) -->";
constexpr std::string_view kEnd = "<!-- runfolder-schema:end -->";
}  // namespace

std::string csv::joint(std::string_view prefix, int i) { return std::string(prefix) + std::to_string(i); }
std::string csv::link(std::string_view link_name, std::string_view suffix) {
  return std::string(link_name) + std::string(suffix);
}

std::span<const CsvLayout> csv_layouts() { return layouts(); }

const CsvLayout& csv_layout(std::string_view kind) {
  for (const auto& l : layouts())
    if (l.kind == kind) return l;
  throw std::out_of_range("run-folder schema: no CSV layout for service kind '" + std::string(kind) + "'");
}

std::span<const FieldSpec> loop_fields() { return kLoopFields; }

std::vector<Column> expand(std::span<const ColumnSpec> specs, int joints, std::span<const std::string> link_names) {
  std::vector<Column> out;
  // Links are the outer loop: a delay estimator writes all columns of one link, then the next.
  std::vector<const ColumnSpec*> per_link;
  for (const auto& c : specs) {
    if (c.repeat == Repeat::once) out.push_back({std::string(c.name), c.type});
    if (c.repeat == Repeat::per_joint)
      for (int i = 0; i < joints; ++i) out.push_back({csv::joint(c.name, i), c.type});
    if (c.repeat == Repeat::per_link) per_link.push_back(&c);
  }
  for (const auto& l : link_names)
    for (const auto* c : per_link) out.push_back({csv::link(l, c->name), c->type});
  return out;
}

std::vector<Column> columns(std::string_view kind, int joints, std::span<const ColumnSpec> extra,
                            std::span<const std::string> link_names) {
  auto out = expand(csv_layout(kind).columns, joints, link_names);
  for (auto& c : expand(extra, joints)) out.push_back(std::move(c));
  return out;
}

std::size_t max_row_bytes(std::span<const Column> columns) {
  std::size_t bytes = 0;
  for (const auto& c : columns) bytes += max_cell_chars(c.type) + 1;
  return bytes;
}

std::size_t header_bytes(std::span<const Column> columns) {
  std::size_t bytes = 0;
  for (const auto& c : columns) bytes += c.name.size() + 1;
  return bytes;
}

std::string to_json_text(std::span<const LawColumns> laws) {
  nlohmann::json j;
  j["csv"] = nlohmann::json::object();
  for (const auto& l : layouts()) j["csv"][std::string(l.kind)] = columns_json(l.columns);
  j["laws"] = nlohmann::json::object();
  for (const auto& l : laws) j["laws"][std::string(l.law)] = columns_json(l.columns);
  j["loop_json"] = nlohmann::json::array();
  for (const auto& f : kLoopFields)
    j["loop_json"].push_back({{"path", f.path}, {"kinds", f.kinds}, {"unit", f.unit}, {"meaning", f.meaning}});
  j["summary_json"] = nlohmann::json::object();
  for (const auto& a : summary_keys()) {
    auto& keys = j["summary_json"][std::string(a.analyser)] = nlohmann::json::array();
    for (const auto& k : a.keys) keys.push_back({{"path", k.path}, {"unit", k.unit}, {"meaning", k.meaning}});
  }
  return j.dump(2) + "\n";
}

std::string markdown_tables(std::span<const LawColumns> laws) {
  std::ostringstream o;
  o << kBegin << "\n";
  for (const auto& l : layouts()) {
    o << "\n**`" << l.kind << "`**: " << l.description << ".\n\n| column | unit | meaning |\n|---|---|---|\n";
    for (const auto& c : l.columns) o << "| `" << shown_name(c) << "` | " << c.unit << " | " << c.meaning << " |\n";
  }
  for (const auto& l : laws) {
    o << "\n**`controller`, law `" << l.law << "`** adds:\n\n| column | unit | meaning |\n|---|---|---|\n";
    for (const auto& c : l.columns) o << "| `" << shown_name(c) << "` | " << c.unit << " | " << c.meaning << " |\n";
  }
  o << "\n**`<service>.loop.json`** fields (`<topic>`, `<link>`: one key per reader topic or link):\n\n"
    << "| field | written by | unit | meaning |\n|---|---|---|---|\n";
  for (const auto& f : kLoopFields)
    o << "| `" << f.path << "` | " << f.kinds << " | " << f.unit << " | " << f.meaning << " |\n";
  o << "\n**`summary.json`** keys, by the analyser that writes them (the order of the printed summary):\n\n"
    << "| key | analyser | unit | meaning |\n|---|---|---|---|\n";
  for (const auto& a : summary_keys())
    for (const auto& k : a.keys)
      o << "| `" << k.path << "` | " << a.analyser << " | " << k.unit << " | " << k.meaning << " |\n";
  o << "\n" << kEnd;
  return o.str();
}

std::string with_markdown_tables(const std::string& doc, std::span<const LawColumns> laws) {
  const auto begin = doc.find(kBegin);
  const auto end = doc.find(kEnd);
  if (begin == std::string::npos || end == std::string::npos || end < begin)
    throw std::invalid_argument("no '" + std::string(kBegin) + "' ... '" + std::string(kEnd) + "' markers");
  return doc.substr(0, begin) + markdown_tables(laws) + doc.substr(end + kEnd.size());
}

}  // namespace teleop::runfolder
