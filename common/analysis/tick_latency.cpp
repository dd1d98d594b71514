#include "analysis/tick_latency.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "config/lockstep_graph.hpp"
#include "runfolder/schema.hpp"

namespace teleop::analysis {
namespace {
namespace csv = runfolder::csv;

std::int64_t to_ns(double s) { return std::llround(s * 1e9); }

LatencyStats stats_of(std::vector<double> ms) {
  LatencyStats s;
  s.samples = ms.size();
  if (ms.empty()) return s;
  std::sort(ms.begin(), ms.end());
  auto at = [&](double p) { return ms[static_cast<std::size_t>(p * static_cast<double>(ms.size() - 1))]; };
  s.p50_ms = at(0.50);
  s.p99_ms = at(0.99);
  s.min_ms = ms.front();
  s.max_ms = ms.back();
  return s;
}

nlohmann::json stats_json(const LatencyStats& s) {
  if (s.samples == 0) return nullptr;
  return {{"samples", s.samples}, {"p50", s.p50_ms}, {"p99", s.p99_ms}, {"min", s.min_ms}, {"max", s.max_ms}};
}

nlohmann::json optional_ms(const std::optional<double>& s) { return s ? nlohmann::json(*s * 1e3) : nlohmann::json(); }

double delay_of(const config::LinkConfig& link) { return link.latency ? link.latency->delay_s : 0.0; }

}  // namespace

double hop_budget_s(const HopTiming& h) {
  const std::int64_t tw = to_ns(1.0 / h.writer_rate_hz), tr = to_ns(1.0 / h.reader_rate_hz);
  const std::int64_t pw = to_ns(h.writer_phase_s), pr = to_ns(h.reader_phase_s), d = to_ns(h.delay_s);
  const auto ticks = static_cast<std::int64_t>(std::ceil(h.writer_rate_hz));  // one second of writer ticks
  std::vector<std::int64_t> waits;
  waits.reserve(static_cast<std::size_t>(ticks));
  for (std::int64_t i = 0; i < ticks; ++i) {
    const std::int64_t written = pw + i * tw;
    const std::int64_t released = written + d;
    // First reader tick strictly after the release: pr + j tr > released.
    const std::int64_t j = released < pr ? 0 : (released - pr) / tr + 1;
    waits.push_back(pr + j * tr - written);
  }
  std::nth_element(waits.begin(), waits.begin() + static_cast<std::ptrdiff_t>(waits.size() / 2), waits.end());
  return static_cast<double>(waits[waits.size() / 2]) * 1e-9;
}

TickLatency analyse_tick_latency(const config::Scenario& scenario, const config::ServiceConfig& plant,
                                 const CsvTable& log, std::int64_t start_time_ns, double settle_s) {
  TickLatency out;
  out.plant = plant.name;
  const config::ServiceConfig* controller = nullptr;
  for (const auto& s : scenario.services)
    if (s.kind() == config::ServiceKind::controller && s.controller().command_topic == plant.plant().command_in.topic)
      controller = &s;
  const config::ServiceConfig* station = nullptr;
  if (controller) {
    out.controller = controller->name;
    const std::string& ref_topic = controller->controller().reference_in.topic;
    for (const auto& s : scenario.services) {
      if (s.kind() != config::ServiceKind::station) continue;
      const auto topics = config::published_topics(scenario, s);
      if (std::find(topics.begin(), topics.end(), ref_topic) != topics.end()) station = &s;
    }
  }
  if (station) out.station = station->name;

  if (controller && station) {
    out.budget_reference_hop_s = hop_budget_s({station->rate_hz, station->phase_s, controller->rate_hz,
                                               controller->phase_s, delay_of(controller->controller().reference_in)});
    out.budget_command_hop_s = hop_budget_s({controller->rate_hz, controller->phase_s, plant.rate_hz, plant.phase_s,
                                             delay_of(plant.plant().command_in)});
    out.budget_e2e_s = *out.budget_reference_hop_s + *out.budget_command_hop_s;
  }

  for (const char* column : {csv::t_ns, csv::cmd_seq, csv::cmd_t_ns, csv::cmd_ref_t_ns}) {
    if (!log.has(column)) {
      out.error = log.path().string() + ": no column " + column + " (a log from an older build)";
      return out;
    }
  }
  const auto& t = log.col_i64(csv::t_ns);
  const auto& seq = log.col_i64(csv::cmd_seq);
  const auto& cmd_t = log.col_i64(csv::cmd_t_ns);
  const auto& ref_t = log.col_i64(csv::cmd_ref_t_ns);
  std::vector<double> e2e, reference_hop, command_hop;
  e2e.reserve(log.rows());
  reference_hop.reserve(log.rows());
  command_hop.reserve(log.rows());
  for (std::size_t i = 1; i < log.rows(); ++i) {
    if (seq[i] == seq[i - 1] || seq[i] == 0 || ref_t[i] <= 0 || cmd_t[i] <= 0) continue;  // no new command
    if (static_cast<double>(t[i] - start_time_ns) < settle_s * 1e9) continue;
    e2e.push_back(static_cast<double>(t[i] - ref_t[i]) * 1e-6);
    reference_hop.push_back(static_cast<double>(cmd_t[i] - ref_t[i]) * 1e-6);
    command_hop.push_back(static_cast<double>(t[i] - cmd_t[i]) * 1e-6);
  }
  if (e2e.empty()) {
    out.error = log.path().string() + ": no command that followed a reference sample was applied after settle_s";
    return out;
  }
  if (out.budget_e2e_s) {
    const double limit_ms = (*out.budget_e2e_s + 0.5 / plant.rate_hz) * 1e3;
    const auto over = std::count_if(e2e.begin(), e2e.end(), [&](double ms) { return ms > limit_ms; });
    out.over_budget_pct = 100.0 * static_cast<double>(over) / static_cast<double>(e2e.size());
  }
  out.e2e = stats_of(std::move(e2e));
  out.reference_hop = stats_of(std::move(reference_hop));
  out.command_hop = stats_of(std::move(command_hop));
  return out;
}

nlohmann::json to_json(const TickLatency& l) {
  nlohmann::json j = {{"controller", l.controller},
                      {"station", l.station},
                      {"e2e_ms", stats_json(l.e2e)},
                      {"reference_hop_ms", stats_json(l.reference_hop)},
                      {"command_hop_ms", stats_json(l.command_hop)},
                      {"budget_ms",
                       {{"e2e", optional_ms(l.budget_e2e_s)},
                        {"reference_hop", optional_ms(l.budget_reference_hop_s)},
                        {"command_hop", optional_ms(l.budget_command_hop_s)}}},
                      {"over_budget_pct", l.e2e.samples > 0 && l.budget_e2e_s ? nlohmann::json(l.over_budget_pct)
                                                                                : nlohmann::json()}};
  if (!l.error.empty()) j["error"] = l.error;
  return j;
}

}  // namespace teleop::analysis
