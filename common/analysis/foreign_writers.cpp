#include "analysis/foreign_writers.hpp"

#include <sstream>

#include "runfolder/schema.hpp"

namespace teleop::analysis {

namespace loop = runfolder::loop;

namespace {
uint64_t count(const nlohmann::json& link, const char* key) {
  return link.contains(key) && link[key].is_number_unsigned() ? link[key].get<uint64_t>() : 0;
}
}  // namespace

std::map<std::string, nlohmann::json> rejected_writers(const std::map<std::string, nlohmann::json>& loops) {
  std::map<std::string, nlohmann::json> out;
  for (const auto& [service, l] : loops) {
    if (!l.contains(loop::links) || !l[loop::links].is_object()) continue;
    for (const auto& [topic, link] : l[loop::links].items()) {
      const uint64_t foreign = count(link, loop::foreign);
      const uint64_t regressions = count(link, loop::sequence_regressions);
      if (foreign == 0 && regressions == 0) continue;
      auto& t = out[topic];
      if (t.is_null()) t = {{"readers", nlohmann::json::object()}, {"foreign", 0}, {"sequence_regressions", 0},
                            {"writers", nlohmann::json::array()}};
      t["readers"][service] = {{"expected_writer", link.value(loop::expected_writer, nlohmann::json())},
                               {"foreign", foreign},
                               {"sequence_regressions", regressions}};
      t["foreign"] = t["foreign"].get<uint64_t>() + foreign;
      t["sequence_regressions"] = t["sequence_regressions"].get<uint64_t>() + regressions;
      if (link.contains(loop::foreign_writers) && link[loop::foreign_writers].is_array())
        for (auto w : link[loop::foreign_writers]) {
          w["reader"] = service;
          t["writers"].push_back(std::move(w));
        }
    }
  }
  return out;
}

std::string rejected_writers_status(const std::map<std::string, nlohmann::json>& rejected) {
  std::string foreign, regressions;
  for (const auto& [topic, t] : rejected) {
    if (t.value("foreign", uint64_t{0}) > 0) foreign += (foreign.empty() ? "" : ", ") + topic;
    if (t.value("sequence_regressions", uint64_t{0}) > 0) regressions += (regressions.empty() ? "" : ", ") + topic;
  }
  std::string status;
  if (!foreign.empty()) status = "foreign writers rejected on " + foreign;
  if (!regressions.empty())
    status += (status.empty() ? "" : "; ") + std::string("samples out of sequence rejected on ") + regressions;
  return status;
}

std::string format_rejected_writers(const std::map<std::string, nlohmann::json>& rejected) {
  if (rejected.empty()) return "foreign writers: none\n";
  std::ostringstream o;
  o << "foreign writers (their samples rejected, docs/security.md):\n";
  for (const auto& [topic, t] : rejected) {
    o << "  " << topic << ": " << t.value("foreign", uint64_t{0}) << " samples of " << t["writers"].size()
      << " foreign writer(s), " << t.value("sequence_regressions", uint64_t{0}) << " out of sequence\n";
    for (const auto& w : t["writers"]) {
      o << "    host " << w.value("host", std::string()) << ", process " << w.value("process", std::string()) << " (pid "
        << w.value("pid", int64_t{0}) << "), read by " << w.value("reader", std::string()) << ": "
        << w.value("reason", std::string()) << ", " << w.value("samples", uint64_t{0}) << " samples\n";
    }
  }
  return o.str();
}

}  // namespace teleop::analysis
