#pragma once
/// Whether the host's load spoiled a real-time run (summary.json `host_load`; its keys:
/// runfolder::summary::load).
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace teleop::analysis {

/// The load figures of one real-time loop.
struct LoopLoad {
  double skipped_deadlines_pct = 0.0;  ///< skipped / (ticks + skipped) [%]
  double wake_latency_p99_us = 0.0;    ///< its loop.json's wake_latency_p99_us [us]
  double period_us = 0.0;              ///< 1e6 / nominal_rate_hz [us]
  bool too_loaded = false;             ///< over one of HostLoad's limits
};

/// Real-time loops that the host's load spoiled.
struct HostLoad {
  /// A loop that skipped more of its deadlines is too loaded [%].
  static constexpr double kMaxSkippedPct = 1.0;
  /// A loop whose wake-up latency p99 exceeds this fraction of its period is too loaded [1].
  static constexpr double kMaxWakeP99OfPeriod = 0.1;
  bool too_loaded = false;               ///< some loop is
  std::map<std::string, LoopLoad> loops;  ///< by service: every loop that ran in real time
};

/// A loop that skipped more than 1 % of its deadlines, or whose wake-up latency p99 exceeded a
/// tenth of its period, makes the run's figures not representative. `loops`: the loop.json of each
/// service. Empty if no loop ran in real time (a lockstep run).
std::optional<HostLoad> host_load(const std::map<std::string, nlohmann::json>& loops);

/// summary.json's `host_load`: {too_loaded, limits, loops}; null for an empty `load`.
nlohmann::json to_json(const std::optional<HostLoad>& load);

}  // namespace teleop::analysis
