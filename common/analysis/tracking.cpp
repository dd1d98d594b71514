#include "analysis/tracking.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <unordered_set>

#include "analysis/builtin_analysers.hpp"
#include "analysis/run_analysis.hpp"
#include "runfolder/schema.hpp"

namespace teleop::analysis {
namespace {
namespace rf = runfolder;

bool finite(const Vector3& v) { return v.allFinite(); }

/// Accumulates |e| [m] and reports in mm.
struct ErrorAccumulator {
  double sum_sq = 0.0, sum = 0.0, max = 0.0;
  std::size_t n = 0;
  std::vector<double> errors_mm;  // for the percentile
  void add(double e_m) {
    const double e = e_m * 1e3;
    sum_sq += e * e;
    sum += e;
    max = std::max(max, e);
    errors_mm.push_back(e);
    ++n;
  }
  TrackingStats stats() const {
    TrackingStats s;
    s.samples = n;
    if (n > 0) {
      s.rms_mm = std::sqrt(sum_sq / static_cast<double>(n));
      s.mean_mm = sum / static_cast<double>(n);
      s.max_mm = max;
      std::vector<double> sorted = errors_mm;
      const auto rank = static_cast<std::size_t>(0.99 * static_cast<double>(n - 1));
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(rank), sorted.end());
      s.p99_mm = sorted[rank];
    }
    return s;
  }
};

bool after_settle(std::int64_t t_ns, std::int64_t start_time_ns, double settle_s) {
  return static_cast<double>(t_ns - start_time_ns) >= settle_s * 1e9;
}

/// The rows of three columns (x, y, z; e.g. runfolder::csv::tip_xyz) as vectors.
std::vector<Vector3> vec3_columns(const CsvTable& t, const char* const (&names)[3]) {
  const auto& x = t.col(names[0]);
  const auto& y = t.col(names[1]);
  const auto& z = t.col(names[2]);
  std::vector<Vector3> out(t.rows());
  for (std::size_t i = 0; i < t.rows(); ++i) out[i] = Vector3(x[i], y[i], z[i]);
  return out;
}

}  // namespace

TrackingStats tracking_error_same_rows(const std::vector<std::int64_t>& t_ns,
                                       const std::vector<Vector3>& tip, const std::vector<Vector3>& ref,
                                       std::int64_t start_time_ns, double settle_s) {
  ErrorAccumulator acc;
  const std::size_t n = std::min({t_ns.size(), tip.size(), ref.size()});
  for (std::size_t i = 0; i < n; ++i) {
    if (!after_settle(t_ns[i], start_time_ns, settle_s)) continue;
    if (!finite(tip[i]) || !finite(ref[i])) continue;
    acc.add((tip[i] - ref[i]).norm());
  }
  return acc.stats();
}

ReferenceSeries reference_from_controller(const CsvTable& c) {
  const auto& t = c.col_i64(rf::csv::ref_t_ns);
  const std::vector<Vector3> p = vec3_columns(c, rf::csv::ref_xyz);
  const bool by_seq = c.has(rf::csv::ref_seq);
  const std::vector<std::int64_t>& key = by_seq ? c.col_i64(rf::csv::ref_seq) : t;

  struct Point {
    std::int64_t t;
    Vector3 p;
  };
  std::vector<Point> pts;
  std::unordered_set<std::int64_t> seen;
  for (std::size_t i = 0; i < c.rows(); ++i) {
    if (t[i] <= 0 || !finite(p[i])) continue;  // no reference received yet
    if (!seen.insert(key[i]).second) continue;
    pts.push_back({t[i], p[i]});
  }
  std::stable_sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.t < b.t; });
  ReferenceSeries r;
  for (const auto& pt : pts) {
    if (!r.t_ns.empty() && r.t_ns.back() == pt.t) continue;  // keep the first sample of a stamp
    r.t_ns.push_back(pt.t);
    r.p.push_back(pt.p);
  }
  return r;
}

std::optional<Vector3> interpolate(const ReferenceSeries& ref, std::int64_t t_ns) {
  if (ref.t_ns.empty() || t_ns < ref.t_ns.front() || t_ns > ref.t_ns.back()) return std::nullopt;
  const auto it = std::lower_bound(ref.t_ns.begin(), ref.t_ns.end(), t_ns);
  const std::size_t k = static_cast<std::size_t>(it - ref.t_ns.begin());
  if (ref.t_ns[k] == t_ns) return ref.p[k];
  // k >= 1 here since t_ns > front.
  const double a = static_cast<double>(t_ns - ref.t_ns[k - 1]) /
                   static_cast<double>(ref.t_ns[k] - ref.t_ns[k - 1]);
  return Vector3((1.0 - a) * ref.p[k - 1] + a * ref.p[k]);
}

TrackingStats tracking_error_interpolated(const std::vector<std::int64_t>& t_ns,
                                          const std::vector<Vector3>& tip, const ReferenceSeries& ref,
                                          std::int64_t start_time_ns, double settle_s,
                                          std::int64_t ref_shift_ns) {
  ErrorAccumulator acc;
  const std::size_t n = std::min(t_ns.size(), tip.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!after_settle(t_ns[i], start_time_ns, settle_s) || !finite(tip[i])) continue;
    const auto r = interpolate(ref, t_ns[i] - ref_shift_ns);
    if (!r) continue;
    acc.add((tip[i] - *r).norm());
  }
  return acc.stats();
}

// ---- the tracking analyser: one TrackingResult per robot of the scenario ----
namespace {

/// Constant delay of a link's latency block [s], 0 without one.
double configured_delay_s(const config::LinkConfig& link) { return link.latency ? link.latency->delay_s : 0.0; }

/// The CSV of `service`; throws AnalysisError with the reason it could not be read.
const CsvTable& table_or_throw(const RunData& run, const std::string& service) {
  if (const CsvTable* t = run.table(service)) return *t;
  const auto why = run.csv_error.find(service);
  throw AnalysisError(why == run.csv_error.end() ? std::string() : why->second);
}

/// A plant's figures: its tip against the reference its controller logged, interpolated, raw and
/// shifted by the path's configured delay. Throws AnalysisError if there is no such reference.
void plant_figures(const RunData& run, const config::ServiceConfig& plant, const config::ServiceConfig* ctrl,
                   const std::vector<std::int64_t>& t_ns, const std::vector<Vector3>& tip, TrackingResult& tr) {
  tr.reference_source = "controller.ref";
  if (!ctrl) throw AnalysisError("no controller commands robot '" + tr.robot + "', so it has no reference");
  tr.reference_service = ctrl->name;
  const CsvTable& ctrl_t = table_or_throw(run, ctrl->name);
  const ReferenceSeries ref = reference_from_controller(ctrl_t);
  if (ref.t_ns.empty()) throw AnalysisError(ctrl_t.path().string() + ": controller logged no reference sample");
  tr.stats = tracking_error_interpolated(t_ns, tip, ref, run.start_time_ns, tr.settle_s);
  tr.lag_shift_s = configured_delay_s(ctrl->controller().reference_in) + configured_delay_s(plant.plant().command_in);
  if (tr.lag_shift_s == 0.0) {
    tr.lag_stats = tr.stats;
    return;
  }
  tr.lag_stats = tracking_error_interpolated(t_ns, tip, ref, run.start_time_ns, tr.settle_s,
                                             std::llround(tr.lag_shift_s * 1e9));
  if (tr.lag_stats->samples == 0) tr.lag_stats.reset();  // no tip sample late enough for the shift
}

/// Drops the figures of a cut window, or of a window without a usable sample, saying why.
void check_window(const RunData& run, const config::ServiceConfig& tip_svc, std::size_t tip_rows, TrackingResult& tr) {
  std::vector<std::string> used = {tip_svc.name};
  if (!tr.reference_service.empty() && tr.reference_service != tip_svc.name) used.push_back(tr.reference_service);
  tr.window = data_window(tr.settle_s, run.scenario.duration_s, used, run.logs);
  if (tr.window->truncated) {
    // Figures over the part of the window that was logged would read as the run's: none.
    tr.error = truncation_text(*tr.window, run.logs) + ": no tracking figures from a cut window";
    tr.stats.reset();
  } else if (tr.stats->samples == 0) {
    std::ostringstream why;
    why << "no tip sample of " << tip_svc.name << ".csv (" << tip_rows << " rows) at t >= settle_s (" << tr.settle_s
        << " s after start) with a finite reference";
    if (tip_svc.kind() == config::ServiceKind::plant) why << " inside the controller's reference time range";
    tr.error = why.str();
    tr.stats.reset();
  }
}

TrackingResult track_robot(const RunData& run, const std::string& robot) {
  TrackingResult tr;
  tr.robot = robot;
  tr.settle_s = run.scenario.analysis.settle_s;
  const config::ServiceConfig* tip_svc = nullptr;
  const config::ServiceConfig* ctrl_svc = nullptr;
  for (const auto& svc : run.scenario.services) {
    if (svc.robot != robot) continue;
    // A joint-space station only commands its robot: its CSV has setpoints, no tip.
    if (!tip_svc && svc.simulates_robot()) tip_svc = &svc;
    if (!ctrl_svc && svc.kind() == config::ServiceKind::controller) ctrl_svc = &svc;
  }
  if (!tip_svc) {
    tr.error = "no station or plant service simulates robot '" + robot + "' (a joint-space station does not)";
    return tr;
  }
  tr.tip_service = tip_svc->name;
  try {
    const CsvTable& tip_t = table_or_throw(run, tip_svc->name);
    const auto& t_ns = tip_t.col_i64(rf::csv::t_ns);
    const auto tip = vec3_columns(tip_t, rf::csv::tip_xyz);
    if (tip_svc->kind() == config::ServiceKind::station) {
      tr.reference_service = tip_svc->name;
      tr.reference_source = "station.ref";
      tr.stats = tracking_error_same_rows(t_ns, tip, vec3_columns(tip_t, rf::csv::ref_xyz), run.start_time_ns, tr.settle_s);
      tr.lag_stats = tr.stats;  // the reference is logged on the tip's own rows: no path delay
    } else {
      plant_figures(run, *tip_svc, ctrl_svc, t_ns, tip, tr);
    }
    check_window(run, *tip_svc, tip_t.rows(), tr);
  } catch (const AnalysisError& e) {
    tr.error = e.what();
    tr.stats.reset();
  }
  if (!tr.stats) tr.lag_stats.reset();
  return tr;
}

/// `stats` as `<prefix>rms_mm`, ..., `<prefix>samples` (prefix "" or "lag_").
void put_stats(nlohmann::json& t, const std::string& prefix, const TrackingStats& stats) {
  t[prefix + "rms_mm"] = stats.rms_mm;
  t[prefix + "max_mm"] = stats.max_mm;
  t[prefix + "p99_mm"] = stats.p99_mm;
  t[prefix + "mean_mm"] = stats.mean_mm;
  t[prefix + "samples"] = stats.samples;
}

nlohmann::json tracking_json(const TrackingResult& tr) {
  nlohmann::json t = {{"settle_s", tr.settle_s},
                      {"tip_service", tr.tip_service},
                      {"reference_service", tr.reference_service},
                      {"reference_source", tr.reference_source}};
  if (tr.stats) {
    put_stats(t, "", *tr.stats);
  } else {  // mean_mm absent, as summary.json has written it (tests/fixtures/analysis_golden)
    for (const char* key : {"rms_mm", "max_mm", "p99_mm"}) t[key] = nullptr;
    t["samples"] = 0;
    t["error"] = tr.error;
  }
  if (tr.window) t["window"] = to_json(*tr.window);
  t["lag_shift_s"] = tr.lag_shift_s;
  if (tr.lag_stats) {
    put_stats(t, "lag_", *tr.lag_stats);
  } else {
    for (const char* key : {"lag_rms_mm", "lag_max_mm", "lag_p99_mm", "lag_mean_mm"}) t[key] = nullptr;
    t["lag_samples"] = 0;
  }
  return t;
}

void print_tracking(const std::string& robot, const TrackingResult& tr, std::ostream& o) {
  const std::string indent = "  " + std::string(12, ' ');
  o << "  " << std::left << std::setw(12) << robot << std::right;
  if (tr.stats)
    o << " rms " << std::setprecision(3) << tr.stats->rms_mm << " mm  p99 " << tr.stats->p99_mm << " mm  max "
      << tr.stats->max_mm << " mm  (" << tr.stats->samples << " samples after " << std::setprecision(1) << tr.settle_s
      << " s, vs " << tr.reference_service << " " << tr.reference_source << ")\n";
  else if (tr.window && tr.window->truncated)
    o << " " << tr.error << "\n";
  else
    o << " n/a: " << tr.error << "\n";
  if (tr.stats && tr.window && !tr.window->gaps.empty())
    o << indent << " over a window with " << tr.window->gaps.size() << " gap(s) in its logs (below)\n";
  if (!tr.stats || tr.lag_shift_s <= 0) return;
  o << indent << " lag (shift " << std::setprecision(1) << tr.lag_shift_s * 1e3 << " ms)";
  if (tr.lag_stats)
    o << " rms " << std::setprecision(3) << tr.lag_stats->rms_mm << " mm  p99 " << tr.lag_stats->p99_mm << " mm  max "
      << tr.lag_stats->max_mm << " mm\n";
  else
    o << " n/a: no tip sample whose shifted time lies in the reference's time range\n";
}

}  // namespace

AnalyserEntry tracking_analyser() {
  return {"tracking", builtin_keys("tracking"),
          [](const RunData& run, Summary& s) {
            for (const auto& [robot, _] : run.scenario.robots) s.tracking[robot] = track_robot(run, robot);
          },
          [](const Summary& s, nlohmann::json& out) {
            out[rf::summary::tracking] = nlohmann::json::object();
            for (const auto& [robot, tr] : s.tracking) out[rf::summary::tracking][robot] = tracking_json(tr);
          },
          [](const Summary& s, std::ostream& o) {
            o << "tracking (after settle):\n";
            for (const auto& [robot, tr] : s.tracking) print_tracking(robot, tr, o);
          }};
}

}  // namespace teleop::analysis
