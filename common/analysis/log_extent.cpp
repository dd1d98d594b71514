#include "analysis/log_extent.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "analysis/builtin_analysers.hpp"
#include "analysis/run_analysis.hpp"
#include "runfolder/schema.hpp"

namespace teleop::analysis {
namespace {
namespace rf = runfolder;

/// Seconds since the run start of a t_ns stamp.
double since_start_s(std::int64_t t_ns, std::int64_t start_time_ns) {
  return static_cast<double>(t_ns - start_time_ns) * 1e-9;
}

nlohmann::json gaps_json(const std::vector<LogGap>& gaps) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& g : gaps) out.push_back({{"from_s", g.from_s}, {"to_s", g.to_s}});
  return out;
}

/// "truncated: ends at 3.00 s of the run's 10.00 s (3004 rows); gap 4.999 - 6.000 s": what is wrong
/// with a log, "" if nothing.
std::string log_problems(const LogExtent& e) {
  std::vector<std::string> parts;
  std::ostringstream p;
  p << std::fixed;
  if (e.truncated) {
    p << "truncated: ";
    if (e.ends_at_s)
      p << "ends at " << std::setprecision(2) << *e.ends_at_s << " s";
    else
      p << "no row";
    p << " of the run's " << std::setprecision(2) << e.expected_end_s << " s (" << e.rows << " rows)";
    parts.push_back(p.str());
  }
  if (e.cut_last_line) parts.emplace_back("last line cut short (skipped)");
  for (const auto& g : e.gaps) {
    p.str("");
    p << "gap " << std::setprecision(3) << g.from_s << " - " << g.to_s << " s";
    parts.push_back(p.str());
  }
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? "; " : " ") + parts[i];
  return out;
}

}  // namespace

LogExtent log_extent(const CsvTable& table, std::int64_t start_time_ns, double duration_s, double period_s) {
  LogExtent e;
  e.rows = table.rows();
  e.cut_last_line = table.cut_last_line();
  e.expected_end_s = duration_s;
  e.gap_limit_s = std::max(0.1, 10.0 * period_s);
  if (!table.has(rf::csv::t_ns) || table.rows() == 0) {
    e.truncated = table.rows() == 0 && duration_s > e.gap_limit_s;
    return e;
  }
  const auto& t = table.col_i64(rf::csv::t_ns);
  e.starts_at_s = since_start_s(t.front(), start_time_ns);
  e.ends_at_s = since_start_s(t.back(), start_time_ns);
  for (std::size_t i = 1; i < t.size(); ++i)
    if (static_cast<double>(t[i] - t[i - 1]) * 1e-9 > e.gap_limit_s)
      e.gaps.push_back({since_start_s(t[i - 1], start_time_ns), since_start_s(t[i], start_time_ns)});
  e.truncated = duration_s - *e.ends_at_s > e.gap_limit_s;
  return e;
}

DataWindow data_window(double from_s, double expected_to_s, const std::vector<std::string>& services,
                       const std::map<std::string, LogExtent>& logs) {
  DataWindow w;
  w.from_s = from_s;
  w.expected_to_s = expected_to_s;
  w.to_s = expected_to_s;
  double first_cut = INFINITY;
  bool any = false;
  for (const auto& name : services) {
    const auto it = logs.find(name);
    if (it == logs.end()) continue;
    const LogExtent& e = it->second;
    const double end = e.ends_at_s.value_or(-INFINITY);
    w.to_s = any ? std::min(w.to_s, end) : end;
    any = true;
    if (e.truncated && end < first_cut) {
      first_cut = end;
      w.truncated = true;
      w.truncated_by = name;
    }
    for (const LogGap& g : e.gaps)
      if (g.to_s > from_s) w.gaps.push_back(g);
  }
  std::sort(w.gaps.begin(), w.gaps.end(), [](const LogGap& a, const LogGap& b) { return a.from_s < b.from_s; });
  return w;
}

std::string truncation_text(const DataWindow& w, const std::map<std::string, LogExtent>& logs) {
  std::ostringstream o;
  o << "truncated: " << w.truncated_by << " log ";
  const auto it = logs.find(w.truncated_by);
  if (it != logs.end() && it->second.ends_at_s)
    o << "ends at " << std::fixed << std::setprecision(3) << *it->second.ends_at_s << " s";
  else
    o << "has no row";
  o << " (run " << std::defaultfloat << w.expected_to_s << " s)";
  return o.str();
}

nlohmann::json to_json(const DataWindow& w) {
  nlohmann::json j = {{"from_s", w.from_s}, {"to_s", w.to_s}, {"expected_to_s", w.expected_to_s},
                      {"truncated", w.truncated}, {"gaps", gaps_json(w.gaps)}};
  if (w.truncated) j["truncated_by"] = w.truncated_by;
  return j;
}

nlohmann::json to_json(const LogExtent& e) {
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  return {{"rows", e.rows},           {"starts_at_s", opt(e.starts_at_s)}, {"ends_at_s", opt(e.ends_at_s)},
          {"expected_end_s", e.expected_end_s}, {"gap_limit_s", e.gap_limit_s}, {"truncated", e.truncated},
          {"cut_last_line", e.cut_last_line}, {"gaps", gaps_json(e.gaps)}};
}

AnalyserEntry log_extents_analyser() {
  return {"log_extents", builtin_keys("log_extents"),
          [](const RunData& run, Summary& s) { s.logs = run.logs; },
          [](const Summary& s, nlohmann::json& out) {
            out[rf::summary::services] = nlohmann::json::object();
            for (const auto& [svc, e] : s.logs) out[rf::summary::services][svc]["log"] = to_json(e);
          },
          [](const Summary& s, std::ostream& o) {
            for (const auto& [svc, e] : s.logs)
              if (const std::string problems = log_problems(e); !problems.empty())
                o << "log " << svc << ":" << problems << "\n";
          }};
}

}  // namespace teleop::analysis
