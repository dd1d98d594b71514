// The QoS profiles without DDS traffic: the enum name tables, QosOverrides / with_overrides,
// describe() and the request-vs-offered rule qos_incompatibility(), one policy at a time (both
// directions where the rule is asymmetric, and the equal case), and the profiles table of
// docs/topics.md against the registry. qos_dds_test.cpp checks the same rule against Cyclone itself.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "dds/qos_profiles.hpp"

namespace td = teleop::dds;
using teleop::from_name;
using teleop::names_list;
using teleop::to_name;

namespace {

// A profile with every policy at its weakest: best effort, volatile, no deadline, automatic
// liveliness with an infinite lease, zero latency budget. Each rule test strengthens one policy.
td::QosProfile weakest() {
  td::QosProfile p;
  p.name = "test";
  p.reliability = td::Reliability::best_effort;
  return p;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Every enumerator's name reads back as that enumerator, and no two share a name.
template <typename E>
void expect_round_trip() {
  const auto table = enum_names(E{});
  for (const auto& entry : table) {
    EXPECT_EQ(to_name(entry.value), entry.name);
    EXPECT_EQ(from_name<E>(entry.name), entry.value) << entry.name;
    int same = 0;
    for (const auto& other : table) same += (other.name == entry.name) ? 1 : 0;
    EXPECT_EQ(same, 1) << entry.name;
  }
  EXPECT_FALSE(from_name<E>("no_such_kind").has_value());
}

// weakest() with one policy changed.
template <typename V>
td::QosProfile with(V td::QosProfile::*field, V value) {
  td::QosProfile p = weakest();
  p.*field = value;
  return p;
}

// A rule where `strong` requested needs `strong` offered: `weak` offered gives `why`, and `strong`
// offered matches both, as does each against itself.
void expect_stronger_offer_needed(const td::QosProfile& strong, const std::string& why,
                                  const td::QosProfile& weak = weakest()) {
  EXPECT_EQ(td::qos_incompatibility(weak, strong), why);
  EXPECT_EQ(td::qos_incompatibility(strong, weak), std::nullopt);
  EXPECT_EQ(td::qos_incompatibility(strong, strong), std::nullopt);
  EXPECT_EQ(td::qos_incompatibility(weak, weak), std::nullopt);
}

// The rule for an optional duration (deadline, liveliness lease; empty = infinite): the writer must
// offer a period no longer than the reader requests. `slower_why` is the reason for `longer`
// offered against `shorter` requested, `infinite_why` for no offer against `shorter`.
void expect_no_longer_offer(std::optional<double> td::QosProfile::*field, double shorter, double longer,
                            const std::string& slower_why, const std::string& infinite_why) {
  const td::QosProfile infinite = weakest();
  td::QosProfile short_p = weakest();
  short_p.*field = shorter;
  td::QosProfile long_p = weakest();
  long_p.*field = longer;
  EXPECT_EQ(td::qos_incompatibility(long_p, short_p), slower_why);
  EXPECT_EQ(td::qos_incompatibility(infinite, short_p), infinite_why);
  EXPECT_EQ(td::qos_incompatibility(short_p, long_p), std::nullopt);
  EXPECT_EQ(td::qos_incompatibility(short_p, infinite), std::nullopt);
  EXPECT_EQ(td::qos_incompatibility(short_p, short_p), std::nullopt);
}

}  // namespace

// ---- name tables ------------------------------------------------------------------------------

TEST(QosNames, EveryTableRoundTrips) {
  expect_round_trip<td::Reliability>();
  expect_round_trip<td::HistoryKind>();
  expect_round_trip<td::Durability>();
  expect_round_trip<td::LivelinessKind>();
}

TEST(QosNames, SpellingsOfTheScenarioFiles) {
  // The contract with the scenario reader (BRIEF-QOS-CONTRACT): these exact words are accepted.
  EXPECT_EQ(names_list<td::Reliability>(), "best_effort or reliable");
  EXPECT_EQ(names_list<td::HistoryKind>(), "keep_last or keep_all");
  EXPECT_EQ(names_list<td::Durability>(), "volatile or transient_local");
  EXPECT_EQ(names_list<td::LivelinessKind>(), "automatic, manual_by_participant or manual_by_topic");
  EXPECT_EQ(from_name<td::Durability>("volatile"), td::Durability::volatile_kind);
}

// ---- overrides --------------------------------------------------------------------------------

TEST(QosOverrides, EmptyUntilAnyPolicyIsSet) {
  EXPECT_TRUE(td::QosOverrides{}.empty());
  const std::vector<td::QosOverrides> one_each = {
      {.reliability = td::Reliability::reliable},
      {.history_kind = td::HistoryKind::keep_all},
      {.history_depth = 5},
      {.durability = td::Durability::transient_local},
      {.deadline_s = 0.02},
      {.liveliness = td::LivelinessKind::manual_by_topic},
      {.liveliness_lease_s = 1.0},
      {.latency_budget_s = 0.005},
  };
  for (std::size_t i = 0; i < one_each.size(); ++i) EXPECT_FALSE(one_each[i].empty()) << "override #" << i;
}

TEST(QosOverrides, NoOverrideKeepsTheProfile) {
  for (const auto& name : td::qos_profile_names()) {
    const td::QosProfile& base = td::qos_profile(name);
    const td::QosProfile got = td::with_overrides(base, {});
    EXPECT_EQ(got.name, base.name);
    EXPECT_EQ(got.description, base.description);
    EXPECT_EQ(td::describe(got), td::describe(base));
  }
}

TEST(QosOverrides, EachOverrideChangesItsPolicyOnly) {
  const td::QosProfile& base = td::qos_profile("control");
  td::QosOverrides o;
  o.reliability = td::Reliability::reliable;
  o.history_kind = td::HistoryKind::keep_all;
  o.history_depth = 7;
  o.durability = td::Durability::transient_local;
  o.deadline_s = 0.02;
  o.liveliness = td::LivelinessKind::manual_by_participant;
  o.liveliness_lease_s = 1.5;
  o.latency_budget_s = 0.004;
  const td::QosProfile all = td::with_overrides(base, o);
  EXPECT_EQ(all.name, "control");
  EXPECT_EQ(all.reliability, td::Reliability::reliable);
  EXPECT_EQ(all.history_kind, td::HistoryKind::keep_all);
  EXPECT_EQ(all.history_depth, 7);
  EXPECT_EQ(all.durability, td::Durability::transient_local);
  EXPECT_EQ(all.deadline_s, 0.02);
  EXPECT_EQ(all.liveliness, td::LivelinessKind::manual_by_participant);
  EXPECT_EQ(all.liveliness_lease_s, 1.5);
  EXPECT_EQ(all.latency_budget_s, 0.004);
  EXPECT_EQ(all.max_blocking_time_s, base.max_blocking_time_s);  // not overridable

  // One at a time: the other policies stay the profile's.
  td::QosOverrides only_depth;
  only_depth.history_depth = 3;
  const td::QosProfile depth = td::with_overrides(base, only_depth);
  EXPECT_EQ(depth.history_depth, 3);
  EXPECT_EQ(depth.reliability, base.reliability);
  EXPECT_EQ(depth.history_kind, base.history_kind);
  EXPECT_EQ(depth.deadline_s, base.deadline_s);
  EXPECT_EQ(depth.liveliness_lease_s, base.liveliness_lease_s);
}

TEST(QosOverrides, InfinityRemovesDeadlineAndLease) {
  td::QosProfile base = td::qos_profile("control");  // 10 ms deadline
  base.liveliness_lease_s = 2.0;
  td::QosOverrides o;
  o.deadline_s = INFINITY;
  o.liveliness_lease_s = INFINITY;
  const td::QosProfile got = td::with_overrides(base, o);
  EXPECT_FALSE(got.deadline_s.has_value());
  EXPECT_FALSE(got.liveliness_lease_s.has_value());
  // ... and the result matches a reader that requests no deadline from a writer that offers none.
  EXPECT_EQ(td::qos_incompatibility(td::qos_profile("control_reliable"), got), std::nullopt);
}

// ---- the matching rule, one policy at a time ---------------------------------------------------

TEST(QosRule, EqualProfilesAlwaysMatch) {
  for (const auto& name : td::qos_profile_names())
    EXPECT_EQ(td::qos_incompatibility(td::qos_profile(name), td::qos_profile(name)), std::nullopt) << name;
}

TEST(QosRule, Reliability) {
  expect_stronger_offer_needed(with(&td::QosProfile::reliability, td::Reliability::reliable),
                               "reliability: the reader requests reliable, the writer offers best_effort");
}

TEST(QosRule, Durability) {
  expect_stronger_offer_needed(with(&td::QosProfile::durability, td::Durability::transient_local),
                               "durability: the reader requests transient_local, the writer offers volatile");
}

TEST(QosRule, Deadline) {
  // A reader requesting 10 ms needs a writer that promises to write at least that often.
  expect_no_longer_offer(&td::QosProfile::deadline_s, 0.010, 0.020,
                         "deadline: the reader requests 0.01 s, the writer offers 0.02 s",
                         "deadline: the reader requests 0.01 s, the writer offers infinite");
}

TEST(QosRule, LivelinessKindEveryPair) {
  const auto& table = enum_names(td::LivelinessKind{});
  for (const auto& offer : table) {
    for (const auto& request : table) {
      td::QosProfile offered = weakest();
      offered.liveliness = offer.value;
      td::QosProfile requested = weakest();
      requested.liveliness = request.value;
      const auto why = td::qos_incompatibility(offered, requested);
      // automatic < manual_by_participant < manual_by_topic: the offer must be at least the request.
      const bool weaker = static_cast<int>(offer.value) < static_cast<int>(request.value);
      SCOPED_TRACE(std::string(offer.name) + " offered, " + std::string(request.name) + " requested");
      ASSERT_EQ(why.has_value(), weaker);
      if (weaker) {
        EXPECT_EQ(*why, "liveliness: the reader requests " + std::string(request.name) + ", the writer offers " +
                            std::string(offer.name));
      }
    }
  }
}

TEST(QosRule, LivelinessLease) {
  expect_no_longer_offer(&td::QosProfile::liveliness_lease_s, 1.0, 2.0,
                         "liveliness lease: the reader requests 1 s, the writer offers 2 s",
                         "liveliness lease: the reader requests 1 s, the writer offers infinite");
}

TEST(QosRule, LatencyBudget) {
  // A writer allowed to delay 5 ms more than the reader accepts (0) does not match it.
  const td::QosProfile zero = weakest();
  EXPECT_EQ(td::qos_incompatibility(with(&td::QosProfile::latency_budget_s, 0.005), zero),
            "latency_budget: the reader requests 0 s, the writer offers 0.005 s");
  expect_stronger_offer_needed(with(&td::QosProfile::latency_budget_s, 0.002),
                               "latency_budget: the reader requests 0.002 s, the writer offers 0.005 s",
                               with(&td::QosProfile::latency_budget_s, 0.005));
}

TEST(QosRule, HistoryAndMaxBlockingTimeDoNotMatter) {
  td::QosProfile a = weakest();
  td::QosProfile b = weakest();
  b.history_kind = td::HistoryKind::keep_all;
  b.max_blocking_time_s = 5.0;
  a.history_depth = 100;
  EXPECT_EQ(td::qos_incompatibility(a, b), std::nullopt);
  EXPECT_EQ(td::qos_incompatibility(b, a), std::nullopt);
}

TEST(QosRule, EveryViolatedPolicyIsNamed) {
  td::QosProfile offered = weakest();
  offered.latency_budget_s = 0.001;
  td::QosProfile requested = weakest();
  requested.reliability = td::Reliability::reliable;
  requested.durability = td::Durability::transient_local;
  requested.deadline_s = 0.01;
  requested.liveliness = td::LivelinessKind::manual_by_topic;
  requested.liveliness_lease_s = 1.0;
  const auto why = td::qos_incompatibility(offered, requested);
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(*why,
            "reliability: the reader requests reliable, the writer offers best_effort; "
            "durability: the reader requests transient_local, the writer offers volatile; "
            "deadline: the reader requests 0.01 s, the writer offers infinite; "
            "liveliness: the reader requests manual_by_topic, the writer offers automatic; "
            "liveliness lease: the reader requests 1 s, the writer offers infinite; "
            "latency_budget: the reader requests 0 s, the writer offers 0.001 s");
}

TEST(QosRule, DurationsCompareInTheNanosecondsGivenToDds) {
  // 10 ms + 1e-13 s rounds to the same 10'000'000 ns as 10 ms, so Cyclone sees equal deadlines.
  td::QosProfile offered = weakest();
  offered.deadline_s = 0.010 + 1e-13;
  td::QosProfile requested = weakest();
  requested.deadline_s = 0.010;
  EXPECT_EQ(td::qos_incompatibility(offered, requested), std::nullopt);
  offered.deadline_s = 0.010 + 1e-9;  // one nanosecond more is longer
  EXPECT_TRUE(td::qos_incompatibility(offered, requested).has_value());
}

TEST(QosRule, ConsequencesDocumentedInTopicsMd) {
  // docs/topics.md, "Matching rules".
  const auto control = td::qos_profile("control");
  const auto why = td::qos_incompatibility(td::qos_profile("control_reliable"), control);
  ASSERT_TRUE(why.has_value());
  EXPECT_TRUE(contains(*why, "deadline")) << *why;
  ASSERT_TRUE(td::qos_incompatibility(td::qos_profile("telemetry"), control).has_value());
  EXPECT_TRUE(contains(*td::qos_incompatibility(control, td::qos_profile("telemetry")), "reliability"));
  EXPECT_TRUE(contains(*td::qos_incompatibility(control, td::qos_profile("control_reliable")), "reliability"));
  // The other way round both work: a best-effort, deadline-free reader takes anything.
  EXPECT_EQ(td::qos_incompatibility(control, td::qos_profile("probe")), std::nullopt);
  EXPECT_EQ(td::qos_incompatibility(td::qos_profile("run_control"), td::qos_profile("telemetry")), std::nullopt);
}

// ---- describe ---------------------------------------------------------------------------------

TEST(QosDescribe, NamesEveryPolicy) {
  EXPECT_EQ(td::describe(td::qos_profile("control")),
            "control: reliability best_effort, history keep_last 1, durability volatile, deadline 0.01 s, "
            "liveliness automatic, lease infinite, latency_budget 0 s, max_blocking_time 0.1 s");
  td::QosProfile p = weakest();
  p.history_kind = td::HistoryKind::keep_all;
  p.durability = td::Durability::transient_local;
  p.liveliness = td::LivelinessKind::manual_by_participant;
  p.liveliness_lease_s = 0.5;
  p.latency_budget_s = 0.002;
  EXPECT_EQ(td::describe(p),
            "test: reliability best_effort, history keep_all, durability transient_local, deadline infinite, "
            "liveliness manual_by_participant, lease 0.5 s, latency_budget 0.002 s, max_blocking_time 0.1 s");
}

TEST(QosDescribe, ListsTheOverriddenPolicies) {
  td::QosOverrides o;
  o.deadline_s = 0.02;
  o.history_depth = 4;
  o.liveliness_lease_s = 1.0;
  const std::string text = td::describe(td::with_overrides(td::qos_profile("control"), o));
  EXPECT_TRUE(contains(text, "deadline 0.02 s")) << text;
  EXPECT_TRUE(contains(text, "history keep_last 4")) << text;
  EXPECT_TRUE(text.ends_with(" (overrides: history, deadline, lease)")) << text;
  // An override equal to the profile's value changes nothing and is not listed.
  td::QosOverrides same;
  same.deadline_s = 0.010;
  EXPECT_FALSE(contains(td::describe(td::with_overrides(td::qos_profile("control"), same)), "overrides")) << text;
}

// ---- docs/topics.md ---------------------------------------------------------------------------

namespace {

// A duration as the docs table writes it: "-" for infinite, "0", else milliseconds ("10 ms").
std::string doc_duration(const std::optional<double>& s) {
  if (!s) return "-";
  if (*s == 0.0) return "0";
  std::ostringstream out;
  out << std::llround(*s * 1e6) / 1e3 << " ms";
  return out.str();
}

std::string doc_history(const td::QosProfile& p) {
  return p.history_kind == td::HistoryKind::keep_all ? std::string("keep_all")
                                                     : "keep_last " + std::to_string(p.history_depth);
}

// The cells of the row "| `<profile>` | ..." of the section "## QoS profiles" (the topic table
// above it has a `run_control` row too).
std::vector<std::string> doc_row(const std::string& text, const std::string& profile) {
  const auto section = text.find("\n## QoS profiles\n");
  if (section == std::string::npos) return {};
  const auto at = text.find("\n| `" + profile + "` |", section);
  if (at == std::string::npos) return {};
  const std::string line = text.substr(at + 1, text.find('\n', at + 1) - at - 1);
  std::vector<std::string> cells;
  std::stringstream in(line.substr(1));
  for (std::string cell; std::getline(in, cell, '|');) {
    const auto b = cell.find_first_not_of(' ');
    const auto e = cell.find_last_not_of(' ');
    cells.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
  }
  return cells;
}

}  // namespace

TEST(QosDocs, ProfilesTableOfTopicsMdIsTheRegistry) {
  std::ifstream file((teleop::test_paths::source_dir() / "docs/topics.md"));
  ASSERT_TRUE(file) << (teleop::test_paths::source_dir() / "docs/topics.md");
  std::stringstream buf;
  buf << file.rdbuf();
  const std::string text = buf.str();
  for (const auto& name : td::qos_profile_names()) {
    const td::QosProfile& p = td::qos_profile(name);
    const auto cells = doc_row(text, name);
    ASSERT_GE(cells.size(), 8u) << "no row for profile '" << name << "' in " << (teleop::test_paths::source_dir() / "docs/topics.md");
    SCOPED_TRACE(name);
    EXPECT_EQ(cells[1], to_name(p.reliability));
    EXPECT_EQ(cells[2], doc_history(p));
    EXPECT_EQ(cells[3], to_name(p.durability));
    EXPECT_EQ(cells[4], doc_duration(p.deadline_s));
    EXPECT_EQ(cells[5], std::string(to_name(p.liveliness)) + " (" + doc_duration(p.liveliness_lease_s) + ")");
    EXPECT_EQ(cells[6], doc_duration(p.latency_budget_s));
    EXPECT_EQ(cells[7], doc_duration(p.max_blocking_time_s));
  }
}
