#include "analysis/run_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <unordered_set>

#include "analysis/foreign_writers.hpp"
#include "analysis/yaml_json.hpp"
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

std::optional<nlohmann::json> read_json_file(const std::filesystem::path& path, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = path.string() + ": cannot open (missing file?)";
    return std::nullopt;
  }
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    error = path.string() + ": not valid JSON: " + e.what();
    return std::nullopt;
  }
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `j[key]` if j is an object that has it, else null (so chains of look-ups never throw).
nlohmann::json member(const nlohmann::json& j, const std::string& key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  return it == j.end() ? nlohmann::json() : *it;
}

/// Constant delay of a link's latency block [s], 0 without one.
double configured_delay_s(const config::LinkConfig& link) { return link.latency ? link.latency->delay_s : 0.0; }

/// The reader links of a service that may carry a latency block.
std::vector<const config::LinkConfig*> reader_links(const config::ServiceConfig& svc) {
  if (const auto* plant = std::get_if<config::PlantConfig>(&svc.role)) return {&plant->command_in};
  if (const auto* c = std::get_if<config::ControllerConfig>(&svc.role)) return {&c->reference_in, &c->state_in};
  return {};
}

nlohmann::json injected_json(const dds::LinkImpairment& imp) {
  return {{"delay_ms", imp.delay_s * 1e3},
          {"jitter", std::string(to_name(imp.jitter))},
          {"jitter_ms", imp.jitter_s * 1e3},
          {"loss_probability", imp.loss_probability},
          {"seed", imp.seed},
          {"preserve_order", imp.preserve_order}};
}

/// One estimate of a delay_estimator: the loop.json "estimates" entry plus the estimator's name.
struct Estimate {
  std::string estimator_service;
  nlohmann::json estimate;
};

/// Every estimate of every `*.loop.json` in `run_dir` of kind "delay_estimator", in file-name order.
/// Such services are not in config::ServiceKind, hence the scan instead of the scenario's list.
/// Unreadable loop.json files of services not in `scenario` are reported in `errors` (those of its
/// services already are).
std::vector<Estimate> delay_estimates(const std::filesystem::path& run_dir, const config::Scenario& scenario,
                                      std::vector<std::string>& errors) {
  const std::string suffix = ".loop.json";
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(run_dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<Estimate> out;
  for (const auto& file : files) {
    const std::string fname = file.filename().string();
    const std::string stem = fname.substr(0, fname.size() - suffix.size());
    std::string err;
    const auto j = read_json_file(file, err);
    if (!j) {
      const bool known = std::any_of(scenario.services.begin(), scenario.services.end(),
                                     [&](const config::ServiceConfig& s) { return s.name == stem; });
      if (!known) errors.push_back(err);
      continue;
    }
    if (!j->is_object() || j->value(rf::loop::kind, std::string()) != "delay_estimator") continue;
    const auto est = j->find(rf::loop::estimates);
    if (est == j->end() || !est->is_object()) {
      errors.push_back(file.string() + ": delay_estimator without an \"estimates\" object");
      continue;
    }
    const std::string service = j->contains(rf::loop::service) && (*j)[rf::loop::service].is_string()
                                    ? (*j)[rf::loop::service].get<std::string>() : stem;
    for (const auto& [link, e] : est->items()) {
      if (!e.is_object()) continue;
      nlohmann::json copy = e;
      if (!copy.contains(rf::loop::estimate_link)) copy[rf::loop::estimate_link] = link;
      out.push_back({service, std::move(copy)});
    }
  }
  return out;
}

/// Seconds since the run start of a t_ns stamp.
double since_start_s(std::int64_t t_ns, std::int64_t start_time_ns) {
  return static_cast<double>(t_ns - start_time_ns) * 1e-9;
}

/// The window [from_s, run end] over the logs of `services` (those without an extent are left out):
/// where their data ends, whether one ends early and which, and their gaps inside it.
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

/// "truncated: plant log ends at 3.003 s (run 10 s)": why a figure over `w` is not given.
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

nlohmann::json gaps_json(const std::vector<LogGap>& gaps) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& g : gaps) out.push_back({{"from_s", g.from_s}, {"to_s", g.to_s}});
  return out;
}

nlohmann::json extent_json(const LogExtent& e) {
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  return {{"rows", e.rows},           {"starts_at_s", opt(e.starts_at_s)}, {"ends_at_s", opt(e.ends_at_s)},
          {"expected_end_s", e.expected_end_s}, {"gap_limit_s", e.gap_limit_s}, {"truncated", e.truncated},
          {"cut_last_line", e.cut_last_line}, {"gaps", gaps_json(e.gaps)}};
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

nlohmann::json to_json(const DataWindow& w) {
  nlohmann::json j = {{"from_s", w.from_s}, {"to_s", w.to_s}, {"expected_to_s", w.expected_to_s},
                      {"truncated", w.truncated}, {"gaps", gaps_json(w.gaps)}};
  if (w.truncated) j["truncated_by"] = w.truncated_by;
  return j;
}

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

Summary analyse_run(const config::Scenario& scenario, const std::filesystem::path& run_dir,
                    std::int64_t start_time_ns) {
  if (!std::filesystem::is_directory(run_dir))
    throw AnalysisError(run_dir.string() + ": run folder does not exist");

  Summary s;
  s.run.start_time_ns = start_time_ns;
  s.run.duration_s = scenario.duration_s;
  s.scenario_file = scenario.file;
  if (!scenario.file.empty()) {
    try {
      s.scenario = yaml_to_json(read_text(scenario.file));
    } catch (const AnalysisError& e) {
      s.errors.push_back(scenario.file.string() + ": " + e.what());
    }
  }

  // Load every service's files once; remember why one is missing.
  std::map<std::string, CsvTable> csv;
  std::map<std::string, std::string> csv_error;
  for (const auto& svc : scenario.services) {
    const auto csv_path = run_dir / (svc.name + ".csv");
    try {
      auto [it, _] = csv.emplace(svc.name, CsvTable::read(csv_path));
      s.samples[svc.name]["csv_rows"] = it->second.rows();
      s.logs[svc.name] = log_extent(it->second, start_time_ns, scenario.duration_s, 1.0 / svc.rate_hz);
      if (it->second.skipped_rows() > 0) s.samples[svc.name]["csv_skipped_rows"] = it->second.skipped_rows();
    } catch (const AnalysisError& e) {
      csv_error[svc.name] = e.what();
      s.errors.push_back(e.what());
    }

    std::string err;
    const auto loop = read_json_file(run_dir / (svc.name + ".loop.json"), err);
    if (!loop) {
      s.errors.push_back(err);
      continue;
    }
    nlohmann::json l = *loop;
    auto& smp = s.samples[svc.name];
    smp[rf::loop::received] = l.contains(rf::loop::received) ? l[rf::loop::received] : nlohmann::json::object();
    smp[rf::loop::rejected] = l.contains(rf::loop::rejected) ? l[rf::loop::rejected] : nlohmann::json::object();
    l.erase(rf::loop::received);
    l.erase(rf::loop::rejected);
    s.loops[svc.name] = std::move(l);
  }
  s.host_load = host_load(s.loops);
  s.rejected_writers = rejected_writers(s.loops);

  for (const auto& [robot, _] : scenario.robots) {
    TrackingResult tr;
    tr.robot = robot;
    tr.settle_s = scenario.analysis.settle_s;
    const config::ServiceConfig* tip_svc = nullptr;
    const config::ServiceConfig* ctrl_svc = nullptr;
    for (const auto& svc : scenario.services) {
      if (svc.robot != robot) continue;
      // A joint-space station only commands its robot: its CSV has setpoints, no tip.
      if (!tip_svc && svc.simulates_robot()) tip_svc = &svc;
      if (!ctrl_svc && svc.kind() == config::ServiceKind::controller) ctrl_svc = &svc;
    }
    if (!tip_svc) {
      tr.error = "no station or plant service simulates robot '" + robot + "' (a joint-space station does not)";
      s.tracking[robot] = std::move(tr);
      continue;
    }
    tr.tip_service = tip_svc->name;
    try {
      const auto it = csv.find(tip_svc->name);
      if (it == csv.end()) throw AnalysisError(csv_error[tip_svc->name]);
      const CsvTable& tip_t = it->second;
      const auto& t_ns = tip_t.col_i64(rf::csv::t_ns);
      const auto tip = vec3_columns(tip_t, rf::csv::tip_xyz);
      if (tip_svc->kind() == config::ServiceKind::station) {
        tr.reference_service = tip_svc->name;
        tr.reference_source = "station.ref";
        tr.stats = tracking_error_same_rows(t_ns, tip, vec3_columns(tip_t, rf::csv::ref_xyz), start_time_ns, tr.settle_s);
        tr.lag_stats = tr.stats;  // the reference is logged on the tip's own rows: no path delay
      } else {
        tr.reference_source = "controller.ref";
        if (!ctrl_svc) throw AnalysisError("no controller commands robot '" + robot + "', so it has no reference");
        tr.reference_service = ctrl_svc->name;
        const auto cit = csv.find(ctrl_svc->name);
        if (cit == csv.end()) throw AnalysisError(csv_error[ctrl_svc->name]);
        const ReferenceSeries ref = reference_from_controller(cit->second);
        if (ref.t_ns.empty())
          throw AnalysisError(cit->second.path().string() + ": controller logged no reference sample");
        tr.stats = tracking_error_interpolated(t_ns, tip, ref, start_time_ns, tr.settle_s);
        tr.lag_shift_s = configured_delay_s(ctrl_svc->controller().reference_in) +
                        configured_delay_s(tip_svc->plant().command_in);
        if (tr.lag_shift_s == 0.0) {
          tr.lag_stats = tr.stats;
        } else {
          tr.lag_stats = tracking_error_interpolated(t_ns, tip, ref, start_time_ns, tr.settle_s,
                                                     std::llround(tr.lag_shift_s * 1e9));
          if (tr.lag_stats->samples == 0) tr.lag_stats.reset();  // no tip sample late enough for the shift
        }
      }
      std::vector<std::string> used = {tip_svc->name};
      if (!tr.reference_service.empty() && tr.reference_service != tip_svc->name) used.push_back(tr.reference_service);
      tr.window = data_window(tr.settle_s, scenario.duration_s, used, s.logs);
      if (tr.window->truncated) {
        // Figures over the part of the window that was logged would read as the run's: none.
        tr.error = truncation_text(*tr.window, s.logs) + ": no tracking figures from a cut window";
        tr.stats.reset();
      } else if (tr.stats->samples == 0) {
        std::ostringstream why;
        why << "no tip sample of " << tip_svc->name << ".csv (" << tip_t.rows() << " rows) at t >= settle_s ("
            << tr.settle_s << " s after start) with a finite reference";
        if (tip_svc->kind() == config::ServiceKind::plant) why << " inside the controller's reference time range";
        tr.error = why.str();
        tr.stats.reset();
      }
    } catch (const AnalysisError& e) {
      tr.error = e.what();
      tr.stats.reset();
    }
    if (!tr.stats) tr.lag_stats.reset();
    s.tracking[robot] = std::move(tr);
  }

  // Joint-space steps (seed 000): the response of the plant simulating the station's robot.
  for (const auto& station : scenario.services) {
    const auto* st = std::get_if<config::StationConfig>(&station.role);
    if (!st || !st->joint_reference || st->joint_reference->type != config::JointReferenceConfig::Type::step) continue;
    const config::ServiceConfig* plant = nullptr;
    const config::ServiceConfig* controller = nullptr;
    for (const auto& svc : scenario.services) {
      if (svc.robot != station.robot) continue;
      if (!plant && svc.kind() == config::ServiceKind::plant) plant = &svc;
      if (!controller && svc.kind() == config::ServiceKind::controller) controller = &svc;
    }
    const auto& ref = *st->joint_reference;
    const JointStep step{ref.time_s, ref.start_rad, ref.target_rad};
    StepResponse r;
    if (!plant) {
      r.step = step;
      r.error = "no plant simulates robot '" + station.robot + "'";
    } else if (const auto it = csv.find(plant->name); it == csv.end()) {
      r.step = step;
      r.error = csv_error[plant->name];
    } else {
      r = analyse_step_response(it->second, step, start_time_ns);
      const DataWindow w = data_window(step.time_s, scenario.duration_s, {plant->name}, s.logs);
      r.window = to_json(w);
      if (w.truncated) {  // "not settled by the end of the run" would be wrong: the log ended first
        r.metrics.reset();
        r.linear.reset();
        r.error = truncation_text(w, s.logs) + ": no step-response figures from a cut window";
      }
    }
    r.robot = station.robot;
    r.station_service = station.name;
    r.plant_service = plant ? plant->name : "";
    r.controller_service = controller ? controller->name : "";
    if (plant)
      if (const auto l = s.loops.find(plant->name); l != s.loops.end()) r.fault = member(l->second, rf::loop::fault);
    if (controller)
      if (const auto l = s.loops.find(controller->name); l != s.loops.end()) {
        r.design = member(l->second, rf::loop::design);
        const nlohmann::json rate = member(l->second, rf::loop::nominal_rate_hz);
        if (r.metrics && rate.is_number() && rate.get<double>() > 0)
          predict_linear_response(r, 1.0 / rate.get<double>(), scenario.duration_s - r.step.time_s);
      }
    s.step_response[station.robot] = std::move(r);
  }

  for (const auto& svc : scenario.services) {
    if (svc.kind() != config::ServiceKind::plant) continue;
    if (const auto it = csv.find(svc.name); it != csv.end())
      s.latency[svc.name] = analyse_tick_latency(scenario, svc, it->second, start_time_ns, scenario.analysis.settle_s);
  }

  const std::vector<Estimate> estimates = delay_estimates(run_dir, scenario, s.errors);
  for (const auto& svc : scenario.services) {
    for (const config::LinkConfig* link : reader_links(svc)) {
      if (!link->latency) continue;
      DelayEntry d;
      d.service = svc.name;
      d.topic = link->topic;
      d.injected = *link->latency;
      if (const auto l = s.loops.find(svc.name); l != s.loops.end())
        d.measured_ms = member(member(member(l->second, rf::loop::links), link->topic), rf::loop::measured_delay_ms);
      for (const auto& e : estimates) {
        if (e.estimate.value(rf::loop::estimate_responder, std::string()) != svc.name ||
            e.estimate.value(rf::loop::estimate_topic, std::string()) != link->topic)
          continue;
        d.estimator = e.estimate;
        d.estimator.erase(rf::loop::estimate_responder);  // the same as the entry's service and topic
        d.estimator.erase(rf::loop::estimate_topic);
        d.estimator["service"] = e.estimator_service;
        break;
      }
      s.delay[svc.name + ":" + link->topic] = std::move(d);
    }
  }
  return s;
}

nlohmann::json host_load(const std::map<std::string, nlohmann::json>& loops) {
  constexpr double kMaxSkippedPct = 1.0;           // of the deadlines
  constexpr double kMaxWakeP99OfPeriod = 0.1;      // of the period
  nlohmann::json out = {{"too_loaded", false},
                        {"limits", {{"skipped_deadlines_pct", kMaxSkippedPct},
                                    {"wake_latency_p99_fraction_of_period", kMaxWakeP99OfPeriod}}},
                        {"loops", nlohmann::json::object()}};
  bool any = false;
  for (const auto& [svc, l] : loops) {
    if (l.value(rf::loop::time_mode, "") != "realtime") continue;
    const double rate = l.value(rf::loop::nominal_rate_hz, 0.0);
    const double ticks = l.value(rf::loop::ticks, 0.0);
    const double skipped = l.value(rf::loop::skipped_deadlines, 0.0);
    if (rate <= 0) continue;
    any = true;
    const double period_us = 1e6 / rate;
    const double skipped_pct = ticks + skipped > 0 ? 100.0 * skipped / (ticks + skipped) : 0.0;
    const double wake_p99 = l.value(rf::loop::wake_latency_p99_us, 0.0);
    const bool bad = skipped_pct > kMaxSkippedPct || wake_p99 > kMaxWakeP99OfPeriod * period_us;
    out["loops"][svc] = {{"skipped_deadlines_pct", skipped_pct}, {"wake_latency_p99_us", wake_p99},
                         {"period_us", period_us}, {"too_loaded", bad}};
    if (bad) out["too_loaded"] = true;
  }
  return any ? out : nlohmann::json();
}

nlohmann::json to_json(const Summary& s) {
  nlohmann::json j;
  j["run"] = {{"run_id", s.run.run_id},
              {"domain", s.run.domain},
              {"partition", s.run.partition},
              {"start_time_ns", s.run.start_time_ns},
              {"duration_s", s.run.duration_s}};
  for (const auto& [k, v] : s.run.extra.items()) j["run"][k] = v;
  j["scenario_file"] = s.scenario_file.string();
  j["scenario"] = s.scenario.is_null() ? nlohmann::json::object() : s.scenario;
  j["tracking"] = nlohmann::json::object();
  for (const auto& [robot, tr] : s.tracking) {
    nlohmann::json t = {{"settle_s", tr.settle_s},
                        {"tip_service", tr.tip_service},
                        {"reference_service", tr.reference_service},
                        {"reference_source", tr.reference_source}};
    if (tr.stats) {
      t["rms_mm"] = tr.stats->rms_mm;
      t["max_mm"] = tr.stats->max_mm;
      t["p99_mm"] = tr.stats->p99_mm;
      t["mean_mm"] = tr.stats->mean_mm;
      t["samples"] = tr.stats->samples;
    } else {
      t["rms_mm"] = nullptr;
      t["max_mm"] = nullptr;
      t["p99_mm"] = nullptr;
      t["samples"] = 0;
      t["error"] = tr.error;
    }
    if (tr.window) t["window"] = to_json(*tr.window);
    t["lag_shift_s"] = tr.lag_shift_s;
    if (tr.lag_stats) {
      t["lag_rms_mm"] = tr.lag_stats->rms_mm;
      t["lag_max_mm"] = tr.lag_stats->max_mm;
      t["lag_p99_mm"] = tr.lag_stats->p99_mm;
      t["lag_mean_mm"] = tr.lag_stats->mean_mm;
      t["lag_samples"] = tr.lag_stats->samples;
    } else {
      for (const char* key : {"lag_rms_mm", "lag_max_mm", "lag_p99_mm", "lag_mean_mm"}) t[key] = nullptr;
      t["lag_samples"] = 0;
    }
    j["tracking"][robot] = std::move(t);
  }
  j["delay"] = nlohmann::json::object();
  for (const auto& [key, d] : s.delay)
    j["delay"][key] = {{"service", d.service},
                       {"topic", d.topic},
                       {"injected", injected_json(d.injected)},
                       {"measured_ms", d.measured_ms},
                       {"estimator", d.estimator}};
  j["latency"] = nlohmann::json::object();
  for (const auto& [plant, l] : s.latency) j["latency"][plant] = to_json(l);
  if (!s.step_response.empty()) {
    j["step_response"] = nlohmann::json::object();
    for (const auto& [robot, r] : s.step_response) j["step_response"][robot] = to_json(r);
  }
  j["loops"] = nlohmann::json::object();
  for (const auto& [svc, l] : s.loops) j["loops"][svc] = l;
  j["samples"] = nlohmann::json::object();
  for (const auto& [svc, smp] : s.samples) j["samples"][svc] = smp;
  j["services"] = nlohmann::json::object();
  for (const auto& [svc, e] : s.logs) j["services"][svc]["log"] = extent_json(e);
  j["errors"] = s.errors;
  j["host_load"] = s.host_load;
  j["foreign_writers"] = nlohmann::json::object();
  for (const auto& [topic, t] : s.rejected_writers) j["foreign_writers"][topic] = t;
  return j;
}

namespace {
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
}  // namespace

std::string format_summary(const Summary& s) {
  std::ostringstream o;
  o << std::fixed;
  o << "tracking (after settle):\n";
  for (const auto& [robot, tr] : s.tracking) {
    o << "  " << std::left << std::setw(12) << robot << std::right;
    if (tr.stats)
      o << " rms " << std::setprecision(3) << tr.stats->rms_mm << " mm  p99 " << tr.stats->p99_mm << " mm  max " << tr.stats->max_mm
        << " mm  (" << tr.stats->samples << " samples after " << std::setprecision(1) << tr.settle_s
        << " s, vs " << tr.reference_service << " " << tr.reference_source << ")\n";
    else if (tr.window && tr.window->truncated)
      o << " " << tr.error << "\n";
    else
      o << " n/a: " << tr.error << "\n";
    if (tr.stats && tr.window && !tr.window->gaps.empty())
      o << "  " << std::string(12, ' ') << " over a window with " << tr.window->gaps.size()
        << " gap(s) in its logs (below)\n";
    if (tr.stats && tr.lag_shift_s > 0) {
      o << "  " << std::string(12, ' ') << " lag (shift " << std::setprecision(1) << tr.lag_shift_s * 1e3 << " ms)";
      if (tr.lag_stats)
        o << " rms " << std::setprecision(3) << tr.lag_stats->rms_mm << " mm  p99 " << tr.lag_stats->p99_mm
          << " mm  max " << tr.lag_stats->max_mm << " mm\n";
      else
        o << " n/a: no tip sample whose shifted time lies in the reference's time range\n";
    }
  }
  for (const auto& [key, d] : s.delay) {
    // A json number or NaN, so that a missing figure prints as "nan" instead of throwing.
    auto num = [](const nlohmann::json& j, const char* k) {
      const nlohmann::json v = member(j, k);
      return v.is_number() ? v.get<double>() : NAN;
    };
    o << "delay " << key << "  injected " << std::setprecision(1) << d.injected.delay_s * 1e3 << " ms";
    if (d.injected.jitter != dds::LinkImpairment::Jitter::none && d.injected.jitter_s > 0)
      o << " (" << to_name(d.injected.jitter) << " jitter " << d.injected.jitter_s * 1e3 << " ms)";
    if (d.injected.loss_probability > 0)
      o << " (loss " << std::setprecision(3) << d.injected.loss_probability << ")";
    o << std::setprecision(1);
    if (d.measured_ms.is_object())
      o << "  measured p50 " << num(d.measured_ms, "p50") << " p99 " << num(d.measured_ms, "p99");
    else
      o << "  measured n/a";
    if (d.estimator.is_object()) {
      const nlohmann::json forward = member(d.estimator, rf::loop::estimate_forward_ms);
      o << "  estimator p50 " << num(forward, "p50") << " bound " << num(d.estimator, rf::loop::estimate_bound_ms)
        << " offset " << std::setprecision(2) << num(d.estimator, rf::loop::estimate_offset_ms) << " ms";
    } else {
      o << "  estimator n/a";
    }
    o << "\n";
  }
  for (const auto& [plant, l] : s.latency) {
    o << "latency " << (l.station.empty() ? "?" : l.station) << " -> " << plant << ":";
    if (l.e2e.samples == 0) {
      o << " n/a: " << l.error << "\n";
      continue;
    }
    o << std::setprecision(3) << " e2e p50 " << l.e2e.p50_ms << " p99 " << l.e2e.p99_ms << " max " << l.e2e.max_ms << " ms";
    if (l.budget_e2e_s)
      o << " (phases allow " << *l.budget_e2e_s * 1e3 << " ms; " << std::setprecision(1) << l.over_budget_pct
        << " % over by more than half a period)";
    o << "\n";
  }
  for (const auto& [svc, e] : s.logs) {
    if (!e.truncated && !e.cut_last_line && e.gaps.empty()) continue;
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
    o << "log " << svc << ":";
    for (std::size_t i = 0; i < parts.size(); ++i) o << (i ? "; " : " ") << parts[i];
    o << "\n";
  }
  if (!s.step_response.empty()) o << "step response (from the step time):\n";
  for (const auto& [robot, r] : s.step_response) o << format_step_response(r);
  o << "loops:\n";
  for (const auto& [svc, l] : s.loops) {
    auto num = [&](const char* key) { return l.contains(key) && l[key].is_number() ? l[key].get<double>() : NAN; };
    o << "  " << std::left << std::setw(12) << svc << std::right;
    if (l.value(rf::loop::time_mode, "") == "lockstep")
      o << " lockstep " << std::setprecision(0) << num(rf::loop::ticks) << " ticks at " << std::setprecision(1)
        << num(rf::loop::nominal_rate_hz) << " Hz in " << std::setprecision(2) << num(rf::loop::wall_time_s)
        << " s wall (" << std::setprecision(1) << num(rf::loop::speed) << "x real time, waited "
        << std::setprecision(2) << num(rf::loop::lockstep_wait_s) << " s)";
    else
      o << " rate " << std::setprecision(1) << num(rf::loop::rate_hz) << " Hz (nominal "
        << num(rf::loop::nominal_rate_hz) << ")  jitter p99 " << num(rf::loop::jitter_p99_us) << " us  max "
        << num(rf::loop::jitter_max_us) << " us  overruns " << std::setprecision(0) << num(rf::loop::overruns);
    if (l.contains(rf::loop::safe_stop_entries)) o << "  safe stops " << l[rf::loop::safe_stop_entries];
    o << "\n";
  }
  bool any_rejected = false;
  for (const auto& [svc, smp] : s.samples) {
    if (!smp.contains("rejected")) continue;
    for (const auto& [topic, n] : smp["rejected"].items()) {
      if (!n.is_number() || n.get<double>() == 0) continue;
      if (!any_rejected) o << "rejected samples:\n";
      any_rejected = true;
      const auto loop = s.loops.find(svc);
      const std::string reasons = loop == s.loops.end() ? "" : rejection_reasons(loop->second, topic);
      o << "  " << svc << " " << topic << ": " << n << (reasons.empty() ? "" : " (" + reasons + ")") << "\n";
    }
  }
  if (!any_rejected) o << "rejected samples: none\n";
  o << format_rejected_writers(s.rejected_writers);
  if (s.host_load.is_object() && s.host_load.value("too_loaded", false)) {
    o << "warning: host too loaded for a real-time run: figures not representative (";
    bool first = true;
    for (const auto& [svc, l] : s.host_load["loops"].items()) {
      if (!l.value("too_loaded", false)) continue;
      o << (first ? "" : "; ") << svc << ": " << std::setprecision(1) << l["skipped_deadlines_pct"].get<double>()
        << " % of deadlines skipped, wake-up p99 " << std::setprecision(0) << l["wake_latency_p99_us"].get<double>()
        << " us against " << 0.1 * l["period_us"].get<double>() << " us allowed";
      first = false;
    }
    o << "); run it in lockstep (--time lockstep) for figures that do not depend on the host\n";
  }
  for (const auto& e : s.errors) o << "warning: " << e << "\n";
  return o.str();
}

}  // namespace teleop::analysis
