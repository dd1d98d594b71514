// QoS overrides, the request-vs-offered matching rule and the one-line description of a profile.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "dds/qos_profiles.hpp"
#include "duration_ns.hpp"

namespace teleop::dds {
namespace {

// Shortest text that reads back as the same double ("0.01", not "0.010000").
std::string seconds_text(double s) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, s);
  return std::string(buf, res.ptr) + " s";
}

// An optional duration: empty (or +infinity) is infinite; anything else is printed as it is, so an
// invalid value (negative, NaN) shows as such.
std::string duration_text(const std::optional<double>& s) {
  return (!s || (std::isinf(*s) && *s > 0)) ? std::string("infinite") : seconds_text(*s);
}

// Durations are compared as Cyclone compares them, in whole nanoseconds after the rounding that
// make_qos applies, so the rule and the middleware agree to the last digit.
bool longer(const std::optional<double>& a, const std::optional<double>& b) {
  return detail::duration_ns(a) > detail::duration_ns(b);
}

// +infinity in an override means "no deadline / infinite lease": stored as an empty optional.
std::optional<double> finite_or_empty(double s) {
  if (std::isinf(s) && s > 0) return std::nullopt;
  return s;
}

std::string history_text(const QosProfile& p) {
  return p.history_kind == HistoryKind::keep_all ? std::string("keep_all")
                                                 : "keep_last " + std::to_string(p.history_depth);
}

// "<policy>: the reader requests <r>, the writer offers <o>"
std::string reason(std::string_view policy, const std::string& requested, const std::string& offered) {
  return std::string(policy) + ": the reader requests " + requested + ", the writer offers " + offered;
}

}  // namespace

bool QosOverrides::empty() const {
  return !reliability && !history_kind && !history_depth && !durability && !deadline_s && !liveliness &&
         !liveliness_lease_s && !latency_budget_s;
}

QosProfile with_overrides(const QosProfile& base, const QosOverrides& o) {
  QosProfile p = base;
  if (o.reliability) p.reliability = *o.reliability;
  if (o.history_kind) p.history_kind = *o.history_kind;
  if (o.history_depth) p.history_depth = *o.history_depth;
  if (o.durability) p.durability = *o.durability;
  if (o.deadline_s) p.deadline_s = finite_or_empty(*o.deadline_s);
  if (o.liveliness) p.liveliness = *o.liveliness;
  if (o.liveliness_lease_s) p.liveliness_lease_s = finite_or_empty(*o.liveliness_lease_s);
  if (o.latency_budget_s) p.latency_budget_s = *o.latency_budget_s;
  return p;
}

std::optional<std::string> qos_incompatibility(const QosProfile& offered, const QosProfile& requested) {
  // DDS 1.4 section 2.2.3, the "RxO" policies: the offered value must be at least as strong as the
  // requested one. Enumerators are declared weakest first, so "at least as strong" is >= on the enum.
  // Same checks as Cyclone's qos_match_mask_p; partition, ownership, presentation and destination
  // order are not configurable here and equal on both ends.
  std::vector<std::string> why;
  if (offered.reliability < requested.reliability)
    why.push_back(reason("reliability", std::string(to_name(requested.reliability)),
                         std::string(to_name(offered.reliability))));
  if (offered.durability < requested.durability)
    why.push_back(reason("durability", std::string(to_name(requested.durability)),
                         std::string(to_name(offered.durability))));
  if (longer(offered.deadline_s, requested.deadline_s))
    why.push_back(reason("deadline", duration_text(requested.deadline_s), duration_text(offered.deadline_s)));
  if (offered.liveliness < requested.liveliness)
    why.push_back(reason("liveliness", std::string(to_name(requested.liveliness)),
                         std::string(to_name(offered.liveliness))));
  if (longer(offered.liveliness_lease_s, requested.liveliness_lease_s))
    why.push_back(reason("liveliness lease", duration_text(requested.liveliness_lease_s),
                         duration_text(offered.liveliness_lease_s)));
  if (longer(offered.latency_budget_s, requested.latency_budget_s))
    why.push_back(
        reason("latency_budget", seconds_text(requested.latency_budget_s), seconds_text(offered.latency_budget_s)));
  if (why.empty()) return std::nullopt;
  std::string out = why.front();
  for (std::size_t i = 1; i < why.size(); ++i) out += "; " + why[i];
  return out;
}

std::string describe(const QosProfile& p) {
  std::string out = p.name + ": reliability " + std::string(to_name(p.reliability)) + ", history " +
                    history_text(p) + ", durability " + std::string(to_name(p.durability)) + ", deadline " +
                    duration_text(p.deadline_s) + ", liveliness " + std::string(to_name(p.liveliness)) +
                    ", lease " + duration_text(p.liveliness_lease_s) + ", latency_budget " +
                    seconds_text(p.latency_budget_s) + ", max_blocking_time " + seconds_text(p.max_blocking_time_s);
  // Name the policies that differ from the defined profile of that name, so a log line shows what a
  // scenario changed without the reader having to know the table.
  const auto names = qos_profile_names();
  if (std::find(names.begin(), names.end(), p.name) == names.end()) return out;
  const QosProfile& base = qos_profile(p.name);
  std::vector<std::string_view> changed;
  if (p.reliability != base.reliability) changed.push_back("reliability");
  if (history_text(p) != history_text(base)) changed.push_back("history");
  if (p.durability != base.durability) changed.push_back("durability");
  if (p.deadline_s != base.deadline_s) changed.push_back("deadline");
  if (p.liveliness != base.liveliness) changed.push_back("liveliness");
  if (p.liveliness_lease_s != base.liveliness_lease_s) changed.push_back("lease");
  if (p.latency_budget_s != base.latency_budget_s) changed.push_back("latency_budget");
  if (p.max_blocking_time_s != base.max_blocking_time_s) changed.push_back("max_blocking_time");
  if (changed.empty()) return out;
  out += " (overrides:";
  for (std::size_t i = 0; i < changed.size(); ++i) out += (i == 0 ? " " : ", ") + std::string(changed[i]);
  return out + ")";
}

}  // namespace teleop::dds
