#include "traffic_recording.hpp"

#include <csignal>
#include <cstring>

namespace teleop::launcher {

namespace {
constexpr const char* kSummaryPrefix = "recorder: summary ";
}

TrafficRecording::TrafficRecording(const std::filesystem::path& bin_dir, const std::filesystem::path& run_dir,
                                   int domain, const std::string& partition)
    : file_(run_dir / "traffic.mcap") {
  sup_.set_line_callback([this](const process::ChildInfo&, const std::string& line) {
    if (line.rfind(kSummaryPrefix, 0) == 0) printed_ = nlohmann::json::parse(line.substr(std::strlen(kSummaryPrefix)), nullptr, false);
  });
  sup_.spawn({.name = "recorder",
              .executable = bin_dir / "teleop_record",
              .args = {"--domain", std::to_string(domain), "--partition", partition, "--out", file_.string()},
              .log_file = run_dir / "recorder.log"});
}

nlohmann::json TrafficRecording::finish(std::chrono::milliseconds wait) {
  sup_.signal_all(SIGINT);
  const bool exited = sup_.wait_all_exited(wait);
  if (!exited) sup_.terminate_all(std::chrono::milliseconds(1000));
  const auto& child = sup_.children().front();
  nlohmann::json out = {{"file", file_.string()},
                        {"exit", child.exit ? child.exit->describe() : "running"},
                        {"closed", exited && child.exit && child.exit->success()}};
  if (!printed_.is_discarded() && !printed_.is_null()) out["summary"] = printed_;
  if (child.usage) out["cpu_s"] = child.usage->cpu_s, out["max_rss_kib"] = child.usage->max_rss_kib;
  return out;
}

}  // namespace teleop::launcher
