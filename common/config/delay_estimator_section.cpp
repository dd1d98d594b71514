// `kind: delay_estimator`: its probed links and statistics.
#include "config/fields.hpp"
#include "config/sections.hpp"

namespace teleop::config {

/// The `links:` map of a delay_estimator; the rest of its keys come from `svc`.
DelayEstimatorConfig parse_estimator(Fields links, Fields& svc) {
  DelayEstimatorConfig e;
  e.window_s = svc.number("window_s", e.window_s);
  require(e.window_s > 0 && e.window_s <= 60, svc, "window_s", "must be in (0, 60] s", fmt_num(e.window_s));
  const double every = svc.number("clock_probe_every", e.clock_probe_every);
  require(every >= 1 && every <= 1e6 && every == std::floor(every), svc, "clock_probe_every",
          "must be an integer >= 1 (ticks)", fmt_num(every));
  e.clock_probe_every = static_cast<int>(every);
  e.probe_timeout_s = svc.number("probe_timeout_s", e.probe_timeout_s);
  require(e.probe_timeout_s > 0, svc, "probe_timeout_s", "must be > 0 s", fmt_num(e.probe_timeout_s));
  links.limit_entries("links");
  for (const auto& name : links.keys()) {
    ProbedLinkConfig link;
    link.name = name;
    require(!link.name.empty() && link.name.size() <= 63, links, link.name, "link names need 1..63 characters", link.name);
    auto l = links.entry(link.name);
    link.responder = l.string("service");
    link.topic = l.topic("topic");
    if (l.has("return")) {
      auto ret = l.map("return");
      link.return_service = ret.string("service");
      link.return_topic = ret.topic("topic");
      ret.finish();
    } else {
      l.raw("return");
    }
    l.finish();
    e.links.push_back(std::move(link));
  }
  links.finish();
  if (e.links.empty()) links.fail(links.path(), "must name at least one link", "");
  return e;
}

}  // namespace teleop::config
