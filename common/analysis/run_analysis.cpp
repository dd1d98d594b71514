#include "analysis/run_analysis.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "analysis/builtin_analysers.hpp"
#include "runfolder/schema.hpp"

namespace teleop::analysis {
namespace {
namespace rf = runfolder;

/// Reads `svc`'s loop.json into run.loops and its received/rejected counts into run.samples.
void read_loop(const std::filesystem::path& run_dir, const config::ServiceConfig& svc, RunData& run,
               std::vector<std::string>& errors) {
  std::string err;
  auto loop = read_json_file(run_dir / (svc.name + ".loop.json"), err);
  if (!loop) {
    errors.push_back(err);
    return;
  }
  nlohmann::json& l = *loop;
  auto& smp = run.samples[svc.name];
  smp[rf::loop::received] = l.contains(rf::loop::received) ? l[rf::loop::received] : nlohmann::json::object();
  smp[rf::loop::rejected] = l.contains(rf::loop::rejected) ? l[rf::loop::rejected] : nlohmann::json::object();
  l.erase(rf::loop::received);
  l.erase(rf::loop::rejected);
  run.loops[svc.name] = std::move(l);
}

}  // namespace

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

nlohmann::json member(const nlohmann::json& j, const std::string& key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  return it == j.end() ? nlohmann::json() : *it;
}

const CsvTable* RunData::table(const std::string& service) const {
  const auto it = csv.find(service);
  return it == csv.end() ? nullptr : &it->second;
}

RunData read_run_folder(const config::Scenario& scenario, const std::filesystem::path& run_dir,
                        std::int64_t start_time_ns, std::vector<std::string>& errors) {
  RunData run{scenario, run_dir, start_time_ns, {}, {}, {}, {}, {}};
  for (const auto& svc : scenario.services) {
    try {
      auto [it, _] = run.csv.emplace(svc.name, CsvTable::read(run_dir / (svc.name + ".csv")));
      run.samples[svc.name]["csv_rows"] = it->second.rows();
      run.logs[svc.name] = log_extent(it->second, start_time_ns, scenario.duration_s, 1.0 / svc.rate_hz);
      if (it->second.skipped_rows() > 0) run.samples[svc.name]["csv_skipped_rows"] = it->second.skipped_rows();
    } catch (const AnalysisError& e) {
      run.csv_error[svc.name] = e.what();
      errors.push_back(e.what());
    }
    read_loop(run_dir, svc, run, errors);
  }
  return run;
}

Summary analyse_run(const config::Scenario& scenario, const std::filesystem::path& run_dir,
                    std::int64_t start_time_ns, const core::Registry<AnalyserEntry>& analysers) {
  if (!std::filesystem::is_directory(run_dir))
    throw AnalysisError(run_dir.string() + ": run folder does not exist");
  Summary s;
  s.analysers = analysers.entries();
  const RunData run = read_run_folder(scenario, run_dir, start_time_ns, s.errors);
  for (const AnalyserEntry* a : s.analysers) a->analyse(run, s);
  return s;
}

nlohmann::json to_json(const Summary& s) {
  nlohmann::json j = nlohmann::json::object();
  for (const AnalyserEntry* a : s.analysers) {
    nlohmann::json part = nlohmann::json::object();
    a->write(s, part);
    for (auto& [key, value] : part.items()) {
      if (!declares(*a, key))
        throw std::logic_error("analyser '" + a->name + "' wrote summary.json key '" + key +
                               "', which it does not declare in its keys");
      j[key] = std::move(value);
    }
  }
  return j;
}

std::string format_summary(const Summary& s) {
  std::ostringstream o;
  o << std::fixed;
  for (const AnalyserEntry* a : s.analysers) a->print(s, o);
  return o.str();
}

}  // namespace teleop::analysis
