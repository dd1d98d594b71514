// The analysers that carry the run folder's own records into summary.json: the run's identity and
// scenario, each service's loop.json and sample counts, the writers its readers rejected, and the
// files that could not be used.
#include <cmath>
#include <iomanip>

#include "analysis/builtin_analysers.hpp"
#include "analysis/foreign_writers.hpp"
#include "analysis/run_analysis.hpp"
#include "runfolder/schema.hpp"

namespace teleop::analysis {
namespace {
namespace rf = runfolder;
namespace key = runfolder::summary;

/// "non_finite 1, too_old 2": the non-zero counts of `topic` in a loop.json's rejected_by_reason
/// (too_old: older by the writer's stamp than the input's limit); "" if it has none.
std::string rejection_reasons(const nlohmann::json& loop, const std::string& topic) {
  const auto all = loop.find("rejected_by_reason");
  if (all == loop.end() || !all->is_object()) return "";
  const auto of_topic = all->find(topic);
  if (of_topic == all->end() || !of_topic->is_object()) return "";
  std::string reasons;
  for (const auto& [reason, count] : of_topic->items())
    if (count.is_number() && count.get<double>() != 0) reasons += (reasons.empty() ? "" : ", ") + reason + " " + count.dump();
  return reasons;
}

void print_rejected_samples(const Summary& s, std::ostream& o) {
  bool any_rejected = false;
  for (const auto& [svc, smp] : s.samples) {
    if (!smp.contains(rf::loop::rejected)) continue;
    for (const auto& [topic, n] : smp[rf::loop::rejected].items()) {
      if (!n.is_number() || n.get<double>() == 0) continue;
      if (!any_rejected) o << "rejected samples:\n";
      any_rejected = true;
      const auto loop = s.loops.find(svc);
      const std::string reasons = loop == s.loops.end() ? "" : rejection_reasons(loop->second, topic);
      o << "  " << svc << " " << topic << ": " << n << (reasons.empty() ? "" : " (" + reasons + ")") << "\n";
    }
  }
  if (!any_rejected) o << "rejected samples: none\n";
}

void print_loop(const std::string& svc, const nlohmann::json& l, std::ostream& o) {
  auto num = [&](const char* k) { return l.contains(k) && l[k].is_number() ? l[k].get<double>() : NAN; };
  o << "  " << std::left << std::setw(12) << svc << std::right;
  if (l.value(rf::loop::time_mode, "") == "lockstep")
    o << " lockstep " << std::setprecision(0) << num(rf::loop::ticks) << " ticks at " << std::setprecision(1)
      << num(rf::loop::nominal_rate_hz) << " Hz in " << std::setprecision(2) << num(rf::loop::wall_time_s)
      << " s wall (" << std::setprecision(1) << num(rf::loop::speed) << "x real time, waited "
      << std::setprecision(2) << num(rf::loop::lockstep_wait_s) << " s)";
  else
    o << " rate " << std::setprecision(1) << num(rf::loop::rate_hz) << " Hz (nominal " << num(rf::loop::nominal_rate_hz)
      << ")  jitter p99 " << num(rf::loop::jitter_p99_us) << " us  max " << num(rf::loop::jitter_max_us)
      << " us  overruns " << std::setprecision(0) << num(rf::loop::overruns);
  if (l.contains(rf::loop::safe_stop_entries)) o << "  safe stops " << l[rf::loop::safe_stop_entries];
  o << "\n";
}

/// `m` as a JSON object (an empty map: {}).
nlohmann::json object_of(const std::map<std::string, nlohmann::json>& m) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : m) j[k] = v;
  return j;
}

}  // namespace

AnalyserEntry run_analyser() {
  return {"run", builtin_keys("run"),
          [](const RunData& run, Summary& s) {
            s.run.start_time_ns = run.start_time_ns;
            s.run.duration_s = run.scenario.duration_s;
            s.scenario_file = run.scenario.file;
            s.scenario = run.scenario.document ? *run.scenario.document : nlohmann::json();
          },
          [](const Summary& s, nlohmann::json& out) {
            auto& r = out[key::run] = {{"run_id", s.run.run_id},
                                       {"domain", s.run.domain},
                                       {"partition", s.run.partition},
                                       {"start_time_ns", s.run.start_time_ns},
                                       {"duration_s", s.run.duration_s}};
            for (const auto& [k, v] : s.run.extra.items()) r[k] = v;
            out[key::scenario_file] = s.scenario_file.string();
            out[key::scenario] = s.scenario.is_null() ? nlohmann::json::object() : s.scenario;
          },
          [](const Summary&, std::ostream&) {}};
}

AnalyserEntry loops_analyser() {
  return {"loops", builtin_keys("loops"), [](const RunData& run, Summary& s) { s.loops = run.loops; },
          [](const Summary& s, nlohmann::json& out) { out[key::loops] = object_of(s.loops); },
          [](const Summary& s, std::ostream& o) {
            o << "loops:\n";
            for (const auto& [svc, l] : s.loops) print_loop(svc, l, o);
          }};
}

AnalyserEntry samples_analyser() {
  return {"samples", builtin_keys("samples"), [](const RunData& run, Summary& s) { s.samples = run.samples; },
          [](const Summary& s, nlohmann::json& out) { out[key::samples] = object_of(s.samples); },
          print_rejected_samples};
}

AnalyserEntry foreign_writers_analyser() {
  return {"foreign_writers", builtin_keys("foreign_writers"),
          [](const RunData& run, Summary& s) { s.rejected_writers = rejected_writers(run.loops); },
          [](const Summary& s, nlohmann::json& out) { out[key::foreign_writers] = object_of(s.rejected_writers); },
          [](const Summary& s, std::ostream& o) { o << format_rejected_writers(s.rejected_writers); }};
}

AnalyserEntry errors_analyser() {
  return {"errors", builtin_keys("errors"), [](const RunData&, Summary&) {},
          [](const Summary& s, nlohmann::json& out) { out[key::errors] = s.errors; },
          [](const Summary& s, std::ostream& o) {
            for (const auto& e : s.errors) o << "warning: " << e << "\n";
          }};
}

}  // namespace teleop::analysis
