#include "controller/controller_node.hpp"

#include <nlohmann/json.hpp>

#include <iostream>

#include "control/laws/law_registry.hpp"
#include "runfolder/schema.hpp"
#include "runtime/input_report.hpp"
#include "runtime/lockstep_loop.hpp"
#include "runtime/probe_responder.hpp"

namespace teleop::controller {

namespace {
/// The controller's CSV has the schema's columns, then those its law adds (declared in the law's
/// registry entry, LawEntry::columns; runfolder/service_columns.hpp): a law whose own column names
/// differ from its entry's is a programming error.
void check_law_columns(int n, const control::ControlLaw& law) {
  std::vector<std::string> declared;
  for (const auto& c : runfolder::expand(control::law_columns(law.name()), n)) declared.push_back(c.name);
  if (declared != law.csv_columns())
    throw std::logic_error("control law '" + law.name() + "': its CSV columns are not the ones its registry entry declares");
}

}  // namespace

ControllerNode::ControllerNode(runtime::ServiceContext& ctx)
    : ControllerNode(ctx, make_controller_setup(ctx.scenario, ctx.service, ctx.clock_uncertainty_s)) {}

ControllerNode::ControllerNode(runtime::ServiceContext& ctx, ControllerSetup setup)
    : cfg_(ctx.service),
      ctrl_(cfg_.controller()),
      model_(std::move(setup.model)),
      core_(std::move(setup.core)),
      design_(std::move(setup.design)),
      state_topic_(ctx.participant, ctrl_.state_in.topic),
      command_topic_(ctx.participant, ctrl_.command_topic),
      state_reader_(ctx.participant, state_topic_, ctrl_.state_in.qos_profile, ctrl_.state_in.latency, ctrl_.state_in.writer),
      command_writer_(ctx.participant, command_topic_, cfg_.publish_qos_profile) {
  if (ctx.scenario.ros2) ros2_command_.emplace(ctx.participant, cfg_.robot, ctrl_.command_topic);
  for (const auto& line : core_->law().startup_log())
    std::cerr << "teleop_controller[" << cfg_.name << "]: " << core_->law().name() << ": " << line << std::endl;
  const auto& ref = ctrl_.reference_in;
  if (ctrl_.reference_space == config::ControllerConfig::ReferenceSpace::joint) {
    joint_reference_topic_.emplace(ctx.participant, ref.topic);
    joint_reference_reader_.emplace(ctx.participant, *joint_reference_topic_, ref.qos_profile, ref.latency, ref.writer);
  } else {
    task_reference_topic_.emplace(ctx.participant, ref.topic);
    task_reference_reader_.emplace(ctx.participant, *task_reference_topic_, ref.qos_profile, ref.latency, ref.writer);
  }
  runtime::set_robot_id(command_.robot_id, cfg_.robot);
  command_.joint_count = static_cast<uint8_t>(model_->dof());
  check_law_columns(model_->dof(), core_->law());
  log_ = ctx.open_log();
  if (ctrl_.predictor && !ctrl_.predictor->horizon_estimator.empty()) {
    estimate_topic_.emplace(ctx.participant, runtime::kEstimateTopic);
    estimate_reader_.emplace(ctx.participant, *estimate_topic_, ctx.scenario.qos_profile("telemetry"),
                             runtime::lockstep_hold(ctx.scenario), ctrl_.predictor->horizon_estimator);
  }
  ctx.lockstep_inputs.add(state_reader_);
  if (task_reference_reader_) ctx.lockstep_inputs.add(*task_reference_reader_);
  if (joint_reference_reader_) ctx.lockstep_inputs.add(*joint_reference_reader_);
  if (estimate_reader_) ctx.lockstep_inputs.add(*estimate_reader_);
  if (const auto& l = ctrl_.console_in) {
    console_topic_.emplace(ctx.participant, l->topic);
    console_reader_.emplace(ctx.participant, *console_topic_, l->qos_profile, l->latency, l->writer);
    ctx.lockstep_inputs.add(*console_reader_);
  }
  if (const auto& ch = ctrl_.channel) {
    channel_topic_.emplace(ctx.participant, ch->in.topic);
    channel_reader_.emplace(ctx.participant, *channel_topic_, ch->in.qos_profile, ch->in.latency, ch->in.writer);
    ctx.lockstep_inputs.add(*channel_reader_);
    channel_.emplace(ctx.participant, cfg_.robot, ch->topic, cfg_.publish_qos_profile);
  }
}

void ControllerNode::require_matches(dds::MatchWaiter& waiter) {
  waiter.add(state_reader_.reader());
  if (task_reference_reader_) waiter.add(task_reference_reader_->reader());
  if (joint_reference_reader_) waiter.add(joint_reference_reader_->reader());
  if (estimate_reader_) waiter.add(estimate_reader_->reader());
  if (console_reader_) waiter.add(console_reader_->reader());
  if (channel_reader_) waiter.add(channel_reader_->reader());
}

void ControllerNode::take_estimates(int64_t now_ns) {
  const auto& p = *ctrl_.predictor;
  estimate_reader_->take_each(now_ns, [&](const teleop_msg_DelayEstimate& e, const dds::SampleMeta&) {
    if (p.horizon_link != e.link || p.horizon_estimator != e.estimator) return;
    if (!e.valid) return;  // nothing measured yet: keep the scenario's horizon_s
    ++estimates_used_;
    const double h = p.horizon_statistic == config::PredictorSettings::Statistic::bound ? e.one_way_bound_s
                                                                                          : e.forward.p50_s;
    // The estimator and this controller share a clock (one host); the estimate's offset is the
    // responder's, which is the plant that also writes the state.
    core_->set_delay_estimate(h + p.actuation_delay_s, e.offset_s);
  });
}

runtime::TickStatus ControllerNode::tick(const runtime::Tick& tick) {
  const int64_t now = tick.release_time_ns();
  auto sent = [&](const dds::SampleMeta& m) { return runtime::sample_time(m, tick.wall_time_ns); };
  state_reader_.take_each(now, [&](const teleop_msg_JointState& s, const dds::SampleMeta& m) {
    core_->offer_state(s, tick.time_s, sent(m));
  });
  if (task_reference_reader_)
    task_reference_reader_->take_each(now, [&](const teleop_msg_TaskState& r, const dds::SampleMeta& m) {
      core_->offer_reference(r, tick.time_s, sent(m));
    });
  if (joint_reference_reader_)
    joint_reference_reader_->take_each(now, [&](const teleop_msg_JointState& r, const dds::SampleMeta& m) {
      core_->offer_joint_reference(r, tick.time_s, sent(m));
    });
  if (console_reader_)
    console_reader_->take_each(now, [&](const teleop_msg_OperatorConsole& c, const dds::SampleMeta& m) {
      core_->offer_console(c, tick.time_s, sent(m));
    });
  if (channel_reader_)
    channel_reader_->take_each(now, [&](const teleop_msg_ChannelPort& c, const dds::SampleMeta& m) {
      core_->offer_channel(c, tick.time_s, sent(m));
    });
  if (estimate_reader_) take_estimates(now);
  if (tick.steps > 1) core_->skipped_ticks(static_cast<int>(tick.steps - 1));
  const auto command = core_->step(tick.time_s, tick.stamp_ns);
  report_staleness(tick.time_s);
  const auto* port = core_->slave_port();
  // Every tick, a command or not: the master's budget must not wait for the slave to move.
  if (channel_)
    channel_->publish(++channel_sent_, tick.stamp_ns, tick.wall_time_ns, port->flow().in_j, port->flow().out_j,
                      core_->outgoing_wave());
  if (!command) return runtime::TickStatus::ok;  // nothing to act on yet: the plant holds its safe stop
  command_.sequence_number = static_cast<uint64_t>(++commands_sent_);
  command_.source_time_ns = tick.stamp_ns;
  command_.state_sequence_number = command->state_sequence;
  command_.state_source_time_ns = command->state_source_time_ns;
  command_.reference_source_time_ns = command->reference_source_time_ns;
  runtime::to_array(command->tau, command_.effort);
  command_writer_.write(command_, tick.wall_time_ns);
  if (ros2_command_)
    ros2_command_->publish(tick.stamp_ns, tick.wall_time_ns, command_.joint_count, nullptr, nullptr, command_.effort);

  log_->begin_row();
  log_->push_int(tick.wall_time_ns);
  log_->push_int(tick.index);
  log_->push_int(static_cast<int64_t>(command->state_sequence));
  log_->push_int(command->state_source_time_ns);
  log_->push_int(static_cast<int64_t>(command->reference_sequence));
  log_->push_int(command->reference_source_time_ns);
  log_->push_all(command->target.position);
  log_->push_all(command->target.velocity);
  log_->push_all(command->qd);
  log_->push_all(command->dqd);
  log_->push_all(command->tau);
  log_->push_all(command->q_used);
  log_->push_all(command->dq_used);
  log_->push(command->horizon_s * 1e3);
  if (port) {
    log_->push(port->flow().in_j);
    log_->push(port->flow().out_j);
    log_->push(port->budget_j());
    log_->push(port->dissipated_energy_j());
    log_->push(port->alpha());
  }
  log_->push_all(command->xi);  // the law's extras (csv_columns), none for most laws
  log_->commit_row();
  return runtime::status_after_logging(*log_);
}

void ControllerNode::report_staleness(double time_s) {
  // Rare transitions only: the stream of a fault, not of every tick.
  auto report = [&](std::optional<bool> change, const runtime::StaleWatch& watch, const std::string& topic,
                    const char* action) {
    if (!change) return;
    std::cerr << "teleop_controller[" << cfg_.name << "]: t=" << time_s << " s: " << topic;
    if (*change)
      std::cerr << " fresh again: resuming";
    else
      std::cerr << " stale: no valid sample for " << watch.max_age_s() * 1e3 << " ms (since t=" << watch.last_sample_s().value_or(0)
                << " s): " << action;
    std::cerr << std::endl;
  };
  report(core_->take_state_change(), core_->state_watch(), ctrl_.state_in.topic,
         "sending no commands (the plant's watchdog stops the slave)");
  report(core_->take_reference_change(), core_->reference_watch(), ctrl_.reference_in.topic,
         "holding the slave where it is (safe hold)");
}

nlohmann::json ControllerNode::finish() {
  log_->close();
  nlohmann::json j;
  const auto& s = core_->state_counters();
  const auto& r = core_->reference_counters();
  j["received"][ctrl_.state_in.topic] = s.accepted + s.rejected();
  j["received"][ctrl_.reference_in.topic] = r.accepted + r.rejected();
  j["rejected"][ctrl_.state_in.topic] = s.rejected();
  j["rejected"][ctrl_.reference_in.topic] = r.rejected();
  j["rejected_by_reason"][ctrl_.state_in.topic] = runtime::rejected_by_reason_json(s);
  j["rejected_by_reason"][ctrl_.reference_in.topic] = runtime::rejected_by_reason_json(r);
  j["commands_sent"] = commands_sent_;
  j["saturated_commands"] = core_->saturated_commands();
  j["undefined_model_ticks"] = core_->undefined_model_ticks();
  j["unreachable_references"] = core_->unreachable_references();
  j["links"][ctrl_.state_in.topic] = runtime::link_counters_json(state_reader_);
  j["links"][ctrl_.reference_in.topic] = task_reference_reader_ ? runtime::link_counters_json(*task_reference_reader_)
                                                              : runtime::link_counters_json(*joint_reference_reader_);
  j["inputs"][ctrl_.state_in.topic] = runtime::input_freshness_json(core_->state_watch());
  j["inputs"][ctrl_.reference_in.topic] = runtime::input_freshness_json(core_->reference_watch());
  j["safe_hold"] = {{"entries", core_->hold_entries()}, {"ticks", core_->hold_ticks()}};
  if (const auto& l = ctrl_.console_in) {
    runtime::add_input_report(j, l->topic, core_->console_counters(), core_->console_watch(), *console_reader_);
    const auto& o = core_->clutch_offset_m();
    j["console"] = {{"hold_entries", core_->console_hold_entries()},
                    {"clutch_reindexes", core_->clutch_reindexes()},
                    {"clutch_offset_m", {o.x(), o.y(), o.z()}}};
  }
  if (const auto& ch = ctrl_.channel) {
    runtime::add_input_report(j, ch->in.topic, core_->channel_counters(), core_->channel_watch(), *channel_reader_);
    core_->slave_port()->report(j["passivity"]);
    if (const auto* half = core_->slave_half()) half->report(j["slave_half"]);
  }
  j["stale_state_ticks"] = core_->stale_state_ticks();
  j["design"] = design_;
  if (const auto* p = core_->predictor()) {
    j["predictor"] = {{"mode", control::to_string(p->mode())}, {"horizon_s", p->horizon_s()},
                      {"window_samples", p->window_samples()}, {"horizon_changes", core_->horizon_changes()},
                      {"estimates_used", estimates_used_},   {"clamped_ticks", p->clamped_ticks()},
                      {"rebuilds", p->rebuilds()},           {"resyncs", p->resyncs()},
                      {"held_ticks", p->held_ticks()},       {"reanchors", p->reanchors()},
                      {"recoveries", p->recoveries()},       {"adaptation", to_name(p->adaptation())}};
    if (p->adaptation() != control::PredictorAdaptation::none) {
      const auto& c = p->correction();
      auto list = [](const JointVector& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
      j["predictor"]["model_estimate"] = {{"mass_scale", c.mass_scale},
                                          {"disturbance_n_m", list(c.disturbance)},
                                          {"viscous_n_m_s_rad", list(c.friction.viscous)},
                                          {"coulomb_n_m", list(c.friction.coulomb)}};
    }
  }
  return j;
}

}  // namespace teleop::controller
