// The writer identity (USER_DATA text) and the per-reader WriterFilter, without DDS: which writers a
// reader takes samples from, and the per-writer sequence check (docs/security.md).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "dds/writer_filter.hpp"
#include "dds/writer_identity.hpp"

namespace td = teleop::dds;

namespace {

td::WriterIdentity identity(std::string run, std::string service) {
  return td::WriterIdentity{std::move(run), std::move(service), "h1", 4242};
}

td::WriterAnnouncement announced(const std::optional<td::WriterIdentity>& id, std::string host = "h1") {
  td::WriterAnnouncement a;
  if (id) {
    a.user_data = id->to_user_data();
    a.identity = td::parse_writer_identity(a.user_data);
  }
  a.host = std::move(host);
  a.process = "teleop_station";
  a.pid = 99;
  return a;
}

/// A filter fed by a table of announcements (handle -> announcement), counting resolutions and logs.
struct Harness {
  td::WriterFilter filter;
  std::vector<std::pair<uint64_t, td::WriterAnnouncement>> writers;
  int resolutions = 0;
  std::vector<std::string> logged;
  explicit Harness(td::ExpectedWriter e) : filter(std::move(e)) {}
  td::WriterFilter::Verdict offer(uint64_t writer, uint64_t seq) {
    return filter.admit(
        writer, seq,
        [&](uint64_t h) {
          ++resolutions;
          for (const auto& [handle, a] : writers)
            if (handle == h) return a;
          return td::WriterAnnouncement{};
        },
        [&](const td::ForeignWriter& w) { logged.push_back(td::describe_foreign_writer("slave/servo_jf", w)); });
  }
};

using V = td::WriterFilter::Verdict;

}  // namespace

TEST(WriterIdentity, RoundTripsThroughItsUserDataText) {
  const td::WriterIdentity id{"seed002_exp2-20261217T093301-4711", "station", "lab1", 1234};
  const std::string text = id.to_user_data();
  EXPECT_EQ(text, "teleop/1 run=seed002_exp2-20261217T093301-4711 service=station host=lab1 pid=1234");
  const auto back = td::parse_writer_identity(text);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->run, id.run);
  EXPECT_EQ(back->service, id.service);
  EXPECT_EQ(back->host, id.host);
  EXPECT_EQ(back->pid, id.pid);
}

TEST(WriterIdentity, SpacesInAFieldCannotForgeAnother) {
  const td::WriterIdentity id{"r service=plant", "station", "my host", 1};
  const auto back = td::parse_writer_identity(id.to_user_data());
  ASSERT_TRUE(back);
  EXPECT_EQ(back->run, "r_service=plant");
  EXPECT_EQ(back->service, "station");
  EXPECT_EQ(back->host, "my_host");
}

TEST(WriterIdentity, RefusesWhatIsNotAnIdentity) {
  for (const char* text : {"", "teleop/1", "teleop/2 run=r service=s host=h pid=1", "run=r service=s host=h pid=1",
                           "teleop/1 run=r service=s host=h", "teleop/1 run= service=s host=h pid=1",
                           "teleop/1 run=r service=s host=h pid=12x", "teleop/1 run=r service=s host=h pid=1 junk",
                           "ddsperf"})
    EXPECT_FALSE(td::parse_writer_identity(text)) << text;
  // Unknown fields are ignored (a later version may add some).
  EXPECT_TRUE(td::parse_writer_identity("teleop/1 run=r service=s host=h pid=1 build=abc"));
}

TEST(WriterFilter, WhyForeignNamesTheDifference) {
  const td::ExpectedWriter e{"run-a", "station", true};
  EXPECT_FALSE(td::why_foreign(e, announced(identity("run-a", "station"))));
  EXPECT_EQ(*td::why_foreign(e, announced(std::nullopt)), "announces no teleop identity");
  EXPECT_EQ(*td::why_foreign(e, announced(identity("seed002_exp2", "station"))),
            "of another run ('seed002_exp2', expected 'run-a')");
  EXPECT_EQ(*td::why_foreign(e, announced(identity("run-a", "plant"))),
            "of another service ('plant', expected 'station')");
  // "" accepts any service of the run, never another run.
  const td::ExpectedWriter any{"run-a", "", false};
  EXPECT_FALSE(td::why_foreign(any, announced(identity("run-a", "plant"))));
  EXPECT_TRUE(td::why_foreign(any, announced(identity("run-b", "plant"))));
}

TEST(WriterFilter, TakesOnlyTheExpectedWriterAndResolvesEachWriterOnce) {
  Harness h({"run-a", "controller", true});
  h.writers = {{1, announced(identity("run-a", "controller"))},
               {2, announced(identity("other-run", "controller"), "h9")},
               {3, announced(std::nullopt, "h7")}};
  for (uint64_t seq = 1; seq <= 5; ++seq) {
    EXPECT_EQ(h.offer(1, seq), V::accepted);
    EXPECT_EQ(h.offer(2, seq), V::foreign);
    EXPECT_EQ(h.offer(3, seq), V::foreign);
  }
  EXPECT_EQ(h.resolutions, 3);
  EXPECT_EQ(h.filter.foreign_samples(), 10u);
  EXPECT_EQ(h.filter.sequence_regressions(), 0u);
  ASSERT_EQ(h.filter.foreign_writers().size(), 2u);
  EXPECT_EQ(h.filter.foreign_writers()[0].samples, 5u);
  EXPECT_EQ(h.filter.foreign_writers()[0].announced.host, "h9");
  // Logged once per foreign writer, naming host, process and topic.
  ASSERT_EQ(h.logged.size(), 2u);
  EXPECT_EQ(h.logged[0],
            "rejecting the samples of a foreign writer on 'slave/servo_jf': host h9, process teleop_station (pid 99), "
            "service 'controller': of another run ('other-run', expected 'run-a')");
  EXPECT_NE(h.logged[1].find("host h7"), std::string::npos);
  EXPECT_NE(h.logged[1].find("announces no teleop identity"), std::string::npos);
}

TEST(WriterFilter, DropsSequenceNumbersThatGoBackPerWriter) {
  Harness h({"run-a", "controller", true});
  h.writers = {{1, announced(identity("run-a", "controller"))}, {2, announced(identity("run-a", "controller"))}};
  std::vector<V> got;
  for (uint64_t seq : {1, 2, 3, 3, 2, 4, 10, 5, 11}) got.push_back(h.offer(1, seq));
  EXPECT_EQ(got, (std::vector<V>{V::accepted, V::accepted, V::accepted, V::regression, V::regression, V::accepted,
                                 V::accepted, V::regression, V::accepted}));
  EXPECT_EQ(h.filter.sequence_regressions(), 3u);
  // A restarted service is a new writer with the same identity: its numbering starts again.
  EXPECT_EQ(h.offer(2, 1), V::accepted);
  EXPECT_EQ(h.offer(2, 2), V::accepted);
  EXPECT_EQ(h.filter.foreign_samples(), 0u);
  EXPECT_TRUE(h.logged.empty());
}

TEST(WriterFilter, WithoutSequenceCheckRepeatsPass) {
  Harness h({"run-a", "", false});
  h.writers = {{1, announced(identity("run-a", "estimator"))}};
  for (int i = 0; i < 3; ++i) EXPECT_EQ(h.offer(1, 7), V::accepted);
  EXPECT_EQ(h.filter.sequence_regressions(), 0u);
}

TEST(WriterFilter, OffWithoutARunTakesEveryWriterAndResolvesNone) {
  Harness h({"", "controller", true});
  EXPECT_FALSE(h.filter.active());
  EXPECT_EQ(h.offer(5, 3), V::accepted);
  EXPECT_EQ(h.offer(5, 1), V::accepted);
  EXPECT_EQ(h.resolutions, 0);
}

TEST(WriterFilter, ForgetsTheLeastRecentWriterWhenFullAndStillRejects) {
  Harness h({"run-a", "controller", true});
  h.writers.push_back({1, announced(identity("run-a", "controller"))});
  for (uint64_t w = 100; w < 100 + 2 * td::WriterFilter::kTrackedWriters; ++w)
    h.writers.push_back({w, announced(std::nullopt)});
  EXPECT_EQ(h.offer(1, 1), V::accepted);
  uint64_t seq = 2;
  for (uint64_t w = 100; w < 100 + 2 * td::WriterFilter::kTrackedWriters; ++w) {
    EXPECT_EQ(h.offer(w, 1), V::foreign);
    EXPECT_EQ(h.offer(1, seq++), V::accepted);  // kept: it is the most recent each time
  }
  EXPECT_EQ(h.filter.foreign_samples(), 2 * td::WriterFilter::kTrackedWriters);
  EXPECT_EQ(h.filter.foreign_writers().size(), td::WriterFilter::kRecordedForeignWriters);
  EXPECT_EQ(h.filter.unrecorded_foreign_writers(), 2 * td::WriterFilter::kTrackedWriters - td::WriterFilter::kRecordedForeignWriters);
  EXPECT_EQ(h.offer(1, 1), V::regression);  // the expected writer's numbering was kept throughout
}
