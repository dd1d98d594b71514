#include "analysis/host_load.hpp"

#include <iomanip>

#include "analysis/builtin_analysers.hpp"
#include "analysis/run_analysis.hpp"
#include "runfolder/schema.hpp"

namespace teleop::analysis {
namespace {
namespace rf = runfolder;
namespace key = runfolder::summary::load;

void print_host_load(const std::optional<HostLoad>& load, std::ostream& o) {
  if (!load || !load->too_loaded) return;
  o << "warning: host too loaded for a real-time run: figures not representative (";
  bool first = true;
  for (const auto& [svc, l] : load->loops) {
    if (!l.too_loaded) continue;
    o << (first ? "" : "; ") << svc << ": " << std::setprecision(1) << l.skipped_deadlines_pct
      << " % of deadlines skipped, wake-up p99 " << std::setprecision(0) << l.wake_latency_p99_us << " us against "
      << HostLoad::kMaxWakeP99OfPeriod * l.period_us << " us allowed";
    first = false;
  }
  o << "); run it in lockstep (--time lockstep) for figures that do not depend on the host\n";
}

}  // namespace

std::optional<HostLoad> host_load(const std::map<std::string, nlohmann::json>& loops) {
  HostLoad out;
  for (const auto& [svc, l] : loops) {
    if (l.value(rf::loop::time_mode, "") != "realtime") continue;
    const double rate = l.value(rf::loop::nominal_rate_hz, 0.0);
    const double ticks = l.value(rf::loop::ticks, 0.0);
    const double skipped = l.value(rf::loop::skipped_deadlines, 0.0);
    if (rate <= 0) continue;
    LoopLoad& load = out.loops[svc];
    load.period_us = 1e6 / rate;
    load.skipped_deadlines_pct = ticks + skipped > 0 ? 100.0 * skipped / (ticks + skipped) : 0.0;
    load.wake_latency_p99_us = l.value(rf::loop::wake_latency_p99_us, 0.0);
    load.too_loaded = load.skipped_deadlines_pct > HostLoad::kMaxSkippedPct ||
                      load.wake_latency_p99_us > HostLoad::kMaxWakeP99OfPeriod * load.period_us;
    out.too_loaded = out.too_loaded || load.too_loaded;
  }
  if (out.loops.empty()) return std::nullopt;
  return out;
}

nlohmann::json to_json(const std::optional<HostLoad>& load) {
  if (!load) return nullptr;
  nlohmann::json out = {{key::too_loaded, load->too_loaded},
                        {key::limits, {{key::skipped_deadlines_pct, HostLoad::kMaxSkippedPct},
                                       {key::wake_latency_p99_fraction_of_period, HostLoad::kMaxWakeP99OfPeriod}}},
                        {key::loops, nlohmann::json::object()}};
  for (const auto& [svc, l] : load->loops)
    out[key::loops][svc] = {{key::skipped_deadlines_pct, l.skipped_deadlines_pct},
                            {key::wake_latency_p99_us, l.wake_latency_p99_us},
                            {key::period_us, l.period_us},
                            {key::too_loaded, l.too_loaded}};
  return out;
}

AnalyserEntry host_load_analyser() {
  return {"host_load", builtin_keys("host_load"),
          [](const RunData& run, Summary& s) { s.host_load = host_load(run.loops); },
          [](const Summary& s, nlohmann::json& out) { out[rf::summary::host_load] = to_json(s.host_load); },
          [](const Summary& s, std::ostream& o) { print_host_load(s.host_load, o); }};
}

}  // namespace teleop::analysis
