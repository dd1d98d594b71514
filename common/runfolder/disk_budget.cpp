#include "runfolder/disk_budget.hpp"

#include <sys/statvfs.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "runfolder/service_columns.hpp"

namespace teleop::runfolder {

std::uint64_t DiskBudget::files_bytes() const {
  std::uint64_t sum = 0;
  for (const auto& f : files) sum += f.bytes;
  return sum;
}

std::uint64_t DiskBudget::needed_bytes() const { return files_bytes() + margin_bytes; }

std::uint64_t DiskBudget::bytes_of(const std::string& suffix) const {
  std::uint64_t sum = 0;
  for (const auto& f : files)
    if (f.file.size() >= suffix.size() && f.file.compare(f.file.size() - suffix.size(), suffix.size(), suffix) == 0)
      sum += f.bytes;
  return sum;
}

std::uint64_t max_rows(double rate_hz, double duration_s) {
  return static_cast<std::uint64_t>(std::ceil(rate_hz * duration_s)) + 2;
}

DiskBudget estimate_run_bytes(const config::Scenario& scenario, const std::vector<const config::ServiceConfig*>& services,
                              bool launcher_folder) {
  DiskBudget b;
  for (const auto* svc : services) {
    const auto cols = service_columns(scenario, *svc);
    const std::uint64_t rows = max_rows(svc->rate_hz, scenario.duration_s);
    const std::uint64_t row = max_row_bytes(cols), header = header_bytes(cols);
    b.files.push_back({svc->name + ".csv", header + rows * row,
                       std::to_string(rows) + " rows x " + std::to_string(row) + " B (" + std::to_string(cols.size()) +
                           " columns) + " + std::to_string(header) + " B header"});
    b.files.push_back({svc->name + ".log", kLogAllowanceBytes, "allowance"});
    b.files.push_back({svc->name + ".loop.json", kLoopJsonAllowanceBytes, "allowance"});
  }
  if (launcher_folder) {
    std::error_code ec;
    const auto scenario_bytes = std::filesystem::file_size(scenario.file, ec);
    b.files.push_back({"scenario.yaml", ec ? config::kMaxScenarioBytes : scenario_bytes, "copy of the scenario"});
    b.files.push_back({"summary.json", kSummaryBaseBytes + kSummaryPerServiceBytes * scenario.services.size(), "allowance"});
    if (!scenario.hosts.empty()) b.files.push_back({"cyclonedds.<host>.xml", kHostConfigAllowanceBytes, "allowance"});
    b.files.push_back({"run.json", kRunJsonAllowanceBytes, "allowance"});
    if (scenario.record) {
      std::uint64_t messages = 0;
      for (const auto& svc : scenario.services) messages += max_rows(svc.rate_hz, scenario.duration_s) * kRecordedMessagesPerTick;
      b.files.push_back({"traffic.mcap", messages * kRecordedBytesPerMessage + kRecordingAllowanceBytes,
                         std::to_string(messages) + " messages x " + std::to_string(kRecordedBytesPerMessage) +
                             " B, uncompressed, + summary"});
      b.files.push_back({"recorder.log", kLogAllowanceBytes, "allowance"});
    }
  }
  b.margin_bytes = kMarginBytes + static_cast<std::uint64_t>(kMarginShare * static_cast<double>(b.files_bytes()));
  return b;
}

std::optional<FreeSpace> free_space(const std::filesystem::path& dir, std::string& error) {
  // The folder is made later: its nearest existing parent is on the filesystem it will be on.
  auto p = std::filesystem::absolute(dir).lexically_normal();
  std::error_code ec;
  while (!std::filesystem::exists(p, ec) && p.has_parent_path() && p.parent_path() != p) p = p.parent_path();
  struct statvfs fs {};
  if (::statvfs(p.c_str(), &fs) != 0) {
    error = "cannot check the free space of " + p.string() + ": statvfs: " + std::strerror(errno);
    return std::nullopt;
  }
  return FreeSpace{p, static_cast<std::uint64_t>(fs.f_bavail) * static_cast<std::uint64_t>(fs.f_frsize)};
}

std::string format_bytes(std::uint64_t bytes) {
  char buf[32];
  const double b = static_cast<double>(bytes);
  if (b < 1e6) std::snprintf(buf, sizeof buf, "%.1f kB", b / 1e3);
  else if (b < 1e9) std::snprintf(buf, sizeof buf, "%.1f MB", b / 1e6);
  else std::snprintf(buf, sizeof buf, "%.1f GB", b / 1e9);
  return buf;
}

std::optional<std::string> check_disk_space(const DiskBudget& budget, const std::filesystem::path& dir) {
  std::string error;
  const auto space = free_space(dir, error);
  if (!space) return error;
  if (space->available_bytes >= budget.needed_bytes()) return std::nullopt;
  const auto csv = budget.bytes_of(".csv");
  return "not enough disk space for the run folder " + dir.string() + ": the run needs up to " +
         format_bytes(budget.needed_bytes()) + " (" + std::to_string(budget.needed_bytes()) + " bytes: CSV logs " +
         format_bytes(csv) + ", other files " + format_bytes(budget.files_bytes() - csv) + ", margin " +
         format_bytes(budget.margin_bytes) + ") but the filesystem of " + space->checked.string() + " has " +
         format_bytes(space->available_bytes) + " (" + std::to_string(space->available_bytes) + " bytes) available";
}

}  // namespace teleop::runfolder
