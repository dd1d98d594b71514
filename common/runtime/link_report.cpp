#include "runtime/link_report.hpp"

#include "runfolder/schema.hpp"

namespace teleop::runtime {

void writer_filter_json(const dds::WriterFilter& filter, nlohmann::json& j) {
  namespace loop = runfolder::loop;
  j[loop::expected_writer] = filter.active() ? nlohmann::json(filter.expected().service) : nlohmann::json();
  j[loop::foreign] = filter.foreign_samples();
  j[loop::sequence_regressions] = filter.sequence_regressions();
  nlohmann::json writers = nlohmann::json::array();
  for (const auto& w : filter.foreign_writers()) {
    const auto& a = w.announced;
    writers.push_back({{"host", a.host},
                       {"process", a.process},
                       {"pid", a.pid},
                       {"service", a.identity ? nlohmann::json(a.identity->service) : nlohmann::json()},
                       {"run", a.identity ? nlohmann::json(a.identity->run) : nlohmann::json()},
                       {"user_data", a.user_data},
                       {"reason", w.reason},
                       {"samples", w.samples}});
  }
  j[loop::foreign_writers] = std::move(writers);
  if (filter.unrecorded_foreign_writers() > 0) j["unrecorded_foreign_writers"] = filter.unrecorded_foreign_writers();
}

}  // namespace teleop::runtime
