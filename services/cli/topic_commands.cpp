#include "topic_commands.hpp"

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <map>
#include <memory>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "dds/env.hpp"
#include "dds/dynamic_reader.hpp"
#include "dds/raw_reader.hpp"
#include "dds/topic_types.hpp"
#include "run_lookup.hpp"
#include "runtime/signals.hpp"
#include "topic_stats.hpp"

namespace teleop::cli {

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kExitOk = 0, kExitNotFound = 1;

/// What a tool's reader asks: best effort (it matches every writer, reliable or not), a deep keep-last
/// history so that the samples between two takes of a 1 kHz topic are kept, no deadline.
dds::QosProfile tool_reader_profile() {
  dds::QosProfile p = dds::qos_profile("control");
  p.name = "tool";
  p.history_depth = 1000;
  p.deadline_s = std::nullopt;
  return p;
}

/// The writers the domain announced within `wait_s` of discovery, of partition `partition` (any if empty).
std::vector<dds::PublicationInfo> discover(const dds::Participant& p, const std::string& partition, double wait_s) {
  dds::PublicationDiscovery discovery(p);
  std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
  auto all = discovery.take_new();
  if (partition.empty()) return all;
  std::vector<dds::PublicationInfo> out;
  for (auto& pub : all)
    if (std::find(pub.partitions.begin(), pub.partitions.end(), partition) != pub.partitions.end())
      out.push_back(std::move(pub));
  return out;
}

/// The type of `topic` among the run's writers, waiting up to opt.discovery_s for one.
const dds::TopicType* type_of(const dds::Participant& p, const RunTarget& run, const std::string& topic,
                              const TopicOptions& opt, std::ostream& err) {
  for (const auto& pub : discover(p, run.partition, opt.discovery_s))
    if (pub.topic_name == topic) {
      if (const auto* t = dds::find_topic_type(pub.type_name)) return t;
      err << "teleop topic: " << topic << " has type " << pub.type_name << ", which is not in idl/teleop.idl\n";
      return nullptr;
    }
  err << "teleop topic: no writer of '" << topic << "' in run " << run.partition << " on domain " << run.domain
      << " (within " << opt.discovery_s << " s; `teleop topic list` shows the run's topics)\n";
  return nullptr;
}

/// Calls fn(sample, meta) for every sample of `topic` until the duration, the count or a signal.
template <class F>
int each_sample(const RunTarget& run, const std::string& topic, const TopicOptions& opt, F&& fn) {
  dds::use_default_config_if_unset();
  dds::Participant participant(static_cast<uint32_t>(run.domain), run.partition);
  const auto* type = type_of(participant, run, topic, opt, std::cerr);
  if (type == nullptr) return kExitNotFound;
  dds::DynamicReader reader(participant, *type, topic, tool_reader_profile());
  runtime::install_stop_signal_handlers();
  const auto end = opt.duration_s > 0 ? Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                           std::chrono::duration<double>(opt.duration_s))
                                      : Clock::time_point::max();
  long seen = 0;
  while (!runtime::stop_requested() && Clock::now() < end && (opt.count == 0 || seen < opt.count)) {
    reader.wait_for_data(100'000'000);
    reader.take_each([&](const void* sample, const dds::SampleMeta& meta) {
      if (opt.count != 0 && seen >= opt.count) return;
      ++seen;
      fn(*type, sample, meta);
    });
  }
  return kExitOk;
}

/// An echo reader of a topic written by `w`: the tool's profile with the writer's reliability and
/// durability, so that a transient-local writer's latest sample (run_control's start, each service's
/// lockstep/clock) reaches a tool that joins after it was written.
dds::QosProfile echo_reader_profile(const dds::PublicationInfo& w) {
  dds::QosProfile p = tool_reader_profile();
  p.reliability = w.reliability;
  p.durability = w.durability;
  return p;
}

/// One JSON line; `taken`: how many samples of the topic the tool took so far, this one included.
void print_sample(const std::string& topic, const dds::TopicType& type, const void* sample, const dds::SampleMeta& m,
                  uint64_t taken, std::ostream& out) {
  const nlohmann::json line = {{"topic", topic},
                               {"taken", taken},
                               {"source_time_ns", m.source_timestamp_ns},
                               {"arrival_ns", m.take_time_ns},
                               {"writer", m.writer_handle},
                               {"sample", type.to_json(sample)}};
  out << line.dump() << "\n" << std::flush;
}

std::optional<uint64_t> sequence_of(const nlohmann::json& j) {
  for (const char* key : {"sequence_number", "seq"})
    if (j.contains(key) && j[key].is_number_integer()) return j[key].get<uint64_t>();
  return std::nullopt;
}

}  // namespace

int list_runs(std::optional<int> domain, const std::filesystem::path& runs_root, const TopicOptions& opt,
              std::ostream& out) {
  if (!domain) {
    const auto runs = local_runs(runs_root);
    if (runs.empty()) out << "no run folders with a run.json under " << runs_root.string() << "\n";
    for (const auto& r : runs)
      out << r.run_id << "  domain " << r.domain << "  " << r.time_mode << "  "
          << (r.finished ? "finished" : r.launcher_alive ? "live" : "ended without summary") << "\n";
    return kExitOk;
  }
  dds::use_default_config_if_unset();
  dds::Participant participant(static_cast<uint32_t>(*domain));
  std::map<std::string, std::set<std::string>> topics_by_run;
  for (const auto& pub : discover(participant, "", opt.discovery_s)) {
    if (dds::find_topic_type(pub.type_name) == nullptr) continue;  // not one of ours (or a built-in)
    for (const auto& part : pub.partitions) topics_by_run[part].insert(pub.topic_name);
  }
  if (topics_by_run.empty()) out << "no run on domain " << *domain << "\n";
  for (const auto& [run, topics] : topics_by_run) out << run << "  " << topics.size() << " topics\n";
  return kExitOk;
}

int topic_list(const RunTarget& run, const TopicOptions& opt, std::ostream& out) {
  dds::use_default_config_if_unset();
  dds::Participant participant(static_cast<uint32_t>(run.domain), run.partition);
  std::map<std::string, std::pair<std::string, int>> topics;  // name -> (type, writers)
  for (const auto& pub : discover(participant, run.partition, opt.discovery_s)) {
    auto& t = topics[pub.topic_name];
    t.first = pub.type_name;
    ++t.second;
  }
  if (topics.empty()) {
    std::cerr << "teleop topic list: no writer in run " << run.partition << " on domain " << run.domain << "\n";
    return kExitNotFound;
  }
  for (const auto& [name, t] : topics)
    out << name << "  " << t.first << "  " << t.second << (t.second == 1 ? " writer" : " writers") << "\n";
  return kExitOk;
}

int topic_echo(const RunTarget& run, const std::vector<std::string>& topics, const TopicOptions& opt,
               std::ostream& out) {
  // One reader per topic, created when its first writer is seen; with several topics, one without
  // a writer yet is waited for while the others are echoed.
  dds::use_default_config_if_unset();
  dds::Participant participant(static_cast<uint32_t>(run.domain), run.partition);
  dds::PublicationDiscovery discovery(participant);
  struct Echoed {
    std::string name;
    std::unique_ptr<dds::DynamicReader> reader;
    uint64_t taken = 0;
  };
  std::vector<Echoed> echoed;
  for (const auto& t : topics)
    if (std::none_of(echoed.begin(), echoed.end(), [&](const Echoed& e) { return e.name == t; })) echoed.push_back({t, nullptr, 0});
  const auto add_writers = [&] {
    for (const auto& pub : discovery.take_new()) {
      if (std::find(pub.partitions.begin(), pub.partitions.end(), run.partition) == pub.partitions.end()) continue;
      for (auto& e : echoed) {
        if (e.reader || e.name != pub.topic_name) continue;
        const auto* type = dds::find_topic_type(pub.type_name);
        if (type == nullptr) {
          std::cerr << "teleop topic echo: " << e.name << " has type " << pub.type_name << ", which is not in idl/teleop.idl\n";
          continue;
        }
        e.reader = std::make_unique<dds::DynamicReader>(participant, *type, e.name, echo_reader_profile(pub));
      }
    }
  };
  std::this_thread::sleep_for(std::chrono::duration<double>(opt.discovery_s));
  add_writers();
  if (echoed.size() == 1 && !echoed.front().reader) {
    std::cerr << "teleop topic: no writer of '" << echoed.front().name << "' in run " << run.partition << " on domain "
              << run.domain << " (within " << opt.discovery_s << " s; `teleop topic list` shows the run's topics)\n";
    return kExitNotFound;
  }
  for (const auto& e : echoed)
    if (!e.reader)
      std::cerr << "teleop topic echo: no writer of '" << e.name << "' in run " << run.partition << " on domain "
                << run.domain << " yet; waiting for one\n";
  runtime::install_stop_signal_handlers();
  const auto end = opt.duration_s > 0 ? Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                           std::chrono::duration<double>(opt.duration_s))
                                      : Clock::time_point::max();
  const uint64_t every = opt.every < 1 ? 1 : static_cast<uint64_t>(opt.every);
  long printed = 0;
  auto next_discovery = Clock::now();
  while (!runtime::stop_requested() && Clock::now() < end && (opt.count == 0 || printed < opt.count)) {
    if (Clock::now() >= next_discovery) {
      add_writers();
      next_discovery = Clock::now() + std::chrono::milliseconds(200);
    }
    std::size_t taken = 0;
    for (auto& e : echoed) {
      if (!e.reader) continue;
      taken += e.reader->take_each([&](const void* sample, const dds::SampleMeta& m) {
        if (opt.count != 0 && printed >= opt.count) return;
        if (e.taken++ % every != 0) return;  // one in `every`, the first one included
        ++printed;
        print_sample(e.name, e.reader->type(), sample, m, e.taken, out);
      });
    }
    if (taken == 0) {
      if (echoed.size() == 1 && echoed.front().reader)
        echoed.front().reader->wait_for_data(100'000'000);
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  return kExitOk;
}

namespace {

void print_periods(const char* what, const WindowFigures& f, std::ostream& out) {
  if (f.samples == 0 || f.mean <= 0) {
    out << "  " << what << ": n/a\n";
    return;
  }
  out << std::fixed << std::setprecision(3) << "  " << what << ": average rate " << 1.0 / f.mean << " Hz\n"
      << std::setprecision(6) << "    min " << f.min << " s  max " << f.max << " s  std dev " << f.stddev
      << " s  window " << f.samples << "\n";
}

}  // namespace

int topic_hz(const RunTarget& run, const std::string& topic, const TopicOptions& opt, std::ostream& out) {
  RateMeter meter(opt.window);
  auto next_report = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt.report_s));
  const auto report = [&] {
    out << topic << ": " << meter.samples() << " samples, " << meter.sequence_gaps() << " missing by sequence number\n";
    print_periods("by source stamp", meter.source_periods(), out);
    print_periods("by arrival", meter.arrival_periods(), out);
    out << std::flush;
  };
  const int code = each_sample(run, topic, opt, [&](const dds::TopicType& type, const void* sample, const dds::SampleMeta& m) {
    meter.add(m.source_timestamp_ns, m.take_time_ns, sequence_of(type.to_json(sample)));
    if (Clock::now() >= next_report) {
      report();
      next_report += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt.report_s));
    }
  });
  if (code == kExitOk) report();
  return code;
}

int topic_delay(const RunTarget& run, const std::string& topic, const TopicOptions& opt, std::ostream& out) {
  Window delays(opt.window);
  auto next_report = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt.report_s));
  const auto report = [&] {
    const auto f = delays.figures();
    if (f.samples == 0) {
      out << topic << ": no sample\n";
      return;
    }
    out << std::fixed << std::setprecision(6) << topic << ": average delay " << f.mean << " s\n    min " << f.min
        << " s  max " << f.max << " s  std dev " << f.stddev << " s  window " << f.samples << "\n" << std::flush;
  };
  const int code = each_sample(run, topic, opt, [&](const dds::TopicType&, const void*, const dds::SampleMeta& m) {
    delays.add(static_cast<double>(m.take_time_ns - m.source_timestamp_ns) * 1e-9);
    if (Clock::now() >= next_report) {
      report();
      next_report += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt.report_s));
    }
  });
  if (code == kExitOk) report();
  return code;
}

}  // namespace teleop::cli
