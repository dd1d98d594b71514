// teleop_record: records a run's DDS traffic into an MCAP file (recorder_node.hpp).
#include <exception>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dds/env.hpp"
#include "recorder/recorder_node.hpp"
#include "runtime/signals.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Records every topic of a run (its writers in the domain and partition) into an MCAP file: "
               "the samples as on the wire (cdr), the IDL as schema (omgidl), source and arrival stamps, one "
               "channel per topic and writer, zstd chunks. Stops at SIGINT/SIGTERM or after --duration.",
               "teleop_record"};
  teleop::recorder::RecorderOptions o;
  std::string topics;
  double duration = 0;
  app.add_option("--domain", o.domain, "DDS domain id of the run")->required()->check(CLI::Range(0, 232));
  app.add_option("--partition", o.partition,
                 "the run's partition (its run id); default: the first partition whose writers appear on the domain");
  app.add_option("--out", o.out, "the MCAP file to write")->required();
  auto* d = app.add_option("--duration", duration, "stop after this many seconds")->check(CLI::PositiveNumber);
  app.add_option("--topics", topics, "only these topics (comma-separated)");
  CLI11_PARSE(app, argc, argv);
  if (d->count() > 0) o.duration_s = duration;
  std::stringstream ts(topics);
  for (std::string t; std::getline(ts, t, ',');)
    if (!t.empty()) o.topics.insert(t);
  teleop::runtime::install_stop_signal_handlers();
  teleop::dds::use_default_config_if_unset();
  try {
    const auto summary = teleop::recorder::record_run(o);
    std::cout << "recorder: summary " << summary.dump() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "teleop_record: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
